"""A Gymnasium environment of the thesis' 8-DOF biped: :class:`BipedEnv`.

Needs ``gymnasium`` (``pip install ./python[gym]``). Each ``step`` holds the action for one
control period ``1 / control_rate`` s of the stiff simulation (located contacts, knee end
stops, compliant floor) and returns the new observation.

**Observation** (35 floats, float64): ``q`` (15: torso position world m, torso quaternion
x y z w, 8 joint angles rad), ``v`` (14: torso linear and angular velocity in the torso
frame, 8 joint rates), and the floor's world force on the left then right foot (6, N).

**Action** (8 floats in ``[-1, 1]``, float64, joint order :data:`strider.JOINT_NAMES`):

- ``action_type="torque"``: joint torques ``a * max_torque`` (N m), held for the control
  period (all joints passive otherwise, knees unlocked, end stops on);
- ``action_type="pd"``: joint setpoints ``a * 1.6`` (rad) for continuous PD drives inside
  the simulation, with the model's gains (``joints.hip`` for hips and knees,
  ``joints.splay``, ``joints.ankle``), updated every control period.

**Reward** per step: ``forward_velocity + healthy_reward - ctrl_cost_weight * |a|^2``, with
``forward_velocity`` the torso's world x displacement over the step divided by its
duration (m/s) and ``a`` the (normalized) action.

**Termination** when the biped falls: the torso's centre below half the standing hip
height (the simulation's fall event) or the torso tilted more than 1 rad from upright;
also when the integrator fails (``info["numerical_failure"]`` says why; not a fall, but the
episode cannot go on);
**truncation** after ``episode_seconds`` of simulated time.

**Start** (``reset``): the ``stand`` scenario's posture (upright, 0.02 rad forward lean, both
feet loaded) with uniform noise of +-``reset_noise`` on the joint angles (rad) and the
rates (rad/s, m/s), drawn from the environment's seeded generator, so ``reset(seed=s)``
gives the same episode start every time.

The aligner (a virtual torque keeping the torso's y axis horizontal, thesis §2.4.3) is on
at ``aligner`` = (kp, kd) (default the thesis' 2D setting 1500 N m/rad, 100 N m s/rad);
``aligner=(0, 0)`` turns it off (full 3D balance).
"""

from __future__ import annotations

from typing import Any, Optional

import numpy as np

try:
    import gymnasium as gym
    from gymnasium import spaces
except ImportError as e:  # pragma: no cover
    raise ImportError("strider.gym needs gymnasium: pip install gymnasium") from e

from . import _strider

OBS_SIZE = _strider.NQ + _strider.NV + 6


def _tilt(q: np.ndarray) -> float:
    x, y, z, w = q[3:7]
    # World z-component of the torso's z axis: R[2, 2] of the quaternion.
    return float(np.arccos(np.clip(1.0 - 2.0 * (x * x + y * y), -1.0, 1.0)))


class BipedEnv(gym.Env):
    """The 8-DOF biped as a Gymnasium environment (see the module docs)."""

    metadata = {"render_modes": []}

    def __init__(
        self,
        action_type: str = "torque",
        control_rate: float = 100.0,
        max_torque: float = 20.0,
        episode_seconds: float = 10.0,
        reset_noise: float = 0.01,
        healthy_reward: float = 1.0,
        ctrl_cost_weight: float = 1e-3,
        aligner: tuple = (1500.0, 100.0),
        biped: Optional[Any] = None,
    ):
        if action_type not in ("torque", "pd"):
            raise _strider_invalid(f"action_type = {action_type!r}; accepted: 'torque', 'pd'")
        for name, value, lo in (
            ("control_rate", control_rate, 0.0),
            ("max_torque", max_torque, 0.0),
            ("episode_seconds", episode_seconds, 0.0),
        ):
            if not (np.isfinite(value) and value > lo):
                raise _strider_invalid(f"{name} = {value}; accepted: finite and > {lo}")
        if not (np.isfinite(reset_noise) and reset_noise >= 0.0):
            raise _strider_invalid(f"reset_noise = {reset_noise}; accepted: finite and >= 0")
        self.biped = biped if biped is not None else _strider.Biped()
        self.action_type = action_type
        self.dt = 1.0 / control_rate
        self.control_rate = float(control_rate)
        self.episode_seconds = float(episode_seconds)
        self.reset_noise = float(reset_noise)
        self.healthy_reward = float(healthy_reward)
        self.ctrl_cost_weight = float(ctrl_cost_weight)
        self.aligner = {"kp": float(aligner[0]), "kd": float(aligner[1])}
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(OBS_SIZE,), dtype=np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(8,), dtype=np.float64)
        # What a = 1 means: N m (torque) or rad (pd setpoint).
        self.action_scale = float(max_torque) if action_type == "torque" else 1.6
        q, v, mode = self.biped.scenario("stand")
        self._q0, self._v0 = q, v
        self._mode = self._base_mode(mode)
        cfg = self.biped.config["joints"]
        self._gains = [cfg["hip"], cfg["splay"], cfg["hip"], cfg["ankle"]] * 2
        self.sim = None

    def _base_mode(self, mode: dict) -> dict:
        mode = dict(mode)
        mode["drives"] = [{"kind": "passive"}] * 8
        mode["knee_locks"] = [{"locked": False, "engaged": False}] * 2
        mode["aligner"] = self.aligner
        return mode

    def _obs(self) -> np.ndarray:
        f = self.sim.contact_forces()["force"]
        return np.concatenate([self.sim.q, self.sim.v, f.ravel()])

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        q = self._q0.copy()
        v = self._v0.copy()
        n = self.reset_noise
        q[7:] += self.np_random.uniform(-n, n, 8)
        v += self.np_random.uniform(-n, n, 14)
        self.sim = _strider.Simulation(self.biped, q, v, mode=self._mode)
        return self._obs(), {"t": 0.0}

    def step(self, action):
        if self.sim is None:
            raise RuntimeError("call reset() before step()")
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (8,) or not np.all(np.isfinite(a)):
            raise _strider_invalid(f"action has shape {a.shape} or non-finite entries; accepted: 8 finite floats")
        a = np.clip(a, self.action_space.low, self.action_space.high)
        x0, t0 = float(self.sim.q[0]), self.sim.t
        t_end = t0 + self.dt
        u = a * self.action_scale
        if self.action_type == "torque":
            out = self.sim.advance(t_end, controller=lambda t, q, v, f: u, rate=self.control_rate)
        else:
            mode = dict(self._mode)
            mode["drives"] = [
                {"kind": "pd", "setpoint": float(s), "gains": g} for s, g in zip(u, self._gains)
            ]
            self.sim.mode = mode
            out = self.sim.advance(t_end)
        q = self.sim.q
        duration = max(self.sim.t - t0, 1e-12)
        forward_velocity = (float(q[0]) - x0) / duration
        fell = out.fall is not None or _tilt(q) > 1.0
        failed = out.numerical_failure is not None
        reward = forward_velocity + self.healthy_reward - self.ctrl_cost_weight * float(a @ a)
        terminated = fell or failed
        truncated = (not terminated) and self.sim.t >= self.episode_seconds - 1e-9
        info = {
            "t": self.sim.t,
            "forward_velocity": forward_velocity,
            "fall": None if out.fall is None else out.fall.reason,
            "numerical_failure": None if not failed else out.numerical_failure.description,
        }
        return self._obs(), float(reward), bool(terminated), bool(truncated), info


def _strider_invalid(msg: str):
    from .errors import InvalidInput

    return InvalidInput(msg)


__all__ = ["BipedEnv", "OBS_SIZE"]
