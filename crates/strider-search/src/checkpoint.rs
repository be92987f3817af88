//! Checkpoints of long jobs (a search's generations, a continuation's levels): one text
//! file whose first line is the run's fingerprint and whose further lines are records,
//! appended and synced as each unit of work completes. A rerun of the same job opens the
//! file, gets back every complete record and continues; a record cut short by a kill is
//! dropped (the file is rewritten atomically without it). A file of another run is refused,
//! so results of two runs never mix.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Why a checkpoint cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CheckpointError {
    /// The file holds another run's records.
    #[error(
        "{path} holds results of a different run (other options or program version): remove it or write to another folder"
    )]
    Stale {
        /// The file.
        path: String,
    },
    /// Reading or writing the file.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
}

impl CheckpointError {
    /// Whether the caller's input is at fault (a folder holding another run's file).
    pub fn is_bad_input(&self) -> bool {
        matches!(self, CheckpointError::Stale { .. })
    }
}

fn io(path: &Path, e: impl std::fmt::Display) -> CheckpointError {
    CheckpointError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Writes `bytes` to `path` so that a reader sees the old file or the new one, never a
/// part: a temporary file in the same folder, synced, then renamed over `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp{}", std::process::id()));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

/// An open checkpoint file.
pub struct Checkpoint {
    path: PathBuf,
    file: std::fs::File,
}

impl Checkpoint {
    /// Opens (or creates) the checkpoint `path` of the run `fingerprint` (one line) and
    /// returns it with the records a previous run of the same fingerprint completed, in
    /// order. Records are single lines; each must have been written whole by
    /// [`Checkpoint::append`] (the last one, if cut short, is dropped).
    pub fn open(
        path: &Path,
        fingerprint: &str,
    ) -> Result<(Checkpoint, Vec<String>), CheckpointError> {
        let fingerprint = fingerprint.replace('\n', " ");
        let mut records = Vec::new();
        match std::fs::read_to_string(path) {
            Ok(text) if !text.is_empty() => {
                let mut lines = text.split_inclusive('\n');
                let head = lines.next().unwrap_or_default();
                if head.strip_suffix('\n') == Some(fingerprint.as_str()) {
                    // Only whole lines (a kill may cut the last one).
                    for l in lines {
                        match l.strip_suffix('\n') {
                            Some(r) => records.push(r.to_string()),
                            None => break,
                        }
                    }
                } else if head.ends_with('\n') || !fingerprint.starts_with(head) {
                    return Err(CheckpointError::Stale {
                        path: path.display().to_string(),
                    });
                }
                // Else a header cut short by a kill before any record: start afresh.
            }
            Ok(_) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(io(path, e)),
        }
        let mut text = format!("{fingerprint}\n");
        for r in &records {
            text.push_str(r);
            text.push('\n');
        }
        write_atomic(path, text.as_bytes()).map_err(|e| io(path, e))?;
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| io(path, e))?;
        Ok((
            Checkpoint {
                path: path.to_path_buf(),
                file,
            },
            records,
        ))
    }

    /// Appends `records` (one line each) and syncs them to disk.
    pub fn append(&mut self, records: &[String]) -> Result<(), CheckpointError> {
        let mut text = String::new();
        for r in records {
            text.push_str(&r.replace('\n', " "));
            text.push('\n');
        }
        self.file
            .write_all(text.as_bytes())
            .and_then(|_| self.file.sync_data())
            .map_err(|e| io(&self.path, e))
    }
}

/// `x` as its exact bits in hex (a record field that reads back bit for bit).
pub fn f64_hex(x: f64) -> String {
    format!("{:016x}", x.to_bits())
}

/// The inverse of [`f64_hex`].
pub fn hex_f64(s: &str) -> Option<f64> {
    u64::from_str_radix(s, 16).ok().map(f64::from_bits)
}

/// `v` as one line of JSON whose floating-point numbers are their exact bits (`"f64:<hex>"`),
/// so [`decode_exact`] gives back the same value bit for bit (plain JSON text may round a
/// float's last bit on the way back).
pub fn encode_exact<T: serde::Serialize>(v: &T) -> Result<String, String> {
    fn walk(v: serde_json::Value) -> serde_json::Value {
        use serde_json::Value;
        match v {
            Value::Number(n) if n.is_f64() => {
                Value::String(format!("f64:{}", f64_hex(n.as_f64().unwrap_or(f64::NAN))))
            }
            Value::Array(a) => Value::Array(a.into_iter().map(walk).collect()),
            Value::Object(o) => Value::Object(o.into_iter().map(|(k, v)| (k, walk(v))).collect()),
            other => other,
        }
    }
    let v = serde_json::to_value(v).map_err(|e| e.to_string())?;
    serde_json::to_string(&walk(v)).map_err(|e| e.to_string())
}

/// The inverse of [`encode_exact`].
pub fn decode_exact<T: serde::de::DeserializeOwned>(s: &str) -> Result<T, String> {
    fn walk(v: serde_json::Value) -> Result<serde_json::Value, String> {
        use serde_json::Value;
        Ok(match v {
            Value::String(s) if s.starts_with("f64:") => {
                let x = hex_f64(&s[4..]).ok_or_else(|| format!("bad number {s:?}"))?;
                Value::Number(
                    serde_json::Number::from_f64(x).ok_or_else(|| format!("non-finite {s:?}"))?,
                )
            }
            Value::Array(a) => Value::Array(a.into_iter().map(walk).collect::<Result<_, _>>()?),
            Value::Object(o) => Value::Object(
                o.into_iter()
                    .map(|(k, v)| walk(v).map(|v| (k, v)))
                    .collect::<Result<_, _>>()?,
            ),
            other => other,
        })
    }
    let v: serde_json::Value = serde_json::from_str(s).map_err(|e| e.to_string())?;
    serde_json::from_value(walk(v)?).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_survive_a_cut_and_a_rerun_and_other_runs_are_refused() {
        let dir = std::env::temp_dir().join(format!("strider-ckpt-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("c.txt");
        let _ = std::fs::remove_file(&p);
        let (mut c, r) = Checkpoint::open(&p, "run A").unwrap();
        assert!(r.is_empty());
        c.append(&["1".into(), "2".into()]).unwrap();
        drop(c);
        // A kill in the middle of a record.
        let mut f = std::fs::OpenOptions::new().append(true).open(&p).unwrap();
        f.write_all(b"3-partial").unwrap();
        drop(f);
        let (mut c, r) = Checkpoint::open(&p, "run A").unwrap();
        assert_eq!(r, vec!["1", "2"]);
        c.append(&["3".into()]).unwrap();
        drop(c);
        let (_, r) = Checkpoint::open(&p, "run A").unwrap();
        assert_eq!(r, vec!["1", "2", "3"]);
        assert!(matches!(
            Checkpoint::open(&p, "run B"),
            Err(CheckpointError::Stale { .. })
        ));
        assert_eq!(hex_f64(&f64_hex(-0.1)), Some(-0.1));
        // Exact round trip of awkward floats through the JSON record.
        let v: (Vec<f64>, u64, String) = (
            vec![0.1 + 0.2, 1.0 / 3.0, 5e-324, -1e308],
            7,
            "touchdown".to_string(),
        );
        let back: (Vec<f64>, u64, String) = decode_exact(&encode_exact(&v).unwrap()).unwrap();
        assert_eq!(
            back.0.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            v.0.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
        assert_eq!((back.1, back.2), (v.1, v.2));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
