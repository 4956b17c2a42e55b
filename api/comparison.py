"""Is a candidate better than the defaults? A paired comparison on runs that share their seeds.

Both parameter sets run on the same held-out seeds, so each seed gives one difference (candidate − defaults) with
the route's and the noise's luck cancelled. Every measure compared is minimised (the proxies, and the truth
measures, which are losses), so a negative difference is an improvement. The verdict needs the Wilcoxon
signed-rank test (two-sided, no assumption of normal differences: a rare broken run is far from normal) to reject
"no difference" at `alpha`; its direction is the sign of the ranked differences, which is what the test weighs.
The 95 % interval is Student's t on the mean difference, for the size of the effect.
"""

from __future__ import annotations

import math
from statistics import fmean
from typing import Literal

import numpy as np
from pydantic import BaseModel
from scipy import stats

Verdict = Literal["better", "worse", "not distinguishable from the defaults"]
ALPHA = 0.05


class PairedComparison(BaseModel):
    """One measure of a candidate against the defaults over `n` seeds both ran on."""

    measure: str
    n: int
    candidate_mean: float
    default_mean: float
    difference_mean: float
    """Mean of (candidate − defaults) per seed: below 0, the candidate's runs are lower (better)."""
    relative_difference: float | None
    """difference_mean / default_mean (None when the defaults' mean is 0)."""
    ci_low: float | None
    ci_high: float | None
    """The 95 % t-interval of the mean difference (None with fewer than 2 pairs)."""
    p_value: float | None
    """Wilcoxon signed-rank, two-sided; 1.0 when every pair is tied, None with no pair."""
    verdict: Verdict

    def sentence(self, label: str | None = None, scale: float = 1.0, unit: str = "") -> str:
        """The verdict with its numbers, in words (values times `scale`, e.g. 100 for cm)."""

        def v(x: float) -> str:
            return f"{x * scale:.3g}{unit}"

        interval = f", 95 % CI [{v(self.ci_low)}, {v(self.ci_high)}]" if self.ci_low is not None else ""
        relative = f" ({self.relative_difference:+.0%})" if self.relative_difference is not None else ""
        p = f"p = {self.p_value:.2g}" if self.p_value is not None else "no p-value"
        return (
            f"{label or self.measure}: {self.verdict} — {v(self.candidate_mean)} against the defaults' "
            f"{v(self.default_mean)}, difference {v(self.difference_mean)}{relative}{interval}, Wilcoxon {p}, "
            f"n = {self.n}"
        )


def compare_paired(
    measure: str, candidate: list[float], default: list[float], alpha: float = ALPHA
) -> PairedComparison:
    """Candidate against defaults on paired runs (element i of both from seed i); both lists of one length."""
    if len(candidate) != len(default):
        raise ValueError("paired samples must have one length")
    n = len(candidate)
    if n == 0:
        return PairedComparison(
            measure=measure,
            n=0,
            candidate_mean=math.nan,
            default_mean=math.nan,
            difference_mean=math.nan,
            relative_difference=None,
            ci_low=None,
            ci_high=None,
            p_value=None,
            verdict="not distinguishable from the defaults",
        )
    d = np.asarray(candidate, float) - np.asarray(default, float)
    mean_d, mean_default = float(d.mean()), fmean(default)
    ci = _t_interval(d)
    p, direction = _signed_rank(d)
    verdict: Verdict = "not distinguishable from the defaults"
    if p is not None and p < alpha and direction != 0:
        verdict = "better" if direction < 0 else "worse"
    return PairedComparison(
        measure=measure,
        n=n,
        candidate_mean=fmean(candidate),
        default_mean=mean_default,
        difference_mean=mean_d,
        relative_difference=mean_d / mean_default if mean_default != 0 else None,
        ci_low=ci[0] if ci else None,
        ci_high=ci[1] if ci else None,
        p_value=p,
        verdict=verdict,
    )


def _t_interval(d: np.ndarray, level: float = 0.95) -> tuple[float, float] | None:
    if len(d) < 2:
        return None
    half = float(stats.t.ppf(0.5 + level / 2, len(d) - 1) * d.std(ddof=1) / math.sqrt(len(d)))
    return float(d.mean()) - half, float(d.mean()) + half


def _signed_rank(d: np.ndarray) -> tuple[float | None, int]:
    """(two-sided Wilcoxon p, sign of W+ − W−) over the non-zero differences; every pair tied: (1.0, 0)."""
    nonzero = d[d != 0]
    if len(nonzero) == 0:
        return 1.0, 0
    ranks = stats.rankdata(np.abs(nonzero))
    balance = float(ranks[nonzero > 0].sum() - ranks[nonzero < 0].sum())
    p = float(stats.wilcoxon(nonzero, alternative="two-sided").pvalue)
    return p, int(np.sign(balance))


class UnpairedComparison(BaseModel):
    """One measure of two candidates run on seeds of their own (a validation's repeats): is the difference of
    their means more than the runs' noise? Welch's t-test, two-sided, because the seeds are not shared."""

    measure: str
    n_a: int
    n_b: int
    mean_a: float
    mean_b: float
    p_value: float | None
    """None with fewer than 2 runs on a side; 1.0 when every run of both is the same value."""
    more_than_noise: bool

    def sentence(self, a: str, b: str) -> str:
        if self.p_value is None:
            return f"{self.measure}: too few runs to tell ({self.n_a} and {self.n_b}; at least 2 each)"
        relative = f" ({(self.mean_a - self.mean_b) / self.mean_b:+.0%})" if self.mean_b != 0 else ""
        verdict = "more than noise" if self.more_than_noise else "within noise"
        return (
            f"{self.measure}: {a} {self.mean_a:.4g} against {b} {self.mean_b:.4g}{relative} — {verdict} "
            f"(Welch p = {self.p_value:.2g}, {self.n_a} and {self.n_b} runs)"
        )


def compare_unpaired(measure: str, a: list[float], b: list[float], alpha: float = ALPHA) -> UnpairedComparison:
    """`a` against `b`, each a list of runs on seeds of its own."""
    p: float | None = None
    if len(a) >= 2 and len(b) >= 2:
        if np.ptp(a) == 0 and np.ptp(b) == 0:
            p = 1.0 if a[0] == b[0] else 0.0  # no spread at all: any difference is beyond the (absent) noise
        else:
            p = float(stats.ttest_ind(a, b, equal_var=False).pvalue)
    return UnpairedComparison(
        measure=measure,
        n_a=len(a),
        n_b=len(b),
        mean_a=fmean(a) if a else math.nan,
        mean_b=fmean(b) if b else math.nan,
        p_value=p,
        more_than_noise=p is not None and p < alpha,
    )
