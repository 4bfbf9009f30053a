"""The sweep's table on disk: one CSV row per finished point, appended as it finishes.

Each row is written in one ``write`` and flushed to the disk before the next point is recorded,
so a crash, Ctrl-C or SIGTERM leaves only whole rows (at worst one torn last line, which
:meth:`SweepTable.done` drops). Re-running the sweep reads the table and skips the points in it.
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
        out = {}
        for row in rows:
            out.setdefault(int(row["point"]), row)
        return out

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
