"""The biped walk's Python face: the per-step table as a dict of arrays or a DataFrame."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Optional

import numpy as np

from . import _strider


@dataclass(frozen=True)
class BipedWalk:
    """A walk of the 8-DOF biped under the thesis' state-machine controller.

    ``summary``: the dict ``strider biped walk --json`` prints (the library's
    ``WalkOverview``: gait averages over the steps after the first four, integrator
    counters, ``fell``; under the LQR also ``controller``, ``family``, ``start``,
    ``final_heading``, ``decisions``); ``steps``: the per-step table, one row per completed
    step (``step``, ``stance`` 0 left / 1 right, ``t_start`` s, ``step_time`` s,
    ``step_length`` m, ``speed`` m/s, ``clearance`` m, ``mean_power`` W,
    ``positive_power`` W, ``peak_power`` W, ``specific_resistance``, ``floor_dissipation``
    J, ``penetration`` m, ``hip_drop`` m, ``torso_y`` m, ``torso_vy`` m/s, ``v_ref`` m/s
    (NaN without speed control), ``aligner_kp`` N m/rad) as a dict of NumPy arrays, or a
    pandas DataFrame with ``as_frame=True``; ``fall``: a :class:`strider.Fall` or None;
    ``final_state``: ``[q; v]`` (29); ``footfalls``: every touchdown of the walking
    controller (time, side, ankle, torso position and velocity); ``decisions``: under the
    LQR every decision ``(t, section, [swing splay, stance splay])``, else None;
    ``params``: the controller parameters the walk started with; ``spec``: the whole walk
    as a dict (pass it back as ``biped_walk(spec=...)`` to replay it); ``samples``: with
    ``record=True`` the trajectory (``t``, ``q`` (n, 15), ``v`` (n, 14), ``normal_force``
    (n, 2), ``joint_torques`` (n, 8)) every ``sample_dt``.
    """

    summary: dict
    steps: Any
    fall: Optional[Any]
    final_state: np.ndarray
    footfalls: list
    decisions: Optional[list]
    params: dict
    spec: dict
    samples: Optional[dict] = None

    @property
    def steps_taken(self) -> int:
        return int(self.summary["steps_taken"])


def walk_spec(**kwargs) -> dict:
    """The walk spec (a dict: ``model``, ``params``, ``placement``, ``start``, ``run``) that
    :func:`biped_walk`'s keyword arguments describe, built as ``strider biped walk`` builds
    it from its flags. Edit it (any field of the library's ``WalkSpec``, e.g.
    ``spec["run"]["simulation"]["rtol"]``) and walk it with ``biped_walk(spec=spec)``."""
    return _strider._walk_spec(**kwargs)


def biped_walk(
    spec: Optional[dict] = None,
    *,
    as_frame: bool = False,
    record: bool = False,
    policy: Optional[Callable[[Any], None]] = None,
    **kwargs,
) -> BipedWalk:
    """Walks the 8-DOF biped: the keyword arguments are ``strider biped walk``'s flags.

    ``biped`` (a :class:`strider.Biped`, default the model note's), ``mode`` ("2d": the
    aligner holds the torso, splays held; "3d"), ``controller`` (sideways foot placement in
    3D: "none", "predictor", "symmetry", "capture", "xcom", or "lqr": the step-to-step LQR
    over the embedded gait family, which walks without the aligner), ``steps``, ``params``
    (TOML text of the controller's ``WalkParams``, as ``--walk-config``; missing fields
    take the mode's defaults), ``aligner`` (``(kp, kd)``, N m/rad and N m s/rad),
    ``aligner_ramp`` (steps) with ``aligner_start``, ``family`` (path of a gait family's
    ``family.json``) and ``start`` ("push" | "gait") for the LQR, ``v_ref`` (m/s) or
    ``v_ramp`` (``(v0, v1)``), ``noise`` (sigma of a torso velocity kick at every
    touchdown, m/s) with ``seed``, ``push`` (``(step, phase, dvy)``: at ``phase`` of step
    ``step`` add ``dvy`` m/s sideways), ``step_down`` (``(x, dz)``: beyond ``x`` the floor
    is ``dz`` higher), ``sample_dt`` (s). Or ``spec``: a whole walk spec as
    :func:`walk_spec` returns (missing fields take the defaults), instead of the keywords.
    ``record``: keep the trajectory in ``samples``.

    ``policy``: closed-loop control from Python on top of the thesis' four-state
    controller: a callable ``f(ctx)`` called at the start of every step (the push start
    and every touchdown), and also at the mid-stance pass if ``f.decides_at_pass`` is true
    and at ``f.decision_times`` (s after each touchdown, increasing), with a
    :class:`strider.WalkContext` ``ctx``: the time, ``q``, ``v``, the controller's state
    (``phase`` 1..4, ``stance``, ``footfall``), the floor forces; setting
    ``ctx.splay_setpoints`` places the feet sideways, setting ``ctx.params`` (a changed
    ``WalkParams`` dict) changes gains, angles, the aligner or ``v_ref`` from then on. The
    walk needs the rule-free placement (``controller="none"``); it holds the GIL. An
    exception in ``f`` ends the walk at the next sample and is re-raised.

    With the same inputs ``summary`` equals the CLI's JSON bit for bit (both are the
    library's ``run_walk``). A fall is an outcome (``fall``), never an exception; bad input
    raises :class:`strider.errors.InvalidInput`.
    """
    if spec is None:
        spec = _strider._walk_spec(**kwargs)
    elif kwargs:
        raise TypeError(f"give spec= or keyword arguments, not both (got {sorted(kwargs)})")
    raw = _strider._biped_walk(spec, record=record, policy=policy)
    steps = raw["steps"]
    if as_frame:
        import pandas as pd  # optional dependency

        steps = pd.DataFrame(steps)
    return BipedWalk(
        summary=raw["summary"],
        steps=steps,
        fall=raw["fall"],
        final_state=raw["final_state"],
        footfalls=raw["footfalls"],
        decisions=raw["decisions"],
        params=raw["params"],
        spec=raw["spec"],
        samples=raw.get("samples"),
    )


__all__ = ["BipedWalk", "biped_walk", "walk_spec"]
