"""dlcc: dynamic load carrying capacity of mobile manipulators (Korayem, Ghariblu, Basu).

``dlcc.solve(model, task) -> Result`` computes the heaviest payload a robot carries between two
rest states in a given time within its actuators' torque-speed lines, and the trajectory.

``dlcc.min_time(model, task, kg)`` finds the shortest motion time that carries ``kg``; sweeps are
``dlcc.sweep.runner.plan`` and ``run``.

``solve``, ``min_time``, ``Result`` and ``load_result`` load on first use (PEP 562), so ``import dlcc`` and the
command line's argument parsing do not import Pinocchio, SciPy or the solvers.
"""

import sys
import types

from .errors import DlccError, InputError, SolverError

__all__ = ["solve", "min_time", "Result", "load_result", "DlccError", "InputError", "SolverError"]
__version__ = "0.1.0"

_LAZY = {"solve": "solve", "min_time": "sweep.mintime", "Result": "result", "load_result": "result"}  # -> submodule


def __getattr__(name):
    if name not in _LAZY:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f"{__name__}.{_LAZY[name]}"), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


class _Package(types.ModuleType):
    """The package module: ``dlcc.solve`` stays the function when the submodule of the same
    name is imported (which binds the submodule on its package)."""

    def __setattr__(self, name, value):
        if name == "solve" and isinstance(value, types.ModuleType):
            value = value.solve
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
