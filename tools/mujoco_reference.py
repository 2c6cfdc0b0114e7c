#!/usr/bin/env python3
"""MuJoCo step-time reference for the `sea` simulator's speed targets.

What it measures
----------------
Nanoseconds per ``mj_step`` (timestep dt = 1e-4 s) for two models, measured in
the same process so that `sea`'s own timings can be quoted as ratios to them:

* ``rig_1dof`` -- the paper's Table I rig as MJCF (built below): a motor disc
  (B = 1.62 kg m^2) and a link disc (M = 0.5 kg m^2) on two hinges about the
  same axis, NOT kinematically coupled, joined by a fixed tendon of length
  theta - q with stiffness K_j = 500 N m/rad, damping D_j = 100 N m s/rad and
  springlength 0.  Link damping 0.01, gravity 0, a motor actuator on the motor
  hinge driven by u(t) = 20 sin(2 pi 3 t) N m, and the end stop at q = 0 as the
  link's joint limit (range -3.14..0), its solref/solimp chosen so that the limit
  acts as the 10000 N m/rad, 10 N m s/rad spring-damper (see RIG_MJCF).  Timed
  with both the "Euler" and the "implicitfast" integrator.  Both are stable at
  dt = 1e-4 (explicit tendon damping needs D dt / mu << 2, mu = BM/(B+M):
  0.026; stop: omega dt = 0.014); ``rig_1dof_step_ns`` is the Euler one:
  MuJoCo's default (as for the arm) and the more accurate of the two here
  (max |q error| over 2 s vs. a dt = 1e-6 run: Euler 1e-4 rad, implicitfast
  5e-4 rad, whose implicit tendon damper adds numerical dissipation).
  ``rig_1dof_no_stop_step_ns``: the same with limits disabled (no constraint).
* ``arm`` -- the published xArm7 URDF with every mesh <visual>/<collision>
  removed (meshes are not shipped; the model keeps no geoms at all), contacts
  disabled, gravity on, zero input, default integrator (Euler), start pose
  qpos = 0.3 rad for all 7 joints.  The URDF's <dynamics damping friction> are
  kept as MuJoCo imports them (dof damping + frictionloss); frictionloss is a
  constraint in MuJoCo, so ``arm_no_frictionloss_step_ns`` is also reported.
  Joint limits stay on (URDF ranges): gravity takes joint2 onto its upper limit
  (2.0944) during the run, so a limit row is active for part of it.

* ``floating`` (``--urdf URDF --stand JSON``, any URDF; ``sea bench URDF --floating
  --mujoco PYTHON`` passes the stand it settled to) -- the robot with a free joint on its
  root body standing on a ground plane z = 0 (``floating_model``): every URDF collision
  primitive (ANYmal C: 45, four of them the foot spheres it stands on), robot geoms
  colliding with the ground only, friction 0.5, MuJoCo's default soft contacts; URDF
  masses (inertia from geoms off), non-zero inertias that are not positive definite
  replaced by their diagonal and the triangle inequality enforced (balanceinertia). A
  position actuator per joint (kp from the stand, critically damped) holds sea's settled
  posture against the joint torques sea's stand carries (ctrl = q + tau / kp). MuJoCo
  settles for ``--settle`` s (checked: the contacts carry m g), then the timed rollouts
  start there: ``step_ns`` with the elliptic friction cone and impratio 10 (checked: at
  rest, within 0.01 rad of sea's posture) and ``default_cone_step_ns`` with MuJoCo's
  default pyramidal cone and impratio 1, under which the feet creep sideways (reported:
  ``default_cone_posture_max_deviation``, ``default_cone_max_speed``).

Which model for which URDF (``MODELS``; ``sea bench URDF --mujoco PYTHON`` runs this
script with ``--urdf URDF`` and fails on any other URDF):

* robots/sea_1dof/sea_1dof.urdf -> ``rig_1dof`` (its MJCF holds the URDF's link inertia
  and sea_damped.toml's K_j, D_j, B, D_l and end stop);
* robots/published/xarm7/xarm7.urdf -> ``arm``.

With ``--urdf`` only that model is timed and its keys lose their prefix (``step_ns``,
``no_stop_step_ns``, ...); without it both are timed under the prefixed keys.

Steps are run in C by ``mujoco.rollout`` (one MjData, calling thread, the
sinusoidal control precomputed per step), so no Python loop is in the timing:
ns/step = elapsed / steps; the reported value is the median over ``--repeats``
rollouts of ``--steps`` steps each, every rollout restarting from the initial
state.  Before timing, the rig is validated: 1 s of constant 10 N m on the
motor must leave it at rest against the stop with tendon force ~= 10 N m.

How to run
----------
From the repository root (mujoco pinned in tools/requirements-mujoco.txt)::

    python3 -m venv ~/.cache/sea-mujoco
    ~/.cache/sea-mujoco/bin/pip install -r tools/requirements-mujoco.txt
    ~/.cache/sea-mujoco/bin/python tools/mujoco_reference.py [--steps 20000] [--repeats 5] [--urdf PATH]

(Python 3.9 or newer; any venv path works, pass its python to ``sea bench --mujoco`` and
tools/bench-vs-mujoco.sh.)

Prints one JSON object on stdout (diagnostics go to stderr).
"""

import argparse
import json
import math
import os
import statistics
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
from mujoco import rollout

DT = 1e-4
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_URDF = os.path.join(ROOT, "robots", "published", "xarm7", "xarm7.urdf")

# End stop (Table I) as a MuJoCo joint limit.  With solref = (-k, -b) ("direct"
# form) and dmin = dmax = d, the limit row obeys a1 = (1-d) a0 - (k r + b v)
# (mass-normalised; r, v = penetration, its rate), i.e. the force on the link is
# M (k r + b v) + d M a0.  So k = 10000 / M, b = 10 / M and d at MuJoCo's minimum
# (1e-4) give the spring-damper 10000 r + 10 v up to a 1e-4 share of the other
# forces.  Like every MuJoCo limit it only pushes (force >= 0).
M_LINK, B_MOTOR = 0.5, 1.62
STOP_K, STOP_D = 10000.0, 10.0
RIG_MJCF = """
<mujoco model="sea_1dof">
  <option timestep="{dt}" gravity="0 0 0" integrator="{integrator}"/>
  <worldbody>
    <body name="motor_disc">
      <joint name="motor" type="hinge" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="1" diaginertia="1 1 {B}"/>
    </body>
    <body name="link_disc">
      <joint name="link" type="hinge" axis="0 0 1" damping="0.01" limited="true" range="-3.14 0"
             solreflimit="{sk} {sd}" solimplimit="0.0001 0.0001 0.001 0.5 2"/>
      <inertial pos="0 0 0" mass="4" diaginertia="0.2503 0.2503 {M}"/>
    </body>
  </worldbody>
  <tendon>
    <!-- length = theta - q; passive force on the tendon -500 length - 100 d(length)/dt -->
    <fixed name="spring" stiffness="500" damping="100" springlength="0">
      <joint joint="motor" coef="1"/>
      <joint joint="link" coef="-1"/>
    </fixed>
  </tendon>
  <actuator>
    <motor name="tau_m" joint="motor" gear="1" ctrllimited="true" ctrlrange="-100 100"/>
  </actuator>
</mujoco>
"""


def rig_model(integrator):
    return mujoco.MjModel.from_xml_string(RIG_MJCF.format(
        dt=DT, integrator=integrator, B=B_MOTOR, M=M_LINK,
        sk=-STOP_K / M_LINK, sd=-STOP_D / M_LINK))


def validate_rig(model):
    """Constant 10 N m for 1 s: at rest on the stop, tendon force K(th-q)+D(thd-qd) ~= 10."""
    data = mujoco.MjData(model)
    data.ctrl[0] = 10.0
    mujoco.mj_step(model, data, nstep=int(round(1.0 / DT)))
    force = 500.0 * data.ten_length[0] + 100.0 * data.ten_velocity[0]  # pulls the link to +q
    th, q = data.qpos
    print(f"  validate {mujoco.mjtIntegrator(model.opt.integrator).name}: tendon force {force:.4f} "
          f"(want 10), theta {th:.5f}, q {q:.6f} (stop spring 10/K = {10 / STOP_K:.6f}), "
          f"qvel {data.qvel}", file=sys.stderr)
    assert abs(force - 10.0) < 0.1 and abs(q - 10.0 / STOP_K) < 2e-4 and np.all(abs(data.qvel) < 1e-2)


def time_steps(model, initial_qpos, control, steps, repeats):
    """Median ns per step of `repeats` C rollouts of `steps` steps from the same state."""
    data = mujoco.MjData(model)
    data.qpos[:] = initial_qpos
    mujoco.mj_forward(model, data)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    x0 = np.empty((1, mujoco.mj_stateSize(model, spec)))
    mujoco.mj_getState(model, data, x0[0], spec)
    out = np.empty((1, steps, x0.shape[1]))  # preallocated state output
    ctrl = None if control is None else np.ascontiguousarray(control.reshape(1, steps, -1))
    with rollout.Rollout(nthread=0) as r:  # nthread=0: run in this thread
        r.rollout([model], [data], x0, ctrl, nstep=steps, state=out)  # warm-up (checks shapes)
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter_ns()
            r.rollout([model], [data], x0, ctrl, nstep=steps, state=out, skip_checks=True)
            times.append((time.perf_counter_ns() - t0) / steps)
    assert np.all(np.isfinite(out)), "simulation diverged"
    print(f"  {model.nv}-dof: median {statistics.median(times):.0f} ns/step, min {min(times):.0f}",
          file=sys.stderr)  # the min is the less load-sensitive figure on a busy machine
    return statistics.median(times), out


def arm_model(urdf):
    """xArm7 with mesh geometry stripped (MuJoCo's URDF import needs no <mujoco> block then)."""
    tree = ET.parse(urdf)
    for link in tree.getroot().findall("link"):
        for tag in ("visual", "collision"):
            for el in link.findall(tag):
                if el.find("geometry/mesh") is not None:
                    link.remove(el)
    with tempfile.NamedTemporaryFile("wb", suffix=".urdf", delete=False) as f:
        tree.write(f)
    try:
        model = mujoco.MjModel.from_xml_path(f.name)
    finally:
        os.unlink(f.name)
    model.opt.timestep = DT
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    return model


def time_rig(steps, repeats):
    """The rig_1dof keys: validation, both integrators, and the run without the stop."""
    t = DT * np.arange(steps)
    u = 20.0 * np.sin(2 * math.pi * 3.0 * t)  # motor torque per step [N m]
    rig = {}
    for integ in ("Euler", "implicitfast"):
        m = rig_model(integ)
        validate_rig(m)
        rig[integ], traj = time_steps(m, [0.0, 0.0], u, steps, repeats)
        # traj[0, k] = (time, theta, q, theta_dot, q_dot) after step k
        print(f"  rig {integ}: q in [{traj[0, :, 2].min():.4f}, {traj[0, :, 2].max():.4f}]",
              file=sys.stderr)
    m = rig_model("Euler")
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_LIMIT
    rig_no_stop_ns, _ = time_steps(m, [0.0, 0.0], u, steps, repeats)
    return {
        "rig_1dof_step_ns": rig["Euler"],
        "rig_1dof_integrator": "Euler",
        "rig_1dof_implicitfast_step_ns": rig["implicitfast"],
        "rig_1dof_end_stop": "joint limit q <= 0, solref/solimp = 10000 N m/rad, 10 N m s/rad",
        "rig_1dof_no_stop_step_ns": rig_no_stop_ns,
    }


def time_arm(urdf, steps, repeats):
    """The arm keys: with and without the URDF's frictionloss."""
    arm = arm_model(urdf)
    assert arm.nv == 7, arm.nv
    arm_ns, _ = time_steps(arm, np.full(7, 0.3), None, steps, repeats)
    arm.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_FRICTIONLOSS
    arm_nofl_ns, _ = time_steps(arm, np.full(7, 0.3), None, steps, repeats)
    return {
        "arm_step_ns": arm_ns,
        "arm_no_frictionloss_step_ns": arm_nofl_ns,
        "arm_integrator": {0: "Euler"}.get(arm.opt.integrator, str(arm.opt.integrator)),
        "arm_urdf": os.path.relpath(os.path.abspath(urdf), ROOT),
        "arm_nv": arm.nv,
    }


def contact_model(urdf, table_top, half_width, depth):
    """The arm with its URDF collision primitives and a fixed box table (top at `table_top`,
    square top of half-width `half_width`, `depth` deep, centred under the base): robot geoms
    collide with the table only (contype 1 / conaffinity 0 against 0 / 1), friction 0.5 as
    sea's default contact law; MuJoCo's default soft contacts otherwise."""
    spec = mujoco.MjSpec.from_file(os.path.abspath(urdf))
    for g in spec.geoms:
        g.contype, g.conaffinity = 1, 0
        g.friction = [0.5, 0.005, 0.0001]
    spec.worldbody.add_geom(
        name="table", type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[half_width, half_width, depth / 2], pos=[0, 0, table_top - depth / 2],
        contype=0, conaffinity=1, friction=[0.5, 0.005, 0.0001])
    model = spec.compile()
    model.opt.timestep = DT
    return model


def time_arm_contact(urdf, q0, table_top, half_width, depth, steps, repeats):
    """The contact keys: the arm from q0 with zero input falls onto the table."""
    model = contact_model(urdf, table_top, half_width, depth)
    assert model.nv == len(q0), (model.nv, len(q0))
    ns, _ = time_steps(model, q0, None, steps, repeats)
    data = mujoco.MjData(model)
    data.qpos[:] = q0
    touching = 0
    for _ in range(steps):
        mujoco.mj_step(model, data)
        touching += data.ncon > 0
    return {
        "arm_contact_step_ns": ns,
        "arm_contact_share": touching / steps,
        "arm_contact_ngeom": model.ngeom,
    }


def inertias_made_valid(urdf):
    """The URDF as an XML tree with every non-zero <inertia> that is not positive definite
    replaced by its diagonal (MuJoCo refuses such a matrix, sea-dynamics loads it with a warning;
    ANYmal C's 'hatch', 0.142 kg, has all six entries 1e-3: eigenvalues 3e-3, 0, 0)."""
    tree = ET.parse(urdf)
    for inertia in tree.getroot().iter("inertia"):
        ixx, iyy, izz, ixy, ixz, iyz = (float(inertia.get(k, "0")) for k in
                                         ("ixx", "iyy", "izz", "ixy", "ixz", "iyz"))
        matrix = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        eigenvalues = np.linalg.eigvalsh(matrix)
        if eigenvalues.max() > 0.0 and eigenvalues.min() <= 1e-12 * eigenvalues.max():
            print(f"  inertia {matrix.tolist()} is not positive definite: its diagonal "
                  f"instead", file=sys.stderr)
            for k in ("ixy", "ixz", "iyz"):
                inertia.set(k, "0")
    return tree


def floating_model(urdf, stand):
    """The robot of `urdf` with a free joint on its root body, standing on a ground plane
    z = 0: every URDF collision primitive (what sea's compliant contacts collide), robot
    geoms colliding with the ground only (contype 1 / conaffinity 0 against 0 / 1), friction
    0.5 as sea's default contact law, MuJoCo's default soft contacts otherwise; a position
    actuator per joint, force kp (ctrl - q) - kv qdot with kp = stand["joints"][name]["kp"]
    and kv critically damping the joint (dampratio 1). Masses and inertias as in the URDF: inertia from geoms off (MuJoCo's default
    would give the inertia-less links fixed to the trunk 29 kg of geom volume), inertias
    not positive definite replaced by their diagonal (`inertias_made_valid`) and the
    triangle inequality enforced (balanceinertia; ANYmal C's camera parts, grams)."""
    with tempfile.NamedTemporaryFile("wb", suffix=".urdf", delete=False) as f:
        inertias_made_valid(urdf).write(f)
    try:
        spec = mujoco.MjSpec.from_file(f.name)
    finally:
        os.unlink(f.name)
    spec.compiler.balanceinertia = True
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    root = spec.worldbody.first_body()
    root.add_freejoint()
    for g in spec.geoms:
        g.contype, g.conaffinity = 1, 0
        g.friction = [0.5, 0.005, 0.0001]
    spec.worldbody.add_geom(
        name="ground", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 1],
        contype=0, conaffinity=1, friction=[0.5, 0.005, 0.0001])
    for name, joint in stand["joints"].items():
        actuator = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        actuator.set_to_position(kp=joint["kp"], dampratio=1.0)
    model = spec.compile()
    model.opt.timestep = DT
    return model


# The friction cones of the floating case: (key infix, cone, impratio). MuJoCo's default
# pyramidal cone with impratio 1 lets the standing feet creep sideways under the lateral
# forces that hold the hips (a soft friction constraint slips in proportion to its force:
# the hips spread by 0.06 rad in 0.5 s on ANYmal C); the elliptic cone with impratio 10
# (MuJoCo's documented remedy for slip) holds them within 1 mrad, as sea's contacts do.
FLOATING_CONES = (
    ("", mujoco.mjtCone.mjCONE_ELLIPTIC, 10.0),
    ("default_cone_", mujoco.mjtCone.mjCONE_PYRAMIDAL, 1.0),
)


def settled_stand(model, stand, settle):
    """MjData of `model` started in `stand` and stepped for `settle` s, its constant ctrl,
    the contacts' total normal force, the robot's weight and the largest joint deviation
    from sea's stand."""
    data = mujoco.MjData(model)
    data.qpos[0:3] = stand["base_position"]
    data.qpos[3:7] = stand["base_quaternion_wxyz"]
    joints = stand["joints"]
    for name, joint in joints.items():
        data.qpos[model.joint(name).qposadr[0]] = joint["q"]
        data.ctrl[model.actuator(name).id] = joint["q"] + joint["tau"] / joint["kp"]
    mujoco.mj_step(model, data, nstep=int(round(settle / DT)))
    deviation = max(abs(data.qpos[model.joint(n).qposadr[0]] - j["q"]) for n, j in joints.items())
    weight = sum(model.body_mass) * np.linalg.norm(model.opt.gravity)
    force = np.zeros(6)
    normal = 0.0
    for i in range(data.ncon):
        mujoco.mj_contactForce(model, data, i, force)
        normal += force[0]  # contact frame: normal first
    return data, normal, weight, deviation


def time_floating(urdf, stand, settle, steps, repeats):
    """The floating keys: the robot standing on four feet in sea's settled stand.

    `stand` (from ``sea bench --floating``): the base pose (position, quaternion w x y z)
    and per joint q, the joint torque tau it carries at rest and the actuator's kp.
    The actuators hold q against tau (ctrl = q + tau / kp), so that the start is MuJoCo's
    equilibrium too up to the contacts' own compliance; MuJoCo settles for `settle` s, then
    the timed rollouts start there, once per cone of FLOATING_CONES. Checked: the contacts
    carry m g (1 %), and with the elliptic cone the robot is at rest (every |qvel| < 0.01)
    within 0.01 rad of sea's posture."""
    model = floating_model(urdf, stand)
    keys = {"floating_nv": model.nv, "floating_ngeom": model.ngeom}
    for infix, cone, impratio in FLOATING_CONES:
        model.opt.cone, model.opt.impratio = cone, impratio
        data, normal, weight, deviation = settled_stand(model, stand, settle)
        speed = abs(data.qvel).max()
        print(f"  floating stand ({mujoco.mjtCone(cone).name}, impratio {impratio}) after "
              f"{settle} s: {data.ncon} contacts carrying {normal:.2f} N (m g = {weight:.2f} "
              f"N), max |q - sea's| {deviation:.2e} rad, base z {data.qpos[2]:.5f} (sea's "
              f"{stand['base_position'][2]:.5f}), max |qvel| {speed:.2e}", file=sys.stderr)
        assert abs(normal - weight) < 1e-2 * weight, "MuJoCo's contacts do not carry m g"
        if infix == "":
            assert speed < 1e-2 and deviation < 1e-2, "MuJoCo's robot does not stand still"
        ctrl = np.tile(data.ctrl, (steps, 1))
        ns, _ = time_steps(model, data.qpos.copy(), ctrl, steps, repeats)
        keys |= {
            f"floating_{infix}step_ns": ns,
            f"floating_{infix}ncon": data.ncon,
            f"floating_{infix}posture_max_deviation": deviation,
            f"floating_{infix}max_speed": speed,
            f"floating_{infix}cone": f"{mujoco.mjtCone(cone).name}, impratio {impratio}",
        }
    return keys


# Which MuJoCo model stands for which of the repository's URDFs (paths from the root).
MODELS = {
    "robots/sea_1dof/sea_1dof.urdf": "rig_1dof",
    "robots/published/xarm7/xarm7.urdf": "arm",
    "robots/iiwa14/iiwa14.urdf": "arm",
}


def model_for(urdf):
    """The MODELS entry of `urdf`, or exit 2 naming the URDF and the known ones."""
    rel = os.path.relpath(os.path.realpath(urdf), os.path.realpath(ROOT))
    if rel not in MODELS:
        known = ", ".join(f"{u} ({m})" for u, m in MODELS.items())
        print(f"mujoco_reference.py: no MuJoCo reference model for URDF '{urdf}' "
              f"(known: {known})", file=sys.stderr)
        sys.exit(2)
    return MODELS[rel]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--urdf", help="time only the MuJoCo model of this URDF (see MODELS); "
                    "its keys lose their model prefix, its main one is step_ns")
    ap.add_argument("--q0", help="with --table-top: start pose of the contact case "
                    "(comma-separated, one per joint)")
    ap.add_argument("--table-top", type=float,
                    help="also time the arm falling from --q0 onto a box table with this "
                    "top height [m] (contact_step_ns, contact_share)")
    ap.add_argument("--table-half-width", type=float, default=2.0)
    ap.add_argument("--table-depth", type=float, default=1.0)
    ap.add_argument("--stand", help="with --urdf: time only the robot with a free joint "
                    "standing on a ground plane in this stand (JSON, see time_floating; "
                    "`sea bench --floating` passes it): the floating_* keys")
    ap.add_argument("--settle", type=float, default=0.5,
                    help="with --stand: simulated time [s] before the timed rollouts")
    a = ap.parse_args()

    head = {"mujoco_version": mujoco.__version__, "dt": DT}
    tail = {
        "steps": a.steps,
        "repeats": a.repeats,
        "timing": "mujoco.rollout (C loop, 1 thread), median over repeats of elapsed/steps",
    }
    if a.urdf is None:
        out = time_rig(a.steps, a.repeats) | time_arm(DEFAULT_URDF, a.steps, a.repeats)
        print(json.dumps(head | out | tail))
        return
    if a.stand is not None:
        if a.urdf is None:
            ap.error("--stand needs --urdf")
        keys = time_floating(a.urdf, json.loads(a.stand), a.settle, a.steps, a.repeats)
        out = {"model": "floating",
               "urdf": os.path.relpath(os.path.realpath(a.urdf), os.path.realpath(ROOT))}
        out |= {k.removeprefix("floating_"): v for k, v in keys.items()}
        print(json.dumps(head | out | tail))
        return
    name = model_for(a.urdf)
    keys = (time_rig(a.steps, a.repeats) if name == "rig_1dof"
            else time_arm(a.urdf, a.steps, a.repeats))
    if a.table_top is not None and name == "arm":
        q0 = [float(x) for x in a.q0.split(",")]
        keys |= time_arm_contact(a.urdf, q0, a.table_top, a.table_half_width, a.table_depth,
                                 a.steps, a.repeats)
    out = {"model": name, "urdf": os.path.relpath(os.path.realpath(a.urdf), os.path.realpath(ROOT))}
    out |= {k.removeprefix(name + "_"): v for k, v in keys.items()}
    print(json.dumps(head | out | tail))


if __name__ == "__main__":
    main()
