"""``habc_gym.warm_up`` loads every compiled kernel a plan uses, so that a seconds budget never pays
for numba's loading or compiling (a kernel called with arrays of another kind, read-only ones for
instance, is compiled apart: about a second, counted inside the budget). A fresh interpreter warms
up, then plans under each budget kind on a small map, a maze and a map of more than a million
cells, and lists the kernels that gained a compiled version meanwhile."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

SCRIPT = textwrap.dedent("""
    import importlib, json, pkgutil
    from numba.core.registry import CPUDispatcher
    from benchmarks.bench_large import KINDS, make_map
    import habc_gym
    from habc_gym.errors import NoFeasiblePath

    def kernels():
        found = {}
        for info in pkgutil.walk_packages(habc_gym.__path__, "habc_gym."):
            if info.name.endswith("__main__"):
                continue
            module = importlib.import_module(info.name)
            for name, value in vars(module).items():
                if isinstance(value, CPUDispatcher):
                    found[info.name + "." + name] = value
        return found

    habc_gym.warm_up()
    before = {name: len(k.overloads) for name, k in kernels().items()}
    side = 1100  # more than a million cells: the large-map stages
    occ = make_map(side, 0, *KINDS["blobs"])
    occ[:40, :40] = False
    occ[-40:, -40:] = False
    runs = [dict(instance="A_MD", preset="fast", seconds=0.3), dict(instance="A_MD", preset="paper", generations=5),
            dict(instance="D_MD", preset="fast", evaluations=300),
            dict(map="maps/maze512-1-0.map", start=(161, 461), goal=(166, 475),
                 preset="fast", seconds=0.3),
            dict(map=occ, start=(20, 20), goal=(side - 20, side - 20), preset="fast", seconds=1.0)]
    for run in runs:
        try:
            habc_gym.plan(run.pop("map", None), run.pop("start", None), run.pop("goal", None), seed=1, **run)
        except NoFeasiblePath:
            pass
    after = kernels()
    print(json.dumps({name: [str(s) for s in k.signatures[before[name]:]]
                      for name, k in after.items() if len(k.overloads) != before.get(name, 0)}))
""")


def test_a_plan_after_warm_up_compiles_and_loads_no_kernel() -> None:
    out = subprocess.run([sys.executable, "-c", SCRIPT], cwd=REPO, capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stderr[-2000:]
    new = json.loads(out.stdout.strip().splitlines()[-1])
    assert new == {}, f"kernels loaded or compiled after warm_up: {new}"
