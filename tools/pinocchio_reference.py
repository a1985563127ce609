#!/usr/bin/env python3
"""pinocchio_reference.py: golden reference values for loadshare-dynamics, computed by Pinocchio.

Usage
    python tools/pinocchio_reference.py URDF --frame FRAME --out OUT.json
           [--seed 0] [--n 50] [--name NAME] [--lock J1,J2,...]

Model. `pinocchio.buildModelFromUrdf(URDF)`: fixed base (no root joint), mimic tags ignored
(a mimic joint is an independent joint), URDF <dynamics> damping/friction not used by any
algorithm below, gravity (0, 0, -9.81) m/s^2 in the world (= URDF root link) frame.
`--lock` freezes the named joints at q = 0 clamped into their position limits
(`pinocchio.buildReducedModel`): their links are merged into the parent body, frames kept.

Configurations. loadshare has one number per joint. Pinocchio gives a continuous joint
(JointModelRUB*) two configuration numbers (cos t, sin t) and one velocity (nq != nv): the
JSON `q` is always one angle/position per joint, `q_pin` is what Pinocchio was fed.

Sampling: numpy.random.default_rng(seed) (PCG64), per state in this order:
    q       U(lower, upper) per joint; continuous joints U(-pi, pi)
    qd      U(-2, 2)^n      qdd   U(-2, 2)^n
    aba_tau U(-5, 5)^n
    ext_wrench: force U(-20, 20)^3 (N), then moment U(-5, 5)^3 (N m)

Per state (n = number of joints = nv; matrices are lists of rows):
    tau            rnea(q, qd, qdd)                            [n]
    mass_matrix    crba(q), full symmetric                     [n][n]
    gravity        computeGeneralizedGravity(q)                [n]
    nonlinear      nonLinearEffects(q, qd) = C qd + g          [n]
    coriolis       computeCoriolisMatrix(q, qd)                [n][n]
    frame_position, frame_rotation   oMf of --frame: origin (m) and world_R_frame
    jacobian       frame Jacobian LOCAL_WORLD_ALIGNED          [6][n]
                   (rows: linear velocity of the frame origin, then angular velocity; world axes)
    jacobian_local frame Jacobian LOCAL (same rows, frame axes) [6][n]
    jacobian_offset  LOCAL_WORLD_ALIGNED Jacobian of the point `point_offset` (top level, m,
                   given in the frame's own axes from its origin), computed by Pinocchio as
                   the Jacobian of an extra frame placed there                 [6][n]
    jdot_qd        classical acceleration of the frame, LOCAL_WORLD_ALIGNED, with qdd = 0
                   (= d/dt(J) qd: [d2p/dt2; dw/dt])           [6]
    aba_tau, aba_qdd   aba(q, qd, aba_tau) = aba_qdd           [n]
    ext_wrench     [f; m] (N, N m): the wrench the robot APPLIES TO the environment at the frame
                   origin, world axes                          [6]
    tau_ext        rnea(q, qd, qdd) with that wrench = tau + J^T ext_wrench   [n]
                   (Pinocchio's fext are forces applied TO the bodies, in each joint's LOCAL
                   frame; the script converts -ext_wrench into that convention and checks the
                   result against tau + J^T ext_wrench)
The first state also carries `frames_world`: the world placement of every frame.

Validation (max over states; the script exits non-zero if a check fails): rnea = M qdd + nle,
nle = C qd + g, rnea(aba_qdd) = aba_tau, tau_ext = tau + J^T F, J (both frames) vs central
finite differences of the frame placement, jdot_qd vs finite differences of J, C vs the
Christoffel symbols of finite-difference dM/dq, and (models with continuous joints) the same
quantities from a copy of the URDF whose continuous joints are made wide-limit revolute.

Output: strict JSON (non-finite numbers written null, e.g. an absent effort limit), floats
with full round-trip precision (Python repr).
"""
import argparse
import copy
import datetime
import hashlib
import json
import math
import os
import platform
import sys
import tempfile
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

SCHEMA = "loadshare-pinref/1"
GRAVITY = np.array([0.0, 0.0, -9.81])
LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
LOCAL = pin.ReferenceFrame.LOCAL
FD_STEP = 1e-6
# A point rigidly attached to the frame (m, frame axes) for `jacobian_offset`.
POINT_OFFSET = np.array([0.03, -0.02, 0.05])

# Tolerances of the internal checks (absolute, on quantities of order 1..100).
TOL = {
    "rnea_vs_M_qdd_plus_nle": 1e-9,
    "nle_vs_C_qd_plus_g": 1e-9,
    "aba_roundtrip": 1e-9,
    "tau_ext_vs_tau_plus_JT_F": 1e-9,
    "jacobian_vs_fd": 1e-6,
    "jacobian_local_vs_fd": 1e-6,
    "jacobian_offset_vs_fd": 1e-6,
    "jdot_qd_vs_fd": 1e-5,
    "coriolis_vs_christoffel_fd": 1e-5,
    "continuous_vs_revolute_copy": 1e-9,
}


def parse_urdf_joints(path):
    """The URDF <joint> elements by name: type, unit axis, whether they carry <mimic>."""
    root = ET.parse(path).getroot()
    out = {}
    for j in root.findall("joint"):
        axis = j.find("axis")
        a = np.array([float(x) for x in axis.get("xyz").split()]) if axis is not None else np.array([1.0, 0.0, 0.0])
        out[j.get("name")] = {"type": j.get("type"), "axis": a / np.linalg.norm(a), "mimic": j.find("mimic") is not None}
    return root, out


def load(path, lock):
    model = pin.buildModelFromUrdf(path)
    locked = []
    if lock:
        qref = pin.neutral(model)
        ids = []
        for name in lock:
            if not model.existJointName(name):
                sys.exit(f"--lock: {path} has no joint {name!r}")
            jid = model.getJointId(name)
            jm = model.joints[jid]
            if jm.nq != 1:
                sys.exit(f"--lock: joint {name!r} has nq = {jm.nq}; only one-number joints can be locked")
            lo, hi = model.lowerPositionLimit[jm.idx_q], model.upperPositionLimit[jm.idx_q]
            qref[jm.idx_q] = min(max(0.0, lo), hi)
            locked.append({"name": name, "value": float(qref[jm.idx_q])})
            ids.append(jid)
        model = pin.buildReducedModel(model, ids, qref)
    model.gravity = pin.Motion(GRAVITY, np.zeros(3))
    return model, locked


def finite(x):
    return float(x) if math.isfinite(x) else None


def joint_table(model, urdf_joints):
    """Per joint: type, axis, limits (null where infinite), Pinocchio indices."""
    joints = []
    for jid in range(1, model.njoints):
        jm, name = model.joints[jid], model.names[jid]
        u = urdf_joints[name]
        if jm.nv != 1:
            sys.exit(f"joint {name}: nv = {jm.nv}; only one-dof joints are supported")
        kind = u["type"]
        if kind not in ("revolute", "continuous", "prismatic"):
            sys.exit(f"joint {name}: unsupported type {kind}")
        if (jm.nq == 2) != (kind == "continuous"):
            sys.exit(f"joint {name}: URDF {kind} but Pinocchio {jm.shortname()} with nq = {jm.nq}")
        if kind == "continuous":
            lower = upper = None
        else:
            lower = finite(model.lowerPositionLimit[jm.idx_q])
            upper = finite(model.upperPositionLimit[jm.idx_q])
        joints.append({
            "name": name, "type": kind, "pinocchio_type": jm.shortname(),
            "axis": u["axis"].tolist(), "mimic_ignored": u["mimic"],
            "lower": lower, "upper": upper,
            "velocity": finite(model.velocityLimit[jm.idx_v]),
            "effort": finite(model.effortLimit[jm.idx_v]),
            "idx_q": int(jm.idx_q), "idx_v": int(jm.idx_v), "nq": int(jm.nq),
        })
    return joints


def to_pin(model, joints, th):
    q = np.zeros(model.nq)
    for j, t in zip(joints, th):
        if j["nq"] == 2:
            q[j["idx_q"]], q[j["idx_q"] + 1] = math.cos(t), math.sin(t)
        else:
            q[j["idx_q"]] = t
    return q


def fext_from_world_wrench(model, data, fid, wrench_by_robot):
    """Pinocchio fext for rnea: the environment pushes on the robot with -wrench_by_robot at the
    frame origin; expressed as a force on the frame's parent joint body, in that joint's LOCAL
    frame (moment about the joint origin). Needs data.oMi/oMf up to date."""
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    jid = model.frames[fid].parentJoint
    p = data.oMf[fid].translation
    f = -wrench_by_robot[:3]
    n = -wrench_by_robot[3:]
    oMi = data.oMi[jid]
    n_joint = n + np.cross(p - oMi.translation, f)        # moment about the joint origin, world axes
    R = oMi.rotation
    fext[jid] = pin.Force(R.T @ f, R.T @ n_joint)
    return fext


def add_offset_frame(model, fid):
    """A frame at POINT_OFFSET (frame axes) from frame `fid`, on the same joint."""
    f = model.frames[fid]
    placement = f.placement * pin.SE3(np.eye(3), POINT_OFFSET)
    frame = pin.Frame("loadshare_point_offset", f.parentJoint, fid, placement, pin.FrameType.OP_FRAME)
    return model.addFrame(frame, False)  # False: do not touch the body inertia


def compute(model, data, fid, q, qd, qdd, aba_tau, wrench, fid_offset):
    r = {}
    r["tau"] = pin.rnea(model, data, q, qd, qdd).copy()
    M = pin.crba(model, data, q).copy()
    r["mass_matrix"] = np.triu(M) + np.triu(M, 1).T
    r["gravity"] = pin.computeGeneralizedGravity(model, data, q).copy()
    r["nonlinear"] = pin.nonLinearEffects(model, data, q, qd).copy()
    r["coriolis"] = pin.computeCoriolisMatrix(model, data, q, qd).copy()
    pin.framesForwardKinematics(model, data, q)
    r["frame_position"] = data.oMf[fid].translation.copy()
    r["frame_rotation"] = data.oMf[fid].rotation.copy()
    r["jacobian"] = pin.computeFrameJacobian(model, data, q, fid, LWA).copy()
    r["jacobian_local"] = pin.computeFrameJacobian(model, data, q, fid, LOCAL).copy()
    r["jacobian_offset"] = pin.computeFrameJacobian(model, data, q, fid_offset, LWA).copy()
    pin.forwardKinematics(model, data, q, qd, np.zeros(model.nv))
    r["jdot_qd"] = pin.getFrameClassicalAcceleration(model, data, fid, LWA).vector.copy()
    r["aba_tau"] = aba_tau.copy()
    r["aba_qdd"] = pin.aba(model, data, q, qd, aba_tau).copy()
    r["ext_wrench"] = wrench.copy()
    pin.framesForwardKinematics(model, data, q)
    fext = fext_from_world_wrench(model, data, fid, wrench)
    r["tau_ext"] = pin.rnea(model, data, q, qd, qdd, fext).copy()
    return r


def frame_placement(model, data, q, fid):
    pin.framesForwardKinematics(model, data, q)
    return pin.SE3(data.oMf[fid])


def checks(model, data, fid, fid_offset, q, qd, qdd, r):
    """Residuals of the internal cross-checks for one state."""
    h = FD_STEP
    res = {}
    M, C = r["mass_matrix"], r["coriolis"]
    res["rnea_vs_M_qdd_plus_nle"] = np.abs(r["tau"] - (M @ qdd + r["nonlinear"])).max()
    res["nle_vs_C_qd_plus_g"] = np.abs(r["nonlinear"] - (C @ qd + r["gravity"])).max()
    res["aba_roundtrip"] = np.abs(pin.rnea(model, data, q, qd, r["aba_qdd"]) - r["aba_tau"]).max()
    res["tau_ext_vs_tau_plus_JT_F"] = np.abs(r["tau_ext"] - (r["tau"] + r["jacobian"].T @ r["ext_wrench"])).max()
    # Jacobians against central differences of the placement along each joint direction.
    nv = model.nv
    Jfd, Jlfd, Jofd = np.zeros((6, nv)), np.zeros((6, nv)), np.zeros((6, nv))
    P0 = frame_placement(model, data, q, fid)
    for k in range(nv):
        e = np.zeros(nv)
        e[k] = h
        Pp = frame_placement(model, data, pin.integrate(model, q, e), fid)
        Pm = frame_placement(model, data, pin.integrate(model, q, -e), fid)
        Jfd[:3, k] = (Pp.translation - Pm.translation) / (2 * h)
        Jfd[3:, k] = pin.log3(Pp.rotation @ Pm.rotation.T) / (2 * h)
        Jlfd[:3, k] = P0.rotation.T @ Jfd[:3, k]
        Jlfd[3:, k] = pin.log3(P0.rotation.T @ Pp.rotation @ Pm.rotation.T @ P0.rotation) / (2 * h)
        Op = frame_placement(model, data, pin.integrate(model, q, e), fid_offset)
        Om = frame_placement(model, data, pin.integrate(model, q, -e), fid_offset)
        Jofd[:3, k] = (Op.translation - Om.translation) / (2 * h)
        Jofd[3:, k] = Jfd[3:, k]
    res["jacobian_vs_fd"] = np.abs(Jfd - r["jacobian"]).max()
    res["jacobian_local_vs_fd"] = np.abs(Jlfd - r["jacobian_local"]).max()
    res["jacobian_offset_vs_fd"] = np.abs(Jofd - r["jacobian_offset"]).max()
    qp, qm = pin.integrate(model, q, h * qd), pin.integrate(model, q, -h * qd)
    Jp = pin.computeFrameJacobian(model, data, qp, fid, LWA).copy()
    Jm = pin.computeFrameJacobian(model, data, qm, fid, LWA).copy()
    res["jdot_qd_vs_fd"] = np.abs((Jp - Jm) / (2 * h) @ qd - r["jdot_qd"]).max()
    # Coriolis matrix vs Christoffel symbols of the first kind from dM/dq (finite differences).
    dM = np.zeros((nv, nv, nv))
    for k in range(nv):
        e = np.zeros(nv)
        e[k] = h
        Mp = pin.crba(model, data, pin.integrate(model, q, e)).copy()
        Mm = pin.crba(model, data, pin.integrate(model, q, -e)).copy()
        Mp, Mm = np.triu(Mp) + np.triu(Mp, 1).T, np.triu(Mm) + np.triu(Mm, 1).T
        dM[:, :, k] = (Mp - Mm) / (2 * h)
    Cc = 0.5 * (np.einsum("ijk,k->ij", dM, qd) + np.einsum("ikj,k->ij", dM, qd) - np.einsum("jki,k->ij", dM, qd))
    res["coriolis_vs_christoffel_fd"] = np.abs(Cc - C).max()
    return res


def revolute_copy(urdf_root, lock):
    """The same URDF with continuous joints turned into revolute ones with limits +-10 rad."""
    root = copy.deepcopy(urdf_root)
    for j in root.findall("joint"):
        if j.get("type") == "continuous":
            j.set("type", "revolute")
            lim = j.find("limit")
            if lim is None:
                lim = ET.SubElement(j, "limit", effort="1", velocity="1")
            lim.set("lower", "-10")
            lim.set("upper", "10")
    fd, tmp = tempfile.mkstemp(suffix=".urdf")
    os.close(fd)
    try:
        ET.ElementTree(root).write(tmp)
        model, _ = load(tmp, lock)
    finally:
        os.unlink(tmp)
    return model


def rows(x):
    return np.asarray(x).tolist()


def main():
    ap = argparse.ArgumentParser(description="Pinocchio golden references for loadshare-dynamics")
    ap.add_argument("urdf")
    ap.add_argument("--frame", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--n", type=int, default=50)
    ap.add_argument("--name", default=None)
    ap.add_argument("--lock", default="")
    a = ap.parse_args()
    lock = [s for s in a.lock.split(",") if s]

    urdf_root, urdf_joints = parse_urdf_joints(a.urdf)
    model, locked = load(a.urdf, lock)
    if not model.existFrame(a.frame):
        sys.exit(f"{a.urdf}: no frame {a.frame!r}")
    fid = model.getFrameId(a.frame)
    joints = joint_table(model, urdf_joints)
    frame_names = [f.name for f in model.frames if f.name != "universe"]
    fid_offset = add_offset_frame(model, fid)
    data = model.createData()
    n = len(joints)
    assert n == model.nv
    lo = np.array([-math.pi if j["type"] == "continuous" else j["lower"] for j in joints])
    hi = np.array([math.pi if j["type"] == "continuous" else j["upper"] for j in joints])
    has_continuous = model.nq != model.nv
    if has_continuous:
        model_rev = revolute_copy(urdf_root, lock)
        assert list(model_rev.names) == list(model.names) and model_rev.nq == model.nv
        fid_rev = model_rev.getFrameId(a.frame)
        fid_rev_offset = add_offset_frame(model_rev, fid_rev)
        data_rev = model_rev.createData()

    rng = np.random.default_rng(a.seed)
    worst = {k: 0.0 for k in TOL if k != "continuous_vs_revolute_copy" or has_continuous}
    states = []
    for s in range(a.n):
        th = rng.uniform(lo, hi)
        qd = rng.uniform(-2.0, 2.0, n)
        qdd = rng.uniform(-2.0, 2.0, n)
        aba_tau = rng.uniform(-5.0, 5.0, n)
        wrench = np.concatenate([rng.uniform(-20.0, 20.0, 3), rng.uniform(-5.0, 5.0, 3)])
        q = to_pin(model, joints, th)
        r = compute(model, data, fid, q, qd, qdd, aba_tau, wrench, fid_offset)
        res = checks(model, data, fid, fid_offset, q, qd, qdd, r)
        if has_continuous:
            r2 = compute(model_rev, data_rev, fid_rev, th, qd, qdd, aba_tau, wrench, fid_rev_offset)
            res["continuous_vs_revolute_copy"] = max(np.abs(np.asarray(r2[k]) - np.asarray(r[k])).max() for k in r)
        for k, v in res.items():
            worst[k] = max(worst[k], float(v))
        state = {"q": th, "q_pin": q, "qd": qd, "qdd": qdd}
        state.update(r)
        state = {k: rows(v) for k, v in state.items()}
        if s == 0:
            pin.framesForwardKinematics(model, data, q)
            state["frames_world"] = {
                f.name: {"translation": rows(data.oMf[i].translation), "rotation": rows(data.oMf[i].rotation)}
                for i, f in enumerate(model.frames) if f.name in frame_names}
        states.append(state)

    failed = {k: v for k, v in worst.items() if not v <= TOL[k]}
    with open(a.urdf, "rb") as fh:
        sha = hashlib.sha256(fh.read()).hexdigest()
    urdf_rel = os.path.relpath(os.path.realpath(a.urdf), os.path.realpath(os.path.join(os.path.dirname(__file__), "..")))
    args = [urdf_rel, "--frame", a.frame, "--seed", str(a.seed), "--n", str(a.n)]
    if lock:
        args += ["--lock", ",".join(lock)]
    if a.name:
        args += ["--name", a.name]
    args += ["--out", os.path.relpath(os.path.realpath(a.out), os.path.realpath(os.path.join(os.path.dirname(__file__), "..")))]
    doc = {
        "schema": SCHEMA,
        "robot": a.name or os.path.splitext(os.path.basename(a.urdf))[0],
        "urdf": urdf_rel, "urdf_sha256": sha,
        "generator": {
            "script": "tools/pinocchio_reference.py", "command": "python tools/pinocchio_reference.py " + " ".join(args),
            "pinocchio": pin.__version__, "numpy": np.__version__, "python": platform.python_version(),
            "seed": a.seed, "n": a.n,
            "utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        },
        "conventions": {
            "base": "fixed; world = URDF root link frame",
            "gravity": "(0, 0, -9.81) m/s^2, world axes",
            "q": "one angle (rad) or position (m) per joint, joint_names order; q_pin = Pinocchio's vector (cos, sin for continuous joints)",
            "matrices": "lists of rows",
            "jacobian": "6 x n, LOCAL_WORLD_ALIGNED: linear velocity of the frame origin then angular velocity, world axes",
            "jacobian_local": "6 x n, LOCAL: same, in the frame's own axes",
            "jacobian_offset": "6 x n, LOCAL_WORLD_ALIGNED Jacobian of the point point_offset (frame axes, from the frame origin)",
            "jdot_qd": "classical acceleration of the frame origin at qdd = 0, world axes (linear then angular)",
            "ext_wrench": "force then moment (N, N m) the robot applies TO the environment, at the frame origin, world axes; tau_ext = tau + J^T ext_wrench",
            "limits": "null = infinite (continuous position limits, absent <limit>)",
            "mimic": "ignored: mimic joints are independent joints",
            "damping_friction": "not used by any quantity",
        },
        "gravity": GRAVITY.tolist(),
        "nq_pinocchio": int(model.nq), "nv": int(model.nv),
        "joint_names": [j["name"] for j in joints],
        "joints": joints,
        "locked_joints": locked,
        "total_mass": float(pin.computeTotalMass(model) + model.inertias[0].mass),
        "moving_mass": float(pin.computeTotalMass(model)),
        "universe_mass": float(model.inertias[0].mass),
        "frame": a.frame,
        "frame_names": frame_names,
        "point_offset": POINT_OFFSET.tolist(),
        "states": states,
        "validation": {"max_residual": worst, "tolerance": {k: TOL[k] for k in worst}, "fd_step": FD_STEP},
    }
    with open(a.out, "w") as fh:
        json.dump(doc, fh, allow_nan=False, separators=(",", ":"))
        fh.write("\n")
    print(f"{doc['robot']}: n={n} nq_pin={model.nq} frame={a.frame} states={a.n} -> {a.out} "
          f"({os.path.getsize(a.out) / 1e6:.2f} MB)")
    print("  " + ", ".join(f"{k}={v:.1e}" for k, v in worst.items()))
    if failed:
        sys.exit(f"VALIDATION FAILED: {failed}")


if __name__ == "__main__":
    main()
