#!/usr/bin/env bash
# Runs every test: sets up what is missing (scripts/setup.sh), then the Rust
# unit, integration and validation tests, then the rclpy tests that drive the
# built node over DDS. Each run uses a ROS_DOMAIN_ID of its own and loopback.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
scripts/setup.sh
echo "== cargo fmt --check, clippy"
cargo fmt --all -- --check
cargo clippy --release --all-targets -- -D warnings
PYO3_PYTHON="$root/.venv/bin/python" cargo clippy --release -p drillsim_py -- -D warnings
echo "== cargo doc --no-deps (warnings denied)"
RUSTDOCFLAGS="-D warnings" cargo doc --release --no-deps --quiet
echo "== Rust tests (cargo test --release)"
cargo test --release
echo "== the patched dependencies' own tests of their fixes (scripts/test_vendor.sh)"
scripts/test_vendor.sh
# shellcheck disable=SC1091
. "$root/install/env.sh"
echo "== Python bindings (pytest tests/python)"
python -m pytest -q -p no:cacheprovider "$root/tests/python"
echo "== rclpy tests (pytest tests/ros)"
export DRILLSTRING_TEST_DOMAIN="${DRILLSTRING_TEST_DOMAIN:-$(( 1 + $$ % 200 ))}"
cd "$root/tests/ros"
python -m pytest -q -p no:cacheprovider "$@"
