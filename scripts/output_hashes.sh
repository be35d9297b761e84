#!/usr/bin/env bash
# Prints one SHA-256 per params file and output kind: the CSV and the bag
# (MCAP and metadata.yaml) that `drillstring_sim simulate` writes for 5 s of
# sim time. A refactor that must not change the physics or the recorded
# bytes keeps every line the same: run it with the old and the new binary
# and diff, or against the record taken before the core reshape (issue 9;
# its bag lines re-recorded when bags began to carry RIHS01 type hashes
# and again when they gained the drilling_kpis and speed_setpoint
# channels, and the shape_markers channel (with node.marker_rate:=0 the
# bags are byte for byte those before it), the CSV lines unchanged):
#   scripts/output_hashes.sh | diff - tests/output_hashes.txt
# A change meant to change the physics re-records that file in its commit.
# Re-recorded 2026-12-22 for two solver changes that move outputs by
# more than rounding (docs/performance.md, that date): the rock law's
# slopes in S (drilling, stick_slip) and the floor under the first
# correction's rate (the starts of eight scenarios); and again that day
# for the predictor's per-component choice among four models (every
# scenario, each output within the Newton tolerance's own effect: see
# docs/performance.md, "2026-12-22 (second sitting)"); and on 2026-12-22
# (third sitting) for two lines: thesis_spin_up, whose spin passes the
# exponential map's short series at 1 ms (63 rad/s) and now takes the long
# one instead of sin_cos, and backward_whirl, whose wall friction's weight
# is now a product with 1 / w instead of a quotient (each output within
# 3.2e-7 of its range of the runs before; docs/performance.md, "2026-12-22
# (third sitting)"); and on 2026-12-24 (second sitting) for the bit's
# block kept while its rotation moves by up to 0.1 instead of 0.01 (every
# scenario with a spinning bit on a straight string: seven CSV lines and
# eight bag lines, vertical_string's bag but not its CSV). Each output
# moves within the Newton tolerance's effect: against runs at tolerance
# 1e-11, each scenario's largest miss (relative to the output's range) is
# of the same size as before in six of the seven; in thesis_rock_bit it is
# the last hinge's axial force, 0.48 N of 291 kN (0.11 N before); single
# outputs elsewhere move further than before but stay as small, e.g.
# thesis_unbalance's spin 5e-9 rad/s: docs/performance.md, "2026-12-24
# (second part)".
# Usage: scripts/output_hashes.sh [BINARY]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${1:-$root/target/release/drillstring_sim}"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
cd "$root"
for f in params/*.yaml; do
  n="$(basename "$f" .yaml)"
  "$bin" simulate --params "$f" --duration 5 --output "$out/$n.csv" >/dev/null 2>&1
  "$bin" simulate --params "$f" --duration 5 --output "$out/$n.mcap" >/dev/null 2>&1
  echo "$n.csv $(sha256sum <"$out/$n.csv" | cut -c1-64)"
  echo "$n.mcap $(cat "$out/$n/${n}_0.mcap" "$out/$n/metadata.yaml" | sha256sum | cut -c1-64)"
done
