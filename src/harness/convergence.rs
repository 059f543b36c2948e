//! The convergence section of a sweep report: for a scene swept over its
//! resolution key (`h_over_l0`, `a_over_l0`, `hd_over_l0`), per metric the
//! error against CPU seconds on log-log axes with one line per variant
//! (the run's axis values less the resolution), the observed orders (error
//! against l0, error against CPU time), the Pareto front over all runs and
//! the cheapest run below a few error levels. Diverged runs are marks at
//! their CPU seconds, on a row above the curves.

use std::collections::BTreeMap;

use serde_json::Value;

use super::report::{diverged, num, other_axes, RunRecord};
use crate::output::OutputError;
use crate::plot;

/// The resolution key of a scene (what l0 is set by).
pub fn resolution_key(scene: &str) -> Option<&'static str> {
    crate::scenes::info(scene).map(|i| i.resolution_key)
}

/// The least-squares slope of log y against log x, with the number of
/// points used (positive, finite pairs); `None` below two distinct x.
pub fn log_slope(points: &[(f64, f64)]) -> Option<(f64, usize)> {
    let p: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0 && x.is_finite() && y.is_finite())
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    let n = p.len() as f64;
    let mx = p.iter().map(|q| q.0).sum::<f64>() / n;
    let my = p.iter().map(|q| q.1).sum::<f64>() / n;
    let sxx: f64 = p.iter().map(|q| (q.0 - mx).powi(2)).sum();
    if p.len() < 2 || sxx < 1e-24 {
        return None;
    }
    let sxy: f64 = p.iter().map(|q| (q.0 - mx) * (q.1 - my)).sum();
    Some((sxy / sxx, p.len()))
}

/// One run on a convergence curve.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// Resolution (the scene's key: H/l0, a/l0, Hd/l0).
    pub resolution: f64,
    pub cpu: f64,
    /// `None` for a run that diverged or has no value of the metric.
    pub error: Option<f64>,
    pub diverged: bool,
    pub label: String,
}

/// The curves of one scene and metric: variant label -> points by resolution.
pub fn curves(runs: &[&RunRecord], key: &str, metric: &str) -> BTreeMap<String, Vec<Point>> {
    let mut out: BTreeMap<String, Vec<Point>> = BTreeMap::new();
    for r in runs {
        let Some(res) = r.point.get(key).and_then(Value::as_f64) else {
            continue;
        };
        let variant = other_axes(&r.point, key, " ").unwrap_or_else(|| "runs".into());
        let error = if diverged(r) {
            None
        } else {
            num(r, metric).map(f64::abs)
        };
        out.entry(variant.clone()).or_default().push(Point {
            resolution: res,
            cpu: num(r, "cpu_seconds").unwrap_or(0.0),
            error,
            diverged: diverged(r),
            label: format!("{variant} {key}={res}"),
        });
    }
    for pts in out.values_mut() {
        pts.sort_by(|a, b| a.resolution.total_cmp(&b.resolution));
    }
    out
}

/// A fitted order and the number of runs it rests on.
pub type Order = Option<(f64, usize)>;

/// Observed orders of one curve: p in error ~ l0^p (l0 ~ 1/resolution) and
/// s in error ~ cpu^s, each with the points used.
pub fn orders(pts: &[Point]) -> (Order, Order) {
    let ok: Vec<&Point> = pts.iter().filter(|p| p.error.is_some()).collect();
    let by_l0: Vec<(f64, f64)> = ok
        .iter()
        .map(|p| (1.0 / p.resolution, p.error.unwrap_or(0.0)))
        .collect();
    let by_cpu: Vec<(f64, f64)> = ok.iter().map(|p| (p.cpu, p.error.unwrap_or(0.0))).collect();
    (log_slope(&by_l0), log_slope(&by_cpu))
}

/// Error levels for the "cheapest run below E" table: the 25th, 50th and
/// 75th percentiles of the errors, to two significant digits.
pub fn levels(errors: &[f64]) -> Vec<f64> {
    let mut e: Vec<f64> = errors.iter().copied().filter(|v| *v > 0.0).collect();
    if e.is_empty() {
        return Vec::new();
    }
    e.sort_by(f64::total_cmp);
    let mut out: Vec<f64> = [0.25, 0.5, 0.75]
        .iter()
        .map(|q| {
            // Rounded up to two significant digits, so the run the level
            // came from is at or below it.
            let v = e[((e.len() - 1) as f64 * q).round() as usize];
            let mag = 10f64.powf(v.log10().floor() - 1.0);
            let up = (v / mag * (1.0 - 1e-9)).ceil() * mag;
            format!("{up:.1e}").parse::<f64>().unwrap_or(up)
        })
        .collect();
    out.dedup();
    out
}

/// The run of least CPU time with an error at or below `e`.
pub fn cheapest_below(all: &[Point], e: f64) -> Option<&Point> {
    all.iter()
        .filter(|p| p.error.is_some_and(|v| v <= e))
        .min_by(|a, b| a.cpu.total_cmp(&b.cpu))
}

/// The markdown and figures of the section, for every scene swept over
/// at least two values of its resolution key.
pub fn section(
    runs: &[RunRecord],
    metrics_of: &dyn Fn(&str) -> Vec<&'static str>,
    w: &dyn Fn(&str, &str) -> Result<(), OutputError>,
) -> Result<String, OutputError> {
    let mut md = String::new();
    let scenes: std::collections::BTreeSet<&str> = runs.iter().map(|r| r.scene.as_str()).collect();
    for scene in scenes {
        let Some(key) = resolution_key(scene) else {
            continue;
        };
        let rs: Vec<&RunRecord> = runs
            .iter()
            .filter(|r| r.scene == scene && r.point.contains_key(key))
            .collect();
        let mut res: Vec<f64> = rs.iter().filter_map(|r| r.point[key].as_f64()).collect();
        res.sort_by(f64::total_cmp);
        res.dedup();
        if res.len() < 2 {
            continue;
        }
        md.push_str(&format!(
            "\n## Convergence: {scene}\n\n{} runs at {key} = {}. Error is the absolute value of the metric; CPU seconds are each run's own threads' (`cpu_seconds`). Orders are least-squares slopes on log-log axes over the runs that did not diverge: p in error ~ l0^p, s in error ~ CPU^s (negative s: the error falls as the cost rises).\n",
            rs.len(),
            res.iter().map(|v| format!("{v}")).collect::<Vec<_>>().join(", ")
        ));
        for metric in metrics_of(scene) {
            let cs = curves(&rs, key, metric);
            let all: Vec<Point> = cs.values().flatten().cloned().collect();
            if all.iter().all(|p| p.error.is_none()) {
                continue;
            }
            let ok: Vec<(f64, f64)> = all
                .iter()
                .filter_map(|p| p.error.map(|e| (p.cpu, e)))
                .collect();
            let front = super::report::pareto(&ok);
            let lines: Vec<(String, Vec<(f64, f64)>)> = cs
                .iter()
                .map(|(v, pts)| {
                    let line = pts
                        .iter()
                        .filter_map(|p| p.error.map(|e| (p.cpu, e)))
                        .collect();
                    (v.clone(), line)
                })
                .collect();
            let marks: Vec<f64> = all.iter().filter(|p| p.diverged).map(|p| p.cpu).collect();
            let fig = format!("{scene}_{metric}_convergence.svg");
            w(
                &fig,
                &plot::loglog_lines(
                    &format!("{scene}: {metric} against CPU seconds"),
                    "CPU seconds",
                    metric,
                    &lines,
                    &front.iter().map(|&i| ok[i]).collect::<Vec<_>>(),
                    &marks,
                ),
            )?;
            md.push_str(&format!("\n### {metric}\n\n![{metric} against CPU seconds]({fig})\n\n| variant | {key} | error | CPU s | order p (vs l0) | order s (vs CPU) |\n|---|---|---|---|---|---|\n"));
            for (v, pts) in &cs {
                let (p, s) = orders(pts);
                let fmt = |o: Order| match o {
                    Some((v, n)) => format!("{v:.2} ({n} runs)"),
                    None => "-".into(),
                };
                let errs: Vec<String> = pts
                    .iter()
                    .map(|p| match p.error {
                        Some(e) => format!("{e:.4}"),
                        None if p.diverged => "diverged".into(),
                        None => "-".into(),
                    })
                    .collect();
                let cpus: Vec<String> = pts.iter().map(|p| format!("{:.1}", p.cpu)).collect();
                let ress: Vec<String> = pts.iter().map(|p| format!("{}", p.resolution)).collect();
                md.push_str(&format!(
                    "| {v} | {} | {} | {} | {} | {} |\n",
                    ress.join(" / "),
                    errs.join(" / "),
                    cpus.join(" / "),
                    fmt(p),
                    fmt(s)
                ));
            }
            md.push_str("\nThe cheapest run at or below each error level (the quartiles of the errors measured):\n\n| error <= | run | error | CPU s |\n|---|---|---|---|\n");
            let errors: Vec<f64> = all.iter().filter_map(|p| p.error).collect();
            for e in levels(&errors) {
                if let Some(p) = cheapest_below(&all, e) {
                    md.push_str(&format!(
                        "| {e} | {} | {:.4} | {:.1} |\n",
                        p.label,
                        p.error.unwrap_or(f64::NAN),
                        p.cpu
                    ));
                }
            }
            let with_error: Vec<&Point> = all.iter().filter(|p| p.error.is_some()).collect();
            let mut on_front: Vec<&Point> = front.iter().map(|&i| with_error[i]).collect();
            on_front.sort_by(|a, b| a.cpu.total_cmp(&b.cpu));
            md.push_str(&format!(
                "\nPareto front, cheapest first (no other run has both less error and less CPU): {}.\n",
                on_front
                    .iter()
                    .map(|p| format!(
                        "{} ({:.4}, {:.1} s)",
                        p.label,
                        p.error.unwrap_or(f64::NAN),
                        p.cpu
                    ))
                    .collect::<Vec<_>>()
                    .join("; ")
            ));
        }
    }
    Ok(md)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slopes_recover_a_power_law() {
        // error = 3 l0^2 at l0 = 1/10 .. 1/80.
        let pts: Vec<(f64, f64)> = [10.0, 20.0, 40.0, 80.0]
            .iter()
            .map(|r: &f64| (1.0 / r, 3.0 / (r * r)))
            .collect();
        let (s, n) = log_slope(&pts).unwrap();
        assert!((s - 2.0).abs() < 1e-12 && n == 4, "{s}");
        assert!(log_slope(&pts[..1]).is_none());
        assert!(log_slope(&[(1.0, 1.0), (1.0, 2.0)]).is_none());
    }

    #[test]
    fn levels_and_the_cheapest_run_below_them() {
        let p = |res: f64, cpu: f64, e: Option<f64>| Point {
            resolution: res,
            cpu,
            error: e,
            diverged: e.is_none(),
            label: format!("{res}"),
        };
        let all = [
            p(10.0, 1.0, Some(0.08)),
            p(20.0, 4.0, Some(0.04)),
            p(40.0, 30.0, Some(0.02)),
            p(80.0, 9.0, None),
        ];
        assert_eq!(levels(&[0.08, 0.04, 0.02]), vec![0.04, 0.08]);
        assert_eq!(levels(&[0.0123, 0.0456, 0.0789]), vec![0.046, 0.079]);
        // Rounded up: the smallest error of two is its own level, not below it.
        assert_eq!(levels(&[0.0123, 0.0456]), vec![0.013, 0.046]);
        assert_eq!(cheapest_below(&all, 0.05).unwrap().resolution, 20.0);
        assert_eq!(cheapest_below(&all, 0.02).unwrap().resolution, 40.0);
        assert!(
            cheapest_below(&all, 0.01).is_none(),
            "a diverged run never counts"
        );
        let (p_l0, p_cpu) = orders(&all);
        assert!((p_l0.unwrap().0 - 1.0).abs() < 1e-12 && p_l0.unwrap().1 == 3);
        assert!(p_cpu.unwrap().0 < 0.0);
    }
}
