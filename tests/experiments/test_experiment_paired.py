"""Paired comparisons (Wilcoxon signed-rank, rank-biserial, geo-mean ratio) against hand-computed values."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import pytest

from habc_gym.experiments.paired import compare, geo_mean_ratio, pairs, rank_biserial, wilcoxon_p

# d = f_b - f_a with distinct magnitudes: |d| ranks 0.2 -> 1, 0.5 -> 2, 0.7 -> 3, 0.9 -> 4, 1.5 -> 5, 2.1 -> 6
FA = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
D = [0.5, -0.2, 1.5, 0.9, -0.7, 2.1]
FB = [a + d for a, d in zip(FA, D, strict=True)]


def test_rank_biserial_by_hand() -> None:
    # R+ (a better: d > 0) = 2 + 5 + 4 + 6 = 17, R- = 1 + 3 = 4
    assert rank_biserial(FA, FB) == pytest.approx((17 - 4) / 21)
    assert rank_biserial(FB, FA) == pytest.approx(-(17 - 4) / 21)
    assert rank_biserial([1.0, 2.0], [1.0, 2.0]) == 0.0
    assert rank_biserial([], []) is None
    # a zero difference is dropped, the rest ranked: d = 1, 0, -2 -> R+ = 1, R- = 2
    assert rank_biserial([1.0, 1.0, 3.0], [2.0, 1.0, 1.0]) == pytest.approx(-1 / 3)


def test_wilcoxon_exact_p_by_hand() -> None:
    # W = min(R+, R-) = 4 for n = 6; subsets of {1..6} with rank sum <= 4: {}, 1, 2, 3, 4, 1+2, 1+3 -> 7 of 64
    assert wilcoxon_p(FA, FB) == pytest.approx(2 * 7 / 64)
    # every pair favours a, n = 5: W = 0, p = 2 / 2^5
    assert wilcoxon_p([1.0, 2.0, 3.0, 4.0, 5.0], [1.1, 2.3, 3.6, 5.0, 7.0]) == pytest.approx(2 / 32)
    assert wilcoxon_p([2.0, 3.0], [2.0, 3.0]) == 1.0
    assert wilcoxon_p([], []) is None


def test_geo_mean_ratio_and_its_bootstrap_interval_by_hand() -> None:
    # ratios 1/2 and 2: geo mean 1; resampled means of the logs are -ln 2, 0, ln 2 with chances 1/4, 1/2,
    # 1/4, so the 2.5 and 97.5 percentiles are -ln 2 and ln 2
    ratio, low, high = geo_mean_ratio([1.0, 4.0], [2.0, 2.0])
    assert ratio == pytest.approx(1.0) and low == pytest.approx(0.5) and high == pytest.approx(2.0)
    ratio, low, high = geo_mean_ratio([2.0, 2.2, 2.4], [3.0, 3.3, 3.6])  # every ratio 2/3: no spread
    assert ratio == pytest.approx(2 / 3) and low == pytest.approx(2 / 3) and high == pytest.approx(2 / 3)
    assert geo_mean_ratio([3.0], [4.0]) == (pytest.approx(0.75), None, None)
    assert geo_mean_ratio([], []) == (None, None, None)
    # reproducible: the bootstrap's generator is seeded
    assert geo_mean_ratio(FA, FB) == geo_mean_ratio(FA, FB)
    r, lo, hi = geo_mean_ratio(FA, FB)
    assert lo < r < hi and r == pytest.approx(math.exp(sum(math.log(a / b) for a, b in zip(FA, FB, strict=True)) / 6))


def _rec(inst: str, alg: str, seed: int, f: float | None) -> dict:
    return {"instance": inst, "algorithm": alg, "seed": seed, "feasible": f is not None, "objective": f}


def test_pairs_match_instance_and_seed_and_skip_runs_without_a_path() -> None:
    records = [_rec("x", "A", 0, 1.0), _rec("x", "B", 0, 2.0), _rec("x", "A", 1, 1.0), _rec("x", "B", 1, None),
               _rec("y", "B", 0, 3.0), _rec("y", "A", 0, 4.0), _rec("x", "C", 0, 0.5)]
    assert pairs(records, "A", "B") == [("x", 0, 1.0, 2.0), ("y", 0, 4.0, 3.0)]
    assert pairs(records, "A", "B", ["y"]) == [("y", 0, 4.0, 3.0)]
    c = compare(records, "A", "B")
    assert (c.pairs, c.a_better, c.ties, c.b_better) == (2, 1, 0, 1)
    assert c.ratio == pytest.approx(math.sqrt(0.5 * 4 / 3))


def test_report_writes_the_paired_comparisons(tmp_path: Path) -> None:
    from exp_helpers import make_maps, write_config
    from test_experiment_report import ALGOS, VALUES, record

    from habc_gym.cli import main
    from habc_gym.experiments import RunStore, load_config

    make_maps(tmp_path)
    config = load_config(write_config(tmp_path, budget={"generations": 10}, seeds=3))
    config = type(config)(config.instances, tuple(ALGOS), config.seeds, config.budget, config.min_clearance, "")
    folder = tmp_path / "runs"
    with RunStore.open(folder, config.resolved()) as store:
        for inst, by_alg in VALUES.items():
            for alg, values in by_alg.items():
                for seed, f in enumerate(values):
                    store.append(record(config, inst, alg, seed, f))
    out = tmp_path / "report"
    assert main(["report", str(folder), "--out", str(out)]) == 0
    with open(out / "paired.csv", newline="") as fh:
        rows = {(r["scope"], r["b"]): r for r in csv.DictReader(fh)}
    assert {r["a"] for r in rows.values()} == {"A"}
    # A vs C on wall_low: d = 1.0, 1.1, 1.2, all for A: W = 0, exact p = 2 / 2^3; every ratio 2/3
    low = rows["wall_low", "C"]
    assert (low["pairs"], low["a_better"], low["b_better"]) == ("3", "3", "0")
    assert float(low["wilcoxon_p"]) == pytest.approx(0.25) and float(low["rank_biserial"]) == 1.0
    assert float(low["ratio"]) == pytest.approx(2 / 3) and float(low["ratio_high"]) == pytest.approx(2 / 3)
    # A vs B on wall_high: 4.0/3.9, 4.0/4.0, 4.4/4.1: one tie dropped, both others for B (n = 2, p = 2/4)
    high = rows["wall_high", "B"]
    assert (high["a_better"], high["ties"], high["b_better"]) == ("0", "1", "2")
    assert float(high["wilcoxon_p"]) == pytest.approx(0.5) and float(high["rank_biserial"]) == -1.0
    assert float(high["ratio"]) == pytest.approx((4.0 / 3.9 * 4.4 / 4.1) ** (1 / 3))
    # the pooled row leaves out C's run without a path on wall_high (seed 0)
    assert rows["all", "C"]["pairs"] == "5" and rows["all", "B"]["pairs"] == "6"
    md = (out / "report.md").read_text()
    assert "## Paired comparisons" in md and "A = `A`" in md
    png = (out / "convergence.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
