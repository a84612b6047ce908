#!/usr/bin/env bash
# Every test of the project: Rust (workspace, no Python) then Python (the built package).
# Installs what the tests need first, so it runs on a fresh machine.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo fmt / clippy / test (and no module cycle in any crate)"
python3 scripts/rust_module_cycles.py crates/*
cargo fmt --all -- --check
cargo clippy --workspace --all-targets --quiet -- -D warnings
cargo test --workspace --exclude pmrl_py --quiet

echo "== build and install the package with its test extras (and Ray, for the sweep tests)"
python3 -m pip install --quiet --upgrade pip
# The gym extra (Gymnasium, cma) always; the baselines extra (stable-baselines3 and torch, about
# 5 GB, 12 min to install here) only with PMRL_TEST_BASELINES=1, else its tests are skipped.
extras="test,gym,ray"
if [ "${PMRL_TEST_BASELINES:-0}" = "1" ]; then extras="test,baselines,ray"; fi
python3 -m pip install --quiet ".[$extras]"

echo "== ruff / stubtest / layer contract"
python3 -m ruff check python tests benches scripts
python3 -m mypy.stubtest pmrl._core
lint-imports --no-cache

echo "== pytest"
python3 -m pytest -q
