"""The sweep's table on disk: one CSV row per finished point, appended as it finishes.

Each row is written in one ``write`` and flushed to the disk before the next point is recorded,
so a crash, Ctrl-C or SIGTERM leaves only whole rows (at worst one torn last line, which
:meth:`SweepTable.done` drops). Re-running the sweep reads the table and skips the points in it, but for
those recorded as errors (a point's last row is its answer).
"""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path

COLUMNS = ("point", "status", "exit_code", "payload_kg", "static_capacity_kg", "iterations", "wall_time_s",
           "verified", "warm_start", "message")


class SweepTable:
    """``sweep.csv`` of a sweep over ``names`` (the varied fields, one column each)."""

    def __init__(self, path: Path, names: list[str]):
        self.path = Path(path)
        self.columns = ["point", *names, *COLUMNS[1:]]

    def done(self) -> dict[int, dict]:
        """The rows already in the table, by point; a torn last line is cut off the file."""
        if not self.path.exists():
            return {}
        data = self.path.read_bytes()
        end = data.rfind(b"\n") + 1
        if end < len(data):  # a row cut short by a kill: drop it, its point is solved again
            with open(self.path, "r+b") as f:
                f.truncate(end)
            data = data[:end]
        rows = list(csv.DictReader(io.StringIO(data.decode("utf-8"))))
        if rows and list(rows[0]) != self.columns:
            from ..errors import InputError

            raise InputError(f'"{self.path}" holds a table with other columns ({", ".join(rows[0])}); '
                             "choose another --out folder for this sweep.")
        return {int(row["point"]): row for row in rows}  # a point solved again (after an error): its last row

    def sort(self) -> None:
        """Put the rows in the order of their points (they are appended as they finish), each point's in the
        order they were written; the table is replaced at once."""
        if not self.path.exists():
            return
        from ..result import write_atomic

        text = self.path.read_text(encoding="utf-8")
        lines = text.splitlines(keepends=True)
        rows = list(csv.reader(lines[1:]))
        order = sorted(range(len(rows)), key=lambda i: int(rows[i][0]))  # stable: a point's rows keep theirs
        if order != list(range(len(rows))):
            write_atomic(self.path, lines[0] + "".join(lines[1 + i] for i in order))

    def append(self, row: dict) -> None:
        """Add one finished point: a whole line, flushed to the disk."""
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=self.columns, lineterminator="\n")
        if not self.path.exists() or self.path.stat().st_size == 0:
            writer.writeheader()
        writer.writerow({k: _cell(row.get(k)) for k in self.columns})
        with open(self.path, "a", encoding="utf-8") as f:
            f.write(buffer.getvalue())
            f.flush()
            os.fsync(f.fileno())


def _cell(value):
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    return str(value).replace("\n", " ")
