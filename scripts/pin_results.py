"""Write (or check) the pinned results, bit for bit: `paper` and `fast` at generation budgets, and
short runs of every algorithm of the paper's protocol at evaluation budgets (their paths, objective,
evaluations, generations and checks: a speed-up of a peer or of the HABC-GA family must keep them).

    python scripts/pin_results.py            # check tests/data/pinned_results.json, exit 1 on a change
    python scripts/pin_results.py --write    # rewrite it (a deliberate change of results)

The same cases are checked by tests/test_pinned.py in CI.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

import numpy as np

FILE = Path(__file__).resolve().parents[1] / "tests" / "data" / "pinned_results.json"

#: (preset, instance, seed, generations)
CASES = [
    ("paper", "A_MD", 0, 40),
    ("paper", "C_HA", 1, 30),
    ("paper", "D_SD", 2, 20),
    ("paper", "E_VA", 3, 40),
    ("fast", "A_MD", 0, 60),
    ("fast", "B_SD", 1, 60),
    ("fast", "D_SD", 2, 60),
    ("fast", "F_VA", 3, 60),
]


#: (algorithm, instance, seed, evaluations): every algorithm of the protocol's configs on a map
#: with doors (D_MD: RRT* restarts that fail, the HABC-GA family's dearest case) and a few on B_SD
PROTOCOL_CASES = [
    *[(a, "D_MD", 0, 3000) for a in ("HABC-GA", "HABC-GA:fast", "HABC-GA_NB", "HABC-GA_ND", "PSO-MFB", "PSO-SA",
                                     "IMOABC", "SPSFA", "RRT*")],
    ("HABC-GA_NG", "D_MD", 0, 1500), ("HABC-GA_WO", "D_MD", 0, 1500), ("IAACO", "D_MD", 0, 600),
    ("HABC-GA", "B_SD", 1, 3000), ("PSO-SA", "B_SD", 1, 3000), ("IMOABC", "B_SD", 1, 3000),
    ("RRT*", "B_SD", 1, 20000), ("IAACO", "B_SD", 1, 300),
]


def case_key(preset: str, instance: str, seed: int, generations: int) -> str:
    return f"{preset}/{instance}/seed{seed}/g{generations}"


def protocol_key(algorithm: str, instance: str, seed: int, evaluations: int) -> str:
    return f"protocol/{algorithm}/{instance}/seed{seed}/e{evaluations}"


def run_protocol_case(algorithm: str, instance: str, seed: int, evaluations: int) -> dict:
    """One run as ``habc-gym experiment`` makes it (an evaluation budget, the instance's problem)."""
    from habc_gym.algorithms import run_algorithm
    from habc_gym.budget import Budget
    from habc_gym.errors import NoFeasiblePath
    from habc_gym.instances import get_instance, instance_grid
    from habc_gym.problem import Problem

    inst = get_instance(instance)
    problem = Problem(instance_grid(instance), inst.start, inst.goal)
    try:
        r = run_algorithm(algorithm, problem, Budget(evaluations=evaluations), seed)
    except NoFeasiblePath:
        return {"feasible": False}
    path = np.ascontiguousarray(np.asarray(r.path, dtype=np.float64))
    return {"feasible": bool(r.feasible), "objective": float(r.objective).hex(),
            "objective_approx": round(float(r.objective), 6), "generations": int(r.generations),
            "evaluations": int(r.evaluations), "checks": int(r.checks), "vertices": int(len(path)),
            "path_sha1": hashlib.sha1(path.tobytes()).hexdigest()}


def all_cases() -> dict[str, tuple]:
    """Every pinned case by its key: ``(runner, arguments)``."""
    cases = {case_key(*c): (run_case, c) for c in CASES}
    cases.update({protocol_key(*c): (run_protocol_case, c) for c in PROTOCOL_CASES})
    return cases


def run_case(preset: str, instance: str, seed: int, generations: int) -> dict:
    import habc_gym

    r = habc_gym.plan(instance=instance, preset=preset, generations=generations, seed=seed)
    path = np.ascontiguousarray(np.asarray(r.path, dtype=np.float64))
    return {"objective": float(r.objective).hex(), "objective_approx": round(float(r.objective), 6),
            "generations": int(r.generations), "evaluations": int(r.evaluations),
            "vertices": int(len(path)), "path_sha1": hashlib.sha1(path.tobytes()).hexdigest()}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="rewrite the pinned file")
    parser.add_argument("--only", default="", help="run only the cases whose key contains this text")
    args = parser.parse_args()
    cases = {k: v for k, v in all_cases().items() if args.only in k}
    got = {k: run(*c) for k, (run, c) in cases.items()}
    if args.write and args.only:
        merged = json.loads(FILE.read_text()) if FILE.exists() else {}
        merged.update(got)
        got = {k: merged[k] for k in all_cases() if k in merged}
    if args.write:
        FILE.parent.mkdir(parents=True, exist_ok=True)
        FILE.write_text(json.dumps(got, indent=1, sort_keys=True) + "\n")
        print(f"wrote {FILE} ({len(got)} cases)")
        return 0
    want = {k: v for k, v in json.loads(FILE.read_text()).items() if k in got}
    bad = [k for k in got if got.get(k) != want.get(k)]
    for k in bad:
        print(f"CHANGED {k}: pinned {want[k]} now {got.get(k)}")
    print(f"{len(want) - len(bad)} of {len(want)} pinned results unchanged")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
