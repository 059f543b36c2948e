//! Writes the scaling study ([`super::scaling`]) as `points.json`,
//! `scaling.csv`, `report.md` and log-log figures.

use std::fs;
use std::path::Path;

use serde_json::{json, Value};

use super::scaling::{loglog_slope, Point};
use crate::output::OutputError;
use crate::plot;

/// The range of N (all particles) the headline slopes are fitted over:
/// 10^4 to 10^6, with room for the ladder's top point (1.01e6 particles).
const FIT: (f64, f64) = (1e4, 1.1e6);

use crate::output::io;

/// Writes the files into `dir` (created) and returns the markdown report.
/// `points` carry the water height H (m) of their scene; `header` is put
/// under the title (machine, date, command).
pub fn write(dir: &Path, points: &[(Point, f64)], header: &str) -> Result<String, OutputError> {
    fs::create_dir_all(dir).map_err(io(dir))?;
    let w = |name: &str, text: &str| -> Result<(), OutputError> {
        let p = dir.join(name);
        fs::write(&p, text).map_err(io(&p))
    };
    let all: Vec<Value> = points.iter().map(|(p, h)| p.to_json(*h)).collect();
    w(
        "points.json",
        &serde_json::to_string_pretty(&json!({ "points": all })).unwrap_or_default(),
    )?;
    let mut csv = csv::Writer::from_writer(Vec::new());
    let columns = [
        "scene",
        "h_over_l0",
        "particles",
        "fluid_particles",
        "threads",
        "steps",
        "cpu_seconds_per_step",
        "particle_steps_per_cpu_second",
        "cpu_ms_per_particle_per_unit_time",
        "ppe_iterations_mean",
        "courant_max",
        "peak_rss_bytes",
        "peak_rss_above_start_bytes_per_particle",
    ];
    let rows = points.iter().map(|(p, h)| {
        [
            p.scene.clone(),
            p.h_over_l0.to_string(),
            p.particles.to_string(),
            p.fluid_particles.to_string(),
            p.threads.to_string(),
            p.steps.to_string(),
            format!("{:.6e}", p.cpu_per_step()),
            format!("{:.6e}", p.particle_steps_per_cpu_second()),
            format!("{:.6e}", p.cpu_ms_per_particle_per_unit_time(*h)),
            format!("{:.3}", p.ppe_iterations_mean),
            format!("{:.4}", p.courant_max),
            p.peak_rss_bytes.to_string(),
            format!(
                "{:.1}",
                p.peak_rss_above_start_bytes as f64 / p.particles.max(1) as f64
            ),
        ]
    });
    let written = std::iter::once(columns.map(String::from))
        .chain(rows)
        .try_for_each(|row| csv.write_record(&row));
    let text = written
        .map_err(|e| e.to_string())
        .and_then(|()| csv.into_inner().map_err(|e| e.to_string()))
        .map(|bytes| String::from_utf8_lossy(&bytes).into_owned())
        .unwrap_or_default();
    w("scaling.csv", &text)?;

    let mut md = format!("# Performance: cost per step against N\n\n{header}\n");
    let mut scenes: Vec<&str> = points.iter().map(|(p, _)| p.scene.as_str()).collect();
    scenes.dedup();
    let mut lines = Vec::new();
    for scene in &scenes {
        let ps: Vec<&(Point, f64)> = points.iter().filter(|(p, _)| p.scene == *scene).collect();
        let xy: Vec<(f64, f64)> = ps
            .iter()
            .map(|(p, _)| (p.particles as f64, p.cpu_per_step()))
            .collect();
        let slope = loglog_slope(&xy, FIT.0, FIT.1);
        let slope_all = loglog_slope(&xy, 0.0, f64::MAX);
        // The same points (10^4 <= N <= 10^6, N of all particles) against
        // their fluid particles: the wall and dummy particles cost little
        // (no PPE row, no predictor), and their share falls as N grows.
        let fluid: Vec<(f64, f64)> = ps
            .iter()
            .filter(|(p, _)| (FIT.0..=FIT.1).contains(&(p.particles as f64)))
            .map(|(p, _)| (p.fluid_particles as f64, p.cpu_per_step()))
            .collect();
        let slope_fluid = loglog_slope(&fluid, 0.0, f64::MAX);
        lines.push((
            scene.to_string(),
            xy.iter().map(|(x, y)| (x.log10(), y.log10())).collect(),
        ));
        md.push_str(&format!(
            "\n## {scene}\n\nLog-log slope of CPU seconds per step against N: **{}** for 10^4 <= N <= 10^6, {} over all points; \
             {} against the fluid particles of the points with 10^4 <= N <= 10^6.\n\n\
             | H/l0 | N (all) | N fluid | threads | timed steps | CPU ms / step | repeats: slowest / fastest | particle-steps / CPU-s | CPU-ms / particle / unit t sqrt(g/H) | PPE it | Courant max | peak RSS MiB | RSS above start, B / particle |\n\
             |---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
            slope.map(|s| format!("{s:.3}")).unwrap_or("n/a".into()),
            slope_all.map(|s| format!("{s:.3}")).unwrap_or("n/a".into()),
            slope_fluid.map(|s| format!("{s:.3}")).unwrap_or("n/a".into()),
        ));
        for (p, h) in &ps {
            md.push_str(&format!(
                "| {} | {} | {} | {} | {} | {:.2} | {:.2} | {:.3e} | {:.3} | {:.1} | {:.3} | {:.1} | {:.0} |\n",
                p.h_over_l0,
                p.particles,
                p.fluid_particles,
                p.threads,
                p.steps,
                1e3 * p.cpu_per_step(),
                p.repeat_spread(),
                p.particle_steps_per_cpu_second(),
                p.cpu_ms_per_particle_per_unit_time(*h),
                p.ppe_iterations_mean,
                p.courant_max,
                p.peak_rss_bytes as f64 / (1u64 << 20) as f64,
                p.peak_rss_above_start_bytes as f64 / p.particles.max(1) as f64,
            ));
        }
        md.push_str("\nShare of CPU time per phase (%):\n\n| N |");
        if let Some((p0, _)) = ps.first() {
            for (name, _) in &p0.phase_cpu_seconds {
                md.push_str(&format!(" {name} |"));
            }
            md.push_str("\n|---|");
            md.push_str(&"---|".repeat(p0.phase_cpu_seconds.len()));
            md.push('\n');
        }
        for (p, _) in &ps {
            let tot: f64 = p.phase_cpu_seconds.iter().map(|x| x.1).sum();
            md.push_str(&format!("| {} |", p.particles));
            for (_, s) in &p.phase_cpu_seconds {
                md.push_str(&format!(" {:.1} |", 100.0 * s / tot.max(1e-12)));
            }
            md.push('\n');
        }
    }
    w(
        "cost_per_step.svg",
        &plot::lines_over_points(
            "CPU seconds per step against N (log10 both)",
            "log10 N (all particles)",
            "log10 CPU s / step",
            &lines,
            ("", &[]),
        ),
    )?;
    md.push_str("\n![cost per step](cost_per_step.svg)\n");
    w("report.md", &md)?;
    Ok(md)
}
