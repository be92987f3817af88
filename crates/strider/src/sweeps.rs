//! What every map command shares: `--shard K/N` and `--threads`, the timing record, and
//! `strider merge DIR... --out MERGED`, which hands merged rows back to the engine that
//! wrote them so the merged folder equals a single machine's run byte for byte.

use std::path::{Path, PathBuf};

use clap::Args;
use strider_sweep::{Manifest, Shard};

use crate::output::{print_json, write_json};

/// `--shard` and `--threads` of a map command.
#[derive(Args, Debug, Clone)]
pub struct SweepArgs {
    /// Run only the cells with index mod N == K (shard K of N, e.g. one Slurm array task)
    /// into --out, with the same folder layout as the whole map; `strider merge` joins the
    /// shards' folders. Default 0/1: the whole map.
    #[arg(long, value_name = "K/N", default_value = "0/1")]
    pub shard: Shard,
    /// Worker threads (default: all cores, or RAYON_NUM_THREADS).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
}

impl SweepArgs {
    /// Runs `job` on a pool of the requested size.
    pub fn install<T: Send>(
        &self,
        job: impl FnOnce() -> anyhow::Result<T> + Send,
    ) -> anyhow::Result<T> {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(n) = self.threads {
            if !(1..=1024).contains(&n) {
                return Err(crate::output::usage(format!(
                    "--threads = {n}; accepted: 1 ..= 1024"
                )));
            }
            b = b.num_threads(n);
        }
        b.build()?.install(job)
    }
}

/// Writes `<rows stem>.timing.json` beside a sweep's manifest: the wall time of this
/// invocation and the threads it had. The one file of a map folder that is not a result
/// (it differs from run to run); everything else is byte for byte reproducible.
pub fn write_timing(
    dir: &Path,
    manifest: &Manifest,
    seconds: f64,
    extra: serde_json::Value,
) -> anyhow::Result<()> {
    let stem = manifest.rows.strip_suffix(".csv").unwrap_or(&manifest.rows);
    let mut v = serde_json::json!({
        "seconds": seconds,
        "threads": rayon::current_num_threads(),
        "shard": manifest.shard,
        "cells": manifest.shard.len(manifest.cells),
    });
    if let (Some(m), serde_json::Value::Object(e)) = (v.as_object_mut(), extra) {
        m.extend(e);
    }
    write_json(&dir.join(format!("{stem}.timing.json")), &v)
}

/// `strider merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// Shard folders (or their `*.sweep.json` manifests) of one map.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Folder for the merged map.
    #[arg(long, value_name = "MERGED")]
    pub out: PathBuf,
    /// Print a JSON summary.
    #[arg(long)]
    pub json: bool,
}

/// Merges the shards and writes the whole map's folder through its engine.
pub fn merge_cmd(a: &MergeArgs) -> anyhow::Result<()> {
    let parts = a
        .dirs
        .iter()
        .map(|d| Manifest::read(d))
        .collect::<Result<Vec<_>, _>>()?;
    let engine = parts[0].0.engine.clone();
    let (cells, shards) = match engine.as_str() {
        strider_control::study::REGION_ENGINE => crate::simple::merge_region(&parts, &a.out)?,
        strider_robustness::ENGINE => crate::region::merge_map(&parts, &a.out)?,
        other => {
            return Err(crate::output::usage(format!(
                "{}: engine {other:?}; accepted: {} | {}",
                a.dirs[0].display(),
                strider_control::study::REGION_ENGINE,
                strider_robustness::ENGINE
            )))
        }
    };
    let shard_times: Vec<serde_json::Value> = parts
        .iter()
        .map(|(m, d)| {
            let stem = m.rows.strip_suffix(".csv").unwrap_or(&m.rows);
            let t = std::fs::read_to_string(d.join(format!("{stem}.timing.json")))
                .ok()
                .and_then(|s| serde_json::from_str::<serde_json::Value>(&s).ok());
            serde_json::json!({"folder": d, "shard": m.shard, "timing": t})
        })
        .collect();
    let m = parts[0].0.whole();
    write_timing(
        &a.out,
        &m,
        0.0,
        serde_json::json!({"merged_from": shard_times}),
    )?;
    if a.json {
        return print_json(&serde_json::json!({
            "engine": engine, "fingerprint": m.fingerprint, "cells": cells,
            "shards": shards, "out": a.out,
        }));
    }
    println!(
        "merged {shards} shards of {engine} {} ({cells} cells) into {}",
        m.fingerprint,
        a.out.display()
    );
    Ok(())
}
