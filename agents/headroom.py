"""The headroom table, every row against global tuned: ``python agents/headroom.py``; see habc_gym.rl.headroom."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without installing

from habc_gym.rl.headroom import main

if __name__ == "__main__":
    sys.exit(main())
