//! The engine's promises on a toy cell: parallel runs equal serial ones, a stopped run
//! resumes to the same bytes, a torn line is redone, shards merge into the whole map's
//! bytes, and wrong or incomplete sets are refused.

use std::path::{Path, PathBuf};

use strider_sweep::{cell_seed, merge, no_progress, Cell, Manifest, Shard, SweepError};

/// A cell whose value depends on its index only (through its seed), with a float that
/// must survive the CSV round trip bit for bit.
#[derive(Clone, Debug, PartialEq)]
struct Toy {
    index: usize,
    value: f64,
}

impl Cell for Toy {
    fn header() -> &'static str {
        "index,value"
    }
    fn index(&self) -> usize {
        self.index
    }
    fn to_csv(&self) -> String {
        format!("{},{}", self.index, self.value)
    }
    fn from_csv(line: &str) -> Option<Self> {
        let (i, v) = line.split_once(',')?;
        Some(Toy {
            index: i.parse().ok()?,
            value: v.parse().ok()?,
        })
    }
}

fn toy(i: usize) -> Toy {
    // Some work, so that threads interleave.
    let mut x = cell_seed(7, i) as f64 / u64::MAX as f64;
    for _ in 0..2000 {
        x = (3.9 * x * (1.0 - x)).sqrt().sin().abs();
    }
    Toy { index: i, value: x }
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("strider-sweep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn manifest(cells: usize, shard: Shard) -> Manifest {
    Manifest {
        engine: "toy".into(),
        fingerprint: strider_sweep::fingerprint("toy map v1"),
        cells,
        shard,
        rows: "toy.csv".into(),
        spec: serde_json::json!({"cells": cells}),
    }
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let m = manifest(300, Shard::WHOLE);
    let (a, b) = (tmp("threads-1"), tmp("threads-2"));
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let four = rayon::ThreadPoolBuilder::new()
        .num_threads(4)
        .build()
        .unwrap();
    let ra = one.install(|| m.run_in(&a, &toy, &no_progress)).unwrap();
    let rb = four.install(|| m.run_in(&b, &toy, &no_progress)).unwrap();
    assert_eq!(ra, rb);
    assert!(ra.iter().all(Option::is_some));
    assert_eq!(files(&a), files(&b));
    let text = std::fs::read_to_string(a.join("toy.csv")).unwrap();
    let idx: Vec<usize> = text
        .lines()
        .skip(2)
        .map(|l| Toy::from_csv(l).unwrap().index)
        .collect();
    assert_eq!(
        idx,
        (0..300).collect::<Vec<_>>(),
        "a finished journal is sorted"
    );
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}

#[test]
fn a_stopped_run_resumes_to_the_same_bytes_and_a_torn_line_is_redone() {
    let m = manifest(200, Shard::WHOLE);
    let (a, b) = (tmp("resume-a"), tmp("resume-b"));
    let part = m.run_in(&a, &toy, &|d, _| d < 80).unwrap();
    let first = part.iter().flatten().count();
    assert!((80..200).contains(&first), "{first}");
    // A kill mid-write leaves a torn last line (cell 17 may or may not be done).
    let journal = a.join("toy.csv");
    let mut text = std::fs::read_to_string(&journal).unwrap();
    assert_eq!(
        text.lines().count() - 2,
        first,
        "every finished cell is on disk"
    );
    text.push_str("17,0.12");
    std::fs::write(&journal, text).unwrap();
    let ran = std::sync::atomic::AtomicUsize::new(0);
    let resumed = m
        .run_in(
            &a,
            &|i| {
                ran.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                toy(i)
            },
            &no_progress,
        )
        .unwrap();
    // Only the missing cells ran; the torn line (a valid-looking prefix without its
    // newline) was not taken for cell 17's row.
    assert_eq!(ran.into_inner(), 200 - first);
    let full = m.run_in(&b, &toy, &no_progress).unwrap();
    assert_eq!(resumed, full);
    assert_eq!(files(&a), files(&b));
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}

#[test]
fn shards_merge_into_the_whole_maps_bytes() {
    let cells = 103;
    let whole = tmp("whole");
    manifest(cells, Shard::WHOLE)
        .run_in(&whole, &toy, &no_progress)
        .unwrap();
    let root = tmp("shards");
    let mut parts = Vec::new();
    for k in 0..4 {
        let dir = root.join(format!("shard-{k}"));
        let got = manifest(cells, Shard::new(k, 4).unwrap())
            .run_in(&dir, &toy, &no_progress)
            .unwrap();
        assert_eq!(
            got.iter().flatten().count(),
            Shard::new(k, 4).unwrap().len(cells)
        );
        parts.push(Manifest::read(&dir).unwrap());
    }
    let merged = merge::<Toy>(&parts).unwrap();
    let out = root.join("merged");
    merged.manifest.write_finished(&out, &merged.rows).unwrap();
    assert_eq!(files(&out), files(&whole));
    // Three of four shards: refused, naming the missing one.
    let e = merge::<Toy>(&parts[..3]).unwrap_err();
    assert!(matches!(e, SweepError::Incomplete(_)), "{e}");
    assert!(
        e.to_string().contains("shard 3/4: not given (25 cells)"),
        "{e}"
    );
    // An interrupted shard: refused, naming it and how to resume.
    let dir = root.join("shard-2");
    let journal = dir.join("toy.csv");
    let text = std::fs::read_to_string(&journal).unwrap();
    let cut: Vec<&str> = text.lines().take(2 + 10).collect();
    std::fs::write(&journal, cut.join("\n") + "\n").unwrap();
    let e = merge::<Toy>(&parts).unwrap_err();
    assert!(e.to_string().contains("shard 2/4"), "{e}");
    assert!(e.to_string().contains("16 of 26 cells missing"), "{e}");
    assert!(e.to_string().contains("--shard 2/4"), "{e}");
    assert!(e.is_bad_input());
    // Rerunning the shard resumes it, and the merge is whole again.
    let ran = std::sync::atomic::AtomicUsize::new(0);
    manifest(cells, Shard::new(2, 4).unwrap())
        .run_in(
            &dir,
            &|i| {
                ran.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                toy(i)
            },
            &no_progress,
        )
        .unwrap();
    assert_eq!(ran.into_inner(), 16);
    let again = merge::<Toy>(&parts).unwrap();
    assert_eq!(again.rows, merged.rows);
    // The same shard twice, or a shard of another run: refused.
    let dup = vec![parts[0].clone(), parts[0].clone()];
    assert!(merge::<Toy>(&dup)
        .unwrap_err()
        .to_string()
        .contains("given twice"));
    let mut other = parts.clone();
    other[1].0.fingerprint = strider_sweep::fingerprint("toy map v2");
    assert!(merge::<Toy>(&other)
        .unwrap_err()
        .to_string()
        .contains("fingerprints differ"));
    let _ = std::fs::remove_dir_all(&root);
    let _ = std::fs::remove_dir_all(&whole);
}

#[test]
fn a_folder_of_another_run_or_shard_is_refused() {
    let dir = tmp("stale");
    manifest(20, Shard::new(0, 2).unwrap())
        .run_in(&dir, &toy, &no_progress)
        .unwrap();
    for m in [
        manifest(20, Shard::new(1, 2).unwrap()),
        Manifest {
            fingerprint: strider_sweep::fingerprint("toy map v2"),
            ..manifest(20, Shard::new(0, 2).unwrap())
        },
    ] {
        let e = m.run_in(&dir, &toy, &no_progress).unwrap_err();
        assert!(matches!(e, SweepError::StaleResults { .. }), "{e}");
    }
    // The journal alone refuses too (the manifest removed).
    std::fs::remove_file(dir.join("toy.sweep.json")).unwrap();
    let e = manifest(20, Shard::new(1, 2).unwrap())
        .run_in(&dir, &toy, &no_progress)
        .unwrap_err();
    assert!(e.to_string().contains("shard 0/2"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
