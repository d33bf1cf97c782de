"""Write (or check) the pinned results: `paper` and `fast` at generation budgets, bit for bit.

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


def case_key(preset: str, instance: str, seed: int, generations: int) -> str:
    return f"{preset}/{instance}/seed{seed}/g{generations}"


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
    args = parser.parse_args()
    got = {case_key(*c): run_case(*c) for c in CASES}
    if args.write:
        FILE.parent.mkdir(parents=True, exist_ok=True)
        FILE.write_text(json.dumps(got, indent=1, sort_keys=True) + "\n")
        print(f"wrote {FILE} ({len(got)} cases)")
        return 0
    want = json.loads(FILE.read_text())
    bad = [k for k in want if got.get(k) != want[k]]
    for k in bad:
        print(f"CHANGED {k}: pinned {want[k]} now {got.get(k)}")
    print(f"{len(want) - len(bad)} of {len(want)} pinned results unchanged")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
