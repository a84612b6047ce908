"""The walking physics is bit-identical to the one the learning study runs on: a fingerprint of
seeded walker trials and of a BipedSim PD rollout (tests/golden_fingerprint.py) equals the one
recorded in tests/data/golden_walker.json (scripts/record_golden.py), float by float."""

from __future__ import annotations

import json
import pathlib

import pytest
from golden_fingerprint import ACTION_PLANS, fingerprint

GOLDEN = json.loads((pathlib.Path(__file__).parent / "data" / "golden_walker.json").read_text())


@pytest.fixture(scope="module")
def current():
    return fingerprint()


@pytest.mark.parametrize("preset", list(ACTION_PLANS))
def test_walker_trials_are_bit_identical(current, preset):
    expected = GOLDEN["walker"][preset]
    assert sorted(current["walker"][preset]) == sorted(expected)
    for trial, results in expected.items():
        assert current["walker"][preset][trial] == results, trial


def test_biped_sim_rollout_is_bit_identical(current):
    assert current["biped_sim"] == GOLDEN["biped_sim"]


def test_fingerprint_covers_walks_and_falls():
    """The recorded trials include ones that walk to the limit and ones that fall."""
    for preset in ACTION_PLANS:
        ends = [results[-1] for results in GOLDEN["walker"][preset].values()]
        assert any(end["fell"] for end in ends), preset
        assert any(end["timed_out"] or not end["fell"] for end in ends), preset
