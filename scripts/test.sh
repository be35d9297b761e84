#!/usr/bin/env bash
# Runs every test: sets up what is missing (scripts/setup.sh), then the Rust
# unit, integration and validation tests, then the rclpy tests that drive the
# built node over DDS. Each run uses a ROS_DOMAIN_ID of its own and loopback.
#   scripts/test.sh [PYTEST ARGS]                 all of it: the rclpy tests on
#       Kilted, then again on Jazzy (the LTS)
#   scripts/test.sh --distro jazzy [PYTEST ARGS]  the rclpy tests only, on
#       Jazzy rclpy (its own venv and interface build: setup.sh --distro jazzy)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# The environment this started with: the Jazzy run gets it back, without
# the Kilted prefix's paths.
start_path="$PATH"
cd "$root"
if [ "${1:-}" = "--distro" ]; then
  distro="${2:?--distro needs kilted or jazzy}"
  shift 2
  if [ "$distro" != kilted ]; then
    scripts/setup.sh --distro "$distro"
    # shellcheck disable=SC1090
    . "$root/install-$distro/env.sh"
    echo "== rclpy tests on $distro (pytest tests/ros)"
    export DRILLSTRING_TEST_DOMAIN="${DRILLSTRING_TEST_DOMAIN:-$(( 1 + $$ % 200 ))}"
    cd "$root/tests/ros"
    exec python -m pytest -q -p no:cacheprovider "$@"
  fi
fi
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
echo "== the rclpy tests again on Jazzy (scripts/test.sh --distro jazzy)"
cd "$root"
env -u VIRTUAL_ENV -u PYTHONPATH -u LD_LIBRARY_PATH -u AMENT_PREFIX_PATH \
  -u DRILLSTRING_PREFIX -u DRILLSTRING_DISTRO PATH="$start_path" \
  DRILLSTRING_TEST_DOMAIN="$(( DRILLSTRING_TEST_DOMAIN % 200 + 1 ))" \
  scripts/test.sh --distro jazzy "$@"
