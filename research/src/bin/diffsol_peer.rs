//! diffsol's stiff solvers on the biped's right-hand side and analytic Jacobian, side by
//! side with Strider's Radau5 and RODAS4 (issue 14; the guide says try `diffsol` first):
//!
//!     cargo run --release -p strider-research --features diffsol --bin diffsol_peer -- \
//!         [stand|slide] [--rtols 1e-6,1e-8,1e-10]
//!
//! Scenarios without events (one integration segment, so every solver integrates the same
//! smooth problem): `stand` (both feet loaded, ankle-pitch balance) for 2 s, `slide` (held
//! upright at rest penetration, sliding forward at 0.5 m/s) for 0.3 s (the durations of
//! `integrator_study` and the scipy peer). Each run's error is
//! the largest difference of the end state from Strider's Radau5 at rtol 1e-12 (atol =
//! rtol / 100 throughout). diffsol (0.20, nalgebra dense LU) takes the Jacobian as a
//! Jacobian-vector product and assembles the matrix column by column from it; the product
//! here multiplies by the analytic Jacobian, evaluated once per state (cached on the
//! state), so the counts are RHS calls, Jacobian evaluations and the solvers' steps. Prints
//! one line per run and a JSON array at the end.
use std::cell::RefCell;
use std::time::Instant;

use diffsol::{NalgebraLU, NalgebraMat, OdeBuilder, OdeSolverMethod, OdeSolverStopReason, Vector};
use nalgebra::{DMatrix, DVector};
use strider_biped::jacobian::JacobianWorkspace;
use strider_biped::scenarios::Scenario;
use strider_biped::sim::{Simulation, SimulationOptions};
use strider_biped::{Biped, BipedConfig, MethodChoice, Mode, Workspace, NQ};

type M = NalgebraMat<f64>;
type Ls = NalgebraLU<f64>;

/// The scenario's start: state, mode and duration.
fn start(case: &str, biped: &Biped) -> anyhow::Result<(Vec<f64>, Mode, f64)> {
    let (sc, duration) = match case {
        "stand" => (Scenario::Stand, 2.0),
        "slide" => (Scenario::Drop, 0.3),
        _ => anyhow::bail!("scenario {case:?}: accepted stand, slide"),
    };
    let (mut q, mut v, mode) = biped.scenario(sc);
    if case == "slide" {
        let d = biped
            .config
            .floor
            .static_penetration(biped.config.total_mass() * biped.config.gravity / 2.0);
        q = biped.standing_q(d).as_slice().to_vec();
        v[0] = 0.5;
    }
    let sim = Simulation::new(biped.clone(), &q, &v, mode, &SimulationOptions::default())?;
    Ok((sim.y.as_slice().to_vec(), sim.mode, duration))
}

#[derive(serde::Serialize)]
struct Run {
    case: String,
    solver: &'static str,
    rtol: f64,
    error: f64,
    wall: f64,
    steps: usize,
    rhs: usize,
    jacobians: usize,
    steps_per_sim_s: f64,
    note: String,
}

fn strider(biped: &Biped, case: &str, method: MethodChoice, rtol: f64) -> anyhow::Result<Run> {
    let (y0, mode, duration) = start(case, biped)?;
    let settings = SimulationOptions {
        method,
        ..SimulationOptions::default()
            .with_rtol(rtol)
            .with_sample_dt(f64::INFINITY)
    };
    let t0 = Instant::now();
    let mut sim = Simulation::new(biped.clone(), &y0[..NQ], &y0[NQ..], mode, &settings)?;
    sim.advance(duration, |_| std::ops::ControlFlow::Continue(()))?;
    let wall = t0.elapsed().as_secs_f64();
    Ok(Run {
        case: case.into(),
        solver: match method {
            MethodChoice::Rodas4 => "strider-rodas4",
            _ => "strider-radau5",
        },
        rtol,
        error: f64::NAN,
        wall,
        steps: sim.stats.steps,
        rhs: sim.stats.rhs_evaluations,
        jacobians: sim.stats.jacobians,
        steps_per_sim_s: sim.stats.steps as f64 / duration,
        note: format!("{:?}", sim.y.as_slice().to_vec()),
    })
}

/// The biped's RHS and analytic Jacobian behind `Fn` closures (diffsol's closure API).
struct Ode {
    biped: Biped,
    mode: Mode,
    ws: RefCell<Workspace>,
    jw: RefCell<JacobianWorkspace>,
    /// The state of the last Jacobian and the Jacobian.
    jac: RefCell<(Vec<f64>, DMatrix<f64>)>,
    rhs_calls: RefCell<usize>,
    jac_evals: RefCell<usize>,
}

impl Ode {
    fn rhs(&self, x: &[f64], y: &mut [f64]) {
        *self.rhs_calls.borrow_mut() += 1;
        let mut f = vec![0.0; x.len()];
        self.biped
            .rhs(&mut self.ws.borrow_mut(), &self.mode, x, &mut f, None);
        y.copy_from_slice(&f);
    }

    fn jac_mul(&self, x: &[f64], v: &[f64], y: &mut [f64]) {
        let mut cache = self.jac.borrow_mut();
        if cache.0.as_slice() != x {
            *self.jac_evals.borrow_mut() += 1;
            let n = x.len();
            let mut f = vec![0.0; n];
            let ws = &mut self.ws.borrow_mut();
            self.biped.rhs(ws, &self.mode, x, &mut f, None);
            let (ref mut xs, ref mut j) = *cache;
            self.biped
                .analytic_jacobian(ws, &mut self.jw.borrow_mut(), &self.mode, x, &f, None, j)
                .expect("analytic Jacobian");
            xs.clear();
            xs.extend_from_slice(x);
        }
        let r = &cache.1 * DVector::from_column_slice(v);
        y.copy_from_slice(r.as_slice());
    }
}

fn diffsol_run(biped: &Biped, case: &str, solver: &'static str, rtol: f64) -> anyhow::Result<Run> {
    let (y0, mode, duration) = start(case, biped)?;
    let n = y0.len();
    let ode = Ode {
        biped: biped.clone(),
        mode,
        ws: RefCell::new(Workspace::new(biped)),
        jw: RefCell::new(JacobianWorkspace::new(biped)),
        jac: RefCell::new((Vec::new(), DMatrix::zeros(n, n))),
        rhs_calls: RefCell::new(0),
        jac_evals: RefCell::new(0),
    };
    let y_init = y0.clone();
    let mut problem = OdeBuilder::<M>::new()
        .rtol(rtol)
        .atol(vec![rtol / 100.0; n])
        .rhs_implicit(
            |x: &[f64], _p: &[f64], _t: f64, y: &mut [f64]| ode.rhs(x, y),
            |x: &[f64], _p: &[f64], _t: f64, v: &[f64], y: &mut [f64]| ode.jac_mul(x, v, y),
        )
        .init(
            move |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(&y_init),
            n,
        )
        .build()
        .map_err(|e| anyhow::anyhow!("diffsol problem: {e}"))?;
    problem.ode_options.max_number_timesteps = 10_000_000;
    let t0 = Instant::now();
    let limit = 60.0;
    macro_rules! drive {
        ($s:expr) => {{
            let mut s = $s.map_err(|e| anyhow::anyhow!("{solver}: {e}"))?;
            s.set_stop_time(duration)
                .map_err(|e| anyhow::anyhow!("{solver}: {e}"))?;
            let mut note = String::new();
            loop {
                match s.step() {
                    Ok(OdeSolverStopReason::TstopReached) => break,
                    Ok(_) => {}
                    Err(e) => {
                        note = format!("failed: {e}");
                        break;
                    }
                }
                if t0.elapsed().as_secs_f64() > limit {
                    note = format!("abandoned after {limit} s at t = {}", s.state().t);
                    break;
                }
            }
            let st = s.get_statistics().clone();
            (s.state().y.clone_as_vec(), st.number_of_steps, note)
        }};
    }
    let (y, steps, note) = match solver {
        "diffsol-bdf" => drive!(problem.bdf::<Ls>()),
        "diffsol-esdirk34" => drive!(problem.esdirk34::<Ls>()),
        "diffsol-tr_bdf2" => drive!(problem.tr_bdf2::<Ls>()),
        _ => anyhow::bail!("unknown solver {solver}"),
    };
    let wall = t0.elapsed().as_secs_f64();
    let rhs = *ode.rhs_calls.borrow();
    let jacobians = *ode.jac_evals.borrow();
    Ok(Run {
        case: case.into(),
        solver,
        rtol,
        error: f64::NAN,
        wall,
        steps,
        rhs,
        jacobians,
        steps_per_sim_s: steps as f64 / duration,
        note: if note.is_empty() {
            format!("{y:?}")
        } else {
            note
        },
    })
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let case = args.first().map(String::as_str).unwrap_or("stand");
    let rtols: Vec<f64> = match args.iter().position(|a| a == "--rtols") {
        Some(i) => args
            .get(i + 1)
            .ok_or_else(|| anyhow::anyhow!("--rtols needs a list"))?
            .split(',')
            .map(|s| s.parse::<f64>())
            .collect::<Result<_, _>>()?,
        None => vec![1e-6, 1e-8, 1e-10],
    };
    let biped = Biped::new(BipedConfig::default())?;
    let reference = strider(&biped, case, MethodChoice::Radau5, 1e-12)?;
    let y_ref: Vec<f64> = serde_json::from_str(&reference.note)?;
    let mut runs = Vec::new();
    for &rtol in &rtols {
        let mut batch = vec![
            strider(&biped, case, MethodChoice::Radau5, rtol)?,
            strider(&biped, case, MethodChoice::Rodas4, rtol)?,
        ];
        for solver in ["diffsol-bdf", "diffsol-esdirk34", "diffsol-tr_bdf2"] {
            batch.push(diffsol_run(&biped, case, solver, rtol)?);
        }
        for mut r in batch {
            if let Ok(y) = serde_json::from_str::<Vec<f64>>(&r.note) {
                r.error = y
                    .iter()
                    .zip(&y_ref)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                r.note.clear();
            }
            println!(
                "{:>6} {:>17} rtol {:.0e}: err {:.2e}, {:8.3} s, {:>8} steps ({:>8.0}/sim-s), {:>9} rhs, {:>7} jac {}",
                r.case, r.solver, r.rtol, r.error, r.wall, r.steps, r.steps_per_sim_s, r.rhs,
                r.jacobians, r.note
            );
            runs.push(r);
        }
    }
    println!("{}", serde_json::to_string(&runs)?);
    Ok(())
}
