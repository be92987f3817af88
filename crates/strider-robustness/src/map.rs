//! A map run by the sweep engine: its fingerprint and manifest, one walk per cell, a
//! shard in a folder, and the merge of shard folders.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use strider_sweep::{fingerprint, Manifest, Progress, Shard};
use strider_walk::run_walk;

use crate::row::{FallDirection, Outcome, Row};
use crate::spec::{MapSpec, ResolvedMap};
use crate::RobustnessError;

/// The engine name in a biped map folder's manifest.
pub const ENGINE: &str = "biped-region";
/// The rows file of a biped map folder (its manifest: `region.sweep.json`).
pub const ROWS: &str = "region.csv";

/// A checked robustness map of the biped.
#[derive(Clone, Debug, PartialEq)]
pub struct BipedMap {
    /// The spec with its axes spelled out.
    pub map: ResolvedMap,
}

impl BipedMap {
    /// The map of `spec`, checked (every walk it describes is valid).
    pub fn new(spec: &MapSpec) -> Result<BipedMap, RobustnessError> {
        Ok(BipedMap {
            map: spec.resolve()?,
        })
    }

    /// The map a folder's manifest describes.
    pub fn of_manifest(m: &Manifest) -> Result<BipedMap, RobustnessError> {
        if m.engine != ENGINE {
            return Err(RobustnessError::Manifest(format!(
                "{}: engine {:?}, not {ENGINE:?}",
                m.rows, m.engine
            )));
        }
        let spec: MapSpec = serde_json::from_value(m.spec.clone()).map_err(|e| {
            RobustnessError::Manifest(format!("{}: not a biped map spec: {e}", m.rows))
        })?;
        let map = BipedMap::new(&spec)?;
        if map.fingerprint() != m.fingerprint || map.cells() != m.cells {
            return Err(RobustnessError::Manifest(format!(
                "{}: fingerprint {} was written by another version of strider (this one: {})",
                m.rows,
                m.fingerprint,
                map.fingerprint()
            )));
        }
        Ok(map)
    }

    /// Cells of the whole map.
    pub fn cells(&self) -> usize {
        self.map.cells()
    }

    /// The fingerprint of everything the rows depend on: the code's version, the spec
    /// and the walk every cell starts from (model, gains, controller, start, options).
    pub fn fingerprint(&self) -> String {
        fingerprint(&format!(
            "{ENGINE} v1 strider {} {:?} {:?}",
            env!("CARGO_PKG_VERSION"),
            self.map,
            self.map.base()
        ))
    }

    /// The manifest of `shard` of the map.
    pub fn manifest(&self, shard: Shard) -> Manifest {
        Manifest {
            engine: ENGINE.into(),
            fingerprint: self.fingerprint(),
            cells: self.cells(),
            shard,
            rows: ROWS.into(),
            spec: serde_json::to_value(&self.map.spec).expect("a map spec serialises"),
        }
    }

    /// Walks cell `index`: its row.
    pub fn cell(&self, index: usize) -> Row {
        let m = &self.map;
        let p = m.point(index);
        let mut row = Row {
            index,
            magnitude: m.magnitude[p.magnitude],
            phase: m.phase[p.phase],
            direction: m.direction[p.direction],
            noise: m.noise[p.noise],
            step_down: m.step_down[p.step_down],
            seed: m.seeds[p.seed],
            steps_taken: 0,
            outcome: Outcome::Walked,
            fall_reason: "-".into(),
            fall_direction: FallDirection::None,
            tilt: 0.0,
            fall_time: None,
        };
        let walk = run_walk(&m.walk(index), |_| ControlFlow::Continue(()));
        row.fill(walk.as_ref().map_err(|e| e.to_string()));
        row
    }

    /// Runs `shard` of the map in folder `dir` (its manifest and `region.csv`; a rerun
    /// resumes, a folder of another run or shard is refused). Returns the shard's rows
    /// done, by index, and whether every cell of the shard is done.
    pub fn run_in(
        &self,
        dir: &Path,
        shard: Shard,
        progress: Progress<'_>,
    ) -> Result<(Vec<Row>, bool), RobustnessError> {
        let slots = self
            .manifest(shard)
            .run_in(dir, &|i| self.cell(i), progress)?;
        let rows: Vec<Row> = slots.into_iter().flatten().collect();
        let complete = rows.len() == shard.len(self.cells());
        Ok((rows, complete))
    }
}

/// Merges the shard folders `parts` (manifests as read by [`Manifest::read`]) of one map:
/// the map and every row, by index. Refuses shards of different runs and an incomplete
/// set (naming the shards with missing cells).
pub fn merge(parts: &[(Manifest, PathBuf)]) -> Result<(BipedMap, Vec<Row>), RobustnessError> {
    let merged = strider_sweep::merge::<Row>(parts)?;
    let map = BipedMap::of_manifest(&merged.manifest)?;
    Ok((map, merged.rows))
}
