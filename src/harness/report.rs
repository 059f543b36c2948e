//! `mpsbench report DIR`: reads the result folders of a sweep (never
//! re-runs physics) and writes `DIR/results.csv` and `DIR/report.md` with
//! SVG figures: error against run time with the Pareto front, the headline
//! metric against each axis, the best run per scene and metric, and the
//! diverged runs.

use std::collections::{BTreeSet, HashMap};
use std::fs;
use std::path::{Path, PathBuf};

use serde_json::{Map, Value};

use crate::output::{read_metrics, OutputError};
use crate::plot;

/// One run's record as found on disk.
#[derive(Clone, Debug)]
pub struct RunRecord {
    pub id: String,
    pub scene: String,
    pub point: Map<String, Value>,
    /// Metrics flattened one level (`probe_peaks.P1`, `warnings.speed`).
    pub metrics: Map<String, Value>,
}

use crate::output::io;

/// The run ids `dir/sweep.json` lists (None without a readable one).
pub fn planned_ids(dir: &Path) -> Option<BTreeSet<String>> {
    let text = fs::read_to_string(dir.join("sweep.json")).ok()?;
    let v: Value = serde_json::from_str(&text).ok()?;
    Some(
        v.get("runs")?
            .as_array()?
            .iter()
            .filter_map(|r| r.get("id")?.as_str().map(String::from))
            .collect(),
    )
}

/// The complete runs under `dir/runs/` that `dir/sweep.json` plans (every
/// complete run when there is no sweep.json), sorted by scene then id, and
/// the ids of the complete runs left out because the plan has no such run
/// (another configuration, an older sweep file).
pub fn read_runs(dir: &Path) -> Result<(Vec<RunRecord>, Vec<String>), OutputError> {
    let runs = dir.join("runs");
    let planned = planned_ids(dir);
    let mut out = Vec::new();
    let mut entries: Vec<PathBuf> = fs::read_dir(&runs)
        .map_err(io(&runs))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join("metrics.json").is_file())
        // A hidden folder is a run still being written (or killed then).
        .filter(|p| {
            !p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with('.'))
        })
        .collect();
    entries.sort();
    let name = |d: &Path| {
        d.file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    let (entries, left_out): (Vec<PathBuf>, Vec<PathBuf>) = entries
        .into_iter()
        .partition(|d| planned.as_ref().is_none_or(|p| p.contains(&name(d))));
    let left_out = left_out.iter().map(|d| name(d)).collect();
    for d in entries {
        let raw = read_metrics(&d)?;
        let mut metrics = Map::new();
        for (k, v) in raw {
            match v {
                Value::Object(inner) => {
                    for (ik, iv) in inner {
                        if !iv.is_object() && !iv.is_array() {
                            metrics.insert(format!("{k}.{ik}"), iv);
                        }
                    }
                }
                Value::Array(_) => {}
                v => {
                    metrics.insert(k, v);
                }
            }
        }
        let point = fs::read_to_string(d.join("point.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<Value>(&t).ok())
            .and_then(|v| v.get("point").and_then(|p| p.as_object().cloned()))
            .unwrap_or_default();
        out.push(RunRecord {
            id: d
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
            scene: metrics
                .get("scene")
                .and_then(|s| s.as_str())
                .unwrap_or("?")
                .to_string(),
            point,
            metrics,
        });
    }
    out.sort_by(|a, b| (&a.scene, &a.id).cmp(&(&b.scene, &b.id)));
    Ok((out, left_out))
}

/// What a report says before its tables: runs left out, planned runs
/// missing, and the commits the runs were made at (a report names its
/// commit; more than one is a warning, as their numbers may differ).
pub fn provenance_notes(
    runs: &[RunRecord],
    left_out: &[String],
    missing: &[String],
) -> (String, Vec<String>) {
    let mut warnings = Vec::new();
    let mut commits: Vec<(String, usize)> = Vec::new();
    for r in runs {
        let c = r
            .metrics
            .get("provenance.git_commit")
            .and_then(Value::as_str)
            .map(|c| c.chars().take(7).collect::<String>())
            .unwrap_or_else(|| "unknown".into());
        match commits.iter_mut().find(|(k, _)| *k == c) {
            Some((_, n)) => *n += 1,
            None => commits.push((c, 1)),
        }
    }
    let mut md = String::new();
    match commits.as_slice() {
        [] => {}
        [(c, _)] => md.push_str(&format!("\nRuns made at commit {c}.\n")),
        many => {
            let list: Vec<String> = many
                .iter()
                .map(|(c, n)| format!("{c} ({n} runs)"))
                .collect();
            let w = format!(
                "the runs come from {} commits: {}",
                many.len(),
                list.join(", ")
            );
            md.push_str(&format!("\n**Warning: {w}.**\n"));
            warnings.push(w);
        }
    }
    if !left_out.is_empty() {
        let w = format!(
            "{} complete runs under runs/ are not in sweep.json (another configuration or sweep file) and are left out: {}",
            left_out.len(),
            left_out.join(", ")
        );
        md.push_str(&format!("\n**Warning: {w}.**\n"));
        warnings.push(w);
    }
    if !missing.is_empty() {
        let w = format!(
            "{} runs that sweep.json plans have no complete result under runs/ (not run yet, failed, or still running) and are not in this report: {}",
            missing.len(),
            missing.join(", ")
        );
        md.push_str(&format!("\n**Warning: {w}.**\n"));
        warnings.push(w);
    }
    (md, warnings)
}

/// The ids `dir/sweep.json` plans that `runs` lacks (none without a plan).
fn missing_runs(dir: &Path, runs: &[RunRecord]) -> Vec<String> {
    let Some(planned) = planned_ids(dir) else {
        return Vec::new();
    };
    let found: BTreeSet<&str> = runs.iter().map(|r| r.id.as_str()).collect();
    planned
        .into_iter()
        .filter(|id| !found.contains(id.as_str()))
        .collect()
}

/// Columns that change from one run of the same configuration to the next.
pub const TIMING_COLUMNS: &[&str] = &[
    "wall_seconds",
    "particle_steps_per_second",
    "provenance.date_utc",
    "provenance.git_commit",
    "provenance.git_dirty",
    "provenance.cpu_model",
    "provenance.cores",
    "provenance.threads",
    "threads",
    "cpu_seconds",
    "peak_rss_bytes",
    "particle_steps_per_cpu_second",
    "fluid_particle_steps_per_cpu_second",
    "cpu_ms_per_particle_per_unit_time",
    "cpu_ms_per_fluid_particle_per_unit_time",
];

/// Whether a `results.csv` column is a cost measurement (changes from one
/// run of the same configuration to the next): [`TIMING_COLUMNS`] and the
/// per-phase times `phase_seconds.*`, `phase_cpu_seconds.*`.
pub fn is_timing_column(c: &str) -> bool {
    TIMING_COLUMNS.contains(&c)
        || c.starts_with("phase_seconds.")
        || c.starts_with("phase_cpu_seconds.")
}

pub(crate) fn cell(v: Option<&Value>) -> String {
    match v {
        None | Some(Value::Null) => String::new(),
        Some(Value::String(s)) => s.clone(),
        Some(v) => v.to_string(),
    }
}

/// The label of a run's point without the axis `skip`: "k=v" per other
/// axis, joined by `sep`; None when `skip` is the only axis. It names the
/// groups of runs that differ only in `skip` (convergence, ensembles).
pub(crate) fn other_axes(point: &Map<String, Value>, skip: &str, sep: &str) -> Option<String> {
    let parts: Vec<String> = point
        .iter()
        .filter(|(k, _)| k.as_str() != skip)
        .map(|(k, v)| format!("{k}={}", cell(Some(v))))
        .collect();
    (!parts.is_empty()).then(|| parts.join(sep))
}

/// `results.csv`: one row per run, every axis value and every metric.
pub fn results_csv(runs: &[RunRecord]) -> String {
    let axes: BTreeSet<&String> = runs.iter().flat_map(|r| r.point.keys()).collect();
    let metrics: BTreeSet<&String> = runs.iter().flat_map(|r| r.metrics.keys()).collect();
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["id".to_string(), "scene".to_string()];
    header.extend(axes.iter().map(|a| format!("axis.{a}")));
    header.extend(metrics.iter().map(|m| m.to_string()));
    let _ = w.write_record(&header);
    for r in runs {
        let mut row = vec![r.id.clone(), r.scene.clone()];
        row.extend(axes.iter().map(|a| cell(r.point.get(*a))));
        row.extend(metrics.iter().map(|m| cell(r.metrics.get(*m))));
        let _ = w.write_record(&row);
    }
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

/// The metric a scene is judged by first, and the others of its table
/// (names of its `metrics.json`, from the scene registry's
/// [`crate::scenes::SceneInfo`]; `tests/harness.rs` runs every scene and
/// checks that it writes each of them). An unknown scene has no table.
pub fn scene_metrics(scene: &str) -> (&'static str, &'static [&'static str]) {
    match crate::scenes::info(scene) {
        Some(i) => (i.report_metrics[0], i.report_metrics),
        None => ("steps", &[]),
    }
}

/// Diverged runs stopped early: their errors and times are not comparable.
pub(crate) fn diverged(r: &RunRecord) -> bool {
    r.metrics.get("diverged") == Some(&Value::Bool(true))
}

pub(crate) fn num(r: &RunRecord, k: &str) -> Option<f64> {
    r.metrics.get(k).and_then(|v| v.as_f64())
}

pub(crate) fn label(r: &RunRecord) -> String {
    if r.point.is_empty() {
        return r.id.clone();
    }
    r.point
        .iter()
        .map(|(k, v)| format!("{k}={}", cell(Some(v))))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Per run id, the scene keys of its `resolved.toml` that differ between
/// runs of the same scene and are no axis (`h_over_l0=20.0`; empty when
/// none). A sweep with one scene file at two resolutions (two `[[scenes]]`
/// entries, no axis between them) is told apart by them: in the tables'
/// run names and in the colours of the by-axis figures.
fn scene_keys(dir: &Path, runs: &[RunRecord]) -> HashMap<String, String> {
    let scene_of = |r: &RunRecord| -> Map<String, Value> {
        fs::read_to_string(dir.join("runs").join(&r.id).join("resolved.toml"))
            .ok()
            .and_then(|t| toml::from_str::<toml::Table>(&t).ok())
            .and_then(|t| t.get("scene").cloned())
            .and_then(|v| serde_json::to_value(v).ok())
            .and_then(|v| v.as_object().cloned())
            .unwrap_or_default()
    };
    let tables: Vec<Map<String, Value>> = runs.iter().map(scene_of).collect();
    let mut out = HashMap::new();
    for (r, t) in runs.iter().zip(&tables) {
        let differing: Vec<String> = t
            .iter()
            .filter(|(k, v)| {
                k.as_str() != "scene"
                    && !r.point.contains_key(k.as_str())
                    && runs
                        .iter()
                        .zip(&tables)
                        .any(|(o, ot)| o.scene == r.scene && ot.get(k.as_str()) != Some(v))
            })
            .map(|(k, v)| format!("{k}={}", cell(Some(v))))
            .collect();
        out.insert(r.id.clone(), differing.join(" "));
    }
    out
}

/// `a b`, or whichever of the two is not empty.
fn joined(a: &str, b: &str) -> String {
    match (a.is_empty(), b.is_empty()) {
        (true, _) => b.to_string(),
        (_, true) => a.to_string(),
        _ => format!("{a} {b}"),
    }
}

/// Axis values in ascending order when all are numbers (beta 0.9, 0.95,
/// 0.97), else in the order the runs gave them.
pub(crate) fn sort_categories(c: &mut [String]) {
    let nums: Option<Vec<f64>> = c.iter().map(|v| v.parse::<f64>().ok()).collect();
    if nums.is_some() {
        c.sort_by(|a, b| {
            a.parse::<f64>()
                .unwrap_or(0.0)
                .total_cmp(&b.parse::<f64>().unwrap_or(0.0))
        });
    }
}

/// Indices of the Pareto-optimal points (lower x and lower y are better).
pub fn pareto(points: &[(f64, f64)]) -> Vec<usize> {
    (0..points.len())
        .filter(|&i| {
            !(0..points.len()).any(|j| {
                j != i
                    && points[j].0 <= points[i].0
                    && points[j].1 <= points[i].1
                    && (points[j].0 < points[i].0 || points[j].1 < points[i].1)
            })
        })
        .collect()
}

/// A written report: its markdown and what its header warns of.
#[derive(Clone, Debug)]
pub struct Report {
    pub markdown: String,
    pub warnings: Vec<String>,
}

/// Writes `results.csv`, `report.md` and the figures into `dir`.
pub fn write_report(dir: &Path) -> Result<Report, OutputError> {
    let (runs, left_out) = read_runs(dir)?;
    let missing = missing_runs(dir, &runs);
    let (notes, warnings) = provenance_notes(&runs, &left_out, &missing);
    let w = |name: &str, text: &str| -> Result<(), OutputError> {
        let p = dir.join(name);
        let tmp = dir.join(format!(".{name}.tmp"));
        fs::write(&tmp, text).map_err(io(&tmp))?;
        fs::rename(&tmp, &p).map_err(io(&p))
    };
    w("results.csv", &results_csv(&runs))?;
    let mut md = format!(
        "# Sweep report\n\nGenerated by `mpsbench report {}` from {} result folders under `runs/` \
         (no physics is re-run). Every number below is read from a run's `metrics.json`; \
         `results.csv` has all of them.\n",
        dir.display(),
        runs.len()
    );
    md.push_str(&notes);
    let keys = scene_keys(dir, &runs);
    let keys_of = |r: &RunRecord| keys.get(&r.id).map_or("", String::as_str);
    let label = |r: &RunRecord| joined(keys_of(r), &label(r));
    let scenes: BTreeSet<&str> = runs.iter().map(|r| r.scene.as_str()).collect();
    for scene in scenes {
        let rs: Vec<&RunRecord> = runs.iter().filter(|r| r.scene == scene).collect();
        let (head, table) = scene_metrics(scene);
        let ok: Vec<&RunRecord> = rs
            .iter()
            .copied()
            .filter(|r| num(r, head).is_some() && !diverged(r))
            .collect();
        md.push_str(&format!("\n## {scene} ({} runs)\n\n", rs.len()));
        // Error against run time, with the Pareto front.
        let pts: Vec<(f64, f64)> = ok
            .iter()
            .map(|r| {
                (
                    num(r, "wall_seconds").unwrap_or(0.0),
                    num(r, head).unwrap_or(0.0),
                )
            })
            .collect();
        let front = pareto(&pts);
        let labels: Vec<String> = ok.iter().map(|r| label(r)).collect();
        let fig = format!("{scene}_pareto.svg");
        w(
            &fig,
            &plot::pareto_scatter(
                &format!("{scene}: {head} against run time"),
                "wall time (s)",
                head,
                &pts,
                &front,
                &labels,
            ),
        )?;
        md.push_str(&format!("![{head} against run time]({fig})\n\nPareto front ({head} against wall time, lower is better on both):\n\n| run | {head} | wall s |\n|---|---|---|\n"));
        let mut f = front.clone();
        f.sort_by(|&a, &b| pts[a].0.total_cmp(&pts[b].0));
        for i in f {
            md.push_str(&format!(
                "| {} | {:.4} | {:.1} |\n",
                labels[i], pts[i].1, pts[i].0
            ));
        }
        md.push_str(&super::cost::cost_section(&rs, label));
        // Headline metric against each axis, one colour per value of another axis.
        let axes: Vec<String> = {
            let mut a: Vec<String> = Vec::new();
            for r in &rs {
                for k in r.point.keys() {
                    if !a.contains(k) {
                        a.push(k.clone());
                    }
                }
            }
            a
        };
        let keyed = rs.iter().any(|r| !keys_of(r).is_empty());
        md.push_str(if keyed {
            "\nEach metric against each axis, runs that did not diverge (one colour per value of another axis and of the scene keys that tell the scene's entries apart):\n"
        } else {
            "\nEach metric against each axis, runs that did not diverge (one colour per value of another axis):\n"
        });
        for metric in table {
            let ok_m: Vec<&RunRecord> = rs
                .iter()
                .copied()
                .filter(|r| num(r, metric).is_some() && !diverged(r))
                .collect();
            for (ai, axis) in axes.iter().enumerate() {
                let cats: Vec<String> = {
                    let mut c: Vec<String> = Vec::new();
                    for r in &ok_m {
                        let v = cell(r.point.get(axis));
                        if !c.contains(&v) {
                            c.push(v);
                        }
                    }
                    sort_categories(&mut c);
                    c
                };
                let colour_axis = axes
                    .iter()
                    .enumerate()
                    .find(|(j, _)| *j != ai)
                    .map(|(_, a)| a.clone());
                let mut groups: Vec<(String, Vec<(usize, f64)>)> = Vec::new();
                for r in &ok_m {
                    let g = colour_axis
                        .as_ref()
                        .map(|c| format!("{c}={}", cell(r.point.get(c))))
                        .unwrap_or_default();
                    let g = joined(keys_of(r), &g);
                    let g = if g.is_empty() { "runs".to_string() } else { g };
                    let x = cats
                        .iter()
                        .position(|c| *c == cell(r.point.get(axis)))
                        .unwrap_or(0);
                    let y = num(r, metric).unwrap_or(0.0);
                    match groups.iter_mut().find(|(n, _)| *n == g) {
                        Some((_, v)) => v.push((x, y)),
                        None => groups.push((g, vec![(x, y)])),
                    }
                }
                let fig = format!("{scene}_{metric}_by_{axis}.svg");
                w(
                    &fig,
                    &plot::categorical_scatter(
                        &format!("{scene}: {metric} by {axis}"),
                        axis,
                        metric,
                        &cats,
                        &groups,
                    ),
                )?;
                md.push_str(&format!("\n![{metric} by {axis}]({fig})\n"));
            }
        }
        // Best run per metric.
        md.push_str("\nBest run per metric (smallest absolute value among runs that did not diverge):\n\n| metric | best run | value |\n|---|---|---|\n");
        for m in table {
            if let Some(b) = ok.iter().filter(|r| num(r, m).is_some()).min_by(|a, b| {
                num(a, m)
                    .unwrap_or(0.0)
                    .abs()
                    .total_cmp(&num(b, m).unwrap_or(0.0).abs())
            }) {
                md.push_str(&format!(
                    "| {m} | {} | {:.4} |\n",
                    label(b),
                    num(b, m).unwrap_or(f64::NAN)
                ));
            }
        }
        // Diverged runs.
        let div: Vec<&&RunRecord> = rs
            .iter()
            .filter(|r| r.metrics.get("diverged") == Some(&Value::Bool(true)))
            .collect();
        md.push_str(&format!("\nDiverged runs: {}\n", div.len()));
        if !div.is_empty() {
            md.push_str("\n| run | reason | step | t (s) |\n|---|---|---|---|\n");
            for r in div {
                md.push_str(&format!(
                    "| {} | {} | {} | {} |\n",
                    label(r),
                    cell(r.metrics.get("diverged_reason")),
                    cell(r.metrics.get("diverged_step")),
                    cell(r.metrics.get("diverged_time"))
                ));
            }
        }
    }
    md.push_str(&super::convergence::section(
        &runs,
        &|scene| {
            crate::scenes::info(scene)
                .map(|i| i.convergence_metrics.to_vec())
                .unwrap_or_default()
        },
        &w,
    )?);
    md.push_str(&super::ensemble::section(&runs));
    if runs.iter().any(|r| r.point.contains_key(STABILITY_AXIS)) {
        md.push_str(&stability_section(&runs, &w)?);
    }
    if runs
        .iter()
        .any(|r| r.scene == <crate::scenes::ogee::OgeeConfig as crate::scenes::Scene>::INFO.name)
    {
        md.push_str(&super::baseline::section(dir, &runs, &w)?);
    }
    w("report.md", &md)?;
    Ok(Report {
        markdown: md,
        warnings,
    })
}

/// The axis a stability map is drawn against.
pub const STABILITY_AXIS: &str = "cfl";

/// Per scene: the stability map (every other-axes combination against the
/// Courant number) and, per row, the stable values and the largest of them
/// (the stable set need not be an interval: with the density source, a
/// small dt can be unstable too).
fn stability_section(
    runs: &[RunRecord],
    w: &dyn Fn(&str, &str) -> Result<(), OutputError>,
) -> Result<String, OutputError> {
    let mut md = String::from("\n## Stability\n\nCourant number `cfl`: dt = cfl l0 / max(|u|max, U_ref). A cell is stable when the run reached its end without a divergence of docs/method.md §6.5.\n");
    let scenes: BTreeSet<&str> = runs.iter().map(|r| r.scene.as_str()).collect();
    for scene in scenes {
        let rs: Vec<&RunRecord> = runs
            .iter()
            .filter(|r| r.scene == scene && r.point.contains_key(STABILITY_AXIS))
            .collect();
        let mut cols: Vec<f64> = rs
            .iter()
            .filter_map(|r| r.point[STABILITY_AXIS].as_f64())
            .collect();
        cols.sort_by(f64::total_cmp);
        cols.dedup();
        let row_of = |r: &RunRecord| {
            r.point
                .iter()
                .filter(|(k, _)| k.as_str() != STABILITY_AXIS)
                .map(|(k, v)| format!("{k}={}", cell(Some(v))))
                .collect::<Vec<_>>()
                .join(" ")
        };
        let mut rows: Vec<String> = rs.iter().map(|r| row_of(r)).collect();
        rows.sort();
        rows.dedup();
        let mut cells = vec![vec![plot::Stability::Missing; cols.len()]; rows.len()];
        for r in &rs {
            let (Some(ri), Some(ci)) = (
                rows.iter().position(|x| *x == row_of(r)),
                cols.iter()
                    .position(|c| Some(*c) == r.point[STABILITY_AXIS].as_f64()),
            ) else {
                continue;
            };
            cells[ri][ci] = if diverged(r) {
                plot::Stability::Diverged(num(r, "diverged_time").unwrap_or(f64::NAN))
            } else {
                plot::Stability::Stable
            };
        }
        let fig = format!("{scene}_stability.svg");
        let col_names: Vec<String> = cols.iter().map(|c| format!("{c}")).collect();
        w(
            &fig,
            &plot::stability_map(
                &format!("{scene}: stability against the Courant number"),
                "cfl",
                &rows,
                &col_names,
                &cells,
            ),
        )?;
        md.push_str(&format!(
            "\n### {scene}\n\n![stability map]({fig})\n\n| variant | stable cfl | largest stable cfl | diverged cfl: reason of the largest |\n|---|---|---|---|\n"
        ));
        for (ri, row) in rows.iter().enumerate() {
            let stable: Vec<String> = (0..cols.len())
                .filter(|&k| cells[ri][k] == plot::Stability::Stable)
                .map(|k| format!("{}", cols[k]))
                .collect();
            let bad: Vec<usize> = (0..cols.len())
                .filter(|&k| matches!(cells[ri][k], plot::Stability::Diverged(_)))
                .collect();
            let reason = bad
                .last()
                .and_then(|&k| {
                    rs.iter().find(|r| {
                        row_of(r) == *row && r.point[STABILITY_AXIS].as_f64() == Some(cols[k])
                    })
                })
                .map(|r| cell(r.metrics.get("diverged_reason")))
                .unwrap_or_default();
            let bad_list: Vec<String> = bad.iter().map(|&k| format!("{}", cols[k])).collect();
            md.push_str(&format!(
                "| {row} | {} | {} | {}{} |\n",
                if stable.is_empty() {
                    "none".to_string()
                } else {
                    stable.join(", ")
                },
                stable.last().cloned().unwrap_or_else(|| "none".into()),
                if bad_list.is_empty() {
                    "-".to_string()
                } else {
                    bad_list.join(", ")
                },
                if reason.is_empty() {
                    String::new()
                } else {
                    format!(": {reason}")
                },
            ));
        }
    }
    Ok(md)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three tank runs at beta 0.97, 0.9, 0.95 (in that order on disk).
    fn fake_sweep(dir: &Path) {
        for (k, beta) in ["0.97", "0.9", "0.95"].iter().enumerate() {
            let d = dir.join("runs").join(format!("run{k}"));
            fs::create_dir_all(&d).unwrap();
            let m = serde_json::json!({
                "scene": "tank", "diverged": false, "wall_seconds": 1.0 + k as f64,
                "cpu_seconds": 1.0 + k as f64, "pressure_l2_rel": 0.02 + 0.01 * k as f64,
                "pressure_noise_rel": 0.01, "max_speed": 0.1 * (k + 1) as f64,
                "pressure_linf_rel": 0.05,
                "provenance": {"git_commit": "abcdef0123"},
            });
            fs::write(d.join("metrics.json"), m.to_string()).unwrap();
            let p = serde_json::json!({"point": {"beta": beta.parse::<f64>().unwrap()}});
            fs::write(d.join("point.json"), p.to_string()).unwrap();
        }
    }

    /// Each by-axis figure is titled and labelled with the metric it plots
    /// (it used to name the scene's headline metric in every figure).
    #[test]
    fn by_axis_figures_name_their_own_metric() {
        let dir = tempfile::tempdir().unwrap();
        fake_sweep(dir.path());
        let r = write_report(dir.path()).unwrap();
        assert!(r.warnings.is_empty(), "{:?}", r.warnings);
        assert!(r.markdown.contains("Runs made at commit abcdef0."));
        let svg = fs::read_to_string(dir.path().join("tank_max_speed_by_beta.svg")).unwrap();
        assert!(svg.contains("tank: max_speed by beta"), "title");
        assert!(
            !svg.contains("pressure_l2_rel"),
            "names the headline metric"
        );
    }

    #[test]
    fn numeric_categories_are_sorted_by_value() {
        let mut c: Vec<String> = ["0.97", "0.9", "0.95"].map(String::from).to_vec();
        sort_categories(&mut c);
        assert_eq!(c, ["0.9", "0.95", "0.97"]);
        let mut c: Vec<String> = ["wendland", "standard"].map(String::from).to_vec();
        sort_categories(&mut c);
        assert_eq!(c, ["wendland", "standard"], "names keep their order");
    }

    /// A sweep over the tank's resolution gets the convergence section: the
    /// error-against-CPU figure, the fitted orders (here error = 1/(H/l0),
    /// so p = 1 exactly) and the cheapest-run table.
    #[test]
    fn a_resolution_sweep_gets_a_convergence_section() {
        let dir = tempfile::tempdir().unwrap();
        for h in [10.0f64, 20.0, 40.0] {
            let d = dir.path().join("runs").join(format!("h{h}"));
            fs::create_dir_all(&d).unwrap();
            let m = serde_json::json!({
                "scene": "tank", "diverged": false, "wall_seconds": h * h,
                "cpu_seconds": h * h, "pressure_l2_rel": 1.0 / h,
                "pressure_noise_rel": 0.5 / h, "max_speed": 0.1, "pressure_linf_rel": 0.05,
            });
            fs::write(d.join("metrics.json"), m.to_string()).unwrap();
            let p = serde_json::json!({"point": {"h_over_l0": h, "kernel": "wendland"}});
            fs::write(d.join("point.json"), p.to_string()).unwrap();
        }
        let r = write_report(dir.path()).unwrap();
        let md = &r.markdown;
        assert!(md.contains("## Convergence: tank"), "{md}");
        assert!(
            md.contains("| kernel=wendland | 10 / 20 / 40 | 0.1000 / 0.0500 / 0.0250 |"),
            "{md}"
        );
        assert!(md.contains("1.00 (3 runs) | -0.50 (3 runs) |"), "{md}");
        assert!(dir
            .path()
            .join("tank_pressure_l2_rel_convergence.svg")
            .is_file());
    }

    /// Two entries of one scene file at two resolutions, with the same axes,
    /// are told apart in the tables and the by-axis figures by the scene key
    /// that differs, and only by that one.
    #[test]
    fn runs_of_one_scene_are_labelled_by_the_scene_keys_that_differ() {
        let dir = tempfile::tempdir().unwrap();
        fake_sweep(dir.path());
        for (k, h) in [20, 40, 40].iter().enumerate() {
            let t = format!("[scene]\nscene = \"tank\"\nh_over_l0 = {h}.0\ndepth = 0.4\n");
            fs::write(dir.path().join(format!("runs/run{k}/resolved.toml")), t).unwrap();
        }
        let (runs, _) = read_runs(dir.path()).unwrap();
        let keys = scene_keys(dir.path(), &runs);
        assert_eq!(keys["run0"], "h_over_l0=20.0");
        assert_eq!(keys["run1"], "h_over_l0=40.0");
        let md = write_report(dir.path()).unwrap().markdown;
        assert!(md.contains("| h_over_l0=20.0 beta=0.97 |"), "{md}");
        assert!(!md.contains("depth="));
        // The by-beta figure colours the two resolutions apart.
        let svg = fs::read_to_string(dir.path().join("tank_pressure_l2_rel_by_beta.svg")).unwrap();
        assert!(svg.contains("h_over_l0=20.0") && svg.contains("h_over_l0=40.0"));
    }

    /// Runs from two commits, runs the sweep does not plan, and planned runs
    /// without a result are warned of.
    #[test]
    fn mixed_commits_and_unplanned_runs_are_warned_of() {
        let dir = tempfile::tempdir().unwrap();
        fake_sweep(dir.path());
        let m = dir.path().join("runs/run2/metrics.json");
        let text = fs::read_to_string(&m)
            .unwrap()
            .replace("abcdef0123", "9999999999");
        fs::write(&m, text).unwrap();
        let plan = serde_json::json!({"runs": [{"id": "run0"}, {"id": "run2"}, {"id": "run9"}]});
        fs::write(dir.path().join("sweep.json"), plan.to_string()).unwrap();
        let r = write_report(dir.path()).unwrap();
        assert_eq!(r.warnings.len(), 3, "{:?}", r.warnings);
        assert!(r.warnings[0].contains("2 commits: abcdef0 (1 runs), 9999999 (1 runs)"));
        assert!(r.warnings[1].contains("left out: run1"));
        assert!(r.warnings[2].starts_with("1 runs that sweep.json plans"));
        assert!(r.warnings[2].ends_with("not in this report: run9"));
        assert!(r.markdown.contains("**Warning: "));
    }
}
