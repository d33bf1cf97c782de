"""Best static planner setting by Optuna's TPE: ``python agents/tune.py``; see habc_gym.rl.tune."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without installing

from habc_gym.rl.tune import main

if __name__ == "__main__":
    sys.exit(main())
