#!/usr/bin/env bash
# Runs the unit tests that the patched dependencies (vendor/) carry for
# their fixes. The vendored crates are outside the workspace and cargo will
# not build them in place (they sit under the workspace's root), so they are
# copied (mtimes kept, for incremental builds) to target/vendor-tests/src and
# built there in the test profile, in a target folder of their own.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
work="$root/target/vendor-tests"
mkdir -p "$work/src"
for crate in rustdds; do
  rm -rf "$work/src/$crate.new"
  cp -a "$root/vendor/$crate" "$work/src/$crate.new"
  printf '\n[workspace]\n' >>"$work/src/$crate.new/Cargo.toml"
  # Keep the old copy's mtimes where the file is unchanged.
  if [ -d "$work/src/$crate" ]; then
    (cd "$work/src/$crate.new" && find . -type f) | while read -r f; do
      if cmp -s "$work/src/$crate.new/$f" "$work/src/$crate/$f"; then
        touch -r "$work/src/$crate/$f" "$work/src/$crate.new/$f"
      fi
    done
    rm -rf "$work/src/$crate"
  fi
  mv "$work/src/$crate.new" "$work/src/$crate"
done
# The tests named in vendor/README.md for each fix.
CARGO_TARGET_DIR="$work/target" cargo test --manifest-path "$work/src/rustdds/Cargo.toml" --lib -- \
  inline_qos_is_written_without_an_option_tag \
  data_that_came_before_its_writer_matched_is_delivered_on_the_match \
  user_data_is_announced_and_read_back_as_its_octets \
  a_dispose_by_key_carries_the_key_hash_fast_dds_reads
