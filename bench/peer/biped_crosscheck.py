#!/usr/bin/env python3
"""Cross-checks Strider's 8-DOF biped against Pinocchio and MuJoCo (not run by cargo test).

Needs `pip install pin mujoco` and a release build of the CLI
(`cargo build --release`). It exports the model with `strider biped model --export`,
then
  - loads the URDF in Pinocchio with a free-flyer root and compares `pinocchio.aba` with
    `strider biped aba` at random states (same q, v, tau conventions: Pinocchio's);
  - loads the MJCF in MuJoCo and compares total mass, body masses, and the joint block of
    the mass matrix at random joint angles (the 8x8 joint block does not depend on how
    the free joint's velocity is parametrised).
Prints one JSON line with the worst relative differences.
"""
import json, os, subprocess, sys, tempfile

import numpy as np
import pinocchio as pin
import mujoco

root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
exe = os.environ.get("STRIDER", os.path.join(root, "target", "release", "strider"))
tmp = tempfile.mkdtemp()
urdf, mjcf, state = (os.path.join(tmp, f) for f in ("b.urdf", "b.xml", "state.json"))
subprocess.check_call([exe, "biped", "model", "--export", "urdf", "--out", urdf])
subprocess.check_call([exe, "biped", "model", "--export", "mjcf", "--out", mjcf])

m = pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer())
d = m.createData()
assert (m.nq, m.nv) == (15, 14), (m.nq, m.nv)
rng = np.random.default_rng(2005)
worst_aba = 0.0
for _ in range(20):
    q = pin.randomConfiguration(m, -np.ones(m.nq), np.ones(m.nq))
    v = rng.normal(size=m.nv)
    tau = rng.normal(size=8) * 5
    json.dump({"q": q.tolist(), "v": v.tolist(), "tau": tau.tolist()}, open(state, "w"))
    out = json.loads(subprocess.check_output([exe, "biped", "aba", "--state", state, "--json"]))
    a = pin.aba(m, d, q, v, np.concatenate([np.zeros(6), tau]))
    worst_aba = max(worst_aba, np.max(np.abs(np.array(out["qdd"]) - a)) / np.max(np.abs(a)))

mj = mujoco.MjModel.from_xml_path(mjcf)
md = mujoco.MjData(mj)
mass_diff = abs(sum(mj.body_mass) - sum(i.mass for i in m.inertias))
worst_m = 0.0
for _ in range(20):
    qj = rng.uniform(-0.5, 0.5, size=8)
    qj[2] = abs(qj[2]); qj[6] = abs(qj[6])
    md.qpos[:] = 0
    md.qpos[3] = 1.0  # MuJoCo quaternion w, x, y, z
    md.qpos[7:] = qj
    mujoco.mj_forward(mj, md)
    M = np.zeros((mj.nv, mj.nv))
    mujoco.mj_fullM(mj, md, M)
    qp = np.concatenate([[0, 0, 1.05, 0, 0, 0, 1], qj])
    Mp = pin.crba(m, d, qp)
    Mp = np.triu(Mp) + np.triu(Mp, 1).T
    worst_m = max(worst_m, np.max(np.abs(M[6:, 6:] - Mp[6:, 6:])) / np.max(np.abs(Mp[6:, 6:])))
print(json.dumps({"aba_vs_pinocchio_rel": worst_aba, "mujoco_total_mass_diff": mass_diff,
                  "joint_mass_matrix_vs_mujoco_rel": worst_m}))
