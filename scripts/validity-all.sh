#!/usr/bin/env bash
# Validity of the default planner on both robots, every generated kind: scenes 0..99 of
# seeds FIRST_SEED..FIRST_SEED+7 (`examples/anytime_probe validity`), one line per kind.
# Usage: scripts/validity-all.sh [FIRST_SEED] > validity.log   (about 6 minutes per call
# on one Xeon core; pinned to core 0). DISTANCE=MIN,MAX draws the generated kinds with that
# start-to-target range in metres (experiments::scenes::Spread) and skips FO and NO (the
# paper's draws take none).
set -euo pipefail
cd "$(dirname "$0")/.."
first="${1:-0}"
cargo build --release --example anytime_probe >&2
probe=target/release/examples/anytime_probe
for robot in sigmaban nao-like; do
    kinds="CLUTTER POLY WALL BORDER FO NO"
    if [ -n "${DISTANCE:-}" ]; then kinds="CLUTTER POLY WALL BORDER"; fi
    for kind in $kinds; do
        echo "== $robot $kind"
        if [ "$robot" = nao-like ]; then
            MODEL=models/nao-like FIRST_SEED="$first" taskset -c 0 "$probe" validity "$kind" 8 100
        else
            FIRST_SEED="$first" taskset -c 0 "$probe" validity "$kind" 8 100
        fi
    done
done
