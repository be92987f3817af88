//! `strider biped region`: a robustness map of the biped from a TOML spec, one row per
//! walk (`region.csv`), its manifest, summary (`region.json`) and figures; a shard of it
//! with `--shard K/N`; the merge of shard folders (`strider merge`).

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::Args;
use strider_plot::{Chart, Heatmap, Series, Style};
use strider_robustness::{BipedMap, MapSpec, Row, Summary};
use strider_sweep::Manifest;

use crate::output::{bar, follow, print_json, write_json, write_text};
use crate::sweeps::{write_timing, SweepArgs};

/// `strider biped region`.
#[derive(Args, Debug)]
pub struct RegionArgs {
    /// The map's spec (TOML: preset, controller, aligner, steps, push_step, step_x and a
    /// [grid] of magnitude, phase, direction, noise, step_down, seeds; see
    /// specs/region-ci.toml).
    #[arg(long, value_name = "SPEC.toml")]
    pub spec: PathBuf,
    /// Output folder: region.csv is appended to as walks finish (rerun to resume).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    #[command(flatten)]
    pub sweep: SweepArgs,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `strider biped region`.
pub fn run(a: &RegionArgs) -> anyhow::Result<()> {
    let text = std::fs::read_to_string(&a.spec)
        .with_context(|| format!("reading --spec {}", a.spec.display()))?;
    let spec = MapSpec::from_toml(&text, &a.spec.display().to_string())?;
    let map = BipedMap::new(&spec)?;
    let shard = a.sweep.shard;
    let t0 = std::time::Instant::now();
    let (rows, complete) = a.sweep.install(|| {
        let pb = bar(shard.len(map.cells()), &format!("biped region {shard}"));
        let r = map.run_in(&a.out, shard, &follow(&pb));
        pb.finish_and_clear();
        Ok(r?)
    })?;
    let seconds = t0.elapsed().as_secs_f64();
    let summary = write_map(&a.out, &map, &rows)?;
    let manifest = map.manifest(shard);
    a.sweep.install(|| {
        write_timing(
            &a.out,
            &manifest,
            seconds,
            serde_json::json!({"complete": complete}),
        )
    })?;
    report(a.json, &a.out, &manifest, &summary, Some(seconds))
}

fn report(
    json: bool,
    out: &Path,
    m: &Manifest,
    s: &Summary,
    seconds: Option<f64>,
) -> anyhow::Result<()> {
    if json {
        return print_json(&serde_json::json!({
            "fingerprint": m.fingerprint, "shard": m.shard, "out": out, "seconds": seconds,
            "summary": s,
        }));
    }
    println!(
        "biped region {} shard {}: {} walks: {} walked, {} fell, {} numerical failures, {} \
         refused{}; wrote {}/region.{{csv,json,sweep.json}} and figures",
        m.fingerprint,
        m.shard,
        s.cells,
        s.walked,
        s.fell,
        s.numerical,
        s.errors,
        seconds.map_or(String::new(), |t| format!(", {t:.1} s")),
        out.display()
    );
    Ok(())
}

/// Merges biped-map shard folders into `out`: returns (cells, shards).
pub fn merge_map(parts: &[(Manifest, PathBuf)], out: &Path) -> anyhow::Result<(usize, usize)> {
    let (map, rows) = strider_robustness::merge(parts)?;
    let manifest = map.manifest(strider_sweep::Shard::WHOLE);
    manifest.write_finished(out, &rows)?;
    write_map(out, &map, &rows)?;
    Ok((rows.len(), parts.len()))
}

/// The folder's results beside its rows: the spec as TOML, the summary and the figures,
/// all functions of the rows alone (so a merge writes the same bytes as one machine).
fn write_map(dir: &Path, map: &BipedMap, rows: &[Row]) -> anyhow::Result<Summary> {
    let s = Summary::of(&map.map, rows);
    write_text(&dir.join("region.spec.toml"), map.map.spec.to_toml())?;
    write_json(
        &dir.join("region.json"),
        &serde_json::json!({"spec": map.map, "summary": s}),
    )?;
    figures(dir, &s)?;
    Ok(s)
}

/// The extent covered by cells centred on `v` (sorted, roughly even).
fn extent(v: &[f64]) -> (f64, f64) {
    let (lo, hi) = (v[0], v[v.len() - 1]);
    let half = match v.len() {
        1 => 0.05 * lo.abs().max(1.0),
        n => 0.5 * (hi - lo) / (n - 1) as f64,
    };
    (lo - half, hi + half)
}

fn figures(dir: &Path, s: &Summary) -> anyhow::Result<()> {
    if s.magnitudes.len() > 1 {
        push_figures(dir, s)?;
    }
    for (name, label, pts) in [
        ("noise", "noise (m/s, sd of the touchdown kick)", &s.noise),
        ("step_down", "step down (m)", &s.step_down),
    ] {
        if pts.len() < 2 {
            continue; // one level: the summary's number says it all
        }
        let mut c = Chart::new(format!("survival vs {name}"), label, "survival");
        c.y_range = Some((0.0, 1.05));
        let series = [Series::new("all walks", pts.clone(), Style::LineMarkers)];
        strider_plot::line_chart(&dir.join(format!("region_{name}")), &c, &series)?;
    }
    Ok(())
}

/// Survival over phase x magnitude per direction, and the largest push survived.
fn push_figures(dir: &Path, s: &Summary) -> anyhow::Result<()> {
    for d in &s.directions {
        let mut hm = Heatmap::new(
            format!(
                "survival, push towards {} deg (fraction of walks that took every step)",
                d.direction
            ),
            "push magnitude (m/s)",
            "push phase (fraction of a step)",
            extent(&s.magnitudes),
            extent(&s.phases),
            d.survival.clone(),
        );
        hm.value_label = "survival".into();
        hm.value_range = Some((0.0, 1.0));
        let stem = format!("region_survival_{}deg", d.direction);
        strider_plot::heatmap(&dir.join(stem), &hm)?;
    }
    let mut chart = Chart::new(
        "largest push survived per phase, every smaller one too (none: the smallest fell)",
        "push phase (fraction of a step)",
        "push magnitude (m/s)",
    );
    chart.x_range = Some(extent(&s.phases));
    chart.y_range = Some((
        0.0,
        s.magnitudes
            .iter()
            .fold(0.0_f64, |a, &b| a.max(b))
            .max(0.01),
    ));
    let series: Vec<Series> = s
        .directions
        .iter()
        .map(|d| {
            let pts = s
                .phases
                .iter()
                .zip(&d.largest_survived)
                .map(|(&p, m)| (p, m.unwrap_or(f64::NAN)))
                .collect();
            Series::new(format!("{} deg", d.direction), pts, Style::LineMarkers)
        })
        .collect();
    strider_plot::line_chart(&dir.join("region_largest_push"), &chart, &series)?;
    Ok(())
}
