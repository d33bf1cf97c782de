"""Train an SB3 agent on HABCGA-v0 (rl-zoo style): ``python agents/train.py --algo ppo``; see habc_gym.rl.train."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without installing

from habc_gym.rl.train import main

if __name__ == "__main__":
    sys.exit(main())
