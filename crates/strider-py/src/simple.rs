//! The very simple 3D walker (thesis ch. 3): stride, batch strides, linearization, limit
//! cycles, designs, controllers, controlled walks and stability regions.
//!
//! Conventions (those of `strider_simple::walker`): state `x = (phi_hip, phi_hip_dot,
//! phi_splay, phi_splay_dot)` of the stance leg, input `u = (u1, u2)` the swing leg's
//! `(phi_hip, phi_splay)` at impact; `phi_hip > 0` foot behind the hip, `phi_splay > 0` leg
//! outward, `u1 < 0` swing foot in front; SI units, rad.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use strider_control::sweep::{self, RegionSpec};
use strider_control::{
    design_lqr, design_poles, AnyController, Controller as _, Design as RsDesign, Measurement,
    OpenLoop, StateFeedback, Symmetry, DEFAULT_LINEAR_GAIN,
};
use strider_hybrid::{linearize, stride, LinearizeError, StrideOptions};
use strider_simple::{
    check_input, check_state, find_cycle, CycleOptions, LimitCycle as RsCycle, PushOff,
    SimpleWalker as RsWalker, SpeedSpec,
};

use crate::arrays::{complex, fixed, mat, to_py, vec1};
use crate::errors::{self, invalid};
use crate::outcome::Fall;

/// Largest number of steps a walk keeps in its per-step table.
pub const MAX_WALK_STEPS: usize = 1_000_000;
/// Largest stability-region grid per axis (4 million walks).
pub const MAX_REGION_GRID: usize = 2001;
/// Largest batch of strides in one call (rows of `X`).
pub const MAX_BATCH: usize = 100_000_000;

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<SimpleWalker>()?;
    m.add_class::<Stride>()?;
    m.add_class::<Linearization>()?;
    m.add_class::<LimitCycle>()?;
    m.add_class::<Design>()?;
    m.add_class::<Controller>()?;
    m.add_class::<WalkResult>()?;
    m.add_class::<Fall>()?;
    m.add_function(wrap_pyfunction!(py_design_lqr, m)?)?;
    m.add_function(wrap_pyfunction!(py_design_poles, m)?)?;
    m.add_function(wrap_pyfunction!(walk, m)?)?;
    m.add_function(wrap_pyfunction!(region, m)?)?;
    m.add_function(wrap_pyfunction!(bench_rust_strides, m)?)?;
    m.add("MAX_WALK_STEPS", MAX_WALK_STEPS)?;
    m.add("MAX_REGION_GRID", MAX_REGION_GRID)?;
    m.add("DEFAULT_LINEAR_GAIN", DEFAULT_LINEAR_GAIN)?;
    Ok(())
}

/// Stride options from optional tolerances (default: the library's, as the CLI's walks).
fn stride_options(rtol: Option<f64>, atol: Option<f64>) -> PyResult<StrideOptions> {
    let mut o = StrideOptions::default();
    if let Some(r) = rtol {
        if !(r.is_finite() && r > 0.0 && r < 1.0) {
            return Err(invalid(format!(
                "invalid rtol = {r}: expected 0 < rtol < 1"
            )));
        }
        o.tol.rtol = r;
    }
    if let Some(a) = atol {
        if !(a.is_finite() && a > 0.0) {
            return Err(invalid(format!("invalid atol = {a}: expected atol > 0")));
        }
        o.tol.atol = a;
    }
    Ok(o)
}

fn check_xu(x: &[f64; 4], u: &[f64; 2]) -> PyResult<()> {
    check_state(x).map_err(errors::simple)?;
    check_input(u).map_err(errors::simple)
}

/// A local rayon pool when `threads` is given (1 = serial, for benchmarks).
fn with_threads<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    match threads {
        None => Ok(f()),
        Some(n) if (1..=1024).contains(&n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| errors::failure(e.to_string()))?;
            Ok(pool.install(f))
        }
        Some(n) => Err(invalid(format!(
            "invalid threads = {n}: expected 1 ..= 1024"
        ))),
    }
}

// ------------------------------------------------------------------------------- walker

/// The very simple 3D walker (van Oort 2005, ch. 3): a point-mass hip on two massless
/// rigid legs with point feet; foot placement is the only input and a push-off at heel
/// strike replaces the impact loss.
///
/// Conventions: state ``x = (phi_hip, phi_hip_dot, phi_splay, phi_splay_dot)`` of the
/// stance leg (rad, rad/s); input ``u = (u1, u2)`` = the swing leg's ``(phi_hip,
/// phi_splay)`` at impact (rad). ``phi_hip > 0``: the foot is behind the hip; ``phi_splay >
/// 0``: the leg points outward; ``u1 < 0`` puts the swing foot in front. World frame x
/// forward, y left, z up; SI units.
///
/// Parameters: ``leg_length`` l (m, > 0), ``gravity`` g (m/s^2, > 0), ``mass`` m (kg,
/// > 0), ``friction`` Coulomb coefficient (None: no slip check), ``push_off_rate`` a given
/// leg-extension rate at impact (m/s, >= 0) instead of the energy-balanced push-off,
/// ``push_off_impulse`` a given impulse (N s, >= 0), ``floor_offset`` height of the floor
/// under the swing foot (m, |offset| < l).
#[pyclass(module = "strider._strider", frozen, from_py_object)]
#[derive(Clone, Copy)]
pub struct SimpleWalker {
    pub w: RsWalker,
}

#[pymethods]
impl SimpleWalker {
    #[new]
    #[pyo3(signature = (leg_length=1.0, gravity=9.81, mass=1.0, *, friction=None, push_off_rate=None, push_off_impulse=None, floor_offset=0.0))]
    fn new(
        leg_length: f64,
        gravity: f64,
        mass: f64,
        friction: Option<f64>,
        push_off_rate: Option<f64>,
        push_off_impulse: Option<f64>,
        floor_offset: f64,
    ) -> PyResult<Self> {
        let push_off = match (push_off_rate, push_off_impulse) {
            (Some(_), Some(_)) => return Err(invalid(
                "give push_off_rate or push_off_impulse, not both (default: the balanced push-off)",
            )),
            (Some(r), None) => PushOff::Rate(r),
            (None, Some(p)) => PushOff::Impulse(p),
            (None, None) => PushOff::Balanced,
        };
        let w = RsWalker {
            leg_length,
            gravity,
            mass,
            push_off,
            friction,
            floor_offset,
        }
        .validated()
        .map_err(errors::simple)?;
        Ok(SimpleWalker { w })
    }

    /// Leg length l (m).
    #[getter]
    fn leg_length(&self) -> f64 {
        self.w.leg_length
    }
    /// Gravitational acceleration g (m/s^2).
    #[getter]
    fn gravity(&self) -> f64 {
        self.w.gravity
    }
    /// Hip mass m (kg).
    #[getter]
    fn mass(&self) -> f64 {
        self.w.mass
    }
    /// Coulomb friction coefficient of the foot (None: no slip check).
    #[getter]
    fn friction(&self) -> Option<f64> {
        self.w.friction
    }
    /// Height (m) of the floor under the swing foot (> 0 a step up).
    #[getter]
    fn floor_offset(&self) -> f64 {
        self.w.floor_offset
    }
    /// The push-off: "balanced", ("rate", m/s) or ("impulse", N s).
    #[getter]
    fn push_off<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.w.push_off)
    }

    fn __repr__(&self) -> String {
        format!(
            "SimpleWalker(leg_length={}, gravity={}, mass={}, push_off={:?}, friction={:?}, floor_offset={})",
            self.w.leg_length, self.w.gravity, self.w.mass, self.w.push_off, self.w.friction,
            self.w.floor_offset
        )
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.w == other.w
    }

    /// Mechanical energy (J) of state ``x``, potential measured from the stance foot.
    fn energy(&self, x: &Bound<'_, PyAny>) -> PyResult<f64> {
        Ok(self.w.energy(&fixed::<4>("x", x)?))
    }

    /// Leg force N (N, > 0 pushes the hip up) at state ``x``.
    fn leg_force(&self, x: &Bound<'_, PyAny>) -> PyResult<f64> {
        Ok(self.w.leg_force(&fixed::<4>("x", x)?))
    }

    /// Hip position (m) relative to the stance foot at state ``x``, in the stance frame
    /// (left leg as stance: x forward, y left, z up).
    fn hip_position<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'_, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(vec1(py, &self.w.hip_position(&fixed::<4>("x", x)?)))
    }

    /// One stride ``x+ = S(x, u)``: the stance phase from the post-impact state ``x`` until
    /// the swing foot at placement ``u`` strikes the floor, then the impact with push-off.
    ///
    /// Returns a :class:`Stride`; a stride that falls returns one whose ``fall`` is a
    /// :class:`Fall` (an outcome, not an exception). Bad input (non-finite, ``|angle| >=
    /// pi/2``) raises :class:`strider.errors.InvalidInput`. ``rtol``/``atol``: integrator
    /// tolerances (default those of the CLI's walks).
    #[pyo3(signature = (x, u, *, rtol=None, atol=None))]
    fn stride(
        &self,
        x: &Bound<'_, PyAny>,
        u: &Bound<'_, PyAny>,
        rtol: Option<f64>,
        atol: Option<f64>,
    ) -> PyResult<Stride> {
        let (x, u) = (fixed::<4>("x", x)?, fixed::<2>("u", u)?);
        check_xu(&x, &u)?;
        let opts = stride_options(rtol, atol)?;
        Ok(match stride(&self.w, &x, &u, &opts) {
            Ok(i) => Stride {
                x_plus: Some(i.x_plus),
                x_minus: Some(i.x_minus),
                step_time: Some(i.t),
                fall: None,
            },
            Err(f) => Stride {
                x_plus: None,
                x_minus: None,
                step_time: None,
                fall: Some(Fall::simple(&f)),
            },
        })
    }

    /// Many strides at once, in parallel with the GIL released: row ``i`` is
    /// ``S(X[i], U[i])`` (``U`` may be one placement for all rows).
    ///
    /// ``X``: (n, 4) float array of post-impact states; ``U``: (n, 2) or (2,). Returns a dict
    /// of arrays: ``x_plus`` (n, 4), ``x_minus`` (n, 4), ``step_time`` (n,), ``fell`` (n,)
    /// bool and ``reason`` (list of n fall tags, "" where the stride completed). Where a
    /// stride fell, ``x_plus`` holds the state at the fall, ``x_minus`` the same and
    /// ``step_time`` the time of the fall (never NaN). ``threads``: size of a private thread
    /// pool (default: all cores).
    #[pyo3(signature = (x, u, *, rtol=None, atol=None, threads=None))]
    fn strides<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'py, f64>,
        u: &Bound<'py, PyAny>,
        rtol: Option<f64>,
        atol: Option<f64>,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let opts = stride_options(rtol, atol)?;
        let shape = x.shape();
        if shape.len() != 2 || shape[1] != 4 {
            return Err(invalid(format!(
                "X has shape {shape:?}; accepted: (n, 4) post-impact states"
            )));
        }
        let n = shape[0];
        if n > MAX_BATCH {
            return Err(invalid(format!(
                "X has {n} rows; accepted: at most {MAX_BATCH} per call"
            )));
        }
        let xs: Vec<[f64; 4]> = match x.as_slice() {
            Ok(s) => s
                .chunks_exact(4)
                .map(|c| [c[0], c[1], c[2], c[3]])
                .collect(),
            Err(_) => {
                let a = x.as_array();
                (0..n)
                    .map(|i| [a[[i, 0]], a[[i, 1]], a[[i, 2]], a[[i, 3]]])
                    .collect()
            }
        };
        let us: Vec<[f64; 2]> = match u.extract::<PyReadonlyArray2<'py, f64>>() {
            Ok(ua) => {
                let s = ua.shape();
                if s.len() != 2 || s[0] != n || s[1] != 2 {
                    return Err(invalid(format!(
                        "U has shape {s:?}; accepted: ({n}, 2) or (2,) foot placements"
                    )));
                }
                let a = ua.as_array();
                (0..n).map(|i| [a[[i, 0]], a[[i, 1]]]).collect()
            }
            Err(_) => vec![fixed::<2>("U", u)?; n],
        };
        for (i, (xi, ui)) in xs.iter().zip(&us).enumerate() {
            check_xu(xi, ui).map_err(|e| invalid(format!("row {i}: {}", e.value(py))))?;
        }
        let w = self.w;
        let results: Vec<_> = py.detach(|| {
            with_threads(threads, || {
                xs.par_iter()
                    .zip(us.par_iter())
                    .map(|(xi, ui)| stride(&w, xi, ui, &opts))
                    .collect::<Vec<_>>()
            })
        })?;
        let mut xp = Vec::with_capacity(4 * n);
        let mut xm = Vec::with_capacity(4 * n);
        let mut t = Vec::with_capacity(n);
        let mut fell = Vec::with_capacity(n);
        let mut reason = Vec::with_capacity(n);
        for r in &results {
            match r {
                Ok(i) => {
                    xp.extend_from_slice(&i.x_plus);
                    xm.extend_from_slice(&i.x_minus);
                    t.push(i.t);
                    fell.push(false);
                    reason.push("");
                }
                Err(f) => {
                    xp.extend_from_slice(&f.x);
                    xm.extend_from_slice(&f.x);
                    t.push(f.t);
                    fell.push(true);
                    reason.push(strider_simple::fall_tag(&f.cause));
                }
            }
        }
        let d = PyDict::new(py);
        d.set_item("x_plus", PyArray1::from_vec(py, xp).reshape([n, 4])?)?;
        d.set_item("x_minus", PyArray1::from_vec(py, xm).reshape([n, 4])?)?;
        d.set_item("step_time", PyArray1::from_vec(py, t))?;
        d.set_item("fell", PyArray1::from_vec(py, fell))?;
        d.set_item("reason", reason)?;
        Ok(d)
    }

    /// The exact linearization of the stride map at ``(x, u)``: ``A = dS/dx`` (4x4), ``B =
    /// dS/du`` (4x2), by variational equations with the saltation term at impact.
    ///
    /// Returns a :class:`Linearization` (its ``fall`` set if the stride falls); a grazing
    /// impact raises :class:`strider.errors.StriderError`.
    #[pyo3(signature = (x, u, *, rtol=None, atol=None))]
    fn linearize(
        &self,
        x: &Bound<'_, PyAny>,
        u: &Bound<'_, PyAny>,
        rtol: Option<f64>,
        atol: Option<f64>,
    ) -> PyResult<Linearization> {
        let (x, u) = (fixed::<4>("x", x)?, fixed::<2>("u", u)?);
        check_xu(&x, &u)?;
        let opts = stride_options(rtol, atol)?;
        match linearize(&self.w, &x, &u, &opts) {
            Ok(l) => Ok(Linearization {
                lin: Some(l),
                fall: None,
            }),
            Err(LinearizeError::Fell(f)) => Ok(Linearization {
                lin: None,
                fall: Some(Fall::simple(&f)),
            }),
            Err(LinearizeError::Grazing { rate }) => Err(errors::failure(format!(
                "the impact is tangential (grazing, g_x . f = {rate:e}): the stride map is not differentiable here"
            ))),
        }
    }

    /// The limit cycle ``x* = S(x*, u*)`` for foot placement ``u* = (hip, splay)`` (rad) and
    /// the family member picked by ``hip_rate`` (post-impact ``phi_hip_dot*``, rad/s) or
    /// ``speed`` (mean forward speed, m/s): what ``strider simple cycle --hip H --splay S
    /// --hip-rate R`` finds, with the same tolerances.
    ///
    /// Raises :class:`strider.errors.NoCycle` if none exists, ``InvalidInput`` for bad input.
    #[pyo3(signature = (*, hip, splay, hip_rate=None, speed=None))]
    fn cycle(
        &self,
        py: Python<'_>,
        hip: f64,
        splay: f64,
        hip_rate: Option<f64>,
        speed: Option<f64>,
    ) -> PyResult<LimitCycle> {
        let spec = match (hip_rate, speed) {
            (Some(h), None) => SpeedSpec::HipRate(h),
            (None, Some(v)) => SpeedSpec::Speed(v),
            _ => {
                return Err(invalid(
                    "give exactly one of hip_rate (rad/s) or speed (m/s)",
                ))
            }
        };
        let w = self.w;
        let c = py
            .detach(|| find_cycle(&w, [hip, splay], spec, &CycleOptions::default()))
            .map_err(errors::simple)?;
        Ok(LimitCycle { c, walker: w })
    }
}

// ------------------------------------------------------------------------------- results

/// One stride's outcome: ``x_plus`` (state just after the impact, the next step's start),
/// ``x_minus`` (just before it), ``step_time`` (s); all None and ``fall`` set if it fell.
#[pyclass(module = "strider._strider", frozen)]
pub struct Stride {
    x_plus: Option<[f64; 4]>,
    x_minus: Option<[f64; 4]>,
    step_time: Option<f64>,
    #[pyo3(get)]
    fall: Option<Fall>,
}

#[pymethods]
impl Stride {
    /// State just after the impact (the next step's start), or None if it fell.
    #[getter]
    fn x_plus<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.x_plus.map(|x| vec1(py, &x))
    }
    /// State just before the impact, or None if it fell.
    #[getter]
    fn x_minus<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.x_minus.map(|x| vec1(py, &x))
    }
    /// Step duration (s), or None if it fell.
    #[getter]
    fn step_time(&self) -> Option<f64> {
        self.step_time
    }
    fn __repr__(&self) -> String {
        match (&self.fall, self.x_plus, self.step_time) {
            (Some(f), _, _) => format!("Stride(fall={})", f.__repr__()),
            (None, Some(x), Some(t)) => format!("Stride(x_plus={x:?}, step_time={t})"),
            _ => "Stride()".into(),
        }
    }
}

/// The exact linearization of one stride: ``A`` (4x4), ``B`` (4x2), ``x_plus``,
/// ``x_minus``, ``step_time`` (s), ``dt_dx0`` (4,) and ``dt_du`` (2,), the gradients of the
/// step time; all None and ``fall`` set if the stride fell.
#[pyclass(module = "strider._strider", frozen)]
pub struct Linearization {
    lin: Option<strider_hybrid::Linearization<4, 2>>,
    #[pyo3(get)]
    fall: Option<Fall>,
}

#[pymethods]
impl Linearization {
    /// ``A = dS/dx`` (4x4).
    #[getter(A)]
    fn a<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.lin.as_ref().map(|l| mat(py, &l.a))
    }
    /// ``B = dS/du`` (4x2).
    #[getter(B)]
    fn b<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.lin.as_ref().map(|l| mat(py, &l.b))
    }
    /// State just after the impact.
    #[getter]
    fn x_plus<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.lin.as_ref().map(|l| vec1(py, &l.impact.x_plus))
    }
    /// State just before the impact.
    #[getter]
    fn x_minus<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.lin.as_ref().map(|l| vec1(py, &l.impact.x_minus))
    }
    /// Step duration (s).
    #[getter]
    fn step_time(&self) -> Option<f64> {
        self.lin.as_ref().map(|l| l.impact.t)
    }
    /// Gradient of the step time with respect to the start state.
    #[getter]
    fn dt_dx0<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.lin.as_ref().map(|l| vec1(py, l.dt_dx0.as_slice()))
    }
    /// Gradient of the step time with respect to the foot placement.
    #[getter]
    fn dt_du<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.lin.as_ref().map(|l| vec1(py, l.dt_du.as_slice()))
    }
}

/// A limit cycle of the simple walker with its exact linearization.
///
/// ``x_star``: the state just after impact ``(u1, phi_hip_dot*, u2, phi_splay_dot*)``;
/// ``u_star``: the foot placement; ``A``, ``B``: the stride map's Jacobians there;
/// ``eigenvalues``: of ``A`` (complex, by decreasing modulus: the energy's 1, two
/// structural zeros and ``lambda``, which decides open-loop stability); ``step_time`` (s),
/// ``step_length``, ``step_width`` (m), ``speed`` (m/s), ``pushoff_rate`` (m/s),
/// ``energy_loss`` (J per step), ``energy`` (J), ``min_leg_force``/``max_leg_force`` (N),
/// ``midstance_splay_rate`` (rad/s), ``residual`` ``max |S(x*) - x*|``.
/// :meth:`to_dict` gives what ``strider simple cycle --json`` prints, bit for bit.
#[pyclass(module = "strider._strider", frozen)]
#[derive(Clone)]
pub struct LimitCycle {
    pub c: RsCycle,
    pub walker: RsWalker,
}

#[pymethods]
impl LimitCycle {
    #[getter]
    fn x_star<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec1(py, &self.c.x_star)
    }
    #[getter]
    fn u_star<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec1(py, &self.c.u_star)
    }
    #[getter(A)]
    fn a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat(py, &self.c.a)
    }
    #[getter(B)]
    fn b<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat(py, &self.c.b)
    }
    #[getter]
    fn eigenvalues<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<numpy::Complex64>> {
        complex(py, &self.c.eig)
    }
    /// The eigenvalue that decides open-loop stability (complex).
    #[getter]
    fn lambda_(&self) -> numpy::Complex64 {
        numpy::Complex64::new(self.c.lambda.0, self.c.lambda.1)
    }
    #[getter]
    fn step_time(&self) -> f64 {
        self.c.step_time
    }
    #[getter]
    fn step_length(&self) -> f64 {
        self.c.step_length
    }
    #[getter]
    fn step_width(&self) -> f64 {
        self.c.step_width
    }
    #[getter]
    fn speed(&self) -> f64 {
        self.c.speed
    }
    #[getter]
    fn pushoff_rate(&self) -> f64 {
        self.c.pushoff_rate
    }
    #[getter]
    fn energy_loss(&self) -> f64 {
        self.c.energy_loss
    }
    #[getter]
    fn energy(&self) -> f64 {
        self.c.energy
    }
    #[getter]
    fn min_leg_force(&self) -> f64 {
        self.c.min_leg_force
    }
    #[getter]
    fn max_leg_force(&self) -> f64 {
        self.c.max_leg_force
    }
    #[getter]
    fn midstance_splay_rate(&self) -> f64 {
        self.c.midstance_splay_rate
    }
    #[getter]
    fn residual(&self) -> f64 {
        self.c.residual
    }
    /// The walker the cycle belongs to.
    #[getter]
    fn walker(&self) -> SimpleWalker {
        SimpleWalker { w: self.walker }
    }

    /// The cycle as the CLI's JSON object (``strider simple cycle --json``), as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.c)
    }

    fn __repr__(&self) -> String {
        let c = &self.c;
        format!(
            "LimitCycle(u_star={:?}, x_star={:?}, step_time={}, speed={}, lambda={:?})",
            c.u_star, c.x_star, c.step_time, c.speed, c.lambda
        )
    }
}

// ------------------------------------------------------------------------------- designs

/// A state-feedback design ``u = u* - K (x - x*)`` about one cycle (pole placement or
/// LQR on the controllable part; the energy's eigenvalue 1 is uncontrollable and reported).
/// ``K`` (2x4), ``x_star``, ``u_star``, ``closed_loop_eigenvalues`` (complex, of ``A - B
/// K``), ``method``; :meth:`to_dict` is ``strider simple design --json``.
#[pyclass(module = "strider._strider", frozen)]
#[derive(Clone)]
pub struct Design {
    pub d: RsDesign,
}

#[pymethods]
impl Design {
    #[getter(K)]
    fn k<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat(py, &self.d.k)
    }
    #[getter]
    fn x_star<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec1(py, &self.d.x_star)
    }
    #[getter]
    fn u_star<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec1(py, &self.d.u_star)
    }
    #[getter]
    fn method(&self) -> String {
        self.d.method.clone()
    }
    #[getter]
    fn closed_loop_eigenvalues<'py>(
        &self,
        py: Python<'py>,
    ) -> Bound<'py, PyArray1<numpy::Complex64>> {
        let ev: Vec<(f64, f64)> = self
            .d
            .closed_loop_eigenvalues
            .iter()
            .map(|e| (e[0], e[1]))
            .collect();
        complex(py, &ev)
    }
    /// The design as the CLI's JSON object (``strider simple design --json``).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.d)
    }
    fn __repr__(&self) -> String {
        format!("Design(method={:?}, K={:?})", self.d.method, self.d.k)
    }
}

/// The family's invariant gradient at `cycle` (the mode no placement moves).
fn grad_of(walker: &SimpleWalker, cycle: &LimitCycle) -> Option<[f64; 4]> {
    Some(strider_simple::invariant_gradient(
        &walker.w,
        &cycle.c.x_star,
        &cycle.c.u_star,
    ))
}

/// Discrete LQR about ``cycle`` with weights ``q`` (state) and ``r`` (input), scalar times
/// identity, on the controllable part; ``walker`` is the controller's model (for the
/// energy check). As ``strider simple design --lqr Q,R``.
#[pyfunction(name = "design_lqr")]
#[pyo3(signature = (walker, cycle, q=1.0, r=1.0))]
fn py_design_lqr(walker: &SimpleWalker, cycle: &LimitCycle, q: f64, r: f64) -> PyResult<Design> {
    let d = design_lqr(&cycle.c, q, r, grad_of(walker, cycle)).map_err(errors::control)?;
    Ok(Design { d })
}

/// Pole placement about ``cycle``: ``poles`` of the controllable part (three, complex
/// ones with their conjugate; default 0.1, 0, -0.1). As ``strider simple design --poles``.
#[pyfunction(name = "design_poles")]
#[pyo3(signature = (walker, cycle, poles=None))]
fn py_design_poles(
    walker: &SimpleWalker,
    cycle: &LimitCycle,
    poles: Option<Vec<numpy::Complex64>>,
) -> PyResult<Design> {
    let poles: Vec<(f64, f64)> = poles.map_or(vec![(0.1, 0.0), (0.0, 0.0), (-0.1, 0.0)], |p| {
        p.iter().map(|c| (c.re, c.im)).collect()
    });
    let d = design_poles(&cycle.c, &poles, grad_of(walker, cycle)).map_err(errors::control)?;
    Ok(Design { d })
}

// ------------------------------------------------------------------------------- controllers

/// A built-in foot-placement controller of the simple walker (thesis ch. 3 and beyond).
///
/// Made by the static constructors: :meth:`open` (``u = u*``), :meth:`feedback` (a
/// :class:`Design`), :meth:`lqr` / :meth:`pole` (design and feedback in one), :meth:`symmetry`
/// (model-predictive: the next mid-stance passes with ``phi_splay_dot = 0``) and
/// :meth:`symmetry_linear` (``u2 = phi_splay + c sqrt(l/g) phi_splay_dot(mid-stance)``).
/// Any Python callable ``f(x) -> u`` can be used by :func:`walk` instead.
#[pyclass(module = "strider._strider", frozen)]
#[derive(Clone)]
pub struct Controller {
    pub c: AnyController,
    pub design: Option<RsDesign>,
    /// The cycle it was made about (open, pole, LQR): a walk's default start.
    pub cycle: Option<RsCycle>,
}

#[pymethods]
impl Controller {
    /// Open loop: ``u = cycle.u_star`` at every step.
    #[staticmethod]
    fn open(cycle: &LimitCycle) -> Self {
        Controller {
            c: AnyController::Open(OpenLoop { u: cycle.c.u_star }),
            design: None,
            cycle: Some(cycle.c),
        }
    }

    /// State feedback ``u = u* - K (x - x*)`` of a design (placements clamped to +-1.5 rad).
    #[staticmethod]
    fn feedback(design: &Design) -> Self {
        Controller {
            c: AnyController::Feedback(StateFeedback::from_design(&design.d)),
            design: Some(design.d.clone()),
            cycle: None,
        }
    }

    /// LQR feedback designed about ``cycle`` on ``walker`` (see :func:`design_lqr`).
    #[staticmethod]
    #[pyo3(signature = (walker, cycle, q=1.0, r=1.0))]
    fn lqr(walker: &SimpleWalker, cycle: &LimitCycle, q: f64, r: f64) -> PyResult<Self> {
        Ok(Controller {
            cycle: Some(cycle.c),
            ..Self::feedback(&py_design_lqr(walker, cycle, q, r)?)
        })
    }

    /// Pole-placement feedback about ``cycle`` on ``walker`` (see :func:`design_poles`).
    #[staticmethod]
    #[pyo3(signature = (walker, cycle, poles=None))]
    fn pole(
        walker: &SimpleWalker,
        cycle: &LimitCycle,
        poles: Option<Vec<numpy::Complex64>>,
    ) -> PyResult<Self> {
        Ok(Controller {
            cycle: Some(cycle.c),
            ..Self::feedback(&py_design_poles(walker, cycle, poles)?)
        })
    }

    /// The model-predictive symmetry controller: keeps ``u1`` (rad) and solves for ``u2``
    /// so that the next step passes mid-stance with ``phi_splay_dot = 0``, predicting with
    /// ``model`` (which may differ from the plant) at the sweeps' tolerance (rtol 1e-8).
    #[staticmethod]
    fn symmetry(model: &SimpleWalker, u1: f64) -> Self {
        Controller {
            c: AnyController::Symmetry(Symmetry::predictive(
                model.w,
                u1,
                sweep::sweep_stride_options(),
            )),
            design: None,
            cycle: None,
        }
    }

    /// The linear symmetry rule ``u2 = phi_splay + gain sqrt(l/g) phi_splay_dot(mid-stance)``
    /// with ``u1`` (rad) fixed; ``gain`` dimensionless, > 0 (default 3.5).
    #[staticmethod]
    #[pyo3(signature = (model, u1, gain=DEFAULT_LINEAR_GAIN))]
    fn symmetry_linear(model: &SimpleWalker, u1: f64, gain: f64) -> PyResult<Self> {
        if !(gain.is_finite() && gain > 0.0) {
            return Err(invalid(format!(
                "invalid gain {gain}: expected a finite dimensionless gain > 0"
            )));
        }
        Ok(Controller {
            c: AnyController::Symmetry(Symmetry::linear(model.w, u1, gain)),
            design: None,
            cycle: None,
        })
    }

    /// The controller's name (``open``, ``pole``, ``lqr``, ``symmetry``, ``symmetry-linear``).
    #[getter]
    fn name(&self) -> String {
        self.c.name()
    }

    /// Whether it decides at mid-stance.
    #[getter]
    fn needs_midstance(&self) -> bool {
        self.c.needs_midstance()
    }

    /// The design behind a pole/LQR controller (None otherwise).
    #[getter]
    fn design(&self) -> Option<Design> {
        self.design.clone().map(|d| Design { d })
    }

    /// The placement for the step that starts at ``x`` (mid-stance state ``midstance`` for
    /// the controllers that need it). A fresh copy decides, so no warm start carries over.
    #[pyo3(signature = (x, midstance=None, k=0))]
    fn foot_placement<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        midstance: Option<&Bound<'py, PyAny>>,
        k: usize,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x = fixed::<4>("x", x)?;
        let mid = midstance.map(|m| fixed::<4>("midstance", m)).transpose()?;
        let mut c = self.c.clone();
        let u = c.foot_placement(&Measurement {
            k,
            x_start: x,
            midstance: mid,
            yaw: 0.0,
        });
        Ok(vec1(py, &u))
    }

    fn __repr__(&self) -> String {
        format!("Controller({})", self.c.name())
    }
}

/// A Python callable as a foot-placement controller: `f(x)` (or `f(x, midstance)` when the
/// callable has a true `needs_midstance` attribute) returns `u`. The first error (raised
/// by the callable, or a bad return value) is kept and re-raised after the walk; from then
/// on the placement is NaN-free but absurd (`u1 = 1.5`), so the walk falls at once.
struct Callback {
    f: Py<PyAny>,
    midstance: bool,
    error: Option<PyErr>,
}

impl strider_control::Controller for Callback {
    fn name(&self) -> String {
        "python".into()
    }
    fn needs_midstance(&self) -> bool {
        self.midstance
    }
    fn foot_placement(&mut self, m: &Measurement) -> [f64; 2] {
        if self.error.is_some() {
            return [1.5, 0.0];
        }
        let r = Python::attach(|py| -> PyResult<[f64; 2]> {
            let x = vec1(py, &m.x_start);
            let out = if self.midstance {
                let mid = m.midstance.map(|s| vec1(py, &s));
                self.f.bind(py).call1((x, mid))?
            } else {
                self.f.bind(py).call1((x,))?
            };
            let u = fixed::<2>("the controller's return value", &out)?;
            if !u.iter().all(|v| v.is_finite()) {
                return Err(invalid(format!(
                    "the controller returned u = {u:?}; accepted: two finite angles (rad)"
                )));
            }
            Ok(u)
        });
        match r {
            Ok(u) => u,
            Err(e) => {
                self.error = Some(e);
                [1.5, 0.0]
            }
        }
    }
}

// ------------------------------------------------------------------------------- walks

/// A controlled walk's outcome and its per-step table.
///
/// ``steps_taken``, ``fall`` (a :class:`Fall` or None), ``final_state`` (the next step's
/// start, or the state at the fall), ``time`` (s), ``controller`` (its name) and
/// ``steps``: a dict of arrays with one row per completed step: ``k``, ``t_start`` (s),
/// ``x_start`` (n, 4), ``u`` (n, 2) the placement applied, ``step_time`` (s), ``x_minus``,
/// ``x_plus`` (n, 4), ``midstance_splay_rate`` (rad/s; NaN where mid-stance was not
/// reached), ``stance_foot`` (n, 3) world position of the stance foot (m), ``stance_left``
/// (bool), ``energy`` (J). :meth:`to_dict` is ``strider simple walk --json``.
#[pyclass(module = "strider._strider", frozen)]
pub struct WalkResult {
    #[pyo3(get)]
    steps_taken: usize,
    #[pyo3(get)]
    fall: Option<Fall>,
    final_state: [f64; 4],
    #[pyo3(get)]
    time: f64,
    #[pyo3(get)]
    controller: String,
    design: Option<RsDesign>,
    rows: Vec<strider_control::StepInfo>,
    energy: Vec<f64>,
    outcome: strider_control::RunOutcome,
}

#[pymethods]
impl WalkResult {
    #[getter]
    fn final_state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec1(py, &self.final_state)
    }

    /// The per-step table as a dict of NumPy arrays (see the class docs).
    #[getter]
    fn steps<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let n = self.rows.len();
        let d = PyDict::new(py);
        let col = |f: &dyn Fn(&strider_control::StepInfo) -> f64| -> Vec<f64> {
            self.rows.iter().map(f).collect()
        };
        let block = |f: &dyn Fn(&strider_control::StepInfo) -> Vec<f64>, w: usize| {
            let v: Vec<f64> = self.rows.iter().flat_map(f).collect();
            PyArray1::from_vec(py, v).reshape([n, w])
        };
        d.set_item(
            "k",
            PyArray1::from_vec(py, self.rows.iter().map(|r| r.k as u64).collect()),
        )?;
        d.set_item("t_start", PyArray1::from_vec(py, col(&|r| r.t_start)))?;
        d.set_item("x_start", block(&|r| r.x_start.to_vec(), 4)?)?;
        d.set_item("u", block(&|r| r.u.to_vec(), 2)?)?;
        d.set_item("step_time", PyArray1::from_vec(py, col(&|r| r.step_time)))?;
        d.set_item("x_minus", block(&|r| r.x_minus.to_vec(), 4)?)?;
        d.set_item("x_plus", block(&|r| r.x_plus.to_vec(), 4)?)?;
        d.set_item(
            "midstance_splay_rate",
            PyArray1::from_vec(py, col(&|r| r.midstance.map_or(f64::NAN, |m| m[3]))),
        )?;
        d.set_item("stance_foot", block(&|r| r.world.stance_foot.to_vec(), 3)?)?;
        d.set_item(
            "stance_left",
            PyArray1::from_vec(py, self.rows.iter().map(|r| r.world.stance_left).collect()),
        )?;
        d.set_item("energy", PyArray1::from_vec(py, self.energy.clone()))?;
        Ok(d)
    }

    /// The walk as the CLI's JSON summary (``strider simple walk --json``), as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let mids: Vec<f64> = self
            .rows
            .iter()
            .map(|r| r.midstance.map_or(f64::NAN, |m| m[3]))
            .collect();
        // serde_json writes NaN as null, as the CLI does.
        let summary = strider_control::study::WalkSummary::of(
            &self.outcome,
            &mids,
            &self.controller,
            self.design.as_ref(),
        );
        to_py(py, &summary)
    }

    fn __repr__(&self) -> String {
        format!(
            "WalkResult(controller={:?}, steps_taken={}, time={}, fall={})",
            self.controller,
            self.steps_taken,
            self.time,
            self.fall.as_ref().map_or("None".into(), |f| f.__repr__())
        )
    }
}

fn parse_push(p: (f64, f64, f64)) -> PyResult<strider_control::Push> {
    let (step, phase, dv) = p;
    if !(step >= 0.0 && step.fract() == 0.0 && (0.0..1.0).contains(&phase) && dv.is_finite()) {
        return Err(invalid(format!(
            "push = {p:?}: expected (STEP, PHASE, DV) with STEP a whole number >= 0, PHASE in [0, 1) and DV a finite velocity (m/s)"
        )));
    }
    Ok(strider_control::Push {
        step: step as usize,
        phase,
        dv,
    })
}

/// Walks the simple walker ``steps`` steps under ``controller``, with disturbances.
///
/// ``controller``: a :class:`Controller`, or a Python callable ``f(x) -> u`` called once
/// per step with the post-impact state ``x`` (4,) and returning the placement ``u`` (2,)
/// that ends the step (with a true ``needs_midstance`` attribute it is called as ``f(x,
/// midstance)``, ``midstance`` the state at ``phi_hip = 0`` or None). ``start``: a
/// :class:`LimitCycle` (its ``x_star``; push phases refer to its step time) or a state
/// (4,); default: the cycle an open, pole or LQR controller was made about. ``perturb``: ``(d phi_hip_dot, d phi_splay_dot)`` added to the start (rad/s).
/// ``noise``: sigma of the noise on both rates after every impact (rad/s) and on both
/// placement angles (rad); ``floor_noise``: sigma of the floor height under each new foot
/// (m); ``seed``: their seed (ChaCha8); ``push``: ``(step, phase, dv)``, a sideways hip
/// velocity change ``dv`` (m/s, > 0 toward the stance foot's side) at ``phase`` of the
/// cycle's step time in step ``step``. With the same inputs the result equals ``strider
/// simple walk ... --json`` bit for bit. A fall is an outcome (``result.fall``).
#[pyfunction]
#[pyo3(signature = (walker, controller, steps=20, *, start=None, perturb=None, noise=0.0, floor_noise=0.0, seed=0, push=None, nominal_step_time=None))]
#[allow(clippy::too_many_arguments)]
fn walk(
    py: Python<'_>,
    walker: &SimpleWalker,
    controller: &Bound<'_, PyAny>,
    steps: usize,
    start: Option<&Bound<'_, PyAny>>,
    perturb: Option<(f64, f64)>,
    noise: f64,
    floor_noise: f64,
    seed: u64,
    push: Option<(f64, f64, f64)>,
    nominal_step_time: Option<f64>,
) -> PyResult<WalkResult> {
    if steps > MAX_WALK_STEPS {
        return Err(invalid(format!(
            "steps = {steps}; accepted: at most {MAX_WALK_STEPS} (the per-step table is kept in memory)"
        )));
    }
    for (name, v) in [("noise", noise), ("floor_noise", floor_noise)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(invalid(format!(
                "invalid {name} {v}: expected a sigma >= 0"
            )));
        }
    }
    let builtin = controller.extract::<PyRef<'_, Controller>>().ok();
    // The start: a cycle (its x* and step time) or a state.
    let (mut x0, cycle_t) = match start {
        Some(s) => match s.extract::<PyRef<'_, LimitCycle>>() {
            Ok(c) => (c.c.x_star, Some(c.c.step_time)),
            Err(_) => (fixed::<4>("start", s)?, None),
        },
        None => match builtin.as_ref().and_then(|c| c.cycle.as_ref()) {
            Some(c) => (c.x_star, Some(c.step_time)),
            None => {
                return Err(invalid(
                    "give start= (a LimitCycle or a state (4,)): this controller was not made about a cycle",
                ))
            }
        },
    };
    if let Some((dh, ds)) = perturb {
        x0[1] += dh;
        x0[3] += ds;
    }
    check_state(&x0).map_err(errors::simple)?;
    let nominal = nominal_step_time
        .or(cycle_t)
        .unwrap_or(strider_control::SimOptions::default().nominal_step_time);
    if !(nominal.is_finite() && nominal > 0.0) {
        return Err(invalid(format!(
            "invalid nominal_step_time {nominal}: expected a time > 0 s"
        )));
    }
    let opts = strider_control::SimOptions {
        measure_midstance: true,
        nominal_step_time: nominal,
        ..Default::default()
    };
    let dist = strider_control::Disturbances {
        push: push.map(parse_push).transpose()?,
        state_noise: noise,
        placement_noise: noise,
        floor_noise,
        seed,
    };
    let w = walker.w;
    let mut rows = Vec::new();
    let (outcome, name, design) = match builtin {
        Some(c) => {
            let mut ctrl = c.c.clone();
            let o = py.detach(|| {
                strider_control::simulate(
                    &w,
                    &x0,
                    steps,
                    &mut ctrl,
                    &dist,
                    &opts,
                    &mut |r| rows.push(*r),
                    None,
                )
            });
            (o, ctrl.name(), c.design.clone())
        }
        None => {
            if !controller.is_callable() {
                return Err(invalid(
                    "controller is neither a strider.Controller nor a callable f(x) -> u",
                ));
            }
            let midstance = controller
                .getattr_opt("needs_midstance")?
                .map(|a| a.is_truthy())
                .transpose()?
                .unwrap_or(false);
            let mut cb = Callback {
                f: controller.clone().unbind(),
                midstance,
                error: None,
            };
            let o = strider_control::simulate(
                &w,
                &x0,
                steps,
                &mut cb,
                &dist,
                &opts,
                &mut |r| rows.push(*r),
                None,
            );
            if let Some(e) = cb.error {
                return Err(e);
            }
            (o, "python".to_string(), None)
        }
    };
    let energy = rows.iter().map(|r| w.energy(&r.x_start)).collect();
    Ok(WalkResult {
        steps_taken: outcome.steps_taken,
        fall: outcome.fell.as_ref().map(|f| Fall {
            reason: f.reason.clone(),
            description: f.description.clone(),
            t: f.time,
            step: Some(f.step),
            x: Some(outcome.final_state.to_vec()),
        }),
        final_state: outcome.final_state,
        time: outcome.time,
        controller: name,
        design,
        rows,
        energy,
        outcome,
    })
}

/// The stability region of ``controller`` about ``cycle``: a ``grid`` x ``grid`` map of
/// initial disturbances ``(d phi_hip_dot, d phi_splay_dot)`` in ``[-range[0], range[0]] x
/// [-range[1], range[1]]`` (rad/s), each walked ``steps`` steps, in parallel with the GIL
/// released (as ``strider simple region``, whose CSV holds the same cells).
///
/// Returns a dict of NumPy arrays: ``dh`` (grid,), ``ds`` (grid,), and indexed ``[iy, ix]``
/// (row = ``ds``): ``outcome`` (0 fell, 1 walks, 2 settles), ``steps_taken``,
/// ``converged``, ``last_change``, ``strides``, ``fell`` (fall tags, "" if it walked); and
/// ``settled_fraction``. Grid: 2 ..= 2001 per axis.
#[pyfunction]
#[pyo3(signature = (walker, cycle, controller, *, grid=101, steps=50, range=(0.6, 0.6), threads=None))]
#[allow(clippy::too_many_arguments)]
fn region<'py>(
    py: Python<'py>,
    walker: &SimpleWalker,
    cycle: &LimitCycle,
    controller: &Bound<'py, PyAny>,
    grid: usize,
    steps: usize,
    range: (f64, f64),
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let ctrl = controller
        .extract::<PyRef<'_, Controller>>()
        .map_err(|_| {
            invalid("region needs a strider.Controller (a Python callable cannot run in parallel without the GIL)")
        })?
        .c
        .clone();
    if !(2..=MAX_REGION_GRID).contains(&grid) {
        return Err(invalid(format!(
            "grid = {grid}; accepted: 2 ..= {MAX_REGION_GRID} points per axis"
        )));
    }
    if steps > MAX_WALK_STEPS {
        return Err(invalid(format!(
            "steps = {steps}; accepted: at most {MAX_WALK_STEPS}"
        )));
    }
    for (name, v) in [("DH", range.0), ("DS", range.1)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(invalid(format!(
                "invalid range {name} = {v}: expected a half-width > 0 rad/s"
            )));
        }
    }
    let spec = RegionSpec {
        grid,
        dh: (-range.0, range.0),
        ds: (-range.1, range.1),
        steps,
    };
    let (w, c) = (walker.w, cycle.c);
    let cells = py
        .detach(|| {
            with_threads(threads, || {
                sweep::stability_region(&w, &c, &ctrl, &spec, None, &sweep::no_progress)
            })
        })?
        .map_err(errors::control)?;
    let cells: Vec<_> = cells.into_iter().flatten().collect();
    let n = grid;
    let d = PyDict::new(py);
    let lin = |r: (f64, f64), i: usize| r.0 + (r.1 - r.0) * i as f64 / (n - 1) as f64;
    d.set_item(
        "dh",
        PyArray1::from_vec(py, (0..n).map(|i| lin(spec.dh, i)).collect()),
    )?;
    d.set_item(
        "ds",
        PyArray1::from_vec(py, (0..n).map(|i| lin(spec.ds, i)).collect()),
    )?;
    let grid2 = |v: Vec<f64>| PyArray1::from_vec(py, v).reshape([n, n]);
    d.set_item(
        "outcome",
        grid2(cells.iter().map(|c| c.outcome.class()).collect())?,
    )?;
    d.set_item(
        "steps_taken",
        PyArray1::from_vec(
            py,
            cells.iter().map(|c| c.outcome.steps_taken as u64).collect(),
        )
        .reshape([n, n])?,
    )?;
    d.set_item(
        "strides",
        PyArray1::from_vec(py, cells.iter().map(|c| c.outcome.strides as u64).collect())
            .reshape([n, n])?,
    )?;
    d.set_item(
        "converged",
        PyArray1::from_vec(py, cells.iter().map(|c| c.outcome.converged).collect())
            .reshape([n, n])?,
    )?;
    d.set_item(
        "last_change",
        grid2(cells.iter().map(|c| c.outcome.last_change).collect())?,
    )?;
    let fell: Vec<&str> = cells.iter().map(|c| c.outcome.fell.as_str()).collect();
    d.set_item(
        "fell",
        py.import("numpy")?
            .call_method1("array", (fell,))?
            .call_method1("reshape", ((n, n),))?,
    )?;
    d.set_item(
        "settled_fraction",
        cells.iter().filter(|c| c.outcome.converged).count() as f64 / (n * n) as f64,
    )?;
    d.set_item("controller", ctrl.name())?;
    Ok(d)
}

/// Benchmark support: ``n`` strides from ``(x, u)`` in a Rust loop (no Python in between)
/// and the wall time (s) they took, to set beside the Python per-call cost in one run.
#[pyfunction(name = "_bench_rust_strides")]
#[pyo3(signature = (walker, x, u, n, *, rtol=None, atol=None))]
fn bench_rust_strides(
    py: Python<'_>,
    walker: &SimpleWalker,
    x: &Bound<'_, PyAny>,
    u: &Bound<'_, PyAny>,
    n: usize,
    rtol: Option<f64>,
    atol: Option<f64>,
) -> PyResult<f64> {
    let (x, u) = (fixed::<4>("x", x)?, fixed::<2>("u", u)?);
    check_xu(&x, &u)?;
    let opts = stride_options(rtol, atol)?;
    let w = walker.w;
    Ok(py.detach(|| {
        let t0 = std::time::Instant::now();
        for _ in 0..n {
            let r = stride(
                &w,
                std::hint::black_box(&x),
                std::hint::black_box(&u),
                &opts,
            );
            std::hint::black_box(&r);
        }
        t0.elapsed().as_secs_f64()
    }))
}
