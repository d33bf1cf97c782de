"""``python -m habc_gym`` = the ``habc-gym`` command."""

import sys

from habc_gym.cli import main

sys.exit(main())
