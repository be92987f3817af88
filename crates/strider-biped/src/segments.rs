//! A simulation's integration segments, for research tools that compare integrators on
//! exactly the ODE Strider integrates (issue 14: the walks against scipy's Radau, observed
//! orders over a stretch of a walk).
//!
//! Between two located events the mode, the floor switches and the supervisor's own state
//! (phase, setpoints, the aligner) are held, so a simulation is a sequence of smooth
//! segments `y' = f(t, y)` on `[t0, t1]`. [`with_segment_observer`] runs a closure with an
//! observer that is handed every segment as it ends ([`Segment`]: start and end, the mode
//! and the supervisor it was integrated under); [`Segment::system`] evaluates that
//! segment's right-hand side and analytic Jacobian and re-integrates it with other
//! options (without events). The observer is per thread and scoped to the call: other
//! threads, and simulations after the call, are not observed; a simulation that the
//! observer itself runs is not observed either.

use std::cell::RefCell;
use std::ops::ControlFlow;

use nalgebra::{Complex, DMatrix, DVector};
use strider_contact::ContactMode;
use strider_stiff::{integrate, Integration, Stats, StiffSystem};

use crate::jacobian::JacobianWorkspace;
use crate::model::Biped;
use crate::sim::{integrator_options, BipedOde, JacobianKind, SimulationOptions};
use crate::submodels::Mode;
use crate::supervisor::Supervisor;
use crate::{BipedError, Workspace, NY};

type Observer = Box<dyn FnMut(&Segment<'_>)>;

thread_local! {
    static OBSERVER: RefCell<Option<Observer>> = const { RefCell::new(None) };
}

/// One integration segment as it ended: the ODE (mode, supervisor, contact modes) held over
/// `[t0, t1]`, its start and end states `[q; v]` and the integrator's counters for it.
pub struct Segment<'a> {
    /// The biped.
    pub biped: &'a Biped,
    /// The mode held over the segment.
    pub mode: &'a Mode,
    /// The supervisor as it was over the segment (before the event that ended it fires).
    pub sup: &'a dyn Supervisor,
    /// Rigid and hybrid floors: the feet's contact modes (`None`: compliant floor).
    pub contacts: Option<&'a [ContactMode; 2]>,
    /// Start time (s).
    pub t0: f64,
    /// Start state (29).
    pub y0: &'a [f64],
    /// End time (s): the located event, the end time asked for, or where it stopped.
    pub t1: f64,
    /// End state (29).
    pub y1: &'a [f64],
    /// What the simulation's own integration of the segment cost.
    pub stats: Stats,
}

/// Runs `f` with `observer` handed every integration segment that a [`crate::Simulation`]
/// on this thread finishes during the call; the previous observer (if any) is restored
/// afterwards, also when `f` panics.
pub fn with_segment_observer<R>(
    observer: impl FnMut(&Segment<'_>) + 'static,
    f: impl FnOnce() -> R,
) -> R {
    struct Restore(Option<Observer>);
    impl Drop for Restore {
        fn drop(&mut self) {
            let previous = self.0.take();
            OBSERVER.with(|o| *o.borrow_mut() = previous);
        }
    }
    let previous = OBSERVER.with(|o| o.borrow_mut().replace(Box::new(observer)));
    let _restore = Restore(previous);
    f()
}

/// Hands `segment` to this thread's observer, if there is one.
pub(crate) fn notify(segment: &Segment<'_>) {
    // Taken out while it runs: a simulation inside the observer is not observed, and the
    // cell is never borrowed twice.
    let Some(mut observer) = OBSERVER.with(|o| o.borrow_mut().take()) else {
        return;
    };
    observer(segment);
    OBSERVER.with(|o| {
        o.borrow_mut().get_or_insert(observer);
    });
}

impl<'a> Segment<'a> {
    /// The segment's ODE with its own workspaces.
    pub fn system(&self) -> SegmentSystem<'_, 'a> {
        SegmentSystem {
            segment: self,
            ws: Workspace::new(self.biped),
            jw: JacobianWorkspace::new(self.biped),
        }
    }

    /// Length of the segment (s).
    pub fn duration(&self) -> f64 {
        self.t1 - self.t0
    }
}

/// A [`Segment`]'s right-hand side, Jacobian and integration.
pub struct SegmentSystem<'s, 'a> {
    segment: &'s Segment<'a>,
    ws: Workspace,
    jw: JacobianWorkspace,
}

impl SegmentSystem<'_, '_> {
    fn ode(&mut self, jacobian: JacobianKind) -> BipedOde<'_> {
        let s = self.segment;
        BipedOde {
            biped: s.biped,
            ws: &mut self.ws,
            jw: match jacobian {
                JacobianKind::Analytic if s.contacts.is_none() => Some(&mut self.jw),
                _ => None,
            },
            mode: s.mode,
            // No fall event: the segment is integrated without events.
            fall_height: f64::NEG_INFINITY,
            sup: s.sup,
            contacts: s.contacts,
            error: None,
        }
    }

    /// `f(t, y)` of the segment's ODE (`y` and `dy` of length 29).
    pub fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), BipedError> {
        check_len(y.len(), dy.len())?;
        let mut ode = self.ode(JacobianKind::Analytic);
        let mut out = DVector::zeros(NY);
        ode.rhs(t, &DVector::from_column_slice(y), &mut out);
        dy.copy_from_slice(out.as_slice());
        ode.error.take().map_or(Ok(()), Err)
    }

    /// `∂f/∂y (t, y)` into `jac` (29 × 29): analytic on the compliant floor, forward
    /// differences on a constrained one.
    pub fn jacobian(
        &mut self,
        t: f64,
        y: &[f64],
        jac: &mut DMatrix<f64>,
    ) -> Result<(), BipedError> {
        check_len(y.len(), NY)?;
        if jac.nrows() != NY || jac.ncols() != NY {
            return Err(BipedError::State(format!(
                "the Jacobian is {}x{}; accepted: {NY}x{NY}",
                jac.nrows(),
                jac.ncols()
            )));
        }
        // A fresh look at the supervisor's dependence pattern at every request.
        self.jw.reset_supervisor_pattern();
        let mut ode = self.ode(JacobianKind::Analytic);
        let y = DVector::from_column_slice(y);
        let mut f = DVector::zeros(NY);
        ode.rhs(t, &y, &mut f);
        if !ode.jacobian(t, &y, &f, jac) {
            strider_stiff::finite_difference_jacobian(&mut ode, t, &y, &f, 1.0, jac);
        }
        ode.error.take().map_or(Ok(()), Err)
    }

    /// Integrates the segment from its start state over `[t0, t1]` as `settings` say
    /// (method, tolerances, step limits, `fixed_step`), from a fresh initial step and
    /// without events (the segment's end is its recorded end time).
    pub fn integrate(&mut self, settings: &SimulationOptions) -> Result<Integration, BipedError> {
        let (t0, t1, y0) = (self.segment.t0, self.segment.t1, self.segment.y0);
        self.integrate_span(t0, y0, t1, settings)
    }

    /// Like [`SegmentSystem::integrate`], over a stretch `[t0, t1]` of the segment from
    /// `y0` (e.g. past the transient that follows the event which began it).
    pub fn integrate_span(
        &mut self,
        t0: f64,
        y0: &[f64],
        t1: f64,
        settings: &SimulationOptions,
    ) -> Result<Integration, BipedError> {
        settings.validate()?;
        let (a, b) = (self.segment.t0, self.segment.t1);
        if !(a <= t0 && t0 <= t1 && t1 <= b) {
            return Err(BipedError::State(format!(
                "stretch [{t0}, {t1}] s; accepted: inside the segment [{a}, {b}] s"
            )));
        }
        check_len(y0.len(), NY)?;
        let options = integrator_options(settings);
        let y0 = DVector::from_column_slice(y0);
        self.jw.reset_supervisor_pattern();
        let mut ode = NoEvents(self.ode(settings.jacobian));
        let out = integrate(&mut ode, t0, &y0, t1, &options, |_| {
            ControlFlow::Continue(())
        })
        .map_err(|e| BipedError::State(e.to_string()))?;
        ode.0.error.take().map_or(Ok(out), Err)
    }
}

fn check_len(y: usize, dy: usize) -> Result<(), BipedError> {
    if y != NY || dy != NY {
        return Err(BipedError::State(format!(
            "y has {y} and dy {dy} entries; accepted: {NY} each"
        )));
    }
    Ok(())
}

/// The biped's ODE with its event functions hidden.
struct NoEvents<'a>(BipedOde<'a>);

impl StiffSystem for NoEvents<'_> {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn rhs(&mut self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        self.0.rhs(t, y, dy)
    }
    fn jacobian(
        &mut self,
        t: f64,
        y: &DVector<f64>,
        f_y: &DVector<f64>,
        jac: &mut DMatrix<f64>,
    ) -> bool {
        self.0.jacobian(t, y, f_y, jac)
    }
    fn time_derivative(
        &mut self,
        t: f64,
        y: &DVector<f64>,
        f_y: &DVector<f64>,
        ft: &mut DVector<f64>,
    ) -> bool {
        self.0.time_derivative(t, y, f_y, ft)
    }
    fn factor_shifted(&mut self, c: f64, jac: &DMatrix<f64>) -> Option<bool> {
        self.0.factor_shifted(c, jac)
    }
    fn solve_shifted(&mut self, b: &mut DVector<f64>) -> bool {
        self.0.solve_shifted(b)
    }
    fn factor_shifted_complex(&mut self, c: Complex<f64>, jac: &DMatrix<f64>) -> Option<bool> {
        self.0.factor_shifted_complex(c, jac)
    }
    fn solve_shifted_complex(&mut self, b: &mut [Complex<f64>]) -> bool {
        self.0.solve_shifted_complex(b)
    }
    fn is_autonomous(&self) -> bool {
        self.0.is_autonomous()
    }
}
