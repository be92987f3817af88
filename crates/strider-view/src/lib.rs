//! Seeing the walkers: a run's **scene description** (static geometry built from the run's
//! own model, [`Scene`]) and its **motion record** (decimated samples of every body's pose,
//! the contact forces, the centre of mass and speed, plus touchdowns, controller states,
//! steps and the fall, [`Motion`]), and the two pictures drawn from them:
//!
//! - `viewer.html` ([`write_viewer`]): one self-contained page (its code, three.js
//!   0.187.0 and the run's data inside) that opens from disk with no network; controls,
//!   overlays and the URL fragment (`#t=1.25&view=front`) are described in
//!   `docs/viewer.md`;
//! - `walk.gif` ([`write_gif`]): side and front views drawn with `strider-plot` from the
//!   same scene and record, so the page and the GIF cannot disagree about the geometry.
//!
//! Recorders build the pair from what the runs already report: [`BipedRecorder`] (body
//! poses by forward kinematics of the biped's `strider-multibody` model, fed the
//! simulation's samples) and [`SimpleRecorder`] (the simple walker's kinematics, fed its
//! trajectory samples and step records). [`Server`] serves a folder on 127.0.0.1 for
//! `strider view --serve`. Conventions: the walkers' (world x forward, y left, z up; SI
//! units; quaternions `x, y, z, w`). This crate never prints.
#![warn(missing_docs)]

pub mod biped;
pub mod gif;
pub mod html;
pub mod record;
pub mod scene;
pub mod serve;
pub mod simple;

use std::path::{Path, PathBuf};

pub use biped::BipedRecorder;
pub use gif::{write_gif, GifOptions};
pub use html::{viewer_html, write_viewer, THREE_VERSION};
pub use record::{Motion, DISPLAY_DT, MAX_FRAMES};
pub use scene::{Scene, Shape};
pub use serve::Server;
pub use simple::SimpleRecorder;

/// Errors of the viewer layer, each naming the value or file at fault.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    /// A file or folder could not be written or read.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What went wrong.
        source: std::io::Error,
    },
    /// The run's data cannot be shown (out of range, out of order, non-finite, empty).
    #[error("viewer: {0}")]
    InvalidInput(String),
    /// The run's model could not be built.
    #[error("viewer: {0}")]
    Model(#[from] strider_biped::BipedError),
    /// The GIF could not be drawn.
    #[error("viewer GIF: {0}")]
    Plot(#[from] strider_plot::PlotError),
}

impl ViewError {
    pub(crate) fn io(path: &Path, source: std::io::Error) -> ViewError {
        ViewError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// The files [`write_run`] wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct Written {
    /// `viewer.html`.
    pub page: PathBuf,
    /// `walk.gif`, if asked for.
    pub gif: Option<PathBuf>,
}

/// Writes `dir/viewer.html` and, with `gif`, `dir/walk.gif` of one run.
pub fn write_run(
    dir: &Path,
    run: &(Scene, Motion),
    gif: Option<&GifOptions>,
) -> Result<Written, ViewError> {
    let page = write_viewer(dir, &run.0, &run.1)?;
    let gif = match gif {
        Some(o) => Some(write_gif(&dir.join("walk.gif"), &run.0, &run.1, o)?),
        None => None,
    };
    Ok(Written { page, gif })
}

/// Writes the page and `walk.gif` of a biped walk (`strider biped walk --out`, the demo).
pub fn write_biped_walk(
    dir: &Path,
    recorder: BipedRecorder,
    spec: &strider_walk::WalkSpec,
    report: &strider_walk::WalkReport,
) -> Result<Written, ViewError> {
    let run = recorder.finish_walk(spec, report)?;
    write_run(dir, &run, Some(&GifOptions::default()))
}

/// Writes the page of a ready-made biped scenario (`strider biped simulate --out`).
pub fn write_biped_scenario(
    dir: &Path,
    recorder: BipedRecorder,
    summary: &strider_biped::scenarios::Summary,
) -> Result<Written, ViewError> {
    let run = recorder.finish_scenario(summary)?;
    write_run(dir, &run, None)
}

/// Writes the page and, with `gif`, `walk.gif` of a simple-walker walk; `fell` is the
/// fall's time (s) and reason.
pub fn write_simple_walk(
    dir: &Path,
    recorder: SimpleRecorder,
    fell: Option<(f64, String)>,
    controller: &str,
    gif: bool,
) -> Result<Written, ViewError> {
    let run = recorder.finish(fell, controller)?;
    write_run(dir, &run, gif.then(GifOptions::default).as_ref())
}

/// The fall of a controlled simple-walker walk as the page shows it: time (s) and reason.
pub fn simple_fall(outcome: &strider_control::RunOutcome) -> Option<(f64, String)> {
    outcome
        .fell
        .as_ref()
        .map(|f| (f.time, f.description.clone()))
}

/// Writes the page (and, with `gif`, `walk.gif`) of a recorded controlled walk of
/// `walker` (the demo's pushed walk).
pub fn write_recorded_walk(
    dir: &Path,
    walker: &strider_simple::SimpleWalker,
    walk: &strider_control::study::RecordedWalk,
    controller: &str,
    gif: bool,
) -> Result<Written, ViewError> {
    let mut rec = SimpleRecorder::new(walker);
    walk.samples
        .iter()
        .for_each(|(t, h, x)| rec.sample(*t, *h, x));
    walk.steps.iter().for_each(|s| rec.control_step(s));
    write_simple_walk(dir, rec, simple_fall(&walk.outcome), controller, gif)
}

/// Writes the page of the demo's open-loop walk of `walker` (no GIF: the pushed walk has
/// the demo's animation).
pub fn write_open_loop_walk(
    dir: &Path,
    walker: &strider_simple::SimpleWalker,
    walk: &strider_control::study::OpenLoopWalk,
) -> Result<Written, ViewError> {
    let mut rec = SimpleRecorder::new(walker);
    walk.samples
        .iter()
        .for_each(|(t, h, x)| rec.sample(*t, *h, x));
    walk.records.iter().for_each(|r| rec.walk_step(r));
    let fell = match &walk.summary.end {
        strider_simple::WalkEnd::Fell { time, fall, .. } => {
            Some((*time, strider_simple::describe_fall(&fall.cause)))
        }
        strider_simple::WalkEnd::Completed => None,
    };
    write_simple_walk(dir, rec, fell, "open loop (u = u*)", false)
}
