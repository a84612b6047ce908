"""Hypothesis profiles of the fuzz suite: ``ci`` (the default, a budget of well under a minute
for the whole suite on a 2-core machine) and ``nightly`` (``HYPOTHESIS_PROFILE=nightly``, about
fifty times as many calls). Every example counts its binding calls so that the suite can report
how many it made (``pytest tests/fuzz -s`` prints them)."""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

_COMMON = {
    "deadline": None,
    "suppress_health_check": [HealthCheck.too_slow, HealthCheck.data_too_large],
}
# CI draws the same examples on every run (a test suite that passes or fails by chance is no
# test); the nightly profile explores fresh ones each time.
settings.register_profile("ci", max_examples=100, derandomize=True, **_COMMON)
settings.register_profile("nightly", max_examples=5000, derandomize=False, **_COMMON)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


def pytest_terminal_summary(terminalreporter):
    """Reports how many binding calls the fuzz suite made under which profile."""
    from fuzz_support import CALLS

    if CALLS["count"]:
        profile = os.environ.get("HYPOTHESIS_PROFILE", "ci")
        terminalreporter.write_line(
            f"fuzz suite: {CALLS['count']} binding calls (hypothesis profile {profile!r})"
        )
