"""Smoke tests of the `pmrl` command line (the README's main command)."""

from __future__ import annotations

import re
import subprocess
import sys

from pmrl.cli import main


def test_demo_prints_a_falling_test_error_and_the_field_count():
    result = subprocess.run(
        [sys.executable, "-m", "pmrl", "demo", "--samples", "4000"],
        capture_output=True, text=True, check=True, timeout=120,
    )
    rows = re.findall(r"^\s*(\d+)\s+(\d+)\s+([0-9.]+)$", result.stdout, flags=re.MULTILINE)
    assert len(rows) == 5, result.stdout
    samples, fields, errors = zip(*((int(s), int(f), float(e)) for s, f, e in rows), strict=True)
    assert samples[-1] == 4000
    assert fields[-1] > 100
    assert errors[-1] < errors[0] and errors[-1] < 0.05, result.stdout


def test_demo_is_deterministic(capsys):
    main(["demo", "--samples", "500", "--seed", "3"])
    first = capsys.readouterr().out
    main(["demo", "--samples", "500", "--seed", "3"])
    second = capsys.readouterr().out
    strip_timing = re.compile(r"trained in .*$", flags=re.MULTILINE)
    assert strip_timing.sub("", first) == strip_timing.sub("", second)
