"""RTAB-Map's loop-closure likelihood and the constants of its Bayes filter, as the mimic computes them."""

from __future__ import annotations

import numpy as np

VIRTUAL_PLACE_PRIOR = 0.9  # Bayes/VirtualPlacePriorThr
LIKELIHOOD_EPSILON = 1e-4  # Rtabmap::adjustLikelihood's epsilon
PREDICTION_LC = (0.1, 0.36, 0.30, 0.16, 0.062, 0.0151, 0.00255, 0.000324, 2.5e-05, 1.3e-06, 4.8e-08, 1.2e-09)
"""Bayes/PredictionLC's default: the virtual place's share, the place's own, then one per neighbour level
(RTAB-Map's list goes on to 6.9e-23; the levels left off weigh less than 1e-10)."""
TO_NEW_PLACE = PREDICTION_LC[0]
_LEVELS = np.array(PREDICTION_LC[1:])
PREDICTION_KERNEL = np.concatenate([_LEVELS[:0:-1], _LEVELS])  # both ways along the path, symmetric
"""A place's predicted mass over its neighbours, before BayesFilter::normalize."""


def adjusted_likelihood(score: np.ndarray) -> tuple[np.ndarray, float]:
    """Rtabmap::adjustLikelihood (Angeli's rule): a node's tf-idf score counts only where it stands out, above
    mean + deviation, and the virtual "new place" gets mean / deviation + 1. As RTAB-Map computes them, the mean and
    deviation are over the nodes that share a word at all (a zero score is ignored) and the deviation is utilite's
    uVariance, over n − 1; otherwise, with many unrelated nodes, a middling score would look outstanding."""
    scored = score[score > 0]
    mean = float(scored.mean()) if scored.size else 0.0
    std = float(scored.std(ddof=1)) if scored.size > 1 else 0.0
    if mean > 0:
        likelihood = np.where(score > mean + std, (score - (std - LIKELIHOOD_EPSILON)) / mean, 1.0)
    else:
        likelihood = np.ones_like(score)
    virtual = mean / std + 1.0 if std > LIKELIHOOD_EPSILON and scored.size else 2.0
    return likelihood, virtual


def predict(previous: np.ndarray, virtual: float) -> tuple[np.ndarray, float]:
    """BayesFilter::generatePrediction × the last posterior, for places in path order (graph neighbours are
    path neighbours until closures join them; neighbours in the short-term memory are not places). Each
    place's column gets the kernel over the places that exist and is normalised (BayesFilter::normalize) to
    1 − Bayes/PredictionLC[0], a shortfall going to the place itself, the rest, PredictionLC[0], to the new
    place; the new place keeps Bayes/VirtualPlacePriorThr and spreads the rest evenly. Mass is conserved."""
    n, half = previous.size, PREDICTION_KERNEL.size // 2
    column = 1.0 - TO_NEW_PLACE
    covered = np.convolve(np.ones(n), PREDICTION_KERNEL)[half : half + n]  # per place: its neighbours' shares
    shortfall = np.maximum(column - covered, 0.0)
    scale = column / np.maximum(covered, column)
    predicted = np.convolve(previous * scale, PREDICTION_KERNEL)[half : half + n] + previous * shortfall
    predicted += virtual * (1.0 - VIRTUAL_PLACE_PRIOR) / n
    return predicted, virtual * VIRTUAL_PLACE_PRIOR + float(previous.sum()) * TO_NEW_PLACE


def loop_hypothesis(posterior: np.ndarray, virtual: float, loop_thr: float) -> tuple[int | None, float]:
    """Rtabmap::process's choice (0.23.8): the hypothesis is the likeliest node, but its value is the sum of every
    loop hypothesis, 1 − P(virtual place) (`_highestHypothesis.second = 1-posterior.begin()->second`); it is
    accepted at or above Rtabmap/LoopThr unless it is the only one ("single hypothesis", `posterior.size() <= 2`
    with the virtual place). Returns the accepted node's index (or None) and the value RTAB-Map logs as
    Loop/Highest_hypothesis_value."""
    value = float(1.0 - virtual)
    if posterior.size < 2 or value < loop_thr:
        return None, value
    return int(np.argmax(posterior)), value
