"""What the mimic remembers: a node's signature, the node, each closure it tried, and its counters."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from slam_runner.backends.mimic.registration import RegistrationSet
from slam_runner.truth.closures import Judgement


@dataclass(frozen=True)
class Signature:
    bow: np.ndarray  # distinct words of the bag of words, sorted
    single: np.ndarray  # words that occur exactly once in the bag, sorted (rehearsal similarity)
    size: int  # quantised words in the bag, repeats included (rehearsal's denominator)
    keypoints: int  # every feature kept, quantised or not: RTAB-Map's getWords().size() (tf-idf's n_i)
    registration: RegistrationSet
    bad: bool


@dataclass
class Node:
    id: int
    t_s: float
    odom: np.ndarray
    truth: np.ndarray
    ranges: np.ndarray
    signature: Signature
    weight: int = 0
    linked: set[int] = field(default_factory=set)  # the nodes its kept loop links join it to


@dataclass(frozen=True)
class ClosureAttempt:
    """One registration tried for a loop closure: accepted, rejected by registration or by the optimiser."""

    t_s: float
    kind: str  # "global" or "proximity"
    source: int
    to: int
    inliers: int
    registered: bool
    accepted: bool
    wrong: bool
    judgement: Judgement | None = None
    evidence: dict[str, float] = field(default_factory=dict)
    """The figures RTAB-Map would log for it, under its statistic names (truth.closures.ClosureRecord)."""


@dataclass
class BackendStats:
    frames: int = 0
    rehearsal_merged: int = 0
    small_displacement_dropped: int = 0
    bad_signatures: int = 0
    keypoints: int = 0  # every frame's keypoints, summed (RTAB-Map's Keypoint/Current_frame/words)
    attempts: list[ClosureAttempt] = field(default_factory=list)
