#!/usr/bin/env bash
# The ready study: the stick-slip map of the 3000 m string on bottom
# (params/stick_slip.yaml, stiff speed loop) over surface speed and WOB.
# 5 x 5 points of 60 s each; about 2 minutes on 2 cores. Writes
# out/stick_slip_map.csv (resumable) and docs/figures/stick_slip_map.png.
# WOB enters as the hook load: the hung weight (1 042 963 N) less the WOB,
# here 150 kN (892 963 N) to 50 kN (992 963 N).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
[ -x target/release/drillstring_sim ] || cargo build --release --quiet
mkdir -p out
target/release/drillstring_sim sweep --params params/stick_slip.yaml \
  --grid top_drive.speed_setpoint=3:15:5 \
  --grid top.hook_load=892963:992963:5 \
  --duration 60 --output out/stick_slip_map.csv \
  --map docs/figures/stick_slip_map.png --map-metric stick_slip_index --boundary 1.0 "$@"
