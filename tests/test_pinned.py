"""Results pinned bit for bit: a change that shifts `paper` or `fast` results, or a run of any
algorithm of the paper's protocol at an evaluation budget, fails here.

Regenerate on purpose with ``python scripts/pin_results.py --write`` and say why in the commit.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]

_spec = importlib.util.spec_from_file_location("pin_results", REPO_ROOT / "scripts" / "pin_results.py")
pin = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(pin)
PINNED = json.loads(pin.FILE.read_text())


@pytest.mark.parametrize("case", pin.CASES, ids=lambda c: pin.case_key(*c))
def test_result_is_pinned(case):
    assert pin.run_case(*case) == PINNED[pin.case_key(*case)]


@pytest.mark.parametrize("case", pin.PROTOCOL_CASES, ids=lambda c: pin.protocol_key(*c))
def test_protocol_run_is_pinned(case):
    assert pin.run_protocol_case(*case) == PINNED[pin.protocol_key(*case)]


def test_every_case_is_pinned():
    assert sorted(PINNED) == sorted(pin.all_cases())
