"""The thesis's three setups (§6.3) as run modes, and what each means for a run's randomness."""

from __future__ import annotations

from typing import Literal

Mode = Literal["replay", "deterministic", "noisy"]
MODES: tuple[str, ...] = ("replay", "deterministic", "noisy")
DETERMINISTIC_PHYSICAL_SEED = 0
"""Setup 2's one realisation of odometry and sensor noise, the same for every candidate and seed."""


def physical_seed(mode: str, seed: int) -> int:
    """The seed of the world's own randomness (odometry, sensors): fixed in setup 2, the run's own in setup 3."""
    return DETERMINISTIC_PHYSICAL_SEED if mode == "deterministic" else seed


def check_mode(mode: str) -> None:
    if mode not in MODES:
        raise ValueError(f"unknown mode {mode!r}; expected one of {', '.join(MODES)}")
