#!/usr/bin/env bash
# The ready study on the whole string: the stick-slip map of the reference
# well (params/wells/reference_stick_slip.yaml: 3000 m built to 50 deg, wall
# friction on every body, velocity-weakening bit, stiff speed loop) over
# surface speed and WOB. 7 x 5 points of 120 s each (the metrics use the
# second half, past the start-up's ringing); about 25 minutes on 2 cores.
# Writes out/reference_stick_slip_map.csv (resumable) and
# docs/figures/reference_stick_slip_map.png.
# WOB enters as the hook load: the hung weight (770 200 N, frictionless,
# `drillstring_sim drag`) less the WOB, here 150 kN (620 200 N) to 50 kN
# (720 200 N).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
[ -x target/release/drillstring_sim ] || cargo build --release --quiet
mkdir -p out
target/release/drillstring_sim sweep --params params/wells/reference_stick_slip.yaml \
  --grid top_drive.speed_setpoint=3:21:7 \
  --grid top.hook_load=620200:720200:5 \
  --duration 120 --output out/reference_stick_slip_map.csv \
  --map docs/figures/reference_stick_slip_map.png --map-metric stick_slip_index --boundary 0.5 "$@"
