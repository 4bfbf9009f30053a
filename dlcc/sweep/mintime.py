"""The shortest motion time for which a task carries a given payload (``dlcc mintime``).

The largest payload grows with the motion time T (a motion retimed to a longer T needs less
torque to accelerate) up to the static capacity of the ends, so the shortest T that carries
``kg`` is found by bracketing and bisection on T: from the task's own T, the bracket grows or
shrinks by a factor 1.25 until one end carries the load and the other does not, then its geometric
mean is solved until the bracket is narrower than ``tolerance`` (relative). A T carries the load
when its solve converges, verifies and reports at least ``kg``. Each solve may start from the
solution at the nearest T solved so far (:mod:`dlcc.warmstart`).

A stop request (:mod:`dlcc.interrupt`) stops the solve under way and ends the search (that solve counts
only where it kept a verified motion carrying the load): the answer is the shortest time found so far that carries the load, its bracket not
closed, or none.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field

from .. import interrupt
from ..errors import InputError
from .spec import apply

GROWTH = 1.25
MAX_BRACKET = 24   # factor-1.25 steps at most while bracketing (a factor 200 in T)


@dataclass
class MinTime:
    """The answer: the shortest time found that carries the load (None if none), the bracket,
    and every solve (time, payload, status, carries, iterations, wall time)."""

    payload_kg: float
    time_s: float | None
    bracket: tuple[float | None, float | None]
    task_time_s: float
    result: object = None          # the Result at ``time_s``
    solves: list = field(default_factory=list)
    message: str = ""
    interrupted: bool = False      # a stop request ended the search

    @property
    def exit_code(self) -> int:
        if self.interrupted:
            return 130
        return 0 if self.time_s is not None else 1

    def summary(self) -> dict:
        return {"payload_kg": self.payload_kg, "time_s": self.time_s, "bracket_s": list(self.bracket),
                "task_time_s": self.task_time_s, "message": self.message, "solves": self.solves,
                **({"interrupted": True} if self.interrupted else {})}


class _Stopped(Exception):
    """A stop request ended the search."""


def min_time(model, task, kg: float, tolerance: float = 0.005, knots: int | None = None, warm: bool = False,
             log=sys.stdout) -> MinTime:
    """The shortest motion time for which ``task`` (a YAML path) carries ``kg``."""
    from ..solve import solve
    from ..task import load_task_mapping, parse_task

    if not (math.isfinite(kg) and kg > 0):
        raise InputError(f"the payload (--payload, or min_time's kg) must be a positive number of kg, found {kg!r}.")
    if not 1e-4 <= tolerance < 0.5:
        raise InputError(f"the tolerance (--tolerance, or min_time's tolerance) is relative, from 1e-4 to 0.5; found "
                         f"{tolerance!r}.")
    raw = load_task_mapping(task)
    T0 = parse_task(raw, str(task)).time
    say = (lambda *a: print(*a, file=log, flush=True)) if log else (lambda *a: None)
    answer = MinTime(float(kg), None, (None, None), T0)
    results: dict[float, object] = {}

    def carries(T: float) -> bool:
        seed = None
        if warm and results:
            near = min(results, key=lambda t: abs(math.log(t / T)))
            seed = results[near] if results[near].payload_kg > 0 and results[near].trajectory else None
        t0 = time.perf_counter()
        result = solve(model, parse_task(apply(raw, "time", T), f"{task} at T = {T:g} s"), log=None, knots=knots,
                       seed=seed)
        ok = bool(result.verified and result.payload_kg >= kg
                  and (result.converged or result.status == "interrupted"))
        # a stopped solve tells nothing unless it kept a verified motion that carries the load (a refinement)
        stopped = result.status == "interrupted" and not ok
        if not stopped:
            results[T] = result
        answer.solves.append({"time_s": T, "payload_kg": result.payload_kg, "status": result.status,
                              "carries": None if stopped else ok, "iterations": len(result.iterations),
                              "wall_time_s": time.perf_counter() - t0})
        say(f"T = {T:.5g} s: interrupted" if stopped else f"T = {T:.5g} s: {result.payload_kg:.4f} kg "
            f"({result.status}); {'carries' if ok else 'does not carry'} {kg:g} kg")
        if interrupt.requested():
            raise _Stopped
        return ok

    try:
        return _search(answer, carries, results, T0, kg, tolerance, say)
    except _Stopped:
        return _stopped(answer, results, kg, say)


def _stopped(answer: MinTime, results: dict, kg: float, say) -> MinTime:
    """The answer of a search ended by a stop request: the shortest time solved so far that carries
    ``kg`` (verified), bracketed below by the longest shorter one that does not; or none."""
    answer.interrupted = True
    carried = [s["time_s"] for s in answer.solves if s["carries"]]
    hi = min(carried, default=None)
    lo = max((s["time_s"] for s in answer.solves if s["carries"] is False and (hi is None or s["time_s"] < hi)),
             default=None)
    count = len(answer.solves)
    if hi is None:
        answer.bracket = (lo, None)
        tried = [f"{s['time_s']:.4g}" for s in answer.solves if s["carries"] is not None]
        did = f"T = {', '.join(tried)} s {'does' if len(tried) == 1 else 'do'} not" if tried else "none finished"
        answer.message = (f"interrupted after {count} solve{'s' * (count > 1)}: no motion time solved carries "
                          f"{kg:g} kg ({did}), so none is kept and nothing is written")
    else:
        answer.time_s, answer.bracket, answer.result = hi, (lo, hi), results[hi]
        between = f"between {lo:.4f} and {hi:.4f} s" if lo is not None else f"at most {hi:.4f} s"
        answer.message = (f"interrupted after {count} solve{'s' * (count > 1)}: kept the shortest motion time found so far that "
                          f"carries {kg:g} kg, {hi:.4f} s (verified, {results[hi].payload_kg:.4f} kg); the "
                          f"shortest lies {between}, the bracket not closed to the tolerance")
    say(answer.message)
    return answer


def _search(answer: MinTime, carries, results: dict, T0: float, kg: float, tolerance: float, say) -> MinTime:
    """Bracket and bisect T (the module docstring)."""
    capacity = None
    lo = hi = None
    if carries(T0):
        hi = T0
        for _ in range(MAX_BRACKET):
            T = hi / GROWTH
            if not carries(T):
                lo = T
                break
            hi = T
    else:
        first = results[T0]
        capacity = min(first.static_capacity_kg.values()) if first.static_capacity_kg else None
        if capacity is not None and capacity < 0.0:  # the ends do not hold even the bare robot: the solve says why
            answer.message = f"no motion time carries {kg:g} kg, however slow the motion: {first.message}"
            say(answer.message)
            return answer
        if capacity is not None and capacity < kg:
            answer.message = (f"no motion time carries {kg:g} kg: the ends hold at most {capacity:.4f} kg at rest "
                              "(their static capacity), however slow the motion.")
            say(answer.message)
            return answer
        lo = T0
        for _ in range(MAX_BRACKET):
            T = lo * GROWTH
            if carries(T):
                hi = T
                break
            lo = T
    if hi is None:
        answer.message = (f"no motion time up to {lo:.4g} s carries {kg:g} kg (the task's T = {T0:g} s); the "
                          "motion may be limited by something time does not relax.")
        say(answer.message)
        answer.bracket = (lo, None)
        return answer
    if lo is None:
        answer.time_s, answer.bracket, answer.result = hi, (None, hi), results[hi]
        answer.message = (f"every motion time tried down to {hi:.4g} s carries {kg:g} kg; the shortest lies below "
                          "it (the bracket did not close).")
        say(answer.message)
        return answer
    while (hi - lo) / hi > tolerance:
        T = math.sqrt(lo * hi)
        if carries(T):
            hi = T
        else:
            lo = T
    answer.time_s, answer.bracket, answer.result = hi, (lo, hi), results[hi]
    change = (hi - T0) / T0
    answer.message = (f"the shortest motion time that carries {kg:g} kg is {hi:.4f} s (between {lo:.4f} and "
                      f"{hi:.4f} s), {abs(change) * 100:.1f}% {'longer' if change > 0 else 'shorter'} than the "
                      f"task's T = {T0:g} s; {len(answer.solves)} solves")
    say(answer.message)
    return answer
