"""Fixtures of the experiment tests (helpers in exp_helpers.py)."""

from __future__ import annotations

from pathlib import Path

import pytest
from exp_helpers import make_maps


@pytest.fixture
def maps(tmp_path: Path) -> Path:
    return make_maps(tmp_path)
