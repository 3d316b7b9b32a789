#!/usr/bin/env bash
# Fingerprints of the final snapshots of fourteen short runs, one line per case: a refactor
# that claims to change no result must print the same lines before and after.
#   scripts/bitwise.sh [BINARY] > before.txt ; ... ; scripts/bitwise.sh > after.txt ; diff before.txt after.txt
set -euo pipefail
bin=${1:-target/release/tanah}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
run() { # case until [--set ...]
  local case=$1 until=$2; shift 2
  "$bin" run "$case" --until "$until" --threads 2 --out "$out/$case" "$@" >/dev/null 2>&1 ||
    { echo "$case: run failed" ; return; }
  local last
  last=$(ls "$out/$case"/*.vtu | sort | tail -1)
  echo "$case $(sha256sum <"$last" | cut -c1-16) $( [ -f "$out/$case/plate.csv" ] && sha256sum <"$out/$case/plate.csv" | cut -c1-16)"
}
run dam_break 0.2
run dam_break_3d 0.03
run column_collapse 0.05
run embankment_quick 0.3 --set plate.start=0.1 --set damping.soil.until=0.15 --set damping.water.until=0.15
run plate_load 0.4
run terzaghi 0.03
run footing_prandtl 0.1
run couette 0.05
run geostatic 0.05
run seepage_embankment 0.05
run submerged_column 0.05
run impact 0.25
run cohesive_block 0.05
run oscillating_plate 0.05
