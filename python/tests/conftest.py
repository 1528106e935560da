"""Shared fixtures: the repository's shipped problems and one cold solve of PF at 2 m/s that
several tests read (solving it once keeps the suite within a minute or two)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import gaitopt

REPO = Path(__file__).resolve().parents[2]
PROBLEMS = REPO / "problems"
PF_FILE = PROBLEMS / "pf_2ms.json"
QUIET = {"print_level": 0}


def pf_dict() -> dict:
    """The shipped PF problem as a dict (its model path relative to ``problems/``)."""
    return json.loads(PF_FILE.read_text())


@pytest.fixture(scope="session")
def pf_cold() -> gaitopt.Solution:
    """PF at 2 m/s solved cold from the shipped problem file."""
    return gaitopt.solve(PF_FILE, ipopt=QUIET)
