"""Compare a trained policy with the paper's settings: ``python agents/evaluate.py``; see habc_gym.rl.evaluate."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without installing

from habc_gym.rl.evaluate import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
