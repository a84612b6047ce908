"""The smoke test of an installed wheel, run by scripts/test.sh with a fresh virtual environment's
interpreter (``python -I``, from a directory outside the source tree), so that only the installed
package can be imported.

Checks that the wheel is an abi3 manylinux wheel, that ``import pmrl`` loads it from the
environment (not from a source tree) with the distribution's version, that the typing files
``_core.pyi`` and ``py.typed`` are installed beside it, and that the environment's ``pmrl``
command trains two trials into a temporary directory. Usage:
``python -I scripts/wheel_smoke.py WHEEL``; exits non-zero with a message on the first failure.
"""

from __future__ import annotations

import csv
import importlib.metadata
import subprocess
import sys
import sysconfig
import tempfile
from pathlib import Path


def check(condition: bool, message: str) -> None:
    if not condition:
        raise SystemExit(f"wheel smoke test: {message}")


def main(wheel: Path) -> int:
    tags = wheel.name.removesuffix(".whl").split("-")[-3:]
    check(tags[1] == "abi3", f"{wheel.name}: expected the abi3 tag, got {tags[1]}")
    check(tags[2].startswith("manylinux"), f"{wheel.name}: expected a manylinux tag")

    import pmrl

    package = Path(pmrl.__file__).resolve().parent
    purelib = Path(sysconfig.get_paths()["purelib"]).resolve()
    check(package.parent == purelib, f"pmrl imported from {package}, not from {purelib}")
    version = importlib.metadata.version("pmrl")
    check(pmrl.__version__ == version, f"__version__ {pmrl.__version__} != metadata {version}")
    for name in ("_core.pyi", "py.typed"):
        check((package / name).is_file(), f"{name} is not installed in {package}")

    command = Path(sys.executable).with_name("pmrl")
    with tempfile.TemporaryDirectory() as out:
        result = subprocess.run(
            [str(command), "train", "--trials", "2", "--out", out, "--run-name", "smoke"],
            capture_output=True, text=True, timeout=600,
        )
        check(result.returncode == 0, f"pmrl train failed:\n{result.stdout}{result.stderr}")
        with open(Path(out) / "smoke" / "trials.csv", newline="") as file:
            trials = [int(row["trial"]) for row in csv.DictReader(file)]
        check(trials == [1, 2], f"trials.csv has trials {trials}, expected [1, 2]")
        check((Path(out) / "smoke" / "learning_curve.png").is_file(), "no learning_curve.png")
    print(f"wheel smoke test: {wheel.name} ({version}) imports, types, trains; ok")
    print(result.stdout.strip().splitlines()[-1])
    return 0


if __name__ == "__main__":
    raise SystemExit(main(Path(sys.argv[1])))
