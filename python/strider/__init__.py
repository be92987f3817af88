"""Strider from Python: the walkers of van Oort's thesis (Twente, 2005) with NumPy arrays.

Three systems, one import:

- the **very simple 3D walker** (thesis ch. 3): :class:`SimpleWalker` with its exact stride
  map (:meth:`SimpleWalker.stride`, batch :meth:`SimpleWalker.strides`), exact
  linearization, limit cycles (:meth:`SimpleWalker.cycle`), designs
  (:func:`design_lqr`, :func:`design_poles`), controllers (:class:`Controller` or any
  Python callable) and controlled walks (:func:`walk`), stability regions (:func:`region`);
- Garcia et al.'s **simplest walking model**: :func:`simplest_cycle`;
- the **8-DOF biped** (thesis ch. 2): :class:`Biped` (``aba``, ``rnea``, ``crba``),
  :class:`Simulation` (``advance``, state, contact forces, a Python torque callback at a
  fixed control rate), :func:`biped_walk` (the per-step table), :func:`periodic_gait`
  (Floquet multipliers) and :func:`gait_family` (the embedded 3D family); and a
  Gymnasium environment in :mod:`strider.gym`.

Conventions (the thesis'): angles in rad, SI units; world frame x forward, y left, z up;
``phi_hip > 0`` when the foot is behind the hip, ``phi_splay > 0`` when the leg points
outward; ``u1 < 0`` puts the swing foot in front. Bad input raises
:class:`strider.errors.InvalidInput` with the CLI's message; a fall is an outcome
(:class:`Fall`), never an exception.
"""

from . import errors
from ._strider import *  # noqa: F401,F403
from ._strider import __version__  # noqa: F401
from ._biped import BipedWalk, biped_walk, walk_spec  # noqa: F401  (pandas is optional: as_frame=True)
from .errors import InvalidInput, NoCycle, StriderError  # noqa: F401
