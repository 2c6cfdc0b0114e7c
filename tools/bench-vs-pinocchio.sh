#!/usr/bin/env bash
# Runs `sea bench --pinocchio` N times (each run times Pinocchio and sea on the same URDF,
# one after the other) and prints, per algorithm, the median of our time, of Pinocchio's
# and of the per-run ratio. Shared machines are noisy: only the ratios mean much.
# Usage: tools/bench-vs-pinocchio.sh URDF [N=5] [ITERS=20000] [PINOCCHIO_BENCH=~/.cache/pinocchio-bench/bench] [--floating]
# (--floating: a free-flyer root on both sides, `sea bench --floating` and `bench --floating`)
# The Pinocchio binary is built by tools/pinocchio-bench/build.sh, which puts it at
# ~/.cache/pinocchio-bench/bench unless told otherwise (the default PINOCCHIO_BENCH here).
set -euo pipefail
cd "$(dirname "$0")/.."
URDF=${1:?usage: tools/bench-vs-pinocchio.sh URDF [N] [ITERS] [PINOCCHIO_BENCH]}
N=${2:-5}
ITERS=${3:-20000}
PIN=${4:-$HOME/.cache/pinocchio-bench/bench}
FLOATING=${5:-}
cargo build -q --release --bin sea
for _ in $(seq "$N"); do
  ./target/release/sea bench "$URDF" --pinocchio "$PIN" --iters "$ITERS" $FLOATING
done | python3 -c '
import json, sys, statistics as st
runs = [json.loads(line) for line in sys.stdin]
for key in runs[0]["ratio"]:
    ours = st.median(r[key] for r in runs)
    theirs = st.median(r["pinocchio"][key] for r in runs)
    ratio = st.median(r["ratio"][key] for r in runs)
    print(f"{key:14s} sea {ours:8.0f} ns   pinocchio {theirs:8.0f} ns   ratio {ratio:.3f}")
'
