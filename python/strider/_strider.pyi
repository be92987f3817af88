"""Type stubs of the extension module ``strider._strider`` (re-exported by ``strider``).

Conventions: angles in rad, SI units; world frame x forward, y left, z up. Simple walker:
state ``x = (phi_hip, phi_hip_dot, phi_splay, phi_splay_dot)`` of the stance leg, input
``u = (u1, u2)`` the swing leg's ``(phi_hip, phi_splay)`` at impact; ``phi_hip > 0`` foot
behind the hip, ``phi_splay > 0`` leg outward, ``u1 < 0`` swing foot in front. Biped:
``q`` (15) = torso position (world), quaternion (x, y, z, w), 8 joints; ``v`` (14) = torso
linear and angular velocity (torso frame), 8 joint rates.
"""

import os
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = Union[npt.NDArray[np.float64], Sequence[float]]
F64 = npt.NDArray[np.float64]
C128 = npt.NDArray[np.complex128]

__version__: str
MAX_WALK_STEPS: int
MAX_REGION_GRID: int
DEFAULT_LINEAR_GAIN: float
NQ: int
NV: int
JOINT_NAMES: List[str]
BODY_NAMES: List[str]

class Fall:
    """A fall: an outcome, not an error. ``reason`` a stable tag (simple walker) or the
    biped's sentence; ``t`` (s); ``step`` (walks); ``x`` the state then (simple walker)."""

    reason: str
    description: str
    t: float
    step: Optional[int]
    x: Optional[List[float]]
    def __bool__(self) -> bool: ...

class SimpleWalker:
    """The very simple 3D walker (thesis ch. 3)."""

    def __init__(
        self,
        leg_length: float = 1.0,
        gravity: float = 9.81,
        mass: float = 1.0,
        *,
        friction: Optional[float] = None,
        push_off_rate: Optional[float] = None,
        push_off_impulse: Optional[float] = None,
        floor_offset: float = 0.0,
    ) -> None: ...
    @property
    def leg_length(self) -> float: ...
    @property
    def gravity(self) -> float: ...
    @property
    def mass(self) -> float: ...
    @property
    def friction(self) -> Optional[float]: ...
    @property
    def floor_offset(self) -> float: ...
    @property
    def push_off(self) -> Any: ...
    def energy(self, x: ArrayLike) -> float:
        """Mechanical energy (J), potential from the stance foot."""
    def leg_force(self, x: ArrayLike) -> float:
        """Leg force N (N)."""
    def hip_position(self, x: ArrayLike) -> F64:
        """Hip position relative to the stance foot (m)."""
    def stride(self, x: ArrayLike, u: ArrayLike, *, rtol: Optional[float] = None, atol: Optional[float] = None) -> "Stride":
        """One stride ``x+ = S(x, u)``; a fall is ``result.fall``."""
    def strides(
        self,
        x: npt.NDArray[np.float64],
        u: ArrayLike,
        *,
        rtol: Optional[float] = None,
        atol: Optional[float] = None,
        threads: Optional[int] = None,
    ) -> Dict[str, Any]:
        """Batch strides (parallel, GIL released): ``x_plus``, ``x_minus`` (n, 4),
        ``step_time``, ``fell`` (n,), ``reason`` (list)."""
    def linearize(self, x: ArrayLike, u: ArrayLike, *, rtol: Optional[float] = None, atol: Optional[float] = None) -> "Linearization":
        """Exact ``A = dS/dx``, ``B = dS/du``."""
    def cycle(self, *, hip: float, splay: float, hip_rate: Optional[float] = None, speed: Optional[float] = None) -> "LimitCycle":
        """The limit cycle for ``u* = (hip, splay)`` at ``hip_rate`` (rad/s) or ``speed`` (m/s)."""

class Stride:
    @property
    def x_plus(self) -> Optional[F64]: ...
    @property
    def x_minus(self) -> Optional[F64]: ...
    @property
    def step_time(self) -> Optional[float]: ...
    fall: Optional[Fall]

class Linearization:
    @property
    def A(self) -> Optional[F64]: ...
    @property
    def B(self) -> Optional[F64]: ...
    @property
    def x_plus(self) -> Optional[F64]: ...
    @property
    def x_minus(self) -> Optional[F64]: ...
    @property
    def step_time(self) -> Optional[float]: ...
    @property
    def dt_dx0(self) -> Optional[F64]: ...
    @property
    def dt_du(self) -> Optional[F64]: ...
    fall: Optional[Fall]

class LimitCycle:
    @property
    def x_star(self) -> F64: ...
    @property
    def u_star(self) -> F64: ...
    @property
    def A(self) -> F64: ...
    @property
    def B(self) -> F64: ...
    @property
    def eigenvalues(self) -> C128: ...
    @property
    def lambda_(self) -> complex: ...
    @property
    def step_time(self) -> float: ...
    @property
    def step_length(self) -> float: ...
    @property
    def step_width(self) -> float: ...
    @property
    def speed(self) -> float: ...
    @property
    def pushoff_rate(self) -> float: ...
    @property
    def energy_loss(self) -> float: ...
    @property
    def energy(self) -> float: ...
    @property
    def min_leg_force(self) -> float: ...
    @property
    def max_leg_force(self) -> float: ...
    @property
    def midstance_splay_rate(self) -> float: ...
    @property
    def residual(self) -> float: ...
    @property
    def walker(self) -> SimpleWalker: ...
    def to_dict(self) -> Dict[str, Any]:
        """``strider simple cycle --json``, bit for bit."""

class Design:
    @property
    def K(self) -> F64: ...
    @property
    def x_star(self) -> F64: ...
    @property
    def u_star(self) -> F64: ...
    @property
    def method(self) -> str: ...
    @property
    def closed_loop_eigenvalues(self) -> C128: ...
    def to_dict(self) -> Dict[str, Any]:
        """``strider simple design --json``."""

def design_lqr(walker: SimpleWalker, cycle: LimitCycle, q: float = 1.0, r: float = 1.0) -> Design: ...
def design_poles(walker: SimpleWalker, cycle: LimitCycle, poles: Optional[Sequence[complex]] = None) -> Design: ...

class Controller:
    """A built-in foot-placement controller."""

    @staticmethod
    def open(cycle: LimitCycle) -> "Controller": ...
    @staticmethod
    def feedback(design: Design) -> "Controller": ...
    @staticmethod
    def lqr(walker: SimpleWalker, cycle: LimitCycle, q: float = 1.0, r: float = 1.0) -> "Controller": ...
    @staticmethod
    def pole(walker: SimpleWalker, cycle: LimitCycle, poles: Optional[Sequence[complex]] = None) -> "Controller": ...
    @staticmethod
    def symmetry(model: SimpleWalker, u1: float) -> "Controller": ...
    @staticmethod
    def symmetry_linear(model: SimpleWalker, u1: float, gain: float = 3.5) -> "Controller": ...
    @property
    def name(self) -> str: ...
    @property
    def needs_midstance(self) -> bool: ...
    @property
    def design(self) -> Optional[Design]: ...
    def foot_placement(self, x: ArrayLike, midstance: Optional[ArrayLike] = None, k: int = 0) -> F64: ...

class WalkResult:
    steps_taken: int
    fall: Optional[Fall]
    time: float
    controller: str
    @property
    def final_state(self) -> F64: ...
    @property
    def steps(self) -> Dict[str, np.ndarray]:
        """Per-step table: k, t_start, x_start, u, step_time, x_minus, x_plus,
        midstance_splay_rate, stance_foot, stance_left, energy."""
    def to_dict(self) -> Dict[str, Any]:
        """``strider simple walk --json``."""

def walk(
    walker: SimpleWalker,
    controller: Union[Controller, Callable[..., ArrayLike]],
    steps: int = 20,
    *,
    start: Optional[Union[LimitCycle, ArrayLike]] = None,
    perturb: Optional[Tuple[float, float]] = None,
    noise: float = 0.0,
    floor_noise: float = 0.0,
    seed: int = 0,
    push: Optional[Tuple[float, float, float]] = None,
    nominal_step_time: Optional[float] = None,
) -> WalkResult: ...
def region(
    walker: SimpleWalker,
    cycle: LimitCycle,
    controller: Controller,
    *,
    grid: int = 101,
    steps: int = 50,
    range: Tuple[float, float] = (0.6, 0.6),
    threads: Optional[int] = None,
) -> Dict[str, Any]: ...
def _bench_rust_strides(
    walker: SimpleWalker, x: ArrayLike, u: ArrayLike, n: int, *, rtol: Optional[float] = None, atol: Optional[float] = None
) -> float: ...

class SimplestGait:
    @property
    def slope(self) -> float: ...
    @property
    def x_star(self) -> F64: ...
    @property
    def step_time(self) -> float: ...
    @property
    def eigenvalues(self) -> C128: ...
    @property
    def A(self) -> F64: ...
    @property
    def residual(self) -> float: ...
    @property
    def iterations(self) -> int: ...
    def to_dict(self) -> Dict[str, Any]: ...

def simplest_cycle(slope: float = 0.009, guess: Optional[Sequence[float]] = None) -> SimplestGait: ...

class Biped:
    """The 8-DOF biped (thesis ch. 2)."""

    def __init__(self) -> None: ...
    @staticmethod
    def from_toml(text: str) -> "Biped": ...
    def to_toml(self) -> str: ...
    @property
    def config(self) -> Dict[str, Any]: ...
    @property
    def nq(self) -> int: ...
    @property
    def nv(self) -> int: ...
    @property
    def total_mass(self) -> float: ...
    @property
    def standing_hip_height(self) -> float: ...
    def export(self, format: str) -> str: ...
    def standing_q(self, penetration: float = 0.0) -> F64: ...
    def aba(self, q: ArrayLike, v: ArrayLike, tau: ArrayLike) -> F64:
        """``dv/dt`` (14) for 8 joint torques or 14 generalized forces, floor off."""
    def rnea(self, q: ArrayLike, v: ArrayLike, a: ArrayLike) -> F64: ...
    def nonlinear_effects(self, q: ArrayLike, v: ArrayLike) -> F64: ...
    def crba(self, q: ArrayLike) -> F64: ...
    def scenario(self, name: str) -> Tuple[F64, F64, Dict[str, Any]]: ...
    def simulate_scenario(self, name: str, duration: Optional[float] = None, sample_dt: float = 1e-3) -> Dict[str, Any]: ...

class SimOutcome:
    t: float
    fall: Optional[Fall]
    reached: bool
    samples: Optional[Dict[str, np.ndarray]]

class Simulation:
    """The biped on its compliant floor."""

    def __init__(
        self,
        biped: Biped,
        q: ArrayLike,
        v: ArrayLike,
        *,
        mode: Optional[Dict[str, Any]] = None,
        options: Optional[Dict[str, Any]] = None,
    ) -> None: ...
    @staticmethod
    def from_scenario(biped: Biped, name: str, *, options: Optional[Dict[str, Any]] = None) -> "Simulation": ...
    @property
    def t(self) -> float: ...
    q: F64
    v: F64
    mode: Dict[str, Any]
    options: Dict[str, Any]
    sample_dt: float
    fall_height: float
    def set_state(self, q: ArrayLike, v: ArrayLike) -> None: ...
    def contact_forces(self) -> Dict[str, np.ndarray]: ...
    def energy(self) -> Dict[str, float]: ...
    @property
    def stats(self) -> Dict[str, int]: ...
    @property
    def events(self) -> List[Dict[str, Any]]: ...
    def kick_torso(self, dv: Sequence[float]) -> None: ...
    def advance(
        self,
        t_end: float,
        *,
        controller: Optional[Callable[[float, F64, F64, F64], ArrayLike]] = None,
        rate: float = 1000.0,
        record: bool = False,
    ) -> SimOutcome: ...

def _walk_spec(**kwargs: Any) -> Dict[str, Any]: ...
def _biped_walk(
    spec: Dict[str, Any], *, record: bool = False, policy: Optional[Callable[["WalkContext"], None]] = None
) -> Dict[str, Any]: ...

class WalkContext:
    """What a Python walking policy sees at a decision and may change (see ``biped_walk``)."""

    @property
    def event(self) -> str: ...
    @property
    def k(self) -> Optional[int]: ...
    @property
    def step(self) -> int: ...
    @property
    def t(self) -> float: ...
    @property
    def q(self) -> F64: ...
    @property
    def v(self) -> F64: ...
    @property
    def phase(self) -> int: ...
    @property
    def stance(self) -> str: ...
    @property
    def phase_start(self) -> float: ...
    @property
    def footfall(self) -> Optional[Dict[str, Any]]: ...
    @property
    def forces(self) -> F64: ...
    splay_setpoints: Tuple[float, float]
    params: Dict[str, Any]
def periodic_gait(*, biped: Optional[Biped] = None, params: Optional[str] = None, rtol: Optional[float] = None) -> Dict[str, Any]: ...
def gait_family(family: Optional[Union[str, "os.PathLike[str]"]] = None) -> Dict[str, Any]: ...
def compute_gait_family(
    spec: Optional[Dict[str, Any]] = None,
    *,
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
    progress: Optional[Callable[[str, float], None]] = None,
) -> Dict[str, Any]: ...
