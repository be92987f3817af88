//! The environment overrides of the 3D drivers: `WalkParams::three_d` changed by `HIP`,
//! `HKP`, `HKD`, `STA`, `SWA`, `ALKP`, `ALKD`, `SPLAY`, `SKP`, `SKD`, `ROLLKP`/`ROLLKD`; the
//! run by `RAMP`/`RKP`/`RKD`, `PUSHDV`/`PUSHSTEP`/`PUSHPHASE`, `V0`, `ANGLE`, `NOISE`,
//! `SEED`; the placement rule by `PLACE=predictor|linear|continuous|capture|xcom` with
//! `GAIN`, `PGAIN`, `OFF`, `TSTEP`, `HOR`.

use strider_walk::{AlignerRamp, Placement, RunOptions, TorsoPush, WalkParams};

/// The number in environment variable `k`, if set and a number.
pub fn env(k: &str) -> Option<f64> {
    std::env::var(k).ok().and_then(|v| v.parse::<f64>().ok())
}

/// The controller parameters, run options and placement rule the environment asks for.
pub fn from_env(steps: usize) -> (WalkParams, RunOptions, Placement) {
    let mut params = WalkParams::three_d();
    params.splay = -0.1;
    let set = |v: &mut f64, k: &str| {
        if let Some(x) = env(k) {
            *v = x;
        }
    };
    set(&mut params.hip_angle, "HIP");
    set(&mut params.hip.kp, "HKP");
    set(&mut params.hip.kd, "HKD");
    set(&mut params.stance_ankle, "STA");
    set(&mut params.swing_ankle, "SWA");
    set(&mut params.aligner.kp, "ALKP");
    set(&mut params.aligner.kd, "ALKD");
    set(&mut params.splay, "SPLAY");
    set(&mut params.splay_gains.kp, "SKP");
    set(&mut params.splay_gains.kd, "SKD");
    if let Some(kp) = env("ROLLKP") {
        params.roll = Some(strider_biped::Gains {
            kp,
            kd: env("ROLLKD").unwrap_or(30.0),
        });
    }
    let placement = placement_from_env();
    (params, run_options_from_env(steps), placement)
}

/// The run's options the environment asks for (`RAMP`/`RKP`/`RKD`,
/// `PUSHDV`/`PUSHSTEP`/`PUSHPHASE`, `V0`, `ANGLE`, `NOISE`, `SEED`) over the defaults.
pub fn run_options_from_env(steps: usize) -> RunOptions {
    let set = |v: &mut f64, k: &str| {
        if let Some(x) = env(k) {
            *v = x;
        }
    };
    let mut opts = RunOptions {
        steps,
        ..Default::default()
    };
    if let Some(n) = env("RAMP") {
        opts.aligner_ramp = Some(AlignerRamp {
            steps: n as usize,
            kp: env("RKP").unwrap_or(0.0),
            kd: env("RKD").unwrap_or(0.0),
        });
    }
    if let Some(dv) = env("PUSHDV") {
        opts.disturbances.push = Some(TorsoPush {
            step: env("PUSHSTEP").unwrap_or(10.0) as usize,
            phase: env("PUSHPHASE").unwrap_or(0.3),
            delta_v: [0.0, dv, 0.0],
        });
    }
    set(&mut opts.v0, "V0");
    set(&mut opts.start_angle, "ANGLE");
    set(&mut opts.disturbances.noise, "NOISE");
    if let Some(s) = env("SEED") {
        opts.disturbances.seed = s as u64;
    }
    opts
}

/// The placement rule of `PLACE` (fixed splays if unset).
pub fn placement_from_env() -> Placement {
    let g = |k: &str, d: f64| env(k).unwrap_or(d);
    match std::env::var("PLACE").as_deref() {
        Ok("predictor") => Placement::Predictor { y_desired: 0.0 },
        Ok("linear") => Placement::SymmetryLinear {
            gain: g("GAIN", 0.5),
            position_gain: g("PGAIN", 0.0),
            y_line: 0.0,
        },
        Ok("continuous") => Placement::SymmetryContinuous {
            gain: g("GAIN", 0.5),
            position_gain: g("PGAIN", 0.0),
            y_line: 0.0,
        },
        Ok("capture") => Placement::CapturePoint {
            offset: g("OFF", 0.05),
        },
        Ok("xcom") => xcom_from_env(),
        _ => Placement::Fixed,
    }
}

/// The XCoM rule with `OFF`, `GAIN`, `TSTEP`, `HOR`.
pub fn xcom_from_env() -> Placement {
    let g = |k: &str, d: f64| env(k).unwrap_or(d);
    Placement::Xcom {
        offset: g("OFF", 0.02),
        gain: g("GAIN", 1.0),
        step_time: g("TSTEP", 0.8),
        max_horizon: g("HOR", 0.4),
    }
}
