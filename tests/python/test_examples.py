"""The example scripts of examples/ run from a clean checkout and say what is true.

Each is run as a user runs it (a subprocess from the repository root) and its functions are
checked against the independent reference (reference.py).
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import reference
from cases import CONFIGURATIONS

ROOT = Path(__file__).resolve().parents[2]


def load(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "examples" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("script", ["model_exchange_fmpy.py", "linearize_fmpy.py"])
def test_example_runs_as_a_script(fmu_file, script, tmp_path):
    out = subprocess.run([sys.executable, str(ROOT / "examples" / script), "--fmu", str(fmu_file)],
                         cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "oscillatable" in out.stdout and "fixed" in out.stdout


def test_model_exchange_example_reports_agreement(fmu_file):
    errors = load("model_exchange_fmpy").compare(fmu_file)
    for chassis, per_output in errors.items():
        for name, e in per_output.items():
            assert e < 1e-6, f"{chassis} {name}: {e}"


@pytest.mark.parametrize("name,kmh", [("oscillatable", 100), ("oscillatable", 40), ("fixed", 120)])
def test_linearization_is_the_reference_state_space(fmu_file, name, kmh):
    example = load("linearize_fmpy")
    p = CONFIGURATIONS[name]
    lin = example.Linearizer(fmu_file)
    try:
        m = lin.matrices(kmh / 3.6, p.packLocked)
    finally:
        lin.close()
    a, b = reference.state_space(p, kmh / 3.6)
    n = p.n_states
    np.testing.assert_allclose(m["A"][:n, :n], a, rtol=1e-12, atol=1e-12 * np.abs(a).max())
    np.testing.assert_allclose(m["B"][:n, 0], b[:, 0], rtol=1e-12)
    want = sorted(abs(lam) / (2 * np.pi) for lam in np.linalg.eigvals(a) if lam.imag > 0)
    got = [f for f, _ in example.yaw_modes(m["A"], p.packLocked)]
    np.testing.assert_allclose(got, want, rtol=1e-10)
