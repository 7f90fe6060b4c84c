#!/usr/bin/env bash
# Sets up .venv with every extra (RLlib too) and runs all tests: the Rust workspace, then pytest.
# Extra arguments go to pytest (e.g. `scripts/test.sh -k gym`).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh "dev,render,train,rllib"
. .venv/bin/activate
# Formatting is part of the tests where the toolchain has rustfmt (rustfmt.toml).
if cargo fmt --version >/dev/null 2>&1; then
    echo "== cargo fmt --check =="
    cargo fmt --all --check
else
    echo "== cargo fmt: rustfmt not installed, formatting not checked =="
fi
if cargo clippy --version >/dev/null 2>&1; then
    echo "== cargo clippy -D warnings =="
    cargo clippy --workspace --all-targets -q -- -D warnings
else
    echo "== cargo clippy: not installed, lints not checked =="
fi
echo "== cargo test --workspace =="
cargo test --workspace -q
echo "== pytest =="
python -m pytest -q "$@"
