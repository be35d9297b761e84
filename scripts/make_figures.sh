#!/usr/bin/env bash
# Regenerates the figures of docs/validation.md with the project's own code:
# each thesis scenario is simulated offline, plotted, and the figure that
# corresponds to the thesis's is copied into docs/figures/.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
cargo build --release --quiet --bin drillstring_sim
sim="$root/target/release/drillstring_sim"
work="$(mktemp -d)"
out="$root/docs/figures"
mkdir -p "$out"
run() { # name params duration rate [--set ...]
  local name=$1 params=$2 duration=$3 rate=$4; shift 4
  "$sim" simulate --params "params/$params.yaml" --duration "$duration" --rate "$rate" --output "$work/$name.csv" "$@" 2>/dev/null
  "$sim" plot --input "$work/$name.csv" --output-dir "$work/$name" >/dev/null
}
keep() { cp "$work/$1/$2.png" "$out/$1_$2.png"; }
run spin_up thesis_spin_up 2 200;                keep spin_up rotation_speed
run hydraulics thesis_hydraulics 3 500;           keep hydraulics hinge_axial_force
run unbalance thesis_unbalance 20 100;            keep unbalance bit_lateral; keep unbalance lateral
run vard thesis_vard 2.5 2000;                    keep vard bit_axial; keep vard spectra
run stabilized thesis_stabilized_impulse 5 200;   keep stabilized lateral
run unstabilized thesis_stabilized_impulse 5 200 --set 'stabilizers.depths=[]'; keep unstabilized lateral
run rock_bit thesis_rock_bit 12 500;              keep rock_bit rotation_speed; keep rock_bit wob_tob
run default default 20 100;                       keep default lateral; keep default stabilizers
"$sim" campbell --params params/default.yaml --rpm 0:150:5 --count 4 --output "$out/default_campbell.png" >/dev/null
rm -rf "$work"
ls -1 "$out"
