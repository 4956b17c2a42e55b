"""RTAB-Map's loop-closure likelihood and the constants of its Bayes filter, as the mimic computes them."""

from __future__ import annotations

import numpy as np

VIRTUAL_PLACE_PRIOR = 0.9  # Bayes/VirtualPlacePriorThr
LIKELIHOOD_EPSILON = 1e-4  # Rtabmap::adjustLikelihood's epsilon
PREDICTION_KERNEL = np.array([0.0151, 0.062, 0.16, 0.30, 0.36, 0.30, 0.16, 0.062, 0.0151])  # Bayes/PredictionLC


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
