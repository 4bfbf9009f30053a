"""dlcc: dynamic load carrying capacity of mobile manipulators (Korayem, Ghariblu, Basu).

``dlcc.solve(model, task) -> Result`` computes the heaviest payload a robot carries between two
rest states in a given time within its actuators' torque-speed lines, and the trajectory.
"""

from .errors import DlccError, InputError, SolverError
from .result import Result, load_result
from .solve import solve

__all__ = ["solve", "Result", "load_result", "DlccError", "InputError", "SolverError"]
__version__ = "0.1.0"
