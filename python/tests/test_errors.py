"""Bad input raises InvalidInput with the CLI's message; a missing cycle raises NoCycle."""

import math

import numpy as np
import pytest

import strider
from strider.errors import InvalidInput, NoCycle, StriderError


def cli_message(cli, *args):
    _, err, code = cli(*args, expect_ok=False)
    assert code == 2, err
    assert err.startswith("error: ")
    return err[len("error: "):]


@pytest.mark.parametrize(
    "flags,call",
    [
        (["--hip", "-0.3", "--splay", "0.05", "--hip-rate", "-1"], lambda w: w.cycle(hip=-0.3, splay=0.05, hip_rate=-1.0)),
        (["--hip", "0.3", "--splay", "0.05", "--hip-rate", "1.2"], lambda w: w.cycle(hip=0.3, splay=0.05, hip_rate=1.2)),
        (["--hip", "-0.3", "--splay", "1.7", "--hip-rate", "1.2"], lambda w: w.cycle(hip=-0.3, splay=1.7, hip_rate=1.2)),
        (["--hip", "-0.3", "--splay", "0.05", "--speed", "nan"], lambda w: w.cycle(hip=-0.3, splay=0.05, speed=math.nan)),
    ],
)
def test_cycle_bad_input_messages(cli, flags, call):
    msg = cli_message(cli, "simple", "cycle", *flags, "--json")
    with pytest.raises(InvalidInput) as e:
        call(strider.SimpleWalker())
    assert str(e.value) == msg
    assert isinstance(e.value, ValueError) and isinstance(e.value, StriderError)


def test_walker_parameter_messages(cli):
    msg = cli_message(cli, "simple", "cycle", "--hip", "-0.3", "--splay", "0.05", "--hip-rate", "1.2", "--leg-length", "-1")
    with pytest.raises(InvalidInput, match="leg length") as e:
        strider.SimpleWalker(leg_length=-1.0)
    assert str(e.value) == msg
    msg = cli_message(cli, "simple", "cycle", "--hip", "-0.3", "--splay", "0.05", "--hip-rate", "1.2", "--friction", "0")
    with pytest.raises(InvalidInput) as e:
        strider.SimpleWalker(friction=0.0)
    assert str(e.value) == msg


def test_no_cycle(cli):
    msg = cli_message(cli, "simple", "cycle", "--hip", "-0.3", "--splay", "0.05", "--speed", "40")
    with pytest.raises(NoCycle) as e:
        strider.SimpleWalker().cycle(hip=-0.3, splay=0.05, speed=40.0)
    assert str(e.value) == msg


def test_simplest_slope_message(cli):
    msg = cli_message(cli, "simplest", "cycle", "--slope", "0.2")
    with pytest.raises(InvalidInput) as e:
        strider.simplest_cycle(0.2)
    assert str(e.value) == msg


def test_biped_config_message(cli, tmp_path):
    cfg = tmp_path / "bad.toml"
    cfg.write_text("gravity = -1.0\n")
    msg = cli_message(cli, "biped", "model", "--config", cfg)
    with pytest.raises(InvalidInput) as e:
        strider.Biped.from_toml(cfg.read_text())
    # The CLI adds the file name as context: "<path>: <library message>".
    assert msg == f"{cfg}: {e.value}"


def test_biped_state_message(cli, tmp_path):
    import json

    b = strider.Biped()
    q = b.standing_q()
    q[3:7] = [0.0, 0.0, 0.0, 2.0]
    f = tmp_path / "s.json"
    f.write_text(json.dumps({"q": q.tolist(), "v": [0.0] * 14, "tau": [0.0] * 8}))
    msg = cli_message(cli, "biped", "aba", "--state", f, "--json")
    with pytest.raises(InvalidInput) as e:
        b.aba(q, np.zeros(14), np.zeros(8))
    assert str(e.value) == msg


def test_shapes_and_nonfinite():
    w = strider.SimpleWalker()
    with pytest.raises(InvalidInput, match="exactly 4"):
        w.stride([0.1, 0.2, 0.3], [-0.3, 0.05])
    with pytest.raises(InvalidInput, match="phi_hip_dot"):
        w.stride([-0.3, math.nan, 0.05, 0.0], [-0.3, 0.05])
    with pytest.raises(InvalidInput, match=r"\(n, 4\)"):
        w.strides(np.zeros((3, 5)), [-0.3, 0.05])
    with pytest.raises(InvalidInput, match="row 1"):
        w.strides(np.array([[-0.3, 1.2, 0.05, 0.0], [-0.3, 1.2, 2.0, 0.0]]), [-0.3, 0.05])
    with pytest.raises(InvalidInput, match="grid"):
        c = w.cycle(hip=-0.3, splay=0.05, hip_rate=1.2)
        strider.region(w, c, strider.Controller.open(c), grid=1)
    with pytest.raises(InvalidInput, match="exactly one of"):
        w.cycle(hip=-0.3, splay=0.05)
    with pytest.raises(InvalidInput, match="noise"):
        c = w.cycle(hip=-0.3, splay=0.05, hip_rate=1.2)
        strider.walk(w, strider.Controller.open(c), 5, noise=-1.0, start=c)
    with pytest.raises(InvalidInput, match="steps"):
        strider.walk(w, strider.Controller.open(c), strider.MAX_WALK_STEPS + 1, start=c)
    b = strider.Biped()
    with pytest.raises(InvalidInput, match="tau has 5"):
        b.aba(b.standing_q(), np.zeros(14), np.zeros(5))
    with pytest.raises(InvalidInput, match="scenario"):
        strider.Simulation.from_scenario(b, "fly")
    sim = strider.Simulation.from_scenario(b, "stand")
    with pytest.raises(InvalidInput, match="end time"):
        sim.advance(-1.0)
    with pytest.raises(InvalidInput, match="rate"):
        sim.advance(0.1, controller=lambda t, q, v, f: np.zeros(8), rate=0.0)
    with pytest.raises(InvalidInput, match="mode"):
        strider.biped_walk(mode="4d")


def test_controller_errors_propagate():
    w = strider.SimpleWalker()
    c = w.cycle(hip=-0.3, splay=0.05, hip_rate=1.2)

    def boom(x):
        raise RuntimeError("controller exploded")

    with pytest.raises(RuntimeError, match="exploded"):
        strider.walk(w, boom, 10, start=c)
    with pytest.raises(InvalidInput, match="exactly 2"):
        strider.walk(w, lambda x: [0.1, 0.2, 0.3], 10, start=c)
    with pytest.raises(InvalidInput, match="finite"):
        strider.walk(w, lambda x: [math.nan, 0.0], 10, start=c)
    sim = strider.Simulation.from_scenario(strider.Biped(), "stand")

    def bad_torque(t, q, v, f):
        raise KeyError("no torque")

    with pytest.raises(KeyError):
        sim.advance(0.01, controller=bad_torque)


@pytest.mark.parametrize(
    "flags,kwargs",
    [
        (["--mode", "3d", "--noise=-1"], dict(mode="3d", noise=-1.0)),
        (["--mode", "3d", "--push", "1,2.5,0.1"], dict(mode="3d", push=(1, 2.5, 0.1))),
        (["--mode", "2d", "--controller", "xcom"], dict(mode="2d", controller="xcom")),
        (["--mode", "3d", "--controller", "lqr", "--aligner", "7,7", "--start", "gait"], dict(mode="3d", controller="lqr", aligner=(7.0, 7.0), start="gait")),
    ],
)
def test_biped_walk_bad_input_messages(cli, flags, kwargs):
    # Both build a WalkSpec and call run_walk: the library's message is the CLI's.
    msg = cli_message(cli, "biped", "walk", *flags, "--steps", "2", "--json")
    with pytest.raises(InvalidInput) as e:
        strider.biped_walk(steps=2, **kwargs)
    assert str(e.value) == msg


def test_biped_walk_spec_errors():
    with pytest.raises(InvalidInput, match="unknown field"):
        strider.biped_walk(spec={"run": {"stepz": 3}})
    with pytest.raises(InvalidInput, match="steps"):
        strider.biped_walk(mode="2d", steps=10**6)
    with pytest.raises(TypeError, match="not both"):
        strider.biped_walk(spec={}, steps=3)
    with pytest.raises(InvalidInput, match="simulation.rtol"):
        strider.Simulation.from_scenario(strider.Biped(), "stand", options={"rtol": 2.0})
