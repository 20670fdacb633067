#!/usr/bin/env bash
# Reproduces docs/results.md: evaluation of the default model, bench, Table II, Table I.
# Usage: scripts/reproduce-results.sh [TABLE1_EPISODES] [ARA_TIME_LIMIT_S] [TABLE2_EPISODES]
set -euo pipefail
cd "$(dirname "$0")/.."
T1=${1:-200}
ARA=${2:-2}
T2=${3:-100000}
cargo build --release
B=./target/release/footstepnet
mkdir -p results
{
  for args in "--preset any" "--preset any-withball --obstacle-radius 0.25" "--preset any-obstacle-multigoal"; do
    for k in "" "--rollouts 1" "--rollouts 16"; do
      echo "eval $args $k: $($B eval $args --episodes 1000 --seed 0 $k --json)"
    done
  done
} | tee results/eval.txt
$B bench --json | tee results/bench.json
$B experiment table2 --episodes "$T2" --seed 0 --out results/table2
$B experiment table1 --episodes "$T1" --seed 0 --ara-time-limit "$ARA" --out results/table1
