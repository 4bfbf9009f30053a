"""What a dynamics defect costs in the merit: each defect row priced by its multiplier.

The merit charges the defects an exact l1 penalty, ``sum_i w_i |d_i|``. It is exact (its minimizers
are the problem's) as soon as every row's price exceeds the magnitude of that row's multiplier
``lambda_i``, the payload a unit of defect there is worth (Nocedal and Wright, Numerical
Optimization, Theorem 17.3, row by row for a weighted norm). One price for all rows must exceed the
largest multiplier: on the PUMA the track's velocity rows are worth about 86 kg per m/s (the
robot's mass) while the median row is worth 1.2. Priced at 100, a step that leaves a wrist's
second-order defect looks a hundred times worse than it is, the trust region and the step's ratio
judge that noise instead of the payload, and the iteration creeps.

Here each row's price is ``PRICE_FACTOR * |lambda_i|`` from the step's own subproblem (its duals),
between ``PRICE_FLOOR`` of the full price and the full price (the task's defect weight times the
row's impulse weight), which the subproblem's virtual controls also pay. Prices follow the
multipliers only once an iterate nearly meets the dynamics (its largest defect within 100
tolerances): from the guess, cheap defects let the first steps buy payload with broken dynamics,
and the repair then ends in a poorer local optimum (on 3 of 22 tasks of
``scripts/convergence_study.py``, by up to 0.8%). With a strict "meets the dynamics" instead, an
iterate whose defects hover just above the tolerance never gets there, and creeps as before.
"""

from __future__ import annotations

import numpy as np

PRICE_FACTOR = 2.0   # a row's price per |multiplier|: the margin above exactness
PRICE_FLOOR = 1e-3   # the least price, as a share of the full one: a row of zero multiplier still costs


class DefectPrices:
    """The merit's price of each defect row, shape (m, 2n).

    Args:
        full: The full price of each kind of row (2n,), or a scalar for all.
        m: Intervals.
    """

    def __init__(self, full, m: int):
        self.m = m
        self.reset(full)

    def reset(self, full) -> None:
        """Full prices everywhere (a raised defect weight, or a new run)."""
        self.full = np.broadcast_to(np.asarray(full, dtype=float), (self.m, np.size(full)))
        self.by_multiplier = None  # (m, 2n) once the multipliers price the rows

    def cost(self, defects: np.ndarray) -> float:
        """``sum_i w_i |d_i|`` over the defects (m, 2n)."""
        w = self.full if self.by_multiplier is None else self.by_multiplier
        return float((np.abs(defects) * w).sum())

    def update(self, multipliers: np.ndarray) -> None:
        """Price each row by its multiplier (m, 2n) from the step's subproblem."""
        full = np.broadcast_to(self.full, multipliers.shape)
        self.by_multiplier = np.clip(PRICE_FACTOR * np.abs(multipliers), PRICE_FLOOR * full, full)
