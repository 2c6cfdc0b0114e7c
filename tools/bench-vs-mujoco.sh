#!/usr/bin/env bash
# Runs `sea bench --mujoco` N times on each robot that has a MuJoCo reference model (each run
# times MuJoCo's model of the robot and our plant step and controllers, one after the other)
# and prints the medians over the runs of the speed-target figures of the sea-sim issue:
#   - the 1-DOF rig (robots/sea_1dof, sea_damped.toml): real-time factor of the reduced
#     backend with the controller amortized (target >= 500), Cartesian-compliance cycle and
#     joint-compliance (31) cycle (the rig scenarios' outer loop);
#   - the xArm7 (robots/published/xarm7, default SEA spec): (sim_step_reduced +
#     control_cycle / 10) / MuJoCo's step (target <= 0.3), and the same for rapier;
#   - the iiwa14 (robots/iiwa14, sea_damped.toml), which has collision primitives: the same
#     without contact, and with contacts (the arm falls onto a table, the same case in MuJoCo:
#     ContactCase in src/timing/plant.rs), (sim_step_{reduced,rapier}_contact + control_cycle / 10) /
#     MuJoCo's contact step (target <= 1.0).
# Shared machines are noisy: the same-run ratios mean more than the times.
# Usage: tools/bench-vs-mujoco.sh [N=5] [ITERS=20000] [PYTHON=~/.cache/sea-mujoco/bin/python]
# (BENCH_LOG=FILE keeps the JSON of every run.)
# Set-up of PYTHON on a fresh machine (Python >= 3.9; versions pinned in the file):
#   python3 -m venv ~/.cache/sea-mujoco
#   ~/.cache/sea-mujoco/bin/pip install -r tools/requirements-mujoco.txt
set -euo pipefail
cd "$(dirname "$0")/.."
N=${1:-5}
ITERS=${2:-20000}
PY=${3:-$HOME/.cache/sea-mujoco/bin/python}
cargo build -q --release --bin sea
for _ in $(seq "$N"); do
  ./target/release/sea bench robots/sea_1dof/sea_1dof.urdf --sea robots/sea_1dof/sea_damped.toml \
    --iters "$ITERS" --mujoco "$PY"
  ./target/release/sea bench robots/published/xarm7/xarm7.urdf --iters "$ITERS" --mujoco "$PY"
  ./target/release/sea bench robots/iiwa14/iiwa14.urdf --sea robots/iiwa14/sea_damped.toml \
    --iters "$ITERS" --mujoco "$PY"
done | tee "${BENCH_LOG:-/dev/null}" | python3 -c '
import json, sys, statistics as st
runs = [json.loads(line) for line in sys.stdin]
keys = ["sim_step_reduced_ns", "sim_step_rapier_ns", "control_cycle_ns", "control_cycle_joint_ns",
        "mujoco_step_ns", "real_time_factor_reduced", "real_time_factor_reduced_joint",
        "ratio_reduced_vs_mujoco", "ratio_reduced_joint_vs_mujoco", "ratio_rapier_vs_mujoco",
        "mujoco_no_frictionloss_step_ns",
        "sim_step_reduced_contact_ns", "sim_step_rapier_contact_ns", "mujoco_contact_step_ns",
        "contact_share_reduced", "contact_share_rapier", "mujoco_contact_share",
        "ratio_reduced_contact_vs_mujoco", "ratio_rapier_contact_vs_mujoco"]
for robot in dict.fromkeys(r["robot"] for r in runs):
    rs = [r for r in runs if r["robot"] == robot]
    model = rs[0]["mujoco"]["model"]
    print(f"{robot} (MuJoCo model {model}), median of {len(rs)} runs:")
    for key in keys:
        xs = [r[key] for r in rs if key in r]
        if not xs:
            continue
        print(f"  {key:32s} {st.median(xs):10.3f}   (min {min(xs):.3f}, max {max(xs):.3f})")
'
