"""Paired comparisons of two algorithms over the same (instance, seed) runs.

With a seeded initialiser (HABC-GA, its ablations and policies share the RRT* initial population
of a seed) two algorithms' runs on the same instance and seed form a pair, and the paired tests
below are more sensitive than the unpaired ANOVA. The report compares the config's first algorithm
(the reference ``A``) with every other one (``B``), over all instances pooled and per instance.

Definitions (where the literature offers several, these are ours):

- pairs: every (instance, seed) where both runs found a path; ``d = f_B - f_A`` (positive where
  ``A`` is better, i.e. lower).
- Wilcoxon signed-rank test (:func:`scipy.stats.wilcoxon`, two-sided, zero differences dropped,
  exact distribution where scipy uses it: up to 50 pairs without ties or zeros); ``p = 1`` when
  every pair ties.
- rank-biserial correlation (matched pairs; Kerby 2014): rank ``|d|`` over the non-zero ``d``
  (average ranks for ties), ``r = (R+ - R-) / (R+ + R-)`` with ``R+`` the rank sum where ``A`` is
  better. ``+1``: ``A`` better in every untied pair; ``0`` when every pair ties.
- geometric-mean ratio ``exp(mean(log(f_A / f_B)))`` (below 1: ``A`` lower), with a 95 %
  percentile bootstrap interval over the pairs (:func:`scipy.stats.bootstrap`, 9999 resamples,
  a generator seeded with 0, so the report is reproducible).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

__all__ = ["PairedComparison", "compare", "geo_mean_ratio", "pairs", "rank_biserial", "wilcoxon_p"]

RESAMPLES = 9999
CONFIDENCE = 0.95
BOOTSTRAP_SEED = 0


@dataclass(frozen=True)
class PairedComparison:
    """``a`` against ``b`` over ``pairs`` paired runs (see the module docstring)."""

    a: str
    b: str
    scope: str
    pairs: int
    a_better: int
    ties: int
    b_better: int
    wilcoxon_p: float | None
    rank_biserial: float | None
    ratio: float | None
    ratio_low: float | None
    ratio_high: float | None

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def pairs(records: Iterable[dict[str, Any]], a: str, b: str,
          instances: Sequence[str] | None = None) -> list[tuple[str, int, float, float]]:
    """``(instance, seed, f_a, f_b)`` for every (instance, seed) where both ``a`` and ``b`` found a
    path (instances restricted to ``instances`` if given), sorted by instance then seed."""
    wanted = None if instances is None else set(instances)
    found: dict[str, dict[tuple[str, int], float]] = {a: {}, b: {}}
    for r in records:
        if r.get("algorithm") in found and r.get("feasible") and r.get("objective") is not None:
            if wanted is None or r["instance"] in wanted:
                found[r["algorithm"]][r["instance"], int(r["seed"])] = float(r["objective"])
    keys = sorted(set(found[a]) & set(found[b]))
    return [(inst, seed, found[a][inst, seed], found[b][inst, seed]) for inst, seed in keys]


def wilcoxon_p(fa: Sequence[float], fb: Sequence[float]) -> float | None:
    """Two-sided Wilcoxon signed-rank p-value of the paired samples; 1.0 when every pair ties,
    None without a pair."""
    from scipy.stats import wilcoxon

    fa, fb = np.asarray(fa, dtype=np.float64), np.asarray(fb, dtype=np.float64)
    if len(fa) == 0:
        return None
    if not np.any(fa != fb):
        return 1.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        p = float(wilcoxon(fa, fb, zero_method="wilcox", alternative="two-sided").pvalue)
    return p if math.isfinite(p) else None


def rank_biserial(fa: Sequence[float], fb: Sequence[float]) -> float | None:
    """Matched-pairs rank-biserial correlation, positive where ``fa`` is lower (see the module
    docstring); None without a pair."""
    from scipy.stats import rankdata

    d = np.asarray(fb, dtype=np.float64) - np.asarray(fa, dtype=np.float64)
    if len(d) == 0:
        return None
    d = d[d != 0]
    if len(d) == 0:
        return 0.0
    ranks = rankdata(np.abs(d))
    plus, minus = float(ranks[d > 0].sum()), float(ranks[d < 0].sum())
    return (plus - minus) / (plus + minus)


def geo_mean_ratio(fa: Sequence[float], fb: Sequence[float], *, resamples: int = RESAMPLES,
                   confidence: float = CONFIDENCE, seed: int = BOOTSTRAP_SEED) -> tuple[float | None, float | None,
                                                                                       float | None]:
    """``(ratio, low, high)``: the geometric mean of ``fa / fb`` and its percentile bootstrap interval
    (None without a pair; the interval None with a single pair)."""
    from scipy.stats import bootstrap

    fa, fb = np.asarray(fa, dtype=np.float64), np.asarray(fb, dtype=np.float64)
    if len(fa) == 0:
        return None, None, None
    logs = np.log(fa) - np.log(fb)
    ratio = float(np.exp(logs.mean()))
    if len(logs) < 2:
        return ratio, None, None
    if np.ptp(logs) == 0:
        return ratio, ratio, ratio
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        kwargs = {"n_resamples": resamples, "confidence_level": confidence, "method": "percentile"}
        try:
            res = bootstrap((logs,), np.mean, rng=np.random.default_rng(seed), **kwargs)
        except TypeError:  # scipy < 1.15 names the generator random_state
            res = bootstrap((logs,), np.mean, random_state=np.random.default_rng(seed), **kwargs)
    low, high = float(res.confidence_interval.low), float(res.confidence_interval.high)
    return ratio, math.exp(low), math.exp(high)


def compare(records: Iterable[dict[str, Any]], a: str, b: str, instances: Sequence[str] | None = None,
            scope: str = "all") -> PairedComparison:
    """Every statistic of ``a`` against ``b`` over their paired runs (on ``instances``, default all)."""
    found = pairs(records, a, b, instances)
    fa = [p[2] for p in found]
    fb = [p[3] for p in found]
    better = sum(x < y for x, y in zip(fa, fb, strict=True))
    ties = sum(x == y for x, y in zip(fa, fb, strict=True))
    ratio, low, high = geo_mean_ratio(fa, fb)
    return PairedComparison(a, b, scope, len(found), better, ties, len(found) - better - ties, wilcoxon_p(fa, fb),
                            rank_biserial(fa, fb), ratio, low, high)
