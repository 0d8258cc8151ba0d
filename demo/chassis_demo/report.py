"""Plain-text tables and progress for the demonstration (stdout for results, stderr for progress)."""

from __future__ import annotations

import sys
import time


def table(headers: list, rows: list, align: str | None = None, indent: str = "  ") -> str:
    """An aligned text table. `align` has one letter per column, 'l' or 'r' (default: first
    column left, the others right). Cells are converted with str()."""
    cells = [[str(c) for c in headers]] + [[str(c) for c in row] for row in rows]
    n = len(headers)
    align = align or "l" + "r" * (n - 1)
    widths = [max(len(row[i]) for row in cells) for i in range(n)]

    def line(row):
        parts = [c.ljust(w) if a == "l" else c.rjust(w) for c, w, a in zip(row, widths, align)]
        return (indent + "  ".join(parts)).rstrip()

    rule = indent + "  ".join("-" * w for w in widths)
    return "\n".join([line(cells[0]), rule] + [line(row) for row in cells[1:]])


def number(x, digits: int) -> str:
    """x with `digits` decimals; '-' for None."""
    return "-" if x is None else f"{x:.{digits}f}"


class Progress:
    """A counter on stderr: rewritten in place on a terminal, milestone lines otherwise."""

    def __init__(self, label: str, total: int | None = None, stream=None):
        self.label, self.total = label, total
        self.stream = stream or sys.stderr
        self.tty = getattr(self.stream, "isatty", lambda: False)()
        self.start = time.perf_counter()
        self.done = 0
        self._milestone = 0

    def __call__(self, done: int, total: int | None = None) -> None:
        self.done, self.total = done, total or self.total
        of = f"/{self.total}" if self.total else ""
        text = f"  {self.label}: {done}{of}"
        if self.tty:
            self.stream.write("\r" + text)
            self.stream.flush()
        elif self.total and done * 4 >= (self._milestone + 1) * self.total:
            self._milestone = done * 4 // self.total
            self.stream.write(text + "\n")
            self.stream.flush()

    def finish(self, note: str = "") -> None:
        seconds = time.perf_counter() - self.start
        runs = f"{self.done} run" + ("" if self.done == 1 else "s")
        text = f"  {self.label}: done, {runs} in {seconds:.1f} s{note}"
        self.stream.write(("\r" + text + "\033[K\n") if self.tty else text + "\n")
        self.stream.flush()
