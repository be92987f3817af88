"""Properties of the simple walker's bindings: fixed points, energy, batch vs single calls,
exact vs finite-difference Jacobians, and a Python controller that equals the built-in LQR."""

import numpy as np
import pytest

import strider


@pytest.fixture(scope="module")
def setup():
    w = strider.SimpleWalker()
    return w, w.cycle(hip=-0.3, splay=0.05, hip_rate=1.2)


def test_cycle_is_a_fixed_point(setup):
    w, c = setup
    s = w.stride(c.x_star, c.u_star, rtol=1e-13, atol=1e-15)
    assert s.fall is None
    assert np.max(np.abs(s.x_plus - c.x_star)) < 1e-10
    assert abs(s.step_time - c.step_time) < 1e-10


def test_balanced_push_off_conserves_energy(setup):
    w, c = setup
    rng = np.random.default_rng(1)
    for _ in range(20):
        x = c.x_star + np.array([0.0, rng.normal(0, 0.05), 0.0, rng.normal(0, 0.05)])
        s = w.stride(x, c.u_star, rtol=1e-12, atol=1e-14)
        if s.fall is None:
            assert abs(w.energy(s.x_plus) - w.energy(x)) < 1e-9


def test_batch_equals_single_calls(setup):
    w, c = setup
    rng = np.random.default_rng(2)
    X = np.tile(c.x_star, (200, 1))
    X[:, 1] += rng.normal(0, 0.3, 200)
    X[:, 3] += rng.normal(0, 0.5, 200)
    U = np.tile(c.u_star, (200, 1)) + rng.normal(0, 0.02, (200, 2))
    batch = w.strides(X, U)
    serial = w.strides(X, U, threads=1)
    for key in ("x_plus", "x_minus", "step_time", "fell"):
        assert np.array_equal(batch[key], serial[key])
    assert batch["fell"].any() and not batch["fell"].all()
    for i in range(200):
        s = w.stride(X[i], U[i])
        if s.fall is None:
            assert not batch["fell"][i] and batch["reason"][i] == ""
            assert np.array_equal(s.x_plus, batch["x_plus"][i])
            assert s.step_time == batch["step_time"][i]
        else:
            assert batch["fell"][i] and batch["reason"][i] == s.fall.reason
            assert np.array_equal(s.fall.x, batch["x_plus"][i])
    # One placement for every row broadcasts.
    one = w.strides(X[:10], c.u_star)
    assert np.array_equal(one["x_plus"], w.strides(X[:10], np.tile(c.u_star, (10, 1)))["x_plus"])


def test_linearization_matches_finite_differences(setup):
    w, c = setup
    opts = dict(rtol=1e-12, atol=1e-14)
    lin = w.linearize(c.x_star, c.u_star, **opts)
    h = 1e-6
    A = np.zeros((4, 4))
    B = np.zeros((4, 2))
    for j in range(4):
        e = np.zeros(4)
        e[j] = h
        A[:, j] = (w.stride(c.x_star + e, c.u_star, **opts).x_plus - w.stride(c.x_star - e, c.u_star, **opts).x_plus) / (2 * h)
    for j in range(2):
        e = np.zeros(2)
        e[j] = h
        B[:, j] = (w.stride(c.x_star, c.u_star + e, **opts).x_plus - w.stride(c.x_star, c.u_star - e, **opts).x_plus) / (2 * h)
    assert np.max(np.abs(A - lin.A)) < 1e-5
    assert np.max(np.abs(B - lin.B)) < 1e-5
    assert np.max(np.abs(lin.A - c.A)) < 1e-7


def test_fall_is_an_outcome(setup):
    w, c = setup
    s = w.stride([-0.3, 0.1, 0.05, 3.0], c.u_star)
    assert s.fall and s.x_plus is None and s.fall.reason in {
        "hip_at_ground", "splay_limit", "leg_pull", "walking_backward", "slip", "impact_pull", "no_impact",
    }
    lin = w.linearize([-0.3, 0.1, 0.05, 3.0], c.u_star)
    assert lin.fall is not None and lin.A is None


def test_python_controller_reproduces_builtin_lqr(setup):
    w, c = setup
    ctrl = strider.Controller.lqr(w, c)
    d = ctrl.design
    K, xs, us = d.K, d.x_star, d.u_star

    def lqr(x):
        return np.clip(us - K @ (x - xs), -1.5, 1.5)

    kw = dict(start=c, perturb=(0.0, 0.05), noise=0.002, seed=11)
    a = strider.walk(w, ctrl, 60, **kw)
    b = strider.walk(w, lqr, 60, **kw)
    assert a.steps_taken == b.steps_taken == 60 and a.fall is None and b.fall is None
    sa, sb = a.steps, b.steps
    assert np.max(np.abs(sa["u"] - sb["u"])) < 1e-12
    assert np.max(np.abs(sa["x_plus"] - sb["x_plus"])) < 1e-12
    assert abs(a.time - b.time) < 1e-12
    assert b.controller == "python"
    # Without feedback the same disturbance throws the laterally unstable cycle over.
    o = strider.walk(w, strider.Controller.open(c), 60, **kw)
    assert o.fall is not None


def test_midstance_callback_is_the_linear_symmetry_rule(setup):
    w, c = setup
    gain = strider.DEFAULT_LINEAR_GAIN * np.sqrt(w.leg_length / w.gravity)

    def rule(x, mid):
        sd = 0.0 if mid is None else mid[3]
        return np.clip([c.u_star[0], x[2] + gain * sd], -1.5, 1.5)

    rule.needs_midstance = True
    kw = dict(start=c, push=(3, 0.3, 0.04), seed=1)
    a = strider.walk(w, strider.Controller.symmetry_linear(w, c.u_star[0]), 40, **kw)
    b = strider.walk(w, rule, 40, **kw)
    assert a.steps_taken == b.steps_taken == 40
    assert np.max(np.abs(a.steps["u"] - b.steps["u"])) < 1e-12


def test_region_shape_and_symmetry_beats_open_loop(setup):
    w, c = setup
    kw = dict(grid=7, steps=30, range=(0.2, 0.2))
    sym = strider.region(w, c, strider.Controller.symmetry_linear(w, c.u_star[0]), **kw)
    opn = strider.region(w, c, strider.Controller.open(c), **kw)
    assert sym["outcome"].shape == (7, 7) and sym["dh"].shape == (7,)
    assert sym["settled_fraction"] > opn["settled_fraction"]
    one = strider.region(w, c, strider.Controller.symmetry_linear(w, c.u_star[0]), threads=1, **kw)
    assert np.array_equal(one["outcome"], sym["outcome"])
    with pytest.raises(strider.InvalidInput, match="callable"):
        strider.region(w, c, lambda x: c.u_star, **kw)


def test_default_start_is_the_controllers_cycle(setup):
    w, c = setup
    kw = dict(perturb=(0.0, 0.01), push=(2, 0.4, 0.02))
    a = strider.walk(w, strider.Controller.lqr(w, c), 10, **kw)
    b = strider.walk(w, strider.Controller.lqr(w, c), 10, start=c, **kw)
    assert np.array_equal(a.final_state, b.final_state) and a.time == b.time
    with pytest.raises(strider.InvalidInput, match="start="):
        strider.walk(w, strider.Controller.symmetry(w, c.u_star[0]), 10)
