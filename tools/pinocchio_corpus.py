#!/usr/bin/env python3
"""Pinocchio's dynamics on every URDF of the PyPI package example-robot-data, as JSON.

For the test ``crates/sea-dynamics/tests/integration/corpus.rs``, which requires every URDF
that Pinocchio loads to load in sea-dynamics and to match Pinocchio to 1e-9. Run by ``.ci/run``
in a venv with ``tools/requirements-reference.txt``::

    python tools/pinocchio_corpus.py OUT_DIR
    python tools/pinocchio_corpus.py --fixture URDF [--floating] OUT.json

The first writes ``OUT_DIR/index.json`` (one entry per URDF and base: the URDF's absolute path,
``floating``, whether Pinocchio loaded it, and the fixture file) and one fixture per
entry. Every URDF is loaded with a fixed base (``pin.buildModelFromUrdf(path)``); the
legged robots and humanoids (``LEGGED``, by package) also with a free-flyer root
(``pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())``). ``mimic`` is off, so a
mimic joint keeps its own coordinate, as in sea-dynamics.

Each fixture has three states (state 0: the neutral configuration, v = a = 0; then two
random ones: joint angles uniform in [-1, 1] rad, a prismatic joint's position mapped
into its limits when they are tighter, v, a, tau_in uniform in [-1, 1]; a free-flyer's
position uniform in [-1, 1] m and a unit quaternion of normalised uniform [-1, 1]
numbers) with ``pin.rnea`` (tau), ``pin.rnea`` with one random wrench per joint in its
local frame, linear part first (tau_fext), ``computeGeneralizedGravity``,
``nonLinearEffects``, ``crba`` (upper triangle mirrored), ``computeCoriolisMatrix``,
``aba`` (ddq for tau_in; omitted where Pinocchio's is not finite, i.e. M singular),
the world placement of every joint frame (``forwardKinematics``, ``oMi``) and the joint
Jacobians in the world frame (``computeJointJacobians``, 6 × nv, linear rows first).

Layouts are sea-dynamics': one angle per continuous joint (Pinocchio's cos, sin are
converted), the free-flyer first as [x y z qx qy qz qw]; vectors are indexed by
``joint_names`` (Pinocchio's order, root_joint included), with ``idx_q``/``idx_v`` giving
each joint's first entry in our layout. Random numbers come from
``numpy.random.default_rng([SEED, crc32(relative path), floating])``.

The second form writes one fixture for one URDF (its path stored as given, relative to
the repository root): the committed ``tests/fixtures/pinocchio/floating/*.json`` are
``--fixture robots/published/ROBOT/ROBOT.urdf --floating`` for solo12, anymal_c and g1.
"""

import glob
import json
import math
import os
import sys
import zlib

import numpy as np
import pinocchio as pin

SEED = 20261114
N_STATES = 3
# Packages whose robots walk (legged robots and humanoids): loaded with a free-flyer too.
LEGGED = (
    "a1_description", "alex_description", "alexander_description", "anymal_b_simple_description",
    "anymal_c_simple_description", "b1_description", "bolt_description", "centauro_description",
    "g1_description", "go1_description", "go2_description", "human_description", "hyq_description",
    "icub_description", "laikago_description", "quadruped_description", "romeo_description",
    "simple_humanoid_description", "solo_description", "talos_data",
)


def corpus_root():
    import cmeel

    prefix = os.path.join(os.path.dirname(cmeel.__file__), "..", "cmeel.prefix")
    return os.path.normpath(os.path.join(prefix, "share", "example-robot-data", "robots"))


def vec(x):
    return [float(e) for e in np.asarray(x).ravel()]


def mat(m):
    return [[float(e) for e in row] for row in np.asarray(m)]


def is_continuous(model, jid):
    return model.joints[jid].shortname() in ("JointModelRUBX", "JointModelRUBY", "JointModelRUBZ",
                                             "JointModelRevoluteUnboundedUnaligned")


def layout(model):
    """Our idx_q / idx_v of each joint (continuous joints take one q)."""
    idx_q, idx_v, nq = [], [], 0
    for jid in range(1, model.njoints):
        idx_q.append(nq)
        idx_v.append(model.idx_vs[jid])
        nq += 1 if is_continuous(model, jid) else model.nqs[jid]
    return idx_q, idx_v, nq


def ours_from_pin_q(model, q):
    out = []
    for jid in range(1, model.njoints):
        iq, n = model.idx_qs[jid], model.nqs[jid]
        if is_continuous(model, jid):
            out.append(math.atan2(q[iq + 1], q[iq]))
        else:
            out.extend(float(x) for x in q[iq:iq + n])
    return out


def random_q(rng, model):
    q = pin.neutral(model)
    for jid in range(1, model.njoints):
        iq, n = model.idx_qs[jid], model.nqs[jid]
        name = model.joints[jid].shortname()
        if name == "JointModelFreeFlyer":
            q[iq:iq + 3] = rng.uniform(-1.0, 1.0, 3)
            quat = rng.uniform(-1.0, 1.0, 4)
            q[iq + 3:iq + 7] = quat / np.linalg.norm(quat)
        elif is_continuous(model, jid):
            t = rng.uniform(-1.0, 1.0)
            q[iq], q[iq + 1] = math.cos(t), math.sin(t)
        else:
            x = rng.uniform(-1.0, 1.0)
            lo, hi = model.lowerPositionLimit[iq], model.upperPositionLimit[iq]
            prismatic = name.startswith("JointModelP")
            if prismatic and np.isfinite(lo) and np.isfinite(hi) and lo < hi and (lo > -1.0 or hi < 1.0):
                x = lo + (x + 1.0) * 0.5 * (hi - lo)
            q[iq] = x
    return q


def state(model, data, q, v, a, fext_list, tau_in):
    st = {"q": ours_from_pin_q(model, q), "v": vec(v), "a": vec(a)}
    st["tau"] = vec(pin.rnea(model, data, q, v, a))
    fext = pin.StdVec_Force()
    fext.append(pin.Force.Zero())
    for w in fext_list:
        fext.append(pin.Force(np.asarray(w[:3]), np.asarray(w[3:])))
    st["fext"] = [vec(w) for w in fext_list]
    st["tau_fext"] = vec(pin.rnea(model, data, q, v, a, fext))
    st["gravity"] = vec(pin.computeGeneralizedGravity(model, data, q))
    st["nle"] = vec(pin.nonLinearEffects(model, data, q, v))
    m = np.array(pin.crba(model, data, q))
    st["mass_matrix"] = mat(np.triu(m) + np.triu(m, 1).T)
    st["coriolis_matrix"] = mat(pin.computeCoriolisMatrix(model, data, q, v))
    st["tau_in"] = vec(tau_in)
    ddq = np.array(pin.aba(model, data, q, v, tau_in))
    if np.all(np.isfinite(ddq)):
        st["ddq"] = vec(ddq)
    st["joint_jacobians"] = mat(pin.computeJointJacobians(model, data, q))
    pin.forwardKinematics(model, data, q)
    st["joint_placements"] = [
        {"translation": vec(data.oMi[j].translation), "rotation": mat(data.oMi[j].rotation)}
        for j in range(1, model.njoints)
    ]
    return st


def fixture(path, rel, floating):
    if floating:
        model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
    else:
        model = pin.buildModelFromUrdf(path)
    data = model.createData()
    rng = np.random.default_rng([SEED, zlib.crc32(rel.encode()), int(floating)])
    idx_q, idx_v, nq = layout(model)
    states = []
    for s in range(N_STATES):
        if s == 0:
            q, v, a = pin.neutral(model), np.zeros(model.nv), np.zeros(model.nv)
        else:
            q, v, a = random_q(rng, model), rng.uniform(-1, 1, model.nv), rng.uniform(-1, 1, model.nv)
        fext_list = rng.uniform(-1.0, 1.0, (model.njoints - 1, 6))
        tau_in = rng.uniform(-1.0, 1.0, model.nv)
        states.append(state(model, data, q, v, a, fext_list, tau_in))
    return {
        "urdf": path,
        "floating": floating,
        "pinocchio_version": pin.__version__,
        "gravity": vec(model.gravity.linear),
        "nq": nq,
        "nv": model.nv,
        "joint_names": list(model.names[1:]),
        "idx_q": idx_q,
        "idx_v": idx_v,
        "states": states,
    }


def main():
    args = sys.argv[1:]
    if args[:1] == ["--fixture"] and len(args) in (3, 4):
        urdf, out = args[1], args[-1]
        floating = "--floating" in args[2:-1]
        fx = fixture(urdf, urdf, floating)
        with open(out, "w") as f:
            json.dump(fx, f, separators=(",", ":"), allow_nan=False)
            f.write("\n")
        print(f"{out}: {os.path.getsize(out)} bytes", file=sys.stderr)
        return
    if len(args) != 1:
        raise SystemExit(__doc__)
    out_dir = args[0]
    os.makedirs(out_dir, exist_ok=True)
    root = corpus_root()
    index = []
    for path in sorted(glob.glob(os.path.join(root, "**", "*.urdf"), recursive=True)):
        rel = os.path.relpath(path, root)
        package = rel.split(os.sep)[0]
        for floating in (False, True) if package in LEGGED else (False,):
            entry = {"urdf": path, "relative": rel, "floating": floating}
            try:
                fx = fixture(path, rel, floating)
            except Exception as e:  # Pinocchio refuses the file: no requirement on us
                entry["pinocchio_error"] = str(e).splitlines()[0] if str(e) else type(e).__name__
                index.append(entry)
                continue
            name = rel.replace(os.sep, "__") + ("__floating" if floating else "") + ".json"
            with open(os.path.join(out_dir, name), "w") as f:
                json.dump(fx, f, separators=(",", ":"), allow_nan=False)
            entry["fixture"] = name
            index.append(entry)
    with open(os.path.join(out_dir, "index.json"), "w") as f:
        json.dump({"corpus": root, "entries": index}, f, indent=1)
    loaded = sum("fixture" in e for e in index)
    print(f"{out_dir}: {loaded} of {len(index)} models loaded by Pinocchio", file=sys.stderr)


if __name__ == "__main__":
    main()
