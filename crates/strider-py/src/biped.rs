//! The 8-DOF biped (thesis ch. 2): the model and its rigid-body algorithms, and the
//! simulation on the compliant floor with a Python torque callback at a fixed control rate.
//!
//! Conventions (those of `strider_biped`, stated once in its crate docs): `nq = 15`, `nv =
//! 14`; `q = [torso position (world, m); torso quaternion x, y, z, w; 8 joint angles]`, `v =
//! [torso linear velocity (torso frame); torso angular velocity (torso frame); 8 joint
//! rates]`; joints left hip, splay, knee, ankle, then right; hip > 0 swings the leg
//! backward, splay > 0 outward, knee > 0 flexion, ankle > 0 toes down.

use std::ops::ControlFlow;

use nalgebra::{DVector, Vector3};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use strider_biped::export::Format;
use strider_biped::scenarios::Scenario;
use strider_biped::sim::{Probe, SimEnd, Supervisor};
use strider_biped::{
    Biped as RsBiped, BipedConfig, Mode, SimulationOptions, Workspace, BODY_NAMES, JOINT_NAMES, NQ,
    NV,
};
use strider_multibody::{aba, crba, nonlinear_effects, rnea, Data};

use crate::arrays::{from_py, rows, to_py, vec1, vector};
use crate::errors::{self, invalid};
use crate::outcome::Fall;

/// Largest number of samples one `advance(..., record=True)` keeps.
pub const MAX_RECORD: usize = 10_000_000;
/// Highest torque-callback rate (Hz).
pub const MAX_RATE: f64 = 1e6;

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Biped>()?;
    m.add_class::<Simulation>()?;
    m.add_class::<SimOutcome>()?;
    m.add("NQ", NQ)?;
    m.add("NV", NV)?;
    m.add("JOINT_NAMES", JOINT_NAMES.to_vec())?;
    m.add("BODY_NAMES", BODY_NAMES.to_vec())?;
    Ok(())
}

fn scenario(name: &str) -> PyResult<Scenario> {
    match name {
        "drop" => Ok(Scenario::Drop),
        "stand" => Ok(Scenario::Stand),
        "passive-fall" | "passive_fall" => Ok(Scenario::PassiveFall),
        _ => Err(invalid(format!(
            "scenario = {name:?}; accepted: \"drop\", \"stand\", \"passive-fall\""
        ))),
    }
}

fn dvec(name: &str, obj: &Bound<'_, PyAny>, len: usize) -> PyResult<DVector<f64>> {
    let v = vector(name, obj)?;
    if v.len() != len {
        return Err(invalid(format!(
            "{name} has {} entries; accepted: exactly {len}",
            v.len()
        )));
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(invalid(format!("{name}[{i}] = {}; accepted: finite", v[i])));
    }
    Ok(DVector::from_vec(v))
}

/// Simulation options from an optional dict (missing keys: the defaults), validated.
fn sim_options(options: Option<&Bound<'_, PyAny>>) -> PyResult<SimulationOptions> {
    let o: SimulationOptions = match options {
        Some(d) => from_py("options", d)?,
        None => SimulationOptions::default(),
    };
    o.validate().map_err(errors::biped)?;
    Ok(o)
}

fn model_err(e: strider_multibody::ModelError) -> PyErr {
    invalid(e.to_string())
}

/// The 8-DOF biped of thesis ch. 2: torso with a free-flyer joint, per leg hip (pitch),
/// splay (roll), knee and ankle, ellipsoid feet on a compliant floor.
///
/// ``Biped()`` is the model note's default; :meth:`from_toml` reads a configuration
/// (missing fields take the defaults), as ``strider biped ... --config FILE``.
/// Coordinates: ``q`` (15) = torso position (world, m), torso quaternion (x, y, z, w), 8
/// joint angles (rad); ``v`` (14) = torso linear then angular velocity (torso frame), 8
/// joint rates; joints in :data:`JOINT_NAMES` order (left hip, splay, knee, ankle, then
/// right). Signs: hip > 0 swings the leg backward, splay > 0 outward, knee > 0 flexion,
/// ankle > 0 toes down.
#[pyclass(module = "strider._strider", frozen, from_py_object)]
#[derive(Clone)]
pub struct Biped {
    pub b: RsBiped,
}

impl Biped {
    fn data(&self) -> Data {
        Data::new(&self.b.model)
    }
}

#[pymethods]
impl Biped {
    #[new]
    fn new() -> PyResult<Self> {
        Ok(Biped {
            b: RsBiped::new(BipedConfig::default()).map_err(errors::biped)?,
        })
    }

    /// A biped from a TOML configuration (the text; missing fields take the defaults).
    /// Raises ``InvalidInput`` with the CLI's message for a bad value.
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        let c = BipedConfig::from_toml(text).map_err(errors::biped)?;
        Ok(Biped {
            b: RsBiped::new(c).map_err(errors::biped)?,
        })
    }

    /// The configuration as TOML text (every field).
    fn to_toml(&self) -> String {
        self.b.config.to_toml()
    }

    /// The configuration as a dict.
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.b.config)
    }

    #[getter]
    fn nq(&self) -> usize {
        self.b.model.nq
    }
    #[getter]
    fn nv(&self) -> usize {
        self.b.model.nv
    }
    /// Total mass (kg).
    #[getter]
    fn total_mass(&self) -> f64 {
        self.b.model.total_mass()
    }
    /// Hip height when standing upright on a rigid floor (m).
    #[getter]
    fn standing_hip_height(&self) -> f64 {
        self.b.config.standing_hip_height()
    }

    /// The model as URDF or MJCF text (``format`` = "urdf" | "mjcf").
    fn export(&self, format: &str) -> PyResult<String> {
        let f = match format {
            "urdf" => Format::Urdf,
            "mjcf" => Format::Mjcf,
            _ => {
                return Err(invalid(format!(
                    "format = {format:?}; accepted: \"urdf\", \"mjcf\""
                )))
            }
        };
        Ok(self.b.export(f))
    }

    /// Upright standing configuration (15) with the feet at ``penetration`` (m) in a flat
    /// floor.
    #[pyo3(signature = (penetration=0.0))]
    fn standing_q<'py>(&self, py: Python<'py>, penetration: f64) -> Bound<'py, PyArray1<f64>> {
        vec1(py, self.b.standing_q(penetration).as_slice())
    }

    /// Forward dynamics ``dv/dt`` (14) with the floor and every submodel off (articulated-body
    /// algorithm). ``tau``: the 8 joint torques (N m; as ``strider biped aba``, bit for bit)
    /// or 14 generalized forces (the first 6 a body-frame wrench [force; torque] on the
    /// torso, normally zero). ``dv/dt`` starts with the torso's body-frame spatial
    /// acceleration (linear first), then the joint accelerations (rad/s^2).
    fn aba<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = dvec("q", q, NQ)?;
        let v = dvec("v", v, NV)?;
        RsBiped::check_state(q.as_slice(), v.as_slice()).map_err(errors::biped)?;
        let t = vector("tau", tau)?;
        if let Some(i) = t.iter().position(|x| !x.is_finite()) {
            return Err(invalid(format!(
                "tau[{i}] = {}; accepted: finite (N m)",
                t[i]
            )));
        }
        match t.len() {
            8 => {
                let mut ws = Workspace::new(&self.b);
                let qdd = self
                    .b
                    .free_dynamics(&mut ws, q.as_slice(), v.as_slice(), &t)
                    .map_err(errors::biped)?;
                Ok(vec1(py, qdd.as_slice()))
            }
            NV => {
                let mut data = self.data();
                let qdd = aba(&self.b.model, &mut data, &q, &v, &DVector::from_vec(t), &[])
                    .map_err(model_err)?;
                Ok(vec1(py, qdd.as_slice()))
            }
            n => Err(invalid(format!(
                "tau has {n} entries; accepted: 8 joint torques or {NV} generalized forces"
            ))),
        }
    }

    /// Inverse dynamics (recursive Newton-Euler): the generalized forces (14) that give
    /// accelerations ``a`` (14) at ``(q, v)`` with the floor off; the first 6 are the
    /// body-frame wrench [force; torque] the free-flyer joint must supply.
    fn rnea<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        a: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = dvec("q", q, NQ)?;
        let v = dvec("v", v, NV)?;
        let a = dvec("a", a, NV)?;
        RsBiped::check_state(q.as_slice(), v.as_slice()).map_err(errors::biped)?;
        let mut data = self.data();
        let tau = rnea(&self.b.model, &mut data, &q, &v, &a, &[]).map_err(model_err)?;
        Ok(vec1(py, tau.as_slice()))
    }

    /// Nonlinear effects ``h(q, v) = C(q, v) v + g(q)`` (14), so that ``M dv/dt + h = tau``.
    fn nonlinear_effects<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = dvec("q", q, NQ)?;
        let v = dvec("v", v, NV)?;
        RsBiped::check_state(q.as_slice(), v.as_slice()).map_err(errors::biped)?;
        let mut data = self.data();
        let h = nonlinear_effects(&self.b.model, &mut data, &q, &v, &[]).map_err(model_err)?;
        Ok(vec1(py, h.as_slice()))
    }

    /// The joint-space inertia matrix ``M(q)`` (14 x 14, symmetric; composite rigid-body
    /// algorithm).
    fn crba<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = dvec("q", q, NQ)?;
        RsBiped::check_state(q.as_slice(), &[0.0; NV]).map_err(errors::biped)?;
        let mut data = self.data();
        let m = crba(&self.b.model, &mut data, &q).map_err(model_err)?;
        // nalgebra is column-major; M is symmetric but copy row by row all the same.
        let m_rows: Vec<Vec<f64>> = (0..NV)
            .map(|i| (0..NV).map(|j| m[(i, j)]).collect())
            .collect();
        rows(py, &m_rows)
    }

    /// The start of a ready-made scenario (``"drop"``, ``"stand"``, ``"passive-fall"``):
    /// ``(q, v, mode)`` with ``mode`` a dict (drives, knee locks, floor switches, aligner).
    fn scenario<'py>(&self, py: Python<'py>, name: &str) -> PyResult<StateAndMode<'py>> {
        let (q, v, mode) = self.b.scenario(scenario(name)?);
        Ok((vec1(py, &q), vec1(py, &v), to_py(py, &mode)?))
    }

    /// Runs a ready-made scenario as ``strider biped simulate --scenario NAME --json`` and
    /// returns its summary dict (equal to the CLI's JSON).
    #[pyo3(signature = (name, duration=None, sample_dt=1e-3))]
    fn simulate_scenario<'py>(
        &self,
        py: Python<'py>,
        name: &str,
        duration: Option<f64>,
        sample_dt: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let s = scenario(name)?;
        if !(sample_dt.is_finite() && sample_dt > 0.0) {
            return Err(invalid(format!(
                "sample_dt = {sample_dt}; accepted: finite and > 0 s"
            )));
        }
        let b = self.b.clone();
        let d = duration.unwrap_or(s.default_duration());
        let settings = SimulationOptions::default().with_sample_dt(sample_dt);
        let summary = py
            .detach(|| {
                strider_biped::scenarios::run_scenario(b, s, d, &settings, |_| {
                    ControlFlow::Continue(())
                })
            })
            .map_err(errors::biped)?;
        to_py(py, &summary)
    }

    fn __repr__(&self) -> String {
        format!(
            "Biped(nq={}, nv={}, total_mass={:.3} kg)",
            self.b.model.nq,
            self.b.model.nv,
            self.b.model.total_mass()
        )
    }
}

/// `(q, v, mode)` of a scenario's start.
type StateAndMode<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyAny>,
);

/// Joint torques held constant between control instants (zero-order hold).
struct Held {
    tau: [f64; 8],
}

impl Supervisor for Held {
    fn torques(&self, _probe: &Probe, tau: &mut [f64; 8]) {
        *tau = self.tau;
    }
}

/// The result of :meth:`Simulation.advance`: ``t`` (s) where it stopped, ``fall`` (a
/// :class:`Fall` if the biped fell, else None), ``numerical_failure`` (a :class:`Fall`
/// tagged ``numerical`` if the integrator failed, else None), ``reached`` (True if it got
/// to the end time) and ``samples`` (with ``record=True``: a dict of arrays ``t``, ``q`` (n, 15),
/// ``v`` (n, 14), ``normal_force`` (n, 2), ``joint_torques`` (n, 8); else None).
#[pyclass(module = "strider._strider", frozen, get_all)]
pub struct SimOutcome {
    t: f64,
    fall: Option<Fall>,
    numerical_failure: Option<Fall>,
    reached: bool,
    samples: Option<Py<PyDict>>,
}

#[pymethods]
impl SimOutcome {
    fn __repr__(&self) -> String {
        format!(
            "SimOutcome(t={}, reached={}, fall={})",
            self.t,
            if self.reached { "True" } else { "False" },
            self.fall.as_ref().map_or("None".into(), |f| f.__repr__())
        )
    }
}

/// The samples of a run, kept for Python (bounded by the caller's check).
#[derive(Default)]
pub struct Recorder {
    t: Vec<f64>,
    q: Vec<f64>,
    v: Vec<f64>,
    normal: Vec<f64>,
    torques: Vec<f64>,
}

impl Recorder {
    pub fn add(&mut self, s: &strider_biped::sim::Sample) {
        self.t.push(s.t);
        self.q.extend_from_slice(s.q.as_slice());
        self.v.extend_from_slice(s.v.as_slice());
        self.normal.push(s.feet[0].force.normal);
        self.normal.push(s.feet[1].force.normal);
        self.torques.extend_from_slice(&s.joint_torques);
    }
    pub fn into_dict<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let n = self.t.len();
        let d = PyDict::new(py);
        d.set_item("t", PyArray1::from_vec(py, self.t))?;
        d.set_item("q", PyArray1::from_vec(py, self.q).reshape([n, NQ])?)?;
        d.set_item("v", PyArray1::from_vec(py, self.v).reshape([n, NV])?)?;
        d.set_item(
            "normal_force",
            PyArray1::from_vec(py, self.normal).reshape([n, 2])?,
        )?;
        d.set_item(
            "joint_torques",
            PyArray1::from_vec(py, self.torques).reshape([n, 8])?,
        )?;
        Ok(d)
    }
}

/// A running simulation of the biped on its compliant floor (stiff Rosenbrock integrator
/// with located contact, knee-lock and fall events).
///
/// ``Simulation(biped, q, v, mode=None, options=None)`` starts from a state (``mode`` a
/// dict as :attr:`mode`; default: every joint passive, knees unlocked, floors on, aligner
/// off; ``options`` a dict as :attr:`options`, missing keys take the defaults);
/// ``Simulation.from_scenario(biped, "stand")`` from a ready-made scenario. Between calls to
/// :meth:`advance` the state (:attr:`q`, :attr:`v`, :meth:`set_state`), the submodels'
/// :attr:`mode` and the integrator :attr:`options` may be changed.
#[pyclass(module = "strider._strider")]
pub struct Simulation {
    sim: strider_biped::sim::Simulation,
    /// The torques the Python controller returned last and its rate: held until the next
    /// point of the control grid, also across calls to `advance`.
    held: Option<([f64; 8], f64)>,
}

pub fn forces_world(feet: &[strider_biped::FootReport; 2]) -> [[f64; 3]; 2] {
    feet.map(|f| {
        let v: Vector3<f64> = f.force.force();
        [v.x, v.y, v.z]
    })
}

#[pymethods]
impl Simulation {
    #[new]
    #[pyo3(signature = (biped, q, v, *, mode=None, options=None))]
    fn new(
        biped: &Biped,
        q: &Bound<'_, PyAny>,
        v: &Bound<'_, PyAny>,
        mode: Option<&Bound<'_, PyAny>>,
        options: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let q = vector("q", q)?;
        let v = vector("v", v)?;
        let mode: Mode = match mode {
            Some(m) => from_py("mode", m)?,
            None => Mode::default(),
        };
        let settings = sim_options(options)?;
        let sim = strider_biped::sim::Simulation::new(biped.b.clone(), &q, &v, mode, &settings)
            .map_err(errors::biped)?;
        Ok(Simulation { sim, held: None })
    }

    /// A simulation at the start of a ready-made scenario (``"drop"``, ``"stand"``,
    /// ``"passive-fall"``), as ``strider biped simulate --scenario``; ``options`` as in the
    /// constructor.
    #[staticmethod]
    #[pyo3(signature = (biped, name, *, options=None))]
    fn from_scenario(
        biped: &Biped,
        name: &str,
        options: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (q, v, mode) = biped.b.scenario(scenario(name)?);
        let settings = sim_options(options)?;
        let sim = strider_biped::sim::Simulation::new(biped.b.clone(), &q, &v, mode, &settings)
            .map_err(errors::biped)?;
        Ok(Simulation { sim, held: None })
    }

    /// Time (s).
    #[getter]
    fn t(&self) -> f64 {
        self.sim.t
    }
    /// Configuration (15): torso position (world, m), quaternion (x, y, z, w), 8 joints.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec1(py, self.sim.q())
    }
    #[setter]
    fn set_q(&mut self, q: &Bound<'_, PyAny>) -> PyResult<()> {
        let q = vector("q", q)?;
        let v = self.sim.v().to_vec();
        self.set(&q, &v)
    }
    /// Velocity (14): torso linear and angular velocity (torso frame), 8 joint rates.
    #[getter]
    fn v<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec1(py, self.sim.v())
    }
    #[setter]
    fn set_v(&mut self, v: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = vector("v", v)?;
        let q = self.sim.q().to_vec();
        self.set(&q, &v)
    }

    /// Sets the state (checked: lengths, finite, unit quaternion within 1e-6).
    fn set_state(&mut self, q: &Bound<'_, PyAny>, v: &Bound<'_, PyAny>) -> PyResult<()> {
        let (q, v) = (vector("q", q)?, vector("v", v)?);
        self.set(&q, &v)
    }

    /// The submodels' discrete state as a dict: ``drives`` (8, each ``{"kind": "passive"}``,
    /// ``{"kind": "pd", "setpoint": rad, "gains": {"kp", "kd"}}``, ``"balance"`` or
    /// ``"hold"``), ``knee_locks``, ``floors`` and ``aligner`` (``kp`` N m/rad, ``kd`` N m
    /// s/rad). Assign a changed dict to change it.
    #[getter]
    fn mode<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.sim.mode)
    }
    #[setter]
    fn set_mode(&mut self, mode: &Bound<'_, PyAny>) -> PyResult<()> {
        self.sim.mode = from_py("mode", mode)?;
        Ok(())
    }

    /// How the simulation is integrated and sampled, a dict: ``method`` ("auto": RODAS4,
    /// or Radau5 at rtol <= 1e-7 | "rodas4" | "ros34pw2" | "radau5"), ``jacobian``,
    /// ``rtol``, ``atol``, ``max_step`` (s), ``sample_dt`` (s,
    /// spacing of recorded samples), ``restart_with_h_next``. Assign a dict (missing keys
    /// take the defaults) to change it for the following integration.
    #[getter]
    fn options<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, self.sim.options())
    }
    #[setter]
    fn set_options(&mut self, options: &Bound<'_, PyAny>) -> PyResult<()> {
        let settings = sim_options(Some(options))?;
        self.sim.set_options(&settings).map_err(errors::biped)
    }

    /// Spacing of recorded samples (s); the ``sample_dt`` of :attr:`options`.
    #[getter]
    fn sample_dt(&self) -> f64 {
        self.sim.options().sample_dt
    }
    #[setter]
    fn set_sample_dt(&mut self, dt: f64) -> PyResult<()> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(invalid(format!(
                "sample_dt = {dt}; accepted: finite and > 0 s"
            )));
        }
        let settings = self.sim.options().with_sample_dt(dt);
        self.sim.set_options(&settings).map_err(errors::biped)
    }

    /// Torso-centre height (m) below which the biped counts as fallen.
    #[getter]
    fn fall_height(&self) -> f64 {
        self.sim.fall_height
    }
    #[setter]
    fn set_fall_height(&mut self, h: f64) -> PyResult<()> {
        if !h.is_finite() {
            return Err(invalid(format!("fall_height = {h}; accepted: finite (m)")));
        }
        self.sim.fall_height = h;
        Ok(())
    }

    /// The floor's action on each foot now: a dict of arrays, left foot first: ``force``
    /// (2, 3) world force on the foot (N; friction x, y and normal z), ``normal`` (2,),
    /// ``torsion`` (2,) (N m about +z), ``point`` (2, 3) the sole's lowest point (world,
    /// m), ``penetration`` (2,) (m, > 0 in the floor), ``floor_on`` (2,) bool.
    fn contact_forces<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let feet = self.sim.feet();
        let d = PyDict::new(py);
        let f = forces_world(&feet);
        d.set_item("force", rows(py, &[f[0].to_vec(), f[1].to_vec()])?)?;
        d.set_item("normal", vec1(py, &feet.map(|f| f.force.normal)))?;
        d.set_item("torsion", vec1(py, &feet.map(|f| f.force.torsion)))?;
        let pts: Vec<Vec<f64>> = feet
            .iter()
            .map(|f| {
                f.contact
                    .map_or(vec![f64::NAN; 3], |c| c.point.as_slice().to_vec())
            })
            .collect();
        d.set_item("point", rows(py, &pts)?)?;
        d.set_item(
            "penetration",
            vec1(
                py,
                &feet.map(|f| f.contact.map_or(f64::NAN, |c| c.penetration)),
            ),
        )?;
        d.set_item(
            "floor_on",
            PyArray1::from_vec(py, feet.map(|f| f.floor_on).to_vec()),
        )?;
        Ok(d)
    }

    /// Mechanical energy now (J): ``kinetic``, ``potential``, ``floor`` (springs), ``total``.
    fn energy<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let e = self.sim.energy();
        let d = PyDict::new(py);
        d.set_item("kinetic", e.kinetic)?;
        d.set_item("potential", e.potential)?;
        d.set_item("floor", e.floor)?;
        d.set_item("total", e.total())?;
        Ok(d)
    }

    /// Integrator counters so far (dict).
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.sim.stats)
    }

    /// Located events so far (touchdowns, lift-offs, floor switch-ons, knee locks), dicts.
    #[getter]
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.sim.events)
    }

    /// Adds ``dv`` (3, world frame, m/s) to the torso's velocity: a push.
    fn kick_torso(&mut self, dv: [f64; 3]) -> PyResult<()> {
        if !dv.iter().all(|x| x.is_finite()) {
            return Err(invalid(format!("dv = {dv:?}; accepted: finite (m/s)")));
        }
        self.sim.kick_torso(Vector3::from(dv));
        Ok(())
    }

    /// Integrates to ``t_end`` (s) and returns a :class:`SimOutcome`; a fall ends the call
    /// early and is an outcome, not an exception.
    ///
    /// ``controller``: a Python callable ``f(t, q, v, forces) -> tau`` called at ``t``,
    /// ``t + 1/rate``, ... (``rate`` in Hz, default 1 kHz) with the state and the floor's
    /// world forces on the feet (2, 3); its 8 joint torques (N m) are held until the next
    /// call (zero-order hold, as a digital controller) and add to the submodels' torques in
    /// :attr:`mode`. An exception in the callable stops the simulation at that instant and
    /// is re-raised. ``record``: keep every sample (spacing :attr:`sample_dt`) and return
    /// them in ``samples``.
    #[pyo3(signature = (t_end, *, controller=None, rate=1000.0, record=false))]
    fn advance<'py>(
        &mut self,
        py: Python<'py>,
        t_end: f64,
        controller: Option<&Bound<'py, PyAny>>,
        rate: f64,
        record: bool,
    ) -> PyResult<SimOutcome> {
        if !(t_end.is_finite() && t_end >= self.sim.t) {
            return Err(invalid(format!(
                "end time {t_end} s; accepted: finite and >= the current time {} s",
                self.sim.t
            )));
        }
        let dt = self.sim.options().sample_dt;
        if record && (t_end - self.sim.t) / dt > MAX_RECORD as f64 {
            return Err(invalid(format!(
                "record: {:.0} samples of {dt} s; accepted: at most {MAX_RECORD} per call (raise sample_dt or advance in pieces)",
                (t_end - self.sim.t) / dt,
            )));
        }
        let mut rec = record.then(Recorder::default);
        let outcome = match controller {
            None => {
                // No controller: no torques are held any more.
                self.held = None;
                let sim = &mut self.sim;
                let rec = &mut rec;
                py.detach(|| {
                    sim.advance(t_end, |s| {
                        if let Some(r) = rec.as_mut() {
                            r.add(s);
                        }
                        ControlFlow::Continue(())
                    })
                })
                .map_err(errors::biped)?
            }
            Some(f) => {
                if !(rate.is_finite() && rate > 0.0 && rate <= MAX_RATE) {
                    return Err(invalid(format!(
                        "rate = {rate} Hz; accepted: 0 < rate <= {MAX_RATE}"
                    )));
                }
                if !f.is_callable() {
                    return Err(invalid(
                        "controller is not callable: f(t, q, v, forces) -> tau (8)",
                    ));
                }
                self.advance_controlled(py, t_end, f, rate, &mut rec)?
            }
        };
        let samples = match rec {
            Some(r) => Some(r.into_dict(py)?.unbind()),
            None => None,
        };
        Ok(SimOutcome {
            t: self.sim.t,
            reached: matches!(outcome, SimEnd::Reached),
            fall: match &outcome {
                SimEnd::Fell(f) => Some(Fall::biped(f, None)),
                _ => None,
            },
            numerical_failure: match &outcome {
                SimEnd::NumericalFailure(f) => Some(Fall::biped_numerical(f, None)),
                _ => None,
            },
            samples,
        })
    }

    fn __repr__(&self) -> String {
        format!("Simulation(t={})", self.sim.t)
    }
}

impl Simulation {
    fn set(&mut self, q: &[f64], v: &[f64]) -> PyResult<()> {
        RsBiped::check_state(q, v).map_err(errors::biped)?;
        self.sim.y.as_mut_slice()[..NQ].copy_from_slice(q);
        self.sim.y.as_mut_slice()[NQ..].copy_from_slice(v);
        Ok(())
    }

    /// The zero-order-hold loop: call the controller on the control grid, hold its torques
    /// through the simulation up to the next grid point. The grid is `k / rate` from time 0,
    /// so a simulation advanced in pieces keeps its control instants.
    fn advance_controlled(
        &mut self,
        py: Python<'_>,
        t_end: f64,
        f: &Bound<'_, PyAny>,
        rate: f64,
        rec: &mut Option<Recorder>,
    ) -> PyResult<SimEnd> {
        let dt = 1.0 / rate;
        let mut held = Held { tau: [0.0; 8] };
        loop {
            let t = self.sim.t;
            if t >= t_end {
                return Ok(SimEnd::Reached);
            }
            // The grid point at or before t and the next one (a tiny slack absorbs the
            // rounding of k dt).
            let k = (t * rate + 1e-6).floor();
            let on_grid = (t - k * dt).abs() <= 1e-6 * dt;
            let t_next = ((k + 1.0) * dt).min(t_end);
            let tau = match self.held {
                // Between grid points (a previous call ended there): keep holding.
                Some((tau, r)) if r == rate && !on_grid => tau,
                _ => {
                    let feet = self.sim.feet();
                    let forces = forces_world(&feet);
                    let q = vec1(py, self.sim.q());
                    let v = vec1(py, self.sim.v());
                    let fw = rows(py, &[forces[0].to_vec(), forces[1].to_vec()])?;
                    let out = f.call1((t, q, v, fw))?;
                    let tau = crate::arrays::fixed::<8>("the controller's torques", &out)?;
                    if let Some(i) = tau.iter().position(|x| !x.is_finite()) {
                        return Err(invalid(format!(
                            "the controller returned tau[{i}] = {}; accepted: finite (N m)",
                            tau[i]
                        )));
                    }
                    self.held = Some((tau, rate));
                    tau
                }
            };
            held.tau = tau;
            let o = self
                .sim
                .advance_with(t_next, &mut held, |s| {
                    if let Some(r) = rec.as_mut() {
                        r.add(s);
                    }
                    ControlFlow::Continue(())
                })
                .map_err(errors::biped)?;
            match o {
                SimEnd::Reached => continue,
                other => return Ok(other),
            }
        }
    }
}
