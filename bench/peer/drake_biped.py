#!/usr/bin/env python3
"""Drake's continuous MultibodyPlant on Strider's exported biped (`drop`, `slide`,
`stand-held`, `passive-fall`) against Strider at matched accuracy (each against its own tight reference).

    bench/peer/.venv/bin/pip install drake scipy numpy
    cargo build --release -p strider-research --bin integrator_study
    bench/peer/.venv/bin/python bench/peer/drake_biped.py [--cases drop,slide,passive-fall]
        [--accuracies 1e-3,...] [--integrators runge_kutta3,radau3] [--limit 600] [--json OUT]

Drake side: the URDF of `strider biped model --export urdf`, an ellipsoid collision geometry
per foot (semi-axes 0.15, 0.075, 0.05 m) and a half-space floor, point contact with
Hunt–Crossley dissipation 3 s/m (Strider's lambda / k) and point stiffness 2e4 N/m on both
geometries (combined in series: Strider's k = 1e4), Coulomb friction 0.8 static / 0.6
dynamic, stiction tolerance 1e-3 m/s; the joint holds (kp 1e4 N m/rad, kd 100 N m s/rad at the
start angles: every joint in `drop` and `slide`, the locked knees in `passive-fall`, whose
other joints are passive) as a `PidController` inside the diagram, so no Python runs per
evaluation. Initial state and duration from `integrator_study serve CASE` (Strider's own),
integrators `runge_kutta3` and `radau3` at target accuracies 1e-3 … 1e-8, max step 0.01 s.
Error: max-norm of the end state against Drake's own `radau3` at accuracy 1e-10 (the models
differ, so each side is measured against itself). Strider's side: `integrator_study probe CASE
METHOD RTOL state` timed (best of 5), its error against its Radau5 rtol 1e-12 reference (from `serve`).
`stand` needs the ankles' pitch balance and the aligner, which are not Drake systems here, and
the walks need the controller: not compared; `stand-held` (standing at rest penetration, every joint
held, the torso pitched to 0.5 rad/s so that it rocks on the soles with friction near stick,
0.5 s) is the stand that both sides can run. Drake's own joint-actuator PD
(`JointActuator.set_controller_gains`) would be the natural hold, but pydrake 1.51 refuses it
on a continuous plant ("PD control is currently only supported for a discrete time plant"),
so the holds stay a `PidController` in the diagram (no Python per evaluation either way).

Model differences left: Drake's friction is Coulomb/Stribeck regularised by the stiction
tolerance, without Strider's viscous (mu_v = 0.05) and torsional terms or its Stribeck drop
shape; Drake puts the contact point mid-penetration (Strider at the ellipsoid's lowest point);
Drake's Hunt–Crossley uses its own combination of the two geometries' stiffness and
dissipation; Strider's end stops and knee locks are not in the drop (all joints held).
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from pydrake.geometry import Ellipsoid, HalfSpace, ProximityProperties
from pydrake.geometry import AddContactMaterial
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, ContactModel, CoulombFriction
from pydrake.multibody.tree import RevoluteJoint
from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
from pydrake.systems.controllers import PidController
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, MatrixGain

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI = os.path.join(ROOT, "target", "release", "strider")
STUDY = os.path.join(ROOT, "target", "release", "integrator_study")
HOLD_KP, HOLD_KD = 1e4, 100.0


def build(urdf, held):
    """The diagram; `held`: names of the joints held at their start angles."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, 0.0)
    Parser(plant).AddModels(urdf)
    props = ProximityProperties()
    AddContactMaterial(dissipation=3.0, point_stiffness=2e4,
                       friction=CoulombFriction(0.8, 0.6), properties=props)
    for foot in ("left_foot", "right_foot"):
        plant.RegisterCollisionGeometry(plant.GetBodyByName(foot), RigidTransform(),
                                        Ellipsoid(0.15, 0.075, 0.05), foot, props)
    plant.RegisterCollisionGeometry(plant.world_body(), HalfSpace.MakePose([0, 0, 1], [0, 0, 0]),
                                    HalfSpace(), "floor", props)
    plant.set_contact_model(ContactModel.kPoint)
    plant.set_stiction_tolerance(1e-3)
    joints = [plant.get_joint(i) for i in plant.GetJointIndices()
              if isinstance(plant.get_joint(i), RevoluteJoint)]
    joints = [j for j in joints if j.name() in held]
    for j in joints:
        plant.AddJointActuator(j.name() + "_hold", j)
    plant.Finalize()
    nq, nv = plant.num_positions(), plant.num_velocities()
    sel = np.zeros((2 * len(joints), nq + nv))
    for k, j in enumerate(joints):
        sel[k, j.position_start()] = 1.0
        sel[len(joints) + k, nq + j.velocity_start()] = 1.0
    n = len(joints)
    pid = builder.AddSystem(PidController(np.full(n, HOLD_KP), np.zeros(n), np.full(n, HOLD_KD)))
    proj = builder.AddSystem(MatrixGain(sel))
    target = builder.AddSystem(ConstantVectorSource(np.zeros(2 * n)))

    builder.Connect(plant.get_state_output_port(), proj.get_input_port())
    builder.Connect(proj.get_output_port(), pid.get_input_port_estimated_state())
    builder.Connect(target.get_output_port(), pid.get_input_port_desired_state())
    builder.Connect(pid.get_output_port_control(), plant.get_actuation_input_port())
    # The hold targets are set per run from the initial angles (see drake_run).
    return builder.Build(), plant, target, joints


def set_state(plant, pc, y0, joint_names):
    """Strider's y = [p, quat x y z w, 8 joints; v_lin, omega (torso frame), 8 rates]."""
    from pydrake.common.eigen_geometry import Quaternion
    from pydrake.multibody.math import SpatialVelocity
    x, yy, z, w = y0[3:7]
    pose = RigidTransform(Quaternion(w, x, yy, z), y0[0:3])
    torso = plant.GetBodyByName("torso")
    plant.SetFreeBodyPose(pc, torso, pose)
    rot = pose.rotation().matrix()
    plant.SetFreeBodySpatialVelocity(pc, torso, SpatialVelocity(rot @ y0[18:21], rot @ y0[15:18]))
    for i, name in enumerate(joint_names):
        j = plant.GetJointByName(name)
        j.set_angle(pc, y0[7 + i])
        j.set_angular_rate(pc, y0[15 + 6 + i])


def drake_run(built, integrator, accuracy, y0, joint_names, duration, limit=None):
    """Drake's run; with `limit` (s of wall time) it advances in 0.05 s chunks and gives up
    past the limit (returns `None` for the state)."""
    diagram, plant, target_source, held = built
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    pc = plant.GetMyMutableContextFromRoot(ctx)
    set_state(plant, pc, y0, joint_names)
    tc = target_source.GetMyMutableContextFromRoot(ctx)
    target = np.zeros(2 * len(held))
    for k, j in enumerate(held):
        target[k] = y0[7 + joint_names.index(j.name())]
    target_source.get_mutable_source_value(tc).SetFromVector(target)
    integ = ResetIntegratorFromFlags(sim, integrator, 0.01)
    integ.set_target_accuracy(accuracy)
    sim.Initialize()
    t0 = time.perf_counter()
    if limit is None:
        sim.AdvanceTo(duration)
    else:
        t = 0.0
        while t < duration:
            t = min(duration, t + 0.05)
            sim.AdvanceTo(t)
            if time.perf_counter() - t0 > limit and t < duration:
                wall = time.perf_counter() - t0
                return wall, None, integ.get_num_steps_taken(), integ.get_num_derivative_evaluations()
    wall = time.perf_counter() - t0
    x = plant.GetPositionsAndVelocities(pc).copy()
    return wall, x, integ.get_num_steps_taken(), integ.get_num_derivative_evaluations()


def scenario(case):
    """Strider's initial state, duration and reference end state of `case`."""
    srv = subprocess.Popen([STUDY, "serve", case], stdin=subprocess.PIPE, stdout=subprocess.PIPE)
    head = json.loads(srv.stdout.readline())
    srv.stdin.write(b"q")
    srv.stdin.close()
    srv.wait()
    return np.array(head["y0"]), head["duration"], np.array(head["reference"])


def strider_side(case, ref):
    """(rtol, method, wall, error) of Strider's run of `case`, timed by the probe."""
    rows = []
    for method in ("radau5", "rodas4"):
        for k in range(3, 11):
            rtol = 10.0 ** -k
            # Best of 5: single runs of a few ms scatter on a loaded machine.
            walls = []
            for _ in range(5):
                out = subprocess.run([STUDY, "probe", case, method, repr(rtol), "state"],
                                     check=True, capture_output=True, text=True).stdout
                walls.append(float(out.split(": ")[1].split(" s wall")[0]))
            wall = min(walls)
            y = np.array(json.loads(out.split("STATE ")[1]))
            rows.append((rtol, method, wall, float(np.max(np.abs(y - ref)))))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default="drop,slide,passive-fall")
    ap.add_argument("--accuracies", default="1e-3,1e-4,1e-5,1e-6,1e-7,1e-8",
                    help="Drake's target accuracies")
    ap.add_argument("--reference", default="radau3",
                    help="Drake integrator of the accuracy-1e-10 reference")
    ap.add_argument("--integrators", default="runge_kutta3,radau3")
    ap.add_argument("--limit", type=float, default=600.0,
                    help="wall-time limit per Drake run (s); slower runs are abandoned")
    ap.add_argument("--json")
    a = ap.parse_args()
    for exe in (CLI, STUDY):
        if not os.path.exists(exe):
            print(f"build first: cargo build --release -p strider-research --bin integrator_study ({exe})",
                  file=sys.stderr)
            sys.exit(2)
    tmp = tempfile.mkdtemp()
    urdf = os.path.join(tmp, "biped.urdf")
    subprocess.run([CLI, "biped", "model", "--export", "urdf", "--out", urdf], check=True)
    model = json.loads(subprocess.run([CLI, "biped", "model", "--json"], check=True,
                                      capture_output=True, text=True).stdout)
    names = model["joints"]
    results = {}
    for case in a.cases.split(","):
        y0, duration, strider_ref = scenario(case)
        held = [n for n in names if case != "passive-fall" or n.endswith("knee")]
        built = build(urdf, held)
        _, ref, _, _ = drake_run(built, a.reference, 1e-10, y0, names, duration)
        print(f"\n{case} ({duration} s): Drake {a.reference} 1e-10 reference")
        drake_rows = []
        for integrator in a.integrators.split(","):
            for acc in (float(x) for x in a.accuracies.split(",")):
                wall, x, steps, nfev = drake_run(built, integrator, acc, y0, names, duration,
                                                 a.limit)
                if x is None:
                    print(f"drake {integrator:>12} accuracy {acc:.0e}: abandoned after "
                          f"{wall:.0f} s ({steps} steps)", flush=True)
                    drake_rows.append({"integrator": integrator, "accuracy": acc,
                                       "wall": wall, "abandoned": True, "steps": steps})
                    break
                err = float(np.max(np.abs(x - ref)))
                drake_rows.append({"integrator": integrator, "accuracy": acc, "wall": wall,
                                   "error": err, "steps": steps, "derivative_evaluations": nfev})
                print(f"drake {integrator:>12} accuracy {acc:.0e}: error {err:.2e}, {wall:.3f} s, "
                      f"{steps} steps, {nfev} evaluations", flush=True)
        strider = strider_side(case, strider_ref)
        for rtol, method, wall, err in strider:
            print(f"strider {method:>6} rtol {rtol:.0e}: error {err:.2e}, {wall:.4f} s")
        print("at matched accuracy (Strider's cheapest run at least as accurate):")
        out = []
        for r in (r for r in drake_rows if not r.get("abandoned")):
            ok = [s for s in strider if s[3] <= r["error"]]
            if not ok:
                print(f"  {r['integrator']:>12} {r['accuracy']:.0e}: error {r['error']:.1e}: "
                      "no Strider run as accurate")
                continue
            best = min(ok, key=lambda s: s[2])
            ratio = r["wall"] / best[2]
            out.append({**r, "strider": {"method": best[1], "rtol": best[0], "wall": best[2],
                                         "error": best[3]}, "ratio": ratio})
            print(f"  {r['integrator']:>12} {r['accuracy']:.0e}: error {r['error']:.1e} in "
                  f"{r['wall']:.3f} s; Strider {best[1]} rtol {best[0]:.0e} ({best[3]:.1e}) in "
                  f"{best[2]:.4f} s: {ratio:.1f}x", flush=True)
        results[case] = {"drake": drake_rows, "strider": strider, "matched": out}
    if a.json:
        with open(a.json, "w") as f:
            json.dump(results, f, indent=1)


if __name__ == "__main__":
    main()
