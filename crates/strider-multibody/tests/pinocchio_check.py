#!/usr/bin/env python3
"""Cross-check of strider-multibody against Pinocchio (not run by cargo test).

Runs `cargo run --release -p strider-multibody --example export_cases` (or
reads the JSON file given as argument), rebuilds each model in Pinocchio and
compares aba, rnea, nonlinear effects, crba and kinetic energy.
Usage: python3 crates/strider-multibody/tests/pinocchio_check.py [cases.json]
Exit status 1 when an error exceeds 1e-9 relative.
"""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np
import pinocchio as pin


def build(desc):
    model = pin.Model()
    model.gravity = pin.Motion(np.array(desc["gravity"] + [0.0, 0.0, 0.0]))
    joint_of = []
    for b in desc["bodies"]:
        parent = 0 if b["parent"] < 0 else joint_of[b["parent"]]
        if b["joint"] == "free_flyer":
            jm = pin.JointModelFreeFlyer()
        else:
            jm = pin.JointModelRevoluteUnaligned(np.array(b["axis"]))
        placement = pin.SE3(np.array(b["rotation"]).reshape(3, 3), np.array(b["translation"]))
        jid = model.addJoint(parent, jm, placement, b["name"])
        inertia = pin.Inertia(b["mass"], np.array(b["lever"]), np.array(b["rotational"]).reshape(3, 3))
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        joint_of.append(jid)
    return model


def rel(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(a - b)) / max(1.0, np.max(np.abs(a)), np.max(np.abs(b))))


def main():
    if len(sys.argv) > 1:
        path = sys.argv[1]
    else:
        path = os.path.join(tempfile.mkdtemp(), "cases.json")
        root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
        subprocess.run(
            ["cargo", "run", "--release", "-q", "-p", "strider-multibody", "--example", "export_cases", "--", path],
            cwd=root, check=True,
        )
    with open(path) as f:
        doc = json.load(f)
    worst_all = 0.0
    for k, entry in enumerate(doc["models"]):
        model = build(entry["model"])
        data = model.createData()
        worst = {"aba": 0.0, "rnea": 0.0, "nle": 0.0, "crba": 0.0, "kinetic": 0.0}
        for c in entry["cases"]:
            q, v, tau, a = (np.array(c[x]) for x in ("q", "v", "tau", "a"))
            fe = np.array(c["fext"]).reshape(-1, 6)
            fext = [pin.Force.Zero()] + [pin.Force(f[:3], f[3:]) for f in fe]
            worst["aba"] = max(worst["aba"], rel(pin.aba(model, data, q, v, tau, fext), c["ddq"]))
            worst["rnea"] = max(worst["rnea"], rel(pin.rnea(model, data, q, v, a, fext), c["tau_rnea"]))
            worst["nle"] = max(worst["nle"], rel(pin.nonLinearEffects(model, data, q, v), c["nle"]))
            m = pin.crba(model, data, q)
            m = np.triu(m) + np.triu(m, 1).T
            worst["crba"] = max(worst["crba"], rel(m, np.array(c["M"]).reshape(model.nv, model.nv)))
            worst["kinetic"] = max(worst["kinetic"], rel([pin.computeKineticEnergy(model, data, q, v)], [c["kinetic"]]))
        print(f"model {k} (nv = {model.nv}, {len(entry['cases'])} cases): worst relative difference " +
              ", ".join(f"{n} {e:.1e}" for n, e in worst.items()))
        worst_all = max(worst_all, max(worst.values()))
    print(f"overall worst relative difference: {worst_all:.1e}")
    sys.exit(0 if worst_all < 1e-9 else 1)


if __name__ == "__main__":
    main()
