#!/usr/bin/env bash
# The test command: installs the independent readers the tests use, then runs every test of the
# workspace. Tests find the Python tools through SWPC_PYTHON.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
export SWPC_PYTHON="$PWD/.venv/bin/python"
export PATH="$PWD/.venv/bin:$PATH"
cargo test --release --workspace "$@"
