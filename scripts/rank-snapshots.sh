#!/usr/bin/env bash
# Evaluates every snapshot of a training run on the three target scenes of the default
# model (situation NO = `any`, FO = `any-withball` with a 0.25 m ball, and
# `any-obstacle-multigoal`) on held-out episodes, one line per snapshot.
# Usage: scripts/rank-snapshots.sh RUN_DIR [EPISODES=500] [SEED=1000]
# Use a seed other than the final evaluation's (0) so that the choice is not fitted to it.
set -euo pipefail
cd "$(dirname "$0")/.."
RUN=${1:?usage: scripts/rank-snapshots.sh RUN_DIR [EPISODES] [SEED]}
N=${2:-500}
SEED=${3:-1000}
B=./target/release/footstepnet
[ -x "$B" ] || cargo build --release
[ -d "$RUN/snapshots" ] || { echo "no $RUN/snapshots (is $RUN a training run folder?)" >&2; exit 2; }
printf '%9s | %-15s | %-21s | %-16s | %s\n' steps "NO succ  mean" "FO succ  coll  mean" "FO guard s/coll" "multigoal"

for d in $(ls "$RUN/snapshots" | sort -n); do
  m="$RUN/snapshots/$d"
  ev() { "$B" eval --model "$m" --episodes "$N" --seed "$SEED" --json "$@"; }
  python3 - "$d" "$(ev --preset any)" \
    "$(ev --preset any-withball --obstacle-radius 0.25)" \
    "$(ev --preset any-obstacle-multigoal)" \
    "$(ev --preset any-withball --obstacle-radius 0.25 --rollouts 1)" <<'PY'
import json, sys
d = sys.argv[1]
no, fo, mg, fg = (json.loads(x) for x in sys.argv[2:6])
m = lambda r: r["mean_steps"] if r["mean_steps"] is not None else float("nan")
print(f"{d:>9} | {no['success_rate']*100:5.1f}% {m(no):6.2f} | "
      f"{fo['success_rate']*100:5.1f}% {fo['collision_rate']*100:4.1f}% {m(fo):5.2f} | "
      f"{fg['success_rate']*100:5.1f}% {fg['collision_rate']*100:4.1f}% | "
      f"{mg['success_rate']*100:5.1f}%")
PY
done
