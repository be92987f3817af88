//! The biped map's promises: rows independent of the thread count, a stopped run resumes
//! to the same bytes, shards merge into the whole map's bytes, a bad spec names its field,
//! and the fall direction reads the torso's tilt.

use std::path::{Path, PathBuf};

use strider_robustness::{BipedMap, FallDirection, MapSpec, Outcome, Summary};
use strider_sweep::{no_progress, Manifest, Shard};

/// Six short 3D walks at aligner 100/13 (fixed splays): no push, and sideways pushes of
/// 0.6 and 1.4 m/s from either side.
const SPEC: &str = r#"
preset = "3d"
aligner = [100.0, 13.0]
steps = 4
push_step = 1
[grid]
magnitude = [0.0, 0.6, 1.4]
phase = [0.3]
direction = [90.0, -90.0]
"#;

fn map() -> BipedMap {
    BipedMap::new(&MapSpec::from_toml(SPEC, "test spec").unwrap()).unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("strider-robust-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn bytes(dir: &Path) -> Vec<u8> {
    std::fs::read(dir.join(strider_robustness::ROWS)).unwrap()
}

fn pool(n: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .unwrap()
}

#[test]
fn rows_do_not_depend_on_threads_shards_or_interruptions() {
    let m = map();
    assert_eq!(m.cells(), 6);
    let (one, two, stopped, merged) = (tmp("one"), tmp("two"), tmp("stopped"), tmp("merged"));
    let (rows, complete) = pool(1)
        .install(|| m.run_in(&one, Shard::WHOLE, &no_progress))
        .unwrap();
    assert!(complete);
    pool(2)
        .install(|| m.run_in(&two, Shard::WHOLE, &no_progress))
        .unwrap();
    assert_eq!(bytes(&one), bytes(&two));

    // Stopped after two walks, then resumed: the same bytes.
    let (part, complete) = pool(1)
        .install(|| m.run_in(&stopped, Shard::WHOLE, &|done, _| done < 2))
        .unwrap();
    assert!(!complete && part.len() < 6, "{}", part.len());
    m.run_in(&stopped, Shard::WHOLE, &no_progress).unwrap();
    assert_eq!(bytes(&stopped), bytes(&one));

    // Three shards merged: the whole run's rows, and an incomplete set is refused.
    let mut parts = Vec::new();
    for k in 0..3 {
        let d = tmp(&format!("shard{k}"));
        m.run_in(&d, Shard::new(k, 3).unwrap(), &no_progress)
            .unwrap();
        parts.push(Manifest::read(&d).unwrap());
    }
    let (mm, merged_rows) = strider_robustness::merge(&parts).unwrap();
    assert_eq!(merged_rows, rows);
    mm.manifest(Shard::WHOLE)
        .write_finished(&merged, &merged_rows)
        .unwrap();
    assert_eq!(bytes(&merged), bytes(&one));
    let e = strider_robustness::merge(&parts[..2]).unwrap_err();
    assert!(e.to_string().contains("shard 2/3"), "{e}");
    assert!(e.is_bad_input());

    // The physics the rows record: no push walks; the larger push is survived less.
    let s = Summary::of(&m.map, &rows);
    assert_eq!(s.cells, 6);
    assert!(rows[0].survived() && rows[3].survived(), "{rows:?}");
    for d in &s.directions {
        assert!(d.survival[0][2] <= d.survival[0][1], "{:?}", d.survival);
    }
    for r in rows.iter().filter(|r| r.outcome == Outcome::Fell) {
        assert!(r.fall_time.is_some() && r.steps_taken < 4, "{r:?}");
    }
    for d in [one, two, stopped, merged] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn a_bad_spec_names_the_field_and_the_accepted_range() {
    let bad = |text: &str, needle: &str| {
        let e = MapSpec::from_toml(text, "s.toml")
            .and_then(|s| BipedMap::new(&s).map(|_| ()))
            .unwrap_err();
        assert!(e.to_string().contains(needle), "{e}");
        assert!(e.is_bad_input());
    };
    bad("preset = \"3d\"\n[grid]\nphase = [2.0]", "grid.phase = 2");
    bad(
        "preset = \"3d\"\n[grid]\nmagnitude = { from = 0.0, to = 1.0, n = 0 }",
        "grid.magnitude.n",
    );
    bad("preset = \"3d\"\nsteps = 3\npush_step = 3", "push_step = 3");
    bad("preset = \"3d\"\n[grid]\nspeed = [1.0]", "unknown field");
    bad("preset = \"2d\"\ncontroller = \"capture\"", "3d");
    bad(
        "preset = \"3d\"\n[grid]\nmagnitude = { from = 0.0, to = 1.0, n = 1000 }\nphase = { from = 0.0, to = 1.0, n = 1000 }",
        "cells",
    );
}

#[test]
fn the_fall_direction_is_the_walks_own_with_the_side_of_a_sideways_fall() {
    use strider_walk::{FallDirection as Walk, FallDrive};
    let drive = |forward: f64, lateral: f64| FallDrive {
        forward,
        lateral,
        stride: true,
    };
    for (d, walk, row) in [
        (drive(0.07, 0.13), Walk::Sideways, FallDirection::Left),
        (drive(-0.08, -0.12), Walk::Sideways, FallDirection::Right),
        (drive(0.68, 0.01), Walk::Forward, FallDirection::Forward),
        (drive(-0.73, -0.02), Walk::Backward, FallDirection::Backward),
    ] {
        assert_eq!(d.direction(), walk, "{d:?}");
        assert_eq!(FallDirection::of_drive(&d), row, "{d:?}");
    }
}
