"""When an accepted loop closure is wrong: the one rule every back-end's closures are judged by."""

from __future__ import annotations

import math

import numpy as np

from slam_runner.se2 import between, wrap

WRONG_CLOSURE_M = 0.2
WRONG_CLOSURE_RAD = math.radians(5)
"""Off the truth by more than this is a wrong match, not a registration's error: four cells of the 5 cm grid,
a visible kink in a wall."""


def is_wrong_closure(measured: np.ndarray, true: np.ndarray) -> bool:
    """Whether a closure's `measured` transform (x, y, yaw from the older node to the newer one) is off the `true`
    transform between the two nodes' true poses by more than 0.2 m or 5°."""
    error = between(np.asarray(true, float), np.asarray(measured, float))
    return bool(math.hypot(error[0], error[1]) > WRONG_CLOSURE_M or abs(wrap(error[2])) > WRONG_CLOSURE_RAD)
