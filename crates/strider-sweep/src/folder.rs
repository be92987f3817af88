//! A sweep's folder and the merge of shard folders.
//!
//! A folder holds one sweep: its rows file (the journal, [`crate::cells`]) and, beside it,
//! its manifest `<rows stem>.sweep.json` ([`Manifest`]: engine, fingerprint, cells, shard,
//! the rows file's name, and the engine's resolved spec, from which the engine renders its
//! summary and figures). A shard's folder has the same layout as the whole map's. A merge
//! checks that the shards belong to one run and cover every cell exactly once, and
//! returns the rows sorted by index, from which the engine writes a folder byte for byte
//! equal to a single machine's run of the same spec.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::cells::{read_journal, write_atomically, write_journal, Progress, Sweep};
use crate::error::io_err;
use crate::{Cell, Shard, SweepError};

/// What a sweep folder holds: which engine ran which run, and which part of it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// The engine that wrote the folder (e.g. `biped-region`, `simple-region`); a merge
    /// hands the rows back to it.
    pub engine: String,
    /// The run's fingerprint ([`crate::fingerprint`]).
    pub fingerprint: String,
    /// Cells of the whole map.
    pub cells: usize,
    /// The part of the map this folder holds.
    pub shard: Shard,
    /// The rows file's name in the folder.
    pub rows: String,
    /// The engine's resolved spec (enough to render the summary and figures).
    pub spec: serde_json::Value,
}

impl Manifest {
    /// The manifest's file name for the rows file `rows` (`region.csv` ->
    /// `region.sweep.json`).
    pub fn file_name(rows: &str) -> String {
        let stem = rows.strip_suffix(".csv").unwrap_or(rows);
        format!("{stem}.sweep.json")
    }

    /// The manifest's path in `dir`.
    pub fn path(&self, dir: &Path) -> PathBuf {
        dir.join(Self::file_name(&self.rows))
    }

    /// The sweep this manifest describes, journalled in `dir`.
    pub fn sweep(&self, dir: &Path) -> Sweep {
        Sweep::new(
            self.cells,
            self.fingerprint.clone(),
            Some(&dir.join(&self.rows)),
        )
        .shard(self.shard)
    }

    /// The same manifest for the whole map (what a merge writes).
    pub fn whole(&self) -> Manifest {
        Manifest {
            shard: Shard::WHOLE,
            ..self.clone()
        }
    }

    /// The manifest's JSON text (pretty, newline-terminated).
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("a manifest serialises");
        s.push('\n');
        s
    }

    /// Reads the manifest of a sweep folder: `path` is the manifest file, or a folder
    /// holding exactly one `*.sweep.json`. Returns it with the folder.
    pub fn read(path: &Path) -> Result<(Manifest, PathBuf), SweepError> {
        let file = if path.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(path)
                .map_err(|e| io_err(path, e))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.file_name()
                        .and_then(|n| n.to_str())
                        .is_some_and(|n| n.ends_with(".sweep.json"))
                })
                .collect();
            found.sort();
            match found.len() {
                1 => found.remove(0),
                0 => {
                    return Err(SweepError::Mismatch(format!(
                        "{} holds no sweep (no *.sweep.json)",
                        path.display()
                    )))
                }
                _ => {
                    return Err(SweepError::Mismatch(format!(
                        "{} holds {} sweeps; name one manifest file instead: {}",
                        path.display(),
                        found.len(),
                        found
                            .iter()
                            .map(|p| p.display().to_string())
                            .collect::<Vec<_>>()
                            .join(", ")
                    )))
                }
            }
        } else {
            path.to_path_buf()
        };
        let text = std::fs::read_to_string(&file).map_err(|e| io_err(&file, e))?;
        let m: Manifest = serde_json::from_str(&text).map_err(|e| SweepError::Io {
            path: file.display().to_string(),
            message: format!("not a sweep manifest: {e}"),
        })?;
        let dir = file.parent().unwrap_or(Path::new(".")).to_path_buf();
        Ok((m, dir))
    }

    /// Runs this manifest's shard in `dir` (created if needed): refuses a folder whose
    /// manifest describes another run or shard, writes the manifest, then runs the cells
    /// with `f` through the journal (resuming whatever a killed run left).
    pub fn run_in<T: Cell>(
        &self,
        dir: &Path,
        f: &(dyn Fn(usize) -> T + Sync),
        progress: Progress<'_>,
    ) -> Result<Vec<Option<T>>, SweepError> {
        std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
        let path = self.path(dir);
        if path.exists() {
            let text = std::fs::read_to_string(&path).map_err(|e| io_err(&path, e))?;
            let old: Option<Manifest> = serde_json::from_str(&text).ok();
            if old.as_ref() != Some(self) {
                return Err(SweepError::StaleResults {
                    path: path.display().to_string(),
                    found: old.map_or("unreadable".into(), |m| {
                        format!("{} shard {}", m.fingerprint, m.shard)
                    }),
                    expected: format!("{} shard {}", self.fingerprint, self.shard),
                });
            }
        }
        write_atomically(&path, self.to_json().as_bytes())?;
        self.sweep(dir).run(f, progress)
    }

    /// Writes this manifest and `rows` (sorted by index) into `dir`: a finished folder's
    /// sweep files, as [`Manifest::run_in`] leaves them.
    pub fn write_finished<'a, T: Cell + 'a>(
        &self,
        dir: &Path,
        rows: impl IntoIterator<Item = &'a T>,
    ) -> Result<(), SweepError> {
        std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
        let mut sorted: Vec<&T> = rows.into_iter().collect();
        sorted.sort_by_key(|r| r.index());
        write_journal(&dir.join(&self.rows), &self.fingerprint, self.shard, sorted)?;
        write_atomically(&self.path(dir), self.to_json().as_bytes())
    }
}

/// The rows of several shard folders merged into the whole map.
#[derive(Clone, Debug, PartialEq)]
pub struct Merged<T> {
    /// The whole map's manifest.
    pub manifest: Manifest,
    /// Every cell's row, by index.
    pub rows: Vec<T>,
    /// The folders merged, with their shards.
    pub parts: Vec<(PathBuf, Shard)>,
}

/// Merges the shard folders `parts` (as read by [`Manifest::read`]): they must come from
/// one engine, run and spec, have the same shard count, name each shard once and cover
/// every cell exactly once. An incomplete set is refused with
/// [`SweepError::Incomplete`], naming each shard with missing cells (a shard not given,
/// or one interrupted: rerun it to resume).
pub fn merge<T: Cell>(parts: &[(Manifest, PathBuf)]) -> Result<Merged<T>, SweepError> {
    let Some((first, first_dir)) = parts.first() else {
        return Err(SweepError::Mismatch("no folders to merge".into()));
    };
    let n = first.shard.count;
    let mut by_shard: BTreeMap<usize, &PathBuf> = BTreeMap::new();
    for (m, dir) in parts {
        let differs = |what: &str| {
            SweepError::Mismatch(format!(
                "{} and {} are not shards of one run: their {what} differ",
                first_dir.display(),
                dir.display()
            ))
        };
        if m.engine != first.engine {
            return Err(differs("engines"));
        }
        if m.fingerprint != first.fingerprint || m.spec != first.spec {
            return Err(differs("fingerprints"));
        }
        if m.cells != first.cells || m.rows != first.rows {
            return Err(differs("maps"));
        }
        if m.shard.count != n {
            return Err(differs("shard counts"));
        }
        if let Some(other) = by_shard.insert(m.shard.index, dir) {
            return Err(SweepError::Mismatch(format!(
                "shard {} given twice: {} and {}",
                m.shard,
                other.display(),
                dir.display()
            )));
        }
    }
    let mut rows: BTreeMap<usize, T> = BTreeMap::new();
    let mut missing = Vec::new();
    for k in 0..n {
        let shard = Shard::new(k, n)?;
        let expected = shard.len(first.cells);
        let Some(dir) = by_shard.get(&k) else {
            if expected > 0 {
                missing.push(format!("shard {shard}: not given ({expected} cells)"));
            }
            continue;
        };
        let path = dir.join(&first.rows);
        let got = read_journal::<T>(&path, &first.fingerprint, shard, first.cells)?;
        if got.len() < expected {
            let absent: Vec<String> = shard
                .cells(first.cells)
                .filter(|i| !got.contains_key(i))
                .take(5)
                .map(|i| i.to_string())
                .collect();
            missing.push(format!(
                "shard {shard} ({}): {} of {expected} cells missing (cells {}{}); rerun it \
                 with --shard {shard} to resume",
                dir.display(),
                expected - got.len(),
                absent.join(", "),
                if expected - got.len() > absent.len() {
                    ", ..."
                } else {
                    ""
                }
            ));
        }
        rows.extend(got);
    }
    if !missing.is_empty() {
        return Err(SweepError::Incomplete(missing.join("; ")));
    }
    Ok(Merged {
        manifest: first.whole(),
        rows: rows.into_values().collect(),
        parts: parts.iter().map(|(m, d)| (d.clone(), m.shard)).collect(),
    })
}
