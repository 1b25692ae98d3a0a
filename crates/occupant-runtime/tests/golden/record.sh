#!/usr/bin/env bash
# Re-records the golden outputs that `tests/golden_outputs.rs` compares byte for byte:
# every scenario under scenarios/ (history.csv, summary.json less `wall_time_s`) and
# `occupant eval` at the states under eval/. Run it only when a change of behaviour is
# intended, and say why in the commit.
#
#   bash crates/occupant-runtime/tests/golden/record.sh [path/to/occupant]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="${1:-$here/../../../../target/release/occupant}"
bin="$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")"
rm -rf "$here/expected"
mkdir -p "$here/expected/eval"
# The shipped scenarios and the golden ones (which add Hamming, an impulsive start,
# muscles with a reaction time, joint tables, CSV forcing and a failing run), each run
# from a scratch copy of its folder so that relative paths in messages are the same.
for dir in "$here/../../scenarios" "$here/scenarios"; do
  scratch="$(mktemp -d)"
  cp -r "$dir"/. "$scratch"
  for s in "$scratch"/*.toml; do
    grep -q '^t_end' "$s" || continue # occupant files
    n="$(basename "${s%.toml}")"
    (cd "$scratch" && "$bin" simulate "$n.toml" --out "out/$n" >/dev/null 2>&1) || true
    mkdir -p "$here/expected/$n"
    cp "$scratch/out/$n/history.csv" "$here/expected/$n/history.csv"
    grep -v '"wall_time_s"' "$scratch/out/$n/summary.json" > "$here/expected/$n/summary.json"
  done
  rm -rf "$scratch"
done
cd "$here/eval"
for s in state_*.json; do
  n="${s%.json}"
  for f in free all; do
    "$bin" eval --torso 3 --state "$s" --forces "$f" --measures > "$here/expected/eval/${n}_$f.json"
  done
done
