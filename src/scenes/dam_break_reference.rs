//! The dam break against its experiments (docs/method.md §6.2): Martin &
//! Moyce's surge front and residual column (errors raw and with the best
//! time shift), and a probe's pressure against Buchner's record (§6.2.3),
//! with the figures of each.

use serde::Serialize;
use std::collections::BTreeMap;

use super::dam_break::DamBreakConfig;
use super::impact::{self, BUCHNER_PLATEAU};
use crate::math::G;
use crate::plot;
use crate::reference::{self, MM52_COLUMN, MM52_COLUMN_TABLE6, MM52_FRONT, MM52_FRONT_TABLE2};
use crate::run::RunOutput;
use crate::scenes::Scene;
use crate::solver::RHO;

/// Linear interpolation of a monotone-in-x series; `None` outside its range.
pub fn interpolate(series: &[(f64, f64)], x: f64) -> Option<f64> {
    if series.is_empty() || x < series[0].0 || x > series[series.len() - 1].0 {
        return None;
    }
    let k = series.partition_point(|s| s.0 < x);
    if k == 0 {
        return Some(series[0].1);
    }
    let (a, b) = (series[k - 1], series[k]);
    Some(if b.0 > a.0 {
        a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0)
    } else {
        b.1
    })
}

/// RMSE of a simulated series against reference points, raw and with the
/// best time shift in [-0.3, 0.3] (docs/method.md §6.2), over the reference
/// points the run reached and `valid` accepts (in the raw comparison).
#[derive(Clone, Debug, Serialize)]
pub struct SeriesError {
    pub rmse: Option<f64>,
    pub rmse_shifted: Option<f64>,
    pub shift: Option<f64>,
    /// Reference abscissae (T or tau) of the points used.
    pub points_used: Vec<f64>,
}

pub fn series_error(
    sim: &[(f64, f64)],
    reference: &[(f64, f64)],
    valid: impl Fn(f64, f64) -> bool,
) -> SeriesError {
    let used: Vec<(f64, f64)> = reference
        .iter()
        .copied()
        .filter(|&(x, _)| interpolate(sim, x).is_some_and(|v| valid(x, v)))
        .collect();
    let rmse_at = |shift: f64| -> Option<f64> {
        let mut s = 0.0;
        for &(x, y) in &used {
            // Before the simulation's first sample the front is at rest.
            let v = if x + shift < sim.first()?.0 {
                sim[0].1
            } else {
                interpolate(sim, x + shift)?
            };
            s += (v - y).powi(2);
        }
        Some((s / used.len() as f64).sqrt())
    };
    if used.is_empty() {
        return SeriesError {
            rmse: None,
            rmse_shifted: None,
            shift: None,
            points_used: vec![],
        };
    }
    let mut best: Option<(f64, f64)> = None;
    for k in -60..=60 {
        let shift = k as f64 * 0.005;
        if let Some(e) = rmse_at(shift) {
            if best.is_none_or(|(b, _)| e < b) {
                best = Some((e, shift));
            }
        }
    }
    SeriesError {
        rmse: rmse_at(0.0),
        rmse_shifted: best.map(|b| b.0),
        shift: best.map(|b| b.1),
        points_used: used.iter().map(|p| p.0).collect(),
    }
}

/// The dam break's errors against Martin & Moyce (§6.2): RMS differences
/// of the front Z(T) and the column H(tau) from the reference tables, raw
/// and after the best time shift, the shift, and the reference abscissae
/// used; `None` (null) where no reference point could be compared.
#[derive(serde::Serialize)]
struct MartinMoyceMetrics<'a> {
    front_rmse_z: Option<f64>,
    front_rmse_z_shifted: Option<f64>,
    front_shift_t: Option<f64>,
    front_points_used_t: &'a [f64],
    column_rmse_h: Option<f64>,
    column_rmse_h_shifted: Option<f64>,
    column_shift_tau: Option<f64>,
    column_points_used_tau: &'a [f64],
    /// The reference tables' names in `reference_data/`.
    reference_front: &'static str,
    reference_column: &'static str,
}

/// The front and column against Martin & Moyce (1952), n^2 = 2 (§6.2):
/// errors raw and time-shifted, and their figures.
pub(crate) fn martin_moyce(
    c: &DamBreakConfig,
    front: &[(f64, f64)],
    column: &[(f64, f64)],
    out: &mut RunOutput,
) {
    let l0 = c.l0();
    let z_wall = c.tank_length / c.column_width;
    let ref_front = reference::series(MM52_FRONT, MM52_FRONT_TABLE2, "T", "Z")
        .expect("compiled-in reference data parses (tests/dam_break.rs)");
    let ref_column = reference::series(MM52_COLUMN, MM52_COLUMN_TABLE6, "tau", "H")
        .expect("compiled-in reference data parses (tests/dam_break.rs)");
    // A front point counts while the simulated front has not reached the
    // downstream wall (within one spacing) and the reference lies inside the tank.
    let fe = series_error(front, &ref_front, |_, z| z < z_wall - l0 / c.column_width);
    let ce = series_error(column, &ref_column, |_, _| true);
    let metrics = MartinMoyceMetrics {
        front_rmse_z: fe.rmse,
        front_rmse_z_shifted: fe.rmse_shifted,
        front_shift_t: fe.shift,
        front_points_used_t: &fe.points_used,
        column_rmse_h: ce.rmse,
        column_rmse_h_shifted: ce.rmse_shifted,
        column_shift_tau: ce.shift,
        column_points_used_tau: &ce.points_used,
        reference_front: MM52_FRONT_TABLE2,
        reference_column: MM52_COLUMN_TABLE6,
    };
    out.scene_metrics.extend(crate::run::metric_map(&metrics));
    out.figures.push((
        "front.svg".into(),
        series_figure(
            "Dam break: surge front",
            "T = n t sqrt(g/a)",
            "Z = x_f / a",
            front,
            fe.shift,
            &ref_front,
            "Martin & Moyce 1952, Table 2 (n^2 = 2)",
        ),
    ));
    out.figures.push((
        "column.svg".into(),
        series_figure(
            "Dam break: residual column",
            "tau = t sqrt(g/a)",
            "H = eta / (n^2 a)",
            column,
            ce.shift,
            &ref_column,
            "Martin & Moyce 1952, Table 6 (n^2 = 2)",
        ),
    ));
}

/// Buchner's comparison (§6.2.3), per reference probe by name: the RMS
/// difference in p* and the points it used, and the simulated impact time,
/// peak, plateau and noise in the starred units; the record's own impact
/// time, peak and plateau (absent when no probe was found).
#[derive(serde::Serialize)]
struct BuchnerMetrics {
    probe_reference_rmse: BTreeMap<String, Option<f64>>,
    probe_reference_points: BTreeMap<String, usize>,
    probe_impact_time_star: BTreeMap<String, Option<f64>>,
    probe_peak_star: BTreeMap<String, Option<f64>>,
    probe_plateau_star: BTreeMap<String, Option<f64>>,
    probe_noise_star: BTreeMap<String, Option<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    reference_impact_time_star: Option<Option<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    reference_peak_star: Option<Option<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    reference_plateau_star: Option<Option<f64>>,
    reference_pressure: &'static str,
}

/// Each reference probe against Buchner's record (§6.2.3): p* = p/(rho g H)
/// over t* = t sqrt(g/H), H the column height; the summaries, the RMS
/// difference and a figure per probe.
pub(crate) fn buchner(c: &DamBreakConfig, out: &mut RunOutput) {
    let h = c.column_height;
    let (ts, rgh) = ((G / h).sqrt(), RHO * G * h);
    let exp = impact::buchner_record();
    let ts_cols = &out.timeseries;
    let mut found = Vec::new();
    for name in &c.reference_probes {
        let col = format!("p_{name}");
        let Some(k) = ts_cols.header.iter().position(|hd| *hd == col) else {
            continue;
        };
        let sim: Vec<(f64, f64)> = ts_cols
            .rows
            .iter()
            .map(|r| (r[0] * ts, r[k] / rgh))
            .collect();
        let cmp = impact::compare(&sim, &exp, c.probe_threshold, BUCHNER_PLATEAU);
        found.push((name.clone(), sim, cmp));
    }
    let per = |f: &dyn Fn(&impact::Comparison) -> Option<f64>| -> BTreeMap<String, Option<f64>> {
        found
            .iter()
            .map(|(n, _, cmp)| (n.clone(), f(cmp)))
            .collect()
    };
    let first = found.first().map(|(_, _, cmp)| &cmp.exp);
    let metrics = BuchnerMetrics {
        probe_reference_rmse: per(&|x| x.rmse),
        probe_reference_points: found
            .iter()
            .map(|(n, _, c)| (n.clone(), c.points))
            .collect(),
        probe_impact_time_star: per(&|x| x.sim.impact_time),
        probe_peak_star: per(&|x| x.sim.peak),
        probe_plateau_star: per(&|x| x.sim.plateau),
        probe_noise_star: per(&|x| x.sim.noise),
        reference_impact_time_star: first.map(|e| e.impact_time),
        reference_peak_star: first.map(|e| e.peak),
        reference_plateau_star: first.map(|e| e.plateau),
        reference_pressure: "buchner_2002_wall_pressure_y0.2H",
    };
    out.scene_metrics.extend(crate::run::metric_map(&metrics));
    for (name, sim, _) in &found {
        out.figures.push((
            format!("probe_{name}.svg"),
            plot::lines_over_points(
                &format!("Dam break: pressure at probe {name} (0.2 H on the downstream wall)"),
                "t* = t sqrt(g/H)",
                "p* = p / (rho g H)",
                &[("MPS".to_string(), sim.clone())],
                ("Buchner 2002 (digitised)", &exp),
            ),
        ));
    }
}

fn series_figure(
    title: &str,
    xl: &str,
    yl: &str,
    sim: &[(f64, f64)],
    shift: Option<f64>,
    reference: &[(f64, f64)],
    ref_label: &str,
) -> String {
    let mut lines = vec![("MPS (raw)".to_string(), sim.to_vec())];
    if let Some(dt) = shift {
        lines.push((
            format!("MPS shifted by {dt:+.3}"),
            sim.iter().map(|&(x, y)| (x - dt, y)).collect(),
        ));
    }
    plot::lines_over_points(title, xl, yl, &lines, (ref_label, reference))
}
