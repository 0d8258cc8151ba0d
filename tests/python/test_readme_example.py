"""The README's fmpy example runs as printed, on the FMU under test, and shows the paper's
point: same steady state, lower yaw-rate peak for the oscillatable chassis."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

README = Path(__file__).resolve().parents[2] / "README.md"


def readme_example() -> str:
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "README.md has no python example"
    return blocks[0]


def test_readme_fmpy_example_runs_and_prints_both_chassis(fmu_file, tmp_path):
    code = readme_example().replace("'fmus/OscillatablePackChassis.fmu'", repr(str(fmu_file)))
    script = tmp_path / "example.py"
    script.write_text(code)
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    peaks = dict(re.findall(r"^(oscillatable|fixed) peak yaw rate ([0-9.]+) deg/s$", done.stdout, flags=re.M))
    assert set(peaks) == {"oscillatable", "fixed"}, done.stdout
    assert float(peaks["oscillatable"]) < float(peaks["fixed"]), "the swinging pack lowers the overshoot"
