"""What a sweep varies: numeric task fields by dotted name, and the grid of their values.

A name walks the task YAML's mappings (``time``, ``actuators.track.K1``, ``start.joints.track``);
an axis letter or an index picks from a list (``goal.position.x`` is the first of ``[x, y, z]``).
Values come as ``START:STOP:COUNT`` (evenly spaced, both ends included) or ``A,B,C``; a sweep YAML
gives the same under ``vary:``, one entry per name. The grid is their product, the first name
varying slowest.
"""

from __future__ import annotations

import copy
import itertools
import math
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError

AXES = {"x": 0, "y": 1, "z": 2}
MAX_POINTS = 100_000


@dataclass(frozen=True)
class Vary:
    """One varied field and its values."""

    name: str
    values: tuple[float, ...]


def _float(text: str, where: str) -> float:
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise InputError(f"{where}: {text!r} is not a number.") from None
    if not math.isfinite(value):
        raise InputError(f"{where}: {text!r} is not a finite number.")
    return value


def _count(text, where: str) -> int:
    value = _float(text, where)
    if value != int(value) or not 1 <= value <= MAX_POINTS:
        raise InputError(f"{where}: the count must be a whole number from 1 to {MAX_POINTS}, found {text!r}.")
    return int(value)


def linspace(start: float, stop: float, count: int) -> tuple[float, ...]:
    """``count`` evenly spaced values from ``start`` to ``stop``, both included."""
    if count == 1:
        return (start,)
    # 12 significant digits: 1.7, not 1.7000000000000002, in the table and the folder names
    return tuple(float(f"{start + (stop - start) * k / (count - 1):.12g}") for k in range(count))


def parse_vary(text: str) -> Vary:
    """``NAME=START:STOP:COUNT`` or ``NAME=A,B,C`` (the ``--vary`` option)."""
    name, sep, spec = str(text).partition("=")
    name, spec = name.strip(), spec.strip()
    if not sep or not name or not spec:
        raise InputError(f"--vary {text!r}: expected NAME=START:STOP:COUNT (e.g. time=1.5:3.0:16) or "
                         "NAME=A,B,C (e.g. goal.position.x=1.0,1.2,1.4).")
    where = f"--vary {name}"
    if ":" in spec:
        parts = spec.split(":")
        if len(parts) != 3:
            raise InputError(f"{where}: expected START:STOP:COUNT, found {spec!r}.")
        return Vary(name, linspace(_float(parts[0], where), _float(parts[1], where), _count(parts[2], where)))
    return Vary(name, tuple(_float(v.strip(), where) for v in spec.split(",")))


def load_sweep(path) -> list[Vary]:
    """The ``vary:`` mapping of a sweep YAML: ``NAME: {start, stop, count}`` or ``NAME: [values]``."""
    import yaml

    from ..errors import read_user_text, require_file

    path = Path(path)
    require_file(path, "sweep", "a sweep YAML file")
    try:
        raw = yaml.safe_load(read_user_text(path, "sweep", "YAML"))
    except yaml.YAMLError as exc:
        raise InputError(f'sweep file "{path}" is not valid YAML: {getattr(exc, "problem", exc)}. '
                         "Fix the syntax.") from None
    if not isinstance(raw, dict) or not isinstance(raw.get("vary"), dict) or not raw["vary"]:
        raise InputError(f'sweep file "{path}": expected a mapping with "vary:", e.g.\n'
                         "vary:\n  time: {start: 1.5, stop: 3.0, count: 16}\n  goal.position.x: [1.0, 1.2]")
    extra = set(raw) - {"vary", "description"}
    if extra:
        raise InputError(f'sweep file "{path}": unknown key(s) {sorted(extra)}; allowed: vary, description.')
    out = []
    for name, spec in raw["vary"].items():
        where = f'sweep file "{path}", vary.{name}'
        if isinstance(spec, list) and spec:
            out.append(Vary(str(name), tuple(_float(v, where) for v in spec)))
        elif isinstance(spec, dict) and set(spec) == {"start", "stop", "count"}:
            out.append(Vary(str(name), linspace(_float(spec["start"], where), _float(spec["stop"], where),
                                                _count(spec["count"], where))))
        else:
            raise InputError(f"{where}: give a list of values or {{start, stop, count}}, found {spec!r}.")
    return out


def grid(varies: list[Vary]) -> list[dict]:
    """Every combination of the varied values, the first name varying slowest."""
    names = [v.name for v in varies]
    if len(set(names)) != len(names):
        raise InputError(f"a field is varied twice ({', '.join(names)}); give each name once.")
    for v in varies:  # the same point solved again is no new answer
        repeated = sorted({x for x in v.values if v.values.count(x) > 1})
        if repeated:
            raise InputError(f"{v.name}: the values repeat {', '.join(f'{x:g}' for x in repeated)}, so the same "
                             "points would be solved again; give distinct values (a range START:STOP:COUNT "
                             "needs START and STOP apart when COUNT exceeds 1).")
    total = math.prod(len(v.values) for v in varies)
    if total > MAX_POINTS:
        raise InputError(f"the sweep has {total} points, more than {MAX_POINTS}; use fewer values.")
    return [dict(zip(names, combo)) for combo in itertools.product(*(v.values for v in varies))]


def apply(raw: dict, name: str, value: float) -> dict:
    """A copy of the task mapping ``raw`` with the numeric field ``name`` set to ``value``."""
    return with_fields(raw, {name: value})


def with_fields(raw: dict, point: dict) -> dict:
    """A copy of the task mapping ``raw`` with each numeric field of ``point`` (name -> value) set."""
    out = copy.deepcopy(raw)
    for name, value in point.items():
        keys = name.split(".")
        node = out
        for depth, key in enumerate(keys):
            node, key = _slot(node, key, name, ".".join(keys[: depth + 1]), ".".join(keys[:depth]))
            if depth < len(keys) - 1:
                node = node[key]
        current = node[key]
        if isinstance(current, bool) or not isinstance(current, (int, float, str)):
            raise InputError(f'task field "{name}" is not a number (found {current!r}); only numeric '
                             "fields can be varied.")
        node[key] = int(value) if isinstance(current, int) and float(value).is_integer() else float(value)
    return out


def _slot(node, key: str, name: str, where: str, parent: str):
    """``(node, key)`` that holds ``where``: a mapping's key, or a list's index (an axis letter or a
    number)."""
    if isinstance(node, list):
        index = AXES.get(key, int(key) if key.isdigit() else None)
        if index is None or index >= len(node):
            raise InputError(f'task field "{name}": "{where}" picks from a list of {len(node)}; use an '
                             f"index from 0 to {len(node) - 1}" + (" or x, y, z" if len(node) == 3 else "") + ".")
        return node, index
    if isinstance(node, dict):
        if key not in node:
            known = ", ".join(sorted(map(str, node))) or "none"
            raise InputError(f'task field "{name}": the task has no "{where}" (keys there: {known}). '
                             "Name a numeric field of the task file by its dotted path, e.g. time, "
                             "actuators.track.K1, goal.position.x.")
        return node, key
    raise InputError(f'task field "{name}": "{parent}" is a single value, not a mapping or a list.')
