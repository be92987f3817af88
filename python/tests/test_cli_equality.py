"""The bindings return what the CLI prints, bit for bit (same library calls, same inputs)."""

import json

import numpy as np
import pytest

import strider

from conftest import same

CYCLE = ["--hip", "-0.3", "--splay", "0.05", "--hip-rate", "1.2"]


def test_acceptance_eigenvalues(cli):
    out, _, _ = cli("simple", "cycle", *CYCLE, "--json")
    ev = strider.SimpleWalker().cycle(hip=-0.3, splay=0.05, hip_rate=1.2).eigenvalues
    assert ev.dtype == np.complex128
    assert [[z.real, z.imag] for z in ev] == out["eigenvalues"]


@pytest.mark.parametrize(
    "args,kw,walker",
    [
        (CYCLE, dict(hip=-0.3, splay=0.05, hip_rate=1.2), {}),
        (["--hip", "-0.3", "--splay", "0.05", "--speed", "0.8"], dict(hip=-0.3, splay=0.05, speed=0.8), {}),
        (
            ["--hip", "-0.25", "--splay", "0.08", "--hip-rate", "1.1", "--leg-length", "0.9", "--gravity", "9.7"],
            dict(hip=-0.25, splay=0.08, hip_rate=1.1),
            dict(leg_length=0.9, gravity=9.7),
        ),
    ],
)
def test_cycle_json(cli, args, kw, walker):
    out, _, _ = cli("simple", "cycle", *args, "--json")
    c = strider.SimpleWalker(**walker).cycle(**kw)
    same(c.to_dict(), out)
    assert c.x_star.tolist() == out["x_star"]
    assert c.A.tolist() == out["A"] and c.B.tolist() == out["B"]


@pytest.mark.parametrize("method", [["--lqr", "1,1"], ["--lqr", "2,0.5"], ["--poles", "0.1,0,-0.1"], ["--poles", "0.2+0.1i,0.2-0.1i,0"]])
def test_design_json(cli, method):
    out, _, _ = cli("simple", "design", *CYCLE, *method, "--json")
    w = strider.SimpleWalker()
    c = w.cycle(hip=-0.3, splay=0.05, hip_rate=1.2)
    if method[0] == "--lqr":
        q, r = map(float, method[1].split(","))
        d = strider.design_lqr(w, c, q, r)
    else:
        poles = [complex(p.replace("i", "j")) for p in method[1].split(",")]
        d = strider.design_poles(w, c, poles)
    same(d.to_dict(), out)


WALKS = [
    # (CLI controller flags, factory, walk kwargs as the CLI flags)
    (["--controller", "open"], lambda w, c: strider.Controller.open(c), dict(perturb=(0.0, 0.001))),
    (["--controller", "lqr"], lambda w, c: strider.Controller.lqr(w, c), dict(perturb=(0.0, 0.02), noise=0.001, seed=3)),
    (["--controller", "pole", "--poles", "0.1,0,-0.1"], lambda w, c: strider.Controller.pole(w, c), dict(perturb=(0.01, -0.03))),
    (["--controller", "symmetry"], lambda w, c: strider.Controller.symmetry(w, c.u_star[0]), dict(push=(3, 0.3, 0.04), seed=1)),
    (
        ["--controller", "symmetry-linear"],
        lambda w, c: strider.Controller.symmetry_linear(w, c.u_star[0]),
        dict(push=(3, 0.3, 0.04), floor_noise=0.005, seed=1),
    ),
]


def walk_flags(kw):
    flags = []
    if "perturb" in kw:
        flags += ["--perturb", "{},{}".format(*kw["perturb"])]
    if "noise" in kw:
        flags += ["--noise", kw["noise"]]
    if "floor_noise" in kw:
        flags += ["--floor-noise", kw["floor_noise"]]
    if "seed" in kw:
        flags += ["--seed", kw["seed"]]
    if "push" in kw:
        flags += ["--push", "{},{},{}".format(*kw["push"])]
    return flags


@pytest.mark.parametrize("flags,factory,kw", WALKS)
def test_walk_json(cli, flags, factory, kw):
    out, _, _ = cli("simple", "walk", *CYCLE, "--steps", 30, *flags, *walk_flags(kw), "--json")
    w = strider.SimpleWalker()
    c = w.cycle(hip=-0.3, splay=0.05, hip_rate=1.2)
    r = strider.walk(w, factory(w, c), 30, start=c, **kw)
    same(r.to_dict(), out)


def test_walk_falls_as_outcome_json(cli):
    out, _, _ = cli("simple", "walk", *CYCLE, "--steps", 30, "--perturb", "0,0.05", "--json")
    w = strider.SimpleWalker()
    c = w.cycle(hip=-0.3, splay=0.05, hip_rate=1.2)
    r = strider.walk(w, strider.Controller.open(c), 30, start=c, perturb=(0, 0.05))
    assert r.fall is not None and r.steps_taken < 30
    assert out["fell"]["reason"] == r.fall.reason
    same(r.to_dict(), out)


def test_region_matches_cli_csv(cli, tmp_path):
    args = ["simple", "region", *CYCLE, "--controller", "symmetry-linear", "--grid", 9, "--steps", 25, "--range", "0.4,0.5"]
    cli(*args, "--out", tmp_path, expect_ok=False)
    lines = (tmp_path / "region_symmetry-linear.csv").read_text().splitlines()
    rows = [l.split(",") for l in lines[2:]]
    rows.sort(key=lambda r: int(r[0]))
    w = strider.SimpleWalker()
    c = w.cycle(hip=-0.3, splay=0.05, hip_rate=1.2)
    reg = strider.region(w, c, strider.Controller.symmetry_linear(w, c.u_star[0]), grid=9, steps=25, range=(0.4, 0.5))
    assert len(rows) == 81
    for r in rows:
        i = int(r[0])
        iy, ix = divmod(i, 9)
        assert float(r[1]) == reg["dh"][ix] and float(r[2]) == reg["ds"][iy]
        assert int(r[3]) == reg["steps_taken"][iy, ix]
        assert r[4] == reg["fell"][iy, ix]
        assert (r[5] == "1") == bool(reg["converged"][iy, ix])
        assert float(r[6]) == reg["last_change"][iy, ix]
    summary = json.loads((tmp_path / "region_symmetry-linear.json").read_text())
    assert summary["settled_fraction"] == reg["settled_fraction"]


def test_simplest_json(cli):
    out, _, _ = cli("simplest", "cycle", "--slope", "0.009", "--json")
    same(strider.simplest_cycle(0.009).to_dict(), out)


def test_biped_aba_json(cli, tmp_path):
    b = strider.Biped()
    rng = np.random.default_rng(4)
    q = b.standing_q()
    q[7:] = rng.uniform(-0.3, 0.3, 8)
    quat = rng.normal(size=4)
    q[3:7] = quat / np.linalg.norm(quat)
    v = rng.normal(size=14)
    tau = rng.normal(size=8)
    f = tmp_path / "state.json"
    f.write_text(json.dumps({"q": q.tolist(), "v": v.tolist(), "tau": tau.tolist()}))
    out, _, _ = cli("biped", "aba", "--state", f, "--json")
    assert b.aba(q, v, tau).tolist() == out["qdd"]


def test_biped_simulate_json(cli):
    out, _, _ = cli("biped", "simulate", "--scenario", "stand", "--duration", "0.5", "--json")
    same(strider.Biped().simulate_scenario("stand", 0.5), out)


def test_biped_model_toml(cli, tmp_path):
    cfg = tmp_path / "model.toml"
    cfg.write_text("gravity = 9.7\nhip_width = 0.28\n")
    out, _, _ = cli("biped", "model", "--config", cfg, "--json")
    b = strider.Biped.from_toml(cfg.read_text())
    assert b.total_mass == out["total_mass"]
    assert b.standing_hip_height == out["standing_hip_height"]
    assert b.config["hip_width"] == 0.28


def test_biped_walk_2d_json(cli):
    out, _, _ = cli("biped", "walk", "--mode", "2d", "--steps", 6, "--json")
    r = strider.biped_walk(mode="2d", steps=6)
    same(r.summary, out)
    assert r.steps_taken == 6 and len(r.steps["step_time"]) == 6


def test_biped_walk_3d_lqr_json(cli):
    out, _, _ = cli("biped", "walk", "--mode", "3d", "--controller", "lqr", "--aligner", "0,0", "--steps", 4, "--json")
    r = strider.biped_walk(mode="3d", controller="lqr", aligner=(0.0, 0.0), steps=4)
    same(r.summary, out)


def test_biped_walk_3d_push_noise_json(cli):
    flags = ["--mode", "3d", "--controller", "symmetry", "--steps", 5, "--noise", 0.005, "--seed", 3, "--push", "2,0.3,0.1"]
    out, _, _ = cli("biped", "walk", *flags, "--json")
    r = strider.biped_walk(mode="3d", controller="symmetry", steps=5, noise=0.005, seed=3, push=(2, 0.3, 0.1))
    same(r.summary, out)


def test_periodic_gait_json(cli):
    # rtol 1e-5 keeps the pair of Newton solves to ~15 s each; the code path is the CLI's.
    out, _, _ = cli("biped", "gait", "--mode", "2d", "--rtol", "1e-5", "--json")
    g = strider.periodic_gait(rtol=1e-5)
    same(g["json"], out)
    m = g["multipliers"]
    assert abs(m[0] + 1.0) < 1e-5  # the mirrored sideways translation
    assert np.all(np.abs(m[1:]) < 1.0)  # the gait is stable


def test_biped_walk_table_as_dataframe():
    pd = pytest.importorskip("pandas")
    r = strider.biped_walk(mode="2d", steps=3, as_frame=True)
    assert isinstance(r.steps, pd.DataFrame) and len(r.steps) == 3
    assert r.steps["step"].tolist() == [1, 2, 3]
    assert (r.steps["step_time"] > 0).all() and r.fall is None


def test_biped_walk_spec_replays_the_walk():
    kw = dict(mode="3d", controller="capture", steps=3, noise=0.002, seed=5)
    spec = strider.walk_spec(**kw)
    assert spec["placement"]["kind"] == "rule" and spec["run"]["steps"] == 3
    a = strider.biped_walk(**kw)
    b = strider.biped_walk(spec=a.spec)
    same(a.summary, b.summary)
    assert a.spec == spec
    # An edited spec is walked as edited: a tighter tolerance changes the integrator's work.
    spec["run"]["simulation"]["rtol"] = 3e-7  # (at or below 1e-7 "auto" picks Radau5)
    c = strider.biped_walk(spec=spec)
    assert c.summary["integrator"]["steps"] > a.summary["integrator"]["steps"]
    assert abs(c.summary["step_time"] - a.summary["step_time"]) < 1e-3
