//! Running the cells of a map: in parallel, deterministic, journalled, resumable.
//!
//! A journal is a CSV file whose first line, `# run: <fingerprint> shard <K/N>`, says which
//! run and which shard its rows belong to, whose second line is the rows' header, and
//! whose other lines are rows, one per finished cell, appended (and written through to the
//! file) as cells finish, so in any order. A rerun reads the file back and runs only the
//! cells it lacks; a torn last line (the process killed mid-write: no newline yet) is
//! ignored and its cell run again. When every cell of the shard is done the journal is rewritten with its rows
//! sorted by index, so a finished journal's bytes depend only on the run, never on the
//! thread count, the order cells finished in, or how often the run was interrupted.
//! Rewrites go to a temporary file renamed over the journal: a kill never truncates it.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

use rayon::prelude::*;

use crate::error::io_err;
use crate::{Shard, SweepError};

/// Progress callback: `(cells done, cells of the shard) -> keep going`.
pub type Progress<'a> = &'a (dyn Fn(usize, usize) -> bool + Sync);

/// A progress callback that never stops.
pub fn no_progress(_: usize, _: usize) -> bool {
    true
}

/// The largest map the engine runs (cells of all shards together); an engine may set a
/// smaller bound of its own. Rows are held in memory: a million rows of ~200 bytes.
pub const MAX_CELLS: usize = 1_000_000;

/// One result row of a sweep: the cell's inputs and what happened.
pub trait Cell: Sized + Send {
    /// CSV header (first column `index`).
    fn header() -> &'static str;
    /// The cell's index.
    fn index(&self) -> usize;
    /// One CSV line (no newline); floats in shortest round-trip form, so that
    /// `from_csv(to_csv(c)) == c` bit for bit.
    fn to_csv(&self) -> String;
    /// Parses a line written by [`Cell::to_csv`]; `None` for a torn or foreign line.
    fn from_csv(line: &str) -> Option<Self>;
}

/// The seed of cell `index` of a sweep seeded `seed` (SplitMix64 of both): a cell's
/// randomness depends on its index alone, never on which thread ran it.
pub fn cell_seed(seed: u64, index: usize) -> u64 {
    let mix = |mut z: u64| {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    mix(seed ^ mix(index as u64))
}

/// The fingerprint of a run: 16 hex digits of the 64-bit FNV-1a hash of `description`,
/// which must name everything the cells' results depend on (model, controller, grid,
/// seeds, code version). Two runs with equal fingerprints may share rows; not a
/// cryptographic hash (it guards against mistakes, not against forgery).
pub fn fingerprint(description: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in description.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// A journal's first line.
fn run_line(fingerprint: &str, shard: Shard) -> String {
    format!("# run: {fingerprint} shard {shard}")
}

/// One sweep: a map of `cells` cells, the shard of it to run, its fingerprint and the
/// journal file that makes it resumable (none: nothing on disk).
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    /// Cells of the whole map.
    pub cells: usize,
    /// The part of it to run.
    pub shard: Shard,
    /// The run's fingerprint ([`fingerprint`]).
    pub fingerprint: String,
    /// The journal.
    pub journal: Option<PathBuf>,
}

impl Sweep {
    /// The whole map of `cells` cells with `fingerprint`, journalled to `journal`.
    pub fn new(cells: usize, fingerprint: String, journal: Option<&Path>) -> Sweep {
        Sweep {
            cells,
            shard: Shard::WHOLE,
            fingerprint,
            journal: journal.map(Path::to_path_buf),
        }
    }

    /// The same sweep restricted to `shard`.
    pub fn shard(self, shard: Shard) -> Sweep {
        Sweep { shard, ..self }
    }

    /// Runs the shard's cells with `f`, resuming from and appending to the journal.
    /// Returns a slot per cell of the whole map in index order: `Some` for the shard's
    /// cells that are done, `None` for other shards' cells and for cells not run because
    /// `progress` asked to stop.
    ///
    /// A journal of another run or another shard is an error ([`SweepError::StaleResults`]),
    /// never silently reused.
    pub fn run<T: Cell>(
        &self,
        f: &(dyn Fn(usize) -> T + Sync),
        progress: Progress<'_>,
    ) -> Result<Vec<Option<T>>, SweepError> {
        if self.cells > MAX_CELLS {
            return Err(SweepError::TooManyCells {
                what: "the map".into(),
                cells: self.cells,
                max: MAX_CELLS,
            });
        }
        let mut done = match &self.journal {
            Some(p) => read_journal::<T>(p, &self.fingerprint, self.shard, self.cells)?,
            None => BTreeMap::new(),
        };
        let file = match &self.journal {
            Some(p) => {
                // Rewrite the clean lines so appends start on a fresh line.
                write_journal(p, &self.fingerprint, self.shard, done.values())?;
                let fh = std::fs::OpenOptions::new()
                    .append(true)
                    .open(p)
                    .map_err(|e| io_err(p, e))?;
                Some((Mutex::new(fh), p.as_path()))
            }
            None => None,
        };
        let todo: Vec<usize> = self
            .shard
            .cells(self.cells)
            .filter(|i| !done.contains_key(i))
            .collect();
        let total = self.shard.len(self.cells);
        let count = AtomicUsize::new(done.len());
        let stop = AtomicBool::new(false);
        let write_err: Mutex<Option<SweepError>> = Mutex::new(None);
        let fresh: Vec<Option<T>> = todo
            .par_iter()
            .map(|&i| {
                if stop.load(Ordering::Relaxed) {
                    return None;
                }
                let c = f(i);
                if let Some((fm, p)) = &file {
                    // One write per row: a kill leaves at most the last line torn.
                    let line = c.to_csv() + "\n";
                    let mut fh = fm.lock().unwrap_or_else(|e| e.into_inner());
                    if let Err(e) = fh.write_all(line.as_bytes()) {
                        let mut slot = write_err.lock().unwrap_or_else(|e| e.into_inner());
                        slot.get_or_insert(io_err(p, e));
                        stop.store(true, Ordering::Relaxed);
                    }
                }
                let k = count.fetch_add(1, Ordering::Relaxed) + 1;
                if !progress(k, total) {
                    stop.store(true, Ordering::Relaxed);
                }
                Some(c)
            })
            .collect();
        if let Some(e) = write_err.into_inner().unwrap_or_else(|e| e.into_inner()) {
            return Err(e);
        }
        for c in fresh.into_iter().flatten() {
            done.insert(c.index(), c);
        }
        if let Some(p) = &self.journal {
            if done.len() == total {
                write_journal(p, &self.fingerprint, self.shard, done.values())?;
            }
        }
        Ok((0..self.cells).map(|i| done.remove(&i)).collect())
    }
}

/// The rows of the journal `path` written for `fingerprint` and `shard` of a
/// `cells`-cell map, by index (an absent file: none).
pub fn read_journal<T: Cell>(
    path: &Path,
    fingerprint: &str,
    shard: Shard,
    cells: usize,
) -> Result<BTreeMap<usize, T>, SweepError> {
    let mut done = BTreeMap::new();
    if !path.exists() {
        return Ok(done);
    }
    let text = std::fs::read_to_string(path).map_err(|e| io_err(path, e))?;
    // Only newline-terminated lines count: each row is written with its newline last, so
    // a line torn by a kill lacks it (even where its prefix would parse as a row).
    let mut lines = text
        .split_inclusive('\n')
        .filter_map(|l| l.strip_suffix('\n'))
        .map(|l| l.strip_suffix('\r').unwrap_or(l));
    let expected = run_line(fingerprint, shard);
    match lines.next() {
        None => return Ok(done),
        Some(l) if l == expected => {}
        Some(l) => {
            return Err(SweepError::StaleResults {
                path: path.display().to_string(),
                found: l.trim_start_matches("# run: ").chars().take(80).collect(),
                expected: format!("{fingerprint} shard {shard}"),
            })
        }
    }
    if lines.next() != Some(T::header()) {
        return Ok(done);
    }
    for l in lines {
        if let Some(c) = T::from_csv(l) {
            let i = c.index();
            if i < cells && shard.owns(i) {
                done.insert(i, c);
            }
        }
    }
    Ok(done)
}

/// Writes a journal with `rows` (in the iterator's order) through a temporary file
/// renamed over `path`.
pub fn write_journal<'a, T: Cell + 'a>(
    path: &Path,
    fingerprint: &str,
    shard: Shard,
    rows: impl IntoIterator<Item = &'a T>,
) -> Result<(), SweepError> {
    let mut out = run_line(fingerprint, shard);
    out.push('\n');
    out.push_str(T::header());
    out.push('\n');
    for c in rows {
        out.push_str(&c.to_csv());
        out.push('\n');
    }
    write_atomically(path, out.as_bytes())
}

/// Writes `bytes` to `path` through a temporary file in the same folder renamed over it.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), SweepError> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, bytes).map_err(|e| io_err(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| io_err(path, e))
}
