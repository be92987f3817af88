"""The biped walk's Python face: the per-step table as a dict of arrays or a DataFrame."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional

import numpy as np

from . import _strider


@dataclass(frozen=True)
class BipedWalk:
    """A walk of the 8-DOF biped under the thesis' state-machine controller.

    ``summary``: the dict ``strider biped walk --json`` prints (gait averages over the steps
    after the first four, integrator counters, ``fell``); ``steps``: the per-step table,
    one row per completed step (``step``, ``stance`` 0 left / 1 right, ``t_start`` s,
    ``step_time`` s, ``step_length`` m, ``speed`` m/s, ``clearance`` m, ``mean_power`` W,
    ``positive_power`` W, ``peak_power`` W, ``specific_resistance``, ``floor_dissipation``
    J, ``penetration`` m, ``hip_drop`` m, ``torso_y`` m, ``torso_vy`` m/s, ``v_ref`` m/s
    (NaN without speed control), ``aligner_kp`` N m/rad) as a dict of NumPy arrays, or a
    pandas DataFrame with ``as_frame=True``; ``fall``: a :class:`strider.Fall` or None;
    ``final_state``: ``[q; v]`` (29); ``touchdowns``: every touchdown (time, side, ankle,
    torso position and velocity); ``samples``: with ``record=True`` the trajectory
    (``t``, ``q`` (n, 15), ``v`` (n, 14), ``normal_force`` (n, 2)) every ``sample_dt``.
    """

    summary: dict
    steps: Any
    fall: Optional[Any]
    final_state: np.ndarray
    touchdowns: list
    samples: Optional[dict] = None

    @property
    def steps_taken(self) -> int:
        return int(self.summary["steps_taken"])


def biped_walk(*, as_frame: bool = False, **kwargs) -> BipedWalk:
    """Walks the 8-DOF biped: the keyword arguments are ``strider biped walk``'s flags.

    ``biped`` (a :class:`strider.Biped`, default the model note's), ``mode`` ("2d": the
    aligner holds the torso, splays held; "3d"), ``controller`` (sideways foot placement in
    3D: "none", "predictor", "symmetry", "capture", "xcom", or "lqr": the step-to-step LQR
    over the embedded gait family, which walks without the aligner), ``steps``, ``params``
    (TOML text of the controller's ``WalkParams``; missing fields take the mode's defaults),
    ``aligner`` (``(kp, kd)``, N m/rad and N m s/rad), ``aligner_ramp`` (steps) with
    ``aligner_start``, ``family`` (JSON text of a gait family) and ``start`` ("push" |
    "gait") for the LQR, ``v_ref`` (m/s) or ``v_ramp`` (``(v0, v1)``), ``noise`` (sigma of
    a torso velocity kick at every touchdown, m/s) with ``seed``, ``push`` (``(step, phase,
    dvy)``: at ``phase`` of step ``step`` add ``dvy`` m/s sideways), ``step_down`` (``(x,
    dz)``: beyond ``x`` the floor is ``dz`` higher), ``sample_dt`` (s) and ``record``.

    With the same inputs ``summary`` equals the CLI's JSON bit for bit. A fall is an
    outcome (``fall``), never an exception; bad input raises
    :class:`strider.errors.InvalidInput`.
    """
    raw = _strider._biped_walk(**kwargs)
    steps = raw["steps"]
    if as_frame:
        import pandas as pd  # optional dependency

        steps = pd.DataFrame(steps)
    return BipedWalk(
        summary=raw["summary"],
        steps=steps,
        fall=raw["fall"],
        final_state=raw["final_state"],
        touchdowns=raw["touchdowns"],
        samples=raw.get("samples"),
    )


__all__ = ["BipedWalk", "biped_walk"]
