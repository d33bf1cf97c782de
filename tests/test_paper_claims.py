"""scripts/paper_claims.py on hand-made report folders: the numbers it quotes and its verdicts."""

from __future__ import annotations

import csv
import importlib.util
from pathlib import Path

import pytest
from scipy import stats

REPO_ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("paper_claims", REPO_ROOT / "scripts" / "paper_claims.py")
claims = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(claims)  # type: ignore[union-attr]

INSTANCES = ("A_MD", "B_HA")


def write(path: Path, rows: list[dict]) -> None:
    with open(path, "w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def folder(tmp: Path, name: str, means: dict[str, dict[str, float]], paired: dict[str, tuple], mindis: float) -> Path:
    """A report folder: per algorithm the mean f on each instance (min = mean - 0.1, two seeds),
    the pooled paired row against HABC-GA (p, ratio, high), runs whose mindis is ``mindis``."""
    out = tmp / name
    out.mkdir()
    summary, runs, pairs = [], [], []
    for inst in INSTANCES:
        for alg, by_inst in means.items():
            f = by_inst[inst]
            summary.append({"instance": inst, "algorithm": alg, "runs": 2, "with_path": 2, "min_f": f - 0.1,
                            "mean_f": f})
            for seed, value in enumerate((f - 0.1, f + 0.1)):
                runs.append({"instance": inst, "algorithm": alg, "seed": seed, "feasible": "True",
                             "objective": value, "mindis": mindis, "generations": 400,
                             "evaluations": 20010, "checks": 40020, "seconds": 2.0,
                             "cpu_seconds": 1.0 + seed})
    for b, (p, ratio, high) in paired.items():
        pairs.append({"a": "HABC-GA", "b": b, "scope": "all", "pairs": 4, "a_better": 4, "ties": 0, "b_better": 0,
                      "wilcoxon_p": p, "rank_biserial": 1.0, "ratio": ratio, "ratio_low": ratio - 0.01,
                      "ratio_high": high})
    write(out / "summary.csv", summary)
    write(out / "runs.csv", runs)
    if pairs:
        write(out / "paired.csv", pairs)
    return out


def test_claims_block_quotes_the_reports_and_applies_its_rules(tmp_path: Path) -> None:
    caps = claims.endpoint_caps(list(INSTANCES))
    peers = {"IMOABC": {"A_MD": 5.6, "B_HA": 5.7}, "IAACO": {"A_MD": 5.0, "B_HA": 6.0}}
    t9 = folder(tmp_path, "t9", {"HABC-GA": {"A_MD": 5.1, "B_HA": 5.0}, **peers},
                {"IMOABC": (0.001, 0.9, 0.95), "IAACO": (0.2, 0.99, 1.02)}, caps["A_MD"])
    ab = folder(tmp_path, "ab", {"HABC-GA": {"A_MD": 5.1, "B_HA": 5.0},
                                 "HABC-GA_NG": {"A_MD": 6.12, "B_HA": 6.0},
                                 "HABC-GA_WO": {"A_MD": 5.61, "B_HA": 5.5},
                                 "HABC-GA_NB": {"A_MD": 5.0, "B_HA": 5.5},
                                 "HABC-GA_ND": {"A_MD": 5.1, "B_HA": 5.0}},
                {"HABC-GA_NG": (0.001, 0.85, 0.9), "HABC-GA_WO": (0.001, 0.9, 0.95),
                 "HABC-GA_NB": (0.01, 0.97, 0.99), "HABC-GA_ND": (1.0, 1.0, 1.01)}, 3.0)
    # a seed only HABC-GA has run yet (a partial experiment) does not enter the means
    rows = claims.read(t9 / "runs.csv")
    write(t9 / "runs.csv", rows + [{**rows[0], "seed": 2, "objective": 99.0}])
    doc = tmp_path / "claims.md"
    doc.write_text(f"head\n{claims.BEGIN}\nold\n{claims.END}\ntail\n", encoding="utf-8")
    assert claims.main(["--table9", str(t9), "--ablations", str(ab), "--doc", str(doc),
                        "--figures", str(tmp_path / "figs")]) == 0
    text = doc.read_text(encoding="utf-8")
    assert text.startswith(f"head\n{claims.BEGIN}") and text.endswith(f"{claims.END}\ntail\n") and "\nold\n" not in text
    lines = {line.split(" | ")[0]: line for line in text.splitlines() if line.startswith("| ")}

    # Table 9: HABC-GA lowest (5.05 against IAACO 5.5, IMOABC 5.65) but IAACO not beaten by the pairs
    lowest = lines["| HABC-GA has the lowest mean f, 10.18 % below the second best (IMOABC)"]
    assert "5.0500 vs 5.5000 (IAACO, second best)" in lowest and "8.18 %" in lowest and lowest.endswith("| partly |")
    # best mean: HABC-GA on B_HA only (IAACO 5.0 on A_MD): 1 of 2 is 22 of 24 less one instance
    assert lines["| HABC-GA has the best mean f on 22 of 24 instances"].endswith("| 1 / 2 | reproduced |")
    assert lines["| IMOABC is the second best by mean f"].endswith("| not |")

    # ablations: RPI within each paper table's group; NG beats everywhere and significant
    ng = lines["| Table 6: HABC-GA beats HABC-GA_NG on every instance; HABC-GA_NG's mean f and mean RPI"]
    assert "2 / 2; 6.0600" in ng and f"RPI {(100 * 1.02 / 5.1 + 100 * 1.0 / 5.0) / 2:.2f}" in ng
    assert ng.endswith("| reproduced |")
    nb = lines["| Table 7: HABC-GA beats HABC-GA_NB on every instance; HABC-GA_NB's mean f and mean RPI"]
    assert "1 / 2;" in nb and nb.endswith("| reproduced |")  # 1 of 2 is the paper's share less one
    nd = lines["| Table 8: HABC-GA beats HABC-GA_ND on every instance; HABC-GA_ND's mean f and mean RPI"]
    assert "0 / 2;" in nd and "RPI 0.00" in nd and nd.endswith("| not |")
    order = lines["| Fig. 7: the genetic augmented exploration (NG, WO) matters most, then the objective-guided "
                  "optimisation (NB), then the restarts (ND)"]
    assert "NG 20.00 > WO 10.00 > NB 5.00 > ND 0.00" in order and order.endswith("| reproduced |")

    # the endpoint cap: every table9 run sits at A_MD's cap on A_MD only
    capped = [line for line in text.splitlines() if line.startswith("| HABC-GA | ") and " / 4 |" in line]
    assert capped and capped[0].startswith("| HABC-GA | 2 / 4 |")
    # checks per evaluation 40020 / 20010; CPU seconds 1 and 2 per instance: median 1.5, 6 s in all
    assert "| HABC-GA | 4 | 20010 | 400 | 2 | 1.5 | 0.00 |" in text

    # Table 9 per instance: min / mean, the instance's lowest mean in bold (IAACO 5.0 on A_MD)
    assert "| A_MD | 5.0000 / 5.1000 | 5.5000 / 5.6000 | 4.9000 / **5.0000** |" in text
    # Fig. 5 (HABC-GA and NB): each run's RPI against the lower mean of the two at its instance (5.0
    # on both): HABC-GA 0, 4 (A_MD) and -2, 2 (B_HA); NB -2, 2 and 8, 12
    expected = stats.f_oneway([0.0, 4.0, -2.0, 2.0], [-2.0, 2.0, 8.0, 12.0])
    fig5 = lines["| Fig. 5: HABC-GA and NB"]
    assert f"| 2 | 8 | {expected.statistic:.2f} | {expected.pvalue:.3g} | 3.085e-06 | HABC-GA 1.00, NB 5.00 |" in fig5
    # Fig. 7 against the best mean of all five (5.0 on both instances): mean RPIs NG 21.2, HABC-GA 1
    assert "Tukey HSD (Fig. 7)" in text and "| HABC-GA_NG | 20.20 |" in text
    for name in ("fig4", "fig5", "fig6", "fig7"):
        assert (tmp_path / "figs" / f"{name}.png").stat().st_size > 0 and f"[{name}](figs/{name}.png)" in text
    assert not (tmp_path / "figs" / "fig8.png").exists()  # Fig. 8 needs the paper's six; this Table 9 has three


def test_claims_without_complete_instances_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    empty = {"HABC-GA": {"A_MD": 5.0, "B_HA": 5.0}}
    t9 = folder(tmp_path, "t9", empty, {}, 2.0)
    # a config algorithm without runs on any instance leaves no complete instance
    rows = claims.read(t9 / "summary.csv")
    rows.append({**rows[0], "algorithm": "IMOABC", "mean_f": "", "min_f": "", "with_path": 0})
    write(t9 / "summary.csv", rows)
    write(t9 / "paired.csv", [{"a": "HABC-GA", "b": "IMOABC", "scope": "all"}])
    assert claims.main(["--table9", str(t9), "--ablations", str(t9)]) == 2
    assert "no instance has runs of every algorithm" in capsys.readouterr().err
