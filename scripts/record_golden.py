"""Records tests/data/golden_walker.json: the walking physics' fingerprint
(tests/golden_fingerprint.py) that tests/test_golden_walker.py compares bit for bit.

Run once on the physics to be kept (``python scripts/record_golden.py``); never re-record to
make a changed physics pass.
"""

from __future__ import annotations

import json
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from golden_fingerprint import fingerprint  # noqa: E402

if __name__ == "__main__":
    path = ROOT / "tests" / "data" / "golden_walker.json"
    path.write_text(json.dumps(fingerprint(), indent=1, sort_keys=True) + "\n")
    print(f"wrote {path}")
