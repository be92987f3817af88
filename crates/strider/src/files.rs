//! The CSV files the commands write, streamed as the data comes: the simple walker's step
//! table and trajectory, the biped's trajectory, step table and LQR decisions.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::ops::ControlFlow;
use std::path::Path;

use anyhow::Context;
use strider_biped::output::TrajectoryWriter;
use strider_biped::sim::Sample;
use strider_simple::StepRecord;
use strider_walk::WalkResult;

use crate::output::create_dir;

fn create(path: &Path) -> anyhow::Result<BufWriter<File>> {
    Ok(BufWriter::new(
        File::create(path).with_context(|| format!("creating {}", path.display()))?,
    ))
}

/// Streams a simple walker's step records and trajectory to CSV files in `dir`.
pub struct WalkFiles {
    steps: BufWriter<File>,
    traj: BufWriter<File>,
}

impl WalkFiles {
    /// Creates `dir/steps.csv` and `dir/trajectory.csv` with headers.
    pub fn create(dir: &Path) -> anyhow::Result<Self> {
        create_dir(dir)?;
        let mut steps = create(&dir.join("steps.csv"))?;
        writeln!(steps, "k,t_start,phi_hip,phi_hip_dot,phi_splay,phi_splay_dot,u1,u2,step_time,phi_hip_minus,phi_hip_dot_minus,phi_splay_minus,phi_splay_dot_minus,foot_x,foot_y,foot_z,stance_left,energy,midstance_splay_rate")?;
        let mut traj = create(&dir.join("trajectory.csv"))?;
        writeln!(
            traj,
            "t,hip_x,hip_y,hip_z,phi_hip,phi_hip_dot,phi_splay,phi_splay_dot"
        )?;
        Ok(WalkFiles { steps, traj })
    }

    /// Appends one step.
    pub fn step(&mut self, r: &StepRecord) -> std::io::Result<()> {
        let x = r.x_start;
        let m = r.x_minus;
        let f = r.stance_foot;
        writeln!(
            self.steps,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.k,
            r.t_start,
            x[0],
            x[1],
            x[2],
            x[3],
            r.u[0],
            r.u[1],
            r.step_time,
            m[0],
            m[1],
            m[2],
            m[3],
            f[0],
            f[1],
            f[2],
            r.stance_left as u8,
            r.energy,
            r.midstance.map_or(f64::NAN, |s| s[3])
        )
    }

    /// Appends one trajectory sample.
    pub fn sample(&mut self, t: f64, hip: [f64; 3], x: &[f64; 4]) -> std::io::Result<()> {
        writeln!(
            self.traj,
            "{t},{},{},{},{},{},{},{}",
            hip[0], hip[1], hip[2], x[0], x[1], x[2], x[3]
        )
    }

    /// Flushes both files.
    pub fn finish(mut self) -> std::io::Result<()> {
        self.steps.flush()?;
        self.traj.flush()
    }
}

/// Runs `run` with an observer that streams every biped sample to `dir/trajectory.csv`
/// (after handing it to `also`). A write error stops the run at that sample and is
/// returned.
pub fn with_trajectory<T>(
    dir: &Path,
    mut also: impl FnMut(&Sample),
    run: impl FnOnce(&mut dyn FnMut(&Sample) -> ControlFlow<()>) -> anyhow::Result<T>,
) -> anyhow::Result<T> {
    create_dir(dir)?;
    let path = dir.join("trajectory.csv");
    let mut w = TrajectoryWriter::new(create(&path)?)?;
    let mut io_err = None;
    let out = run(&mut |sample| {
        also(sample);
        match w.write(sample) {
            Ok(()) => ControlFlow::Continue(()),
            Err(e) => {
                io_err = Some(e);
                ControlFlow::Break(())
            }
        }
    })?;
    if let Some(e) = io_err {
        return Err(e).with_context(|| format!("writing {}", path.display()));
    }
    w.finish()?;
    Ok(out)
}

/// Runs `run` streaming the trajectory to `dir` if given, always handing samples to `also`.
pub fn maybe_trajectory<T>(
    dir: Option<&Path>,
    mut also: impl FnMut(&Sample),
    run: impl FnOnce(&mut dyn FnMut(&Sample) -> ControlFlow<()>) -> anyhow::Result<T>,
) -> anyhow::Result<T> {
    match dir {
        Some(d) => with_trajectory(d, also, run),
        None => run(&mut |s| {
            also(s);
            ControlFlow::Continue(())
        }),
    }
}

/// The biped walk's per-step table.
pub fn write_steps(path: &Path, r: &WalkResult) -> anyhow::Result<()> {
    let mut w = create(path)?;
    writeln!(w, "step,stance,t_start,step_time,step_length,speed,clearance,mean_power,positive_power,peak_power,specific_resistance,floor_dissipation,penetration,hip_drop,torso_y,torso_vy,v_ref,aligner_kp,slips,unloaded_time")?;
    for s in &r.steps {
        writeln!(
            w,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            s.step,
            s.stance
                .map_or("", |x| if x.index() == 0 { "left" } else { "right" }),
            s.t_start,
            s.step_time,
            s.step_length,
            s.speed,
            s.clearance,
            s.mean_power,
            s.positive_power,
            s.peak_power,
            s.specific_resistance,
            s.floor_dissipation,
            s.penetration,
            s.hip_drop,
            s.torso_y,
            s.torso_vy,
            s.v_ref.map_or(String::new(), |v| v.to_string()),
            s.aligner_kp,
            s.slips,
            s.unloaded_time
        )?;
    }
    w.flush()?;
    Ok(())
}

/// The LQR's decisions: time, section within the step, swing and stance splay.
pub fn write_decisions(path: &Path, decisions: &[(f64, usize, [f64; 2])]) -> anyhow::Result<()> {
    let mut w = create(path)?;
    writeln!(w, "t,section,swing_splay,stance_splay")?;
    for (t, k, u) in decisions {
        writeln!(w, "{t},{k},{},{}", u[0], u[1])?;
    }
    w.flush()?;
    Ok(())
}
