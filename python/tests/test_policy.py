"""Closed-loop control of the biped's walk from Python: a step policy on top of the thesis'
four-state controller (strider.biped_walk(policy=f) with a strider.WalkContext)."""

import numpy as np
import pytest

import strider
from conftest import same


def test_a_policy_that_changes_nothing_is_the_walk_without_one():
    kw = dict(mode="3d", steps=4, noise=0.003, seed=2)
    calls = []
    a = strider.biped_walk(**kw)
    b = strider.biped_walk(**kw, policy=lambda ctx: calls.append(ctx.step))
    same(a.summary, b.summary)
    assert calls == [0, 1, 2, 3]


def test_a_python_speed_schedule_reproduces_the_builtin_ramp():
    # The runner ramps v_ref at every step's start; a Python policy doing the same at the
    # same instant gives the same walk, bit for bit.
    n, v0, v1 = 5, 0.6, 0.75
    builtin = strider.biped_walk(mode="2d", steps=n, v_ramp=(v0, v1))

    def schedule(ctx):
        p = ctx.params
        p["speed"]["v_ref"] = v0 + (v1 - v0) * ctx.step / (n - 1)
        ctx.params = p

    python = strider.biped_walk(mode="2d", steps=n, policy=schedule)
    same(builtin.summary, python.summary)
    assert np.array_equal(builtin.steps["v_ref"], python.steps["v_ref"])
    assert python.steps["v_ref"][-1] == v1


def test_the_context_shows_the_controllers_state_at_each_decision():
    seen = []

    def watch(ctx):
        seen.append((ctx.event, ctx.k, ctx.step, ctx.t, ctx.phase, ctx.stance, ctx.footfall, ctx.forces.copy(), ctx.q.copy()))

    watch.decides_at_pass = True
    watch.decision_times = [0.15]
    r = strider.biped_walk(mode="3d", steps=3, policy=watch)
    assert r.steps_taken == 3
    events = [e[0] for e in seen]
    # Every step: its start, a decision 0.15 s in, the mid-stance pass (steps last ~0.6 s).
    assert events[:3] == ["touchdown", "time", "pass"] and events.count("touchdown") == 3
    for ev, k, step, t, phase, stance, footfall, forces, q in seen:
        assert q.shape == (15,) and forces.shape == (2, 3)
        if ev == "touchdown":
            assert phase in (1, 3) and stance == ("right" if phase == 1 else "left")
            if step > 0:
                assert footfall["t"] == t  # the step starts at the footfall that began it
        elif ev == "pass":
            assert phase in (2, 4)
            # Mid-stance: the stance foot carries about the weight.
            stance_force = forces[0 if stance == "left" else 1, 2]
            assert stance_force > 0.5 * strider.Biped().total_mass * 9.81
        else:
            assert k == 0 and footfall is not None or step == 0
            start = footfall["t"] if footfall is not None else 0.0
            assert abs(t - start - 0.15) < 1e-9
    # The footfalls alternate sides and match the walk's record.
    sides = [f["stance"] for f in r.footfalls]
    assert sides == ["left", "right", "left"]


def test_setpoints_placed_from_python_move_the_feet():
    # A wider stance from step 1 on: the splay setpoints are the sideways foot placement.
    def wide(ctx):
        if ctx.step >= 1:
            ctx.splay_setpoints = (-0.08, -0.08)  # 3D default: -0.1 (inward)

    narrow = strider.biped_walk(mode="3d", steps=6)
    wider = strider.biped_walk(mode="3d", steps=6, policy=wide)
    assert wider.fall is None and len(wider.footfalls) == 6
    w0 = [abs(f["ankle"][1] - g["ankle"][1]) for f, g in zip(narrow.footfalls, narrow.footfalls[1:])]
    w1 = [abs(f["ankle"][1] - g["ankle"][1]) for f, g in zip(wider.footfalls, wider.footfalls[1:])]
    assert min(w1[1:]) > max(w0[1:]) + 0.03  # m: about 0.15 against 0.09


def test_policy_errors():
    def boom(ctx):
        if ctx.step == 2:
            raise RuntimeError("policy exploded")

    with pytest.raises(RuntimeError, match="exploded"):
        strider.biped_walk(mode="3d", steps=50, policy=boom)
    with pytest.raises(strider.InvalidInput, match="placement must be the rule fixed"):
        strider.biped_walk(mode="3d", controller="capture", steps=3, policy=lambda ctx: None)
    with pytest.raises(strider.InvalidInput, match="splay_setpoints"):
        strider.biped_walk(mode="3d", steps=3, policy=lambda ctx: setattr(ctx, "splay_setpoints", (np.nan, 0.0)))

    def other_mode(ctx):
        p = ctx.params
        p["mode"] = "2d"
        ctx.params = p

    with pytest.raises(strider.InvalidInput, match="mode"):
        strider.biped_walk(mode="3d", steps=3, policy=other_mode)
    f = lambda ctx: None  # noqa: E731
    f.decision_times = [0.3, 0.2]
    with pytest.raises(strider.InvalidInput, match="decision_times"):
        strider.biped_walk(mode="3d", steps=3, policy=f)
