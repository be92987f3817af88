"""The biped's bindings: the rigid-body algorithms agree with each other, the simulation's
state and contacts, and a Python torque controller at 1 kHz against the built-in drives."""

import numpy as np
import pytest

import strider


@pytest.fixture(scope="module")
def biped():
    return strider.Biped()


def random_state(b, rng):
    q = b.standing_q()
    q[:3] += rng.normal(0, 0.1, 3)
    quat = rng.normal(size=4)
    q[3:7] = quat / np.linalg.norm(quat)
    q[7:] = rng.uniform(-0.5, 0.5, 8)
    return q, rng.normal(size=14)


def test_aba_inverts_rnea_and_crba_is_the_mass_matrix(biped):
    rng = np.random.default_rng(0)
    for _ in range(5):
        q, v = random_state(biped, rng)
        a = rng.normal(size=14)
        tau = biped.rnea(q, v, a)
        assert np.max(np.abs(biped.aba(q, v, tau) - a)) < 1e-10
        M = biped.crba(q)
        assert np.max(np.abs(M - M.T)) < 1e-12
        assert np.all(np.linalg.eigvalsh(M) > 0)
        h = biped.nonlinear_effects(q, v)
        assert np.max(np.abs(M @ a + h - tau)) < 1e-10
        # 8 joint torques are the 14 generalized forces with a zero base wrench.
        tj = rng.normal(size=8)
        a8, a14 = biped.aba(q, v, tj), biped.aba(q, v, np.r_[np.zeros(6), tj])
        assert np.max(np.abs(a8 - a14)) < 1e-13 * np.max(np.abs(a8))


def test_free_fall_accelerates_at_g(biped):
    q = biped.standing_q()
    qdd = biped.aba(q, np.zeros(14), np.zeros(8))
    assert np.allclose(qdd[:3], [0.0, 0.0, -9.81]) and np.allclose(qdd[3:], 0.0)


def test_simulation_state_round_trip_and_contacts(biped):
    sim = strider.Simulation.from_scenario(biped, "stand")
    q, v = sim.q.copy(), sim.v.copy()
    sim.set_state(q, v + 0.0)
    assert np.array_equal(sim.q, q)
    out = sim.advance(0.5)
    assert out.reached and out.fall is None and sim.t == 0.5
    c = sim.contact_forces()
    weight = biped.total_mass * 9.81
    # Standing still: the two normal forces carry the weight.
    assert abs(c["normal"].sum() - weight) < 0.02 * weight
    assert c["force"].shape == (2, 3) and c["floor_on"].all()
    mode = sim.mode
    assert mode["drives"][2]["kind"] in {"passive", "pd", "hold", "balance"}
    mode["aligner"] = {"kp": 10.0, "kd": 1.0}
    sim.mode = mode
    assert sim.mode["aligner"] == {"kp": 10.0, "kd": 1.0}
    with pytest.raises(strider.InvalidInput):
        sim.mode = {"drives": "no"}
    rec = sim.advance(0.6, record=True)
    assert rec.samples["q"].shape[1] == 15 and len(rec.samples["t"]) >= 99


def test_passive_fall_is_an_outcome(biped):
    sim = strider.Simulation.from_scenario(biped, "passive-fall")
    out = sim.advance(3.0)
    assert out.fall is not None and not out.reached and out.t < 3.0
    assert "torso" in out.fall.reason


def pd_stand_controller(biped, mode):
    """The stand scenario's drives (PD hips and splays, ankle balance on the torso pitch),
    written in Python and run at the control rate."""
    drives = mode["drives"]

    def pitch_and_rate(q, v):
        x, y, z, w = q[3:7]
        # Rotation matrix of the torso quaternion; pitch about world y, rate in world.
        R = np.array([
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ])
        pitch = np.arctan2(R[0, 2], R[2, 2])
        omega = R @ v[3:6]
        return pitch, omega[1]

    def f(t, q, v, forces):
        tau = np.zeros(8)
        pitch, rate = pitch_and_rate(q, v)
        for j, d in enumerate(drives):
            g = d.get("gains", {})
            if d["kind"] == "pd":
                tau[j] = g["kp"] * (d["setpoint"] - q[7 + j]) - g["kd"] * v[6 + j]
            elif d["kind"] == "balance":
                tau[j] = g["kp"] * (pitch - d["setpoint"]) + g["kd"] * rate
        return tau

    return f


# Hips and ankles (joints 0, 3, 4, 7) go to the Python controller; splays stay Rust PDs.
PYTHON_JOINTS = [0, 3, 4, 7]


def hip_damped_stand(biped, kd):
    """The stand scenario with the hips' damping set to ``kd`` (N m s/rad)."""
    sim = strider.Simulation.from_scenario(biped, "stand")
    mode = sim.mode
    for j in (0, 4):
        mode["drives"][j]["gains"]["kd"] = kd
    sim.mode = mode
    return sim, mode


def test_python_torque_controller_at_1khz_stands_like_the_builtin(biped):
    # The thesis' hip damping (100 N m s/rad) held for 1 ms is unstable on the light torso
    # (sampled damping needs kd dt / I < 2); 5 N m s/rad is stable at 1 kHz.
    ref, mode = hip_damped_stand(biped, 5.0)
    sim, _ = hip_damped_stand(biped, 5.0)
    law = pd_stand_controller(biped, mode)

    def f(t, q, v, forces):
        tau = law(t, q, v, forces)
        keep = np.zeros(8)
        keep[PYTHON_JOINTS] = tau[PYTHON_JOINTS]
        return keep

    m = sim.mode
    for j in PYTHON_JOINTS:
        m["drives"][j] = {"kind": "passive"}
    sim.mode = m
    ref.advance(1.0)
    out = sim.advance(1.0, controller=f, rate=1000.0)
    assert out.reached and out.fall is None
    # A 1 ms zero-order hold of the same law tracks the continuous one to ~1e-5.
    assert np.max(np.abs(sim.q - ref.q)) < 1e-4
    assert sim.stats["segments"] >= 1000


def test_torque_callback_grid_and_hold(biped):
    sim = strider.Simulation.from_scenario(biped, "stand")
    calls = []

    def f(t, q, v, forces):
        calls.append(t)
        assert q.shape == (15,) and v.shape == (14,) and forces.shape == (2, 3)
        return np.zeros(8)

    sim.advance(0.0105, controller=f, rate=1000.0)
    sim.advance(0.02, controller=f, rate=1000.0)
    # One call per control period, on the grid k / rate, also across separate advance
    # calls: the second call starts at 10.5 ms and holds the 10 ms torques until 11 ms.
    assert np.allclose(np.diff(calls), 1e-3)
    assert len(calls) == 20 and abs(calls[-1] - 0.019) < 1e-12
