#!/usr/bin/env bash
# Starts the drillstring node with a params file and optional overrides,
# setting it up first if needed. Prints a one-line live status.
#   launch_scripts/run_node.sh [PARAMS.yaml] [KEY:=VALUE ...] [-- EXTRA ROS ARGS]
# Examples:
#   launch_scripts/run_node.sh
#   launch_scripts/run_node.sh params/thesis_vard.yaml node.real_time_factor:=0.5
#   launch_scripts/run_node.sh params/default.yaml node.record:=true
# Environment: ROS_DOMAIN_ID, ROS_AUTOMATIC_DISCOVERY_RANGE (LOCALHOST keeps it
# on loopback).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
params="$root/params/default.yaml"
if [ $# -gt 0 ] && [[ "$1" == *.yaml ]]; then params="$1"; shift; fi
overrides=()
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --) shift; extra=("$@"); break ;;
    *:=*) overrides+=(-p "$1") ;;
    *) echo "run_node.sh: expected KEY:=VALUE, got '$1'" >&2; exit 2 ;;
  esac
  shift
done
"$root/scripts/setup.sh" --quiet
exec "$root/install/lib/drillstring_sim/drillstring_node" --status --ros-args \
  --params-file "$params" ${overrides[@]+"${overrides[@]}"} ${extra[@]+"${extra[@]}"}
