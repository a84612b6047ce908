"""The package version has one source, Cargo's ``workspace.package.version``: maturin writes it
into the distribution's metadata, and the extension reports it as ``pmrl.__version__``."""

from __future__ import annotations

import importlib.metadata
import sys
from pathlib import Path

import pytest

import pmrl

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib

CARGO_TOML = Path(__file__).resolve().parents[1] / "Cargo.toml"


def cargo_version() -> str:
    with open(CARGO_TOML, "rb") as file:
        return str(tomllib.load(file)["workspace"]["package"]["version"])


def test_the_package_version_is_cargos():
    assert pmrl.__version__ == cargo_version()


def test_the_installed_distribution_has_cargos_version():
    try:
        installed = importlib.metadata.distribution("pmrl")
    except importlib.metadata.PackageNotFoundError:
        installed = None
    imported = Path(pmrl.__file__).resolve()
    if installed is None or Path(installed.locate_file("pmrl/__init__.py")).resolve() != imported:
        pytest.skip("the pmrl imported is not an installed one (scripts/test.sh installs it)")
    # A plain X.Y.Z Cargo version is its own PEP 440 form (maturin would turn 0.2.0-alpha.1
    # into 0.2.0a1).
    assert installed.version == cargo_version()


def test_the_bindings_crate_inherits_the_workspace_version():
    with open(CARGO_TOML.parent / "crates" / "pmrl_py" / "Cargo.toml", "rb") as file:
        package = tomllib.load(file)["package"]
    assert package["version"] == {"workspace": True}
