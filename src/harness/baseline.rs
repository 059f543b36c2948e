//! The comparison against the WC-MPS baseline (issue 6, docs/method.md §5):
//! for sweeps with ogee runs, per case and resolution the free surfaces
//! over the spillway's outline, the wall pressures and the separation gaps
//! of every run on one figure each, every run judged on what the physics
//! of §9 requires, the straight-face difference against a reference
//! profile, and C against head; for tank runs, the pressure noise. Read
//! from the result folders, never re-run.

use std::fs;
use std::path::Path;

use super::report::{cell, diverged, label, num, RunRecord};
use crate::output::OutputError;
use crate::plot;
use crate::scenes::{ogee::OgeeConfig, tank::TankConfig, Scene};

/// x/Hd range of the straight 60° face used for the excess (docs/method.md §9).
pub const FACE: (f64, f64) = (2.1, 3.2);

/// Above this H/Hd a crest must show suction (docs/method.md §9): crest
/// pressures are about atmospheric at the design head and fall below it as
/// the head rises (EM 1110-2-1603, para 3-9), so the design-head case B,
/// whose measured H/Hd comes out 1.0-1.1, is not held to it.
pub const SUCTION_ABOVE: f64 = 1.2;

/// The crest pressure, in rho g Hd, a crest above [`SUCTION_ABOVE`] must
/// reach (the section's text).
pub const SUCTION_MIN: f64 = -0.1;

/// A two-column series of a run's folder (`free_surface.csv`: x/Hd, y/Hd;
/// `wall_pressure.csv`: x/Hd, p/(rho g Hd); `separation_gap.csv`: x/Hd,
/// gap/l0), empty if missing.
fn series(dir: &Path, r: &RunRecord, file: &str) -> Vec<(f64, f64)> {
    fs::read_to_string(dir.join("runs").join(&r.id).join(file))
        .ok()
        .and_then(|text| crate::reference::profile_csv(&text).ok())
        .unwrap_or_default()
}

fn profile(dir: &Path, r: &RunRecord) -> Vec<(f64, f64)> {
    series(dir, r, "free_surface.csv")
}

/// The ogee scene of a run, from the `[scene]` table of its `resolved.toml`.
fn scene_of(dir: &Path, r: &RunRecord) -> Option<crate::scenes::ogee::OgeeConfig> {
    let scene = fs::read_to_string(dir.join("runs").join(&r.id).join("resolved.toml"))
        .ok()?
        .parse::<toml::Table>()
        .ok()?
        .get("scene")?
        .clone()
        .try_into::<crate::scenes::SceneConfig>()
        .ok()?;
    match scene {
        crate::scenes::SceneConfig::Ogee(c) => Some(c),
        _ => None,
    }
}

/// The spillway under the sheet (x/Hd, y/Hd): the vertical upstream face,
/// the crest and the straight face down to the toe, rebuilt from the scene
/// in the run's `resolved.toml`; empty when that cannot be read.
fn outline(dir: &Path, r: &RunRecord) -> Vec<(f64, f64)> {
    let Some(c) = scene_of(dir, r) else {
        return Vec::new();
    };
    let g = c.geometry(c.x_in_over_hd * c.hd, c.x_out_over_hd * c.hd);
    let Ok(curve) = g.curve() else {
        return Vec::new();
    };
    let (x0, x1) = (g.face_x() / c.hd - 1e-9, g.toe()[0] / c.hd + 1e-9);
    curve
        .sample(c.hd / 50.0)
        .into_iter()
        .map(|s| curve.point(s))
        .map(|p| (p[0] / c.hd, p[1] / c.hd))
        .filter(|p| (x0..=x1).contains(&p.0))
        .collect()
}

/// The depth h normal to a bed sloping at `theta` (rad) of an ideal-fluid
/// sheet carrying `q` (m²/s) with specific energy `e` (m) above the bed:
/// the supercritical root of e = h cos(theta) + q² / (2 g h²), the energy
/// equation of a parallel flow (pressure hydrostatic across it, in
/// g cos(theta)). None when e is below the critical energy, 1.5 h_c
/// cos(theta) with h_c³ = q² / (g cos(theta)).
pub fn supercritical_depth(e: f64, q: f64, theta: f64) -> Option<f64> {
    let g = crate::math::G;
    let f = |h: f64| h * theta.cos() + q * q / (2.0 * g * h * h);
    let hc = (q * q / (g * theta.cos())).cbrt();
    if f(hc) > e {
        return None;
    }
    // f falls from +inf at h -> 0 to its minimum at hc: bisect on (0, hc].
    let (mut lo, mut hi) = (hc * 1e-6, hc);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > e {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// The free surface y/Hd over the straight face (x/Hd in [`FACE`], every
/// 0.05 Hd) of an ideal fluid with the run's own q and head: the energy
/// above the crest E = H + V0² / 2g (V0 = q / (P + H), the approach flow)
/// conserved down to the face, where the flow is parallel to the bed, and
/// the depth from [`supercritical_depth`], stood up as h / cos(theta). An
/// outside reference for the face surface (no measured profile of this
/// crest is known, docs/method.md §9.2); friction can only slow a real
/// sheet and thicken it, so a faithful surface lies on this line or a
/// little above it. Empty without a scene, a head, or a solution.
fn ideal_sheet(dir: &Path, r: &RunRecord) -> Vec<(f64, f64)> {
    let (Some(c), Some(h_over_hd)) = (scene_of(dir, r), num(r, "head_over_hd")) else {
        return Vec::new();
    };
    let g = c.geometry(c.x_in_over_hd * c.hd, c.x_out_over_hd * c.hd);
    let (q, head, p) = (c.q, h_over_hd * c.hd, c.p_over_hd * c.hd);
    let e = head + (q / (p + head)).powi(2) / (2.0 * crate::math::G);
    let theta = c.face_angle_deg.to_radians();
    let t = g.tangent_point();
    let n = ((FACE.1 - FACE.0) / 0.05).round() as usize;
    (0..=n)
        .map(|k| FACE.0 + (FACE.1 - FACE.0) * k as f64 / n as f64)
        .filter_map(|x| {
            let bed = t[1] - theta.tan() * (x * c.hd - t[0]);
            let h = supercritical_depth(e - bed, q, theta)?;
            Some((x, (bed + h / theta.cos()) / c.hd))
        })
        .collect()
}

/// What a finished ogee run misses of the requirements of docs/method.md
/// §9 (a steady state; the sheet attached, gap below 1.5 l0; above
/// [`SUCTION_ABOVE`] a crest at or below [`SUCTION_MIN`]; mass balance within
/// 1 %), comma-separated; "none" when it misses none. C rising with head
/// compares two cases and has its own table.
pub fn misses(r: &RunRecord) -> String {
    if diverged(r) {
        return "diverged".into();
    }
    let mut m = Vec::new();
    if r.metrics.get("steady") != Some(&serde_json::Value::Bool(true)) {
        m.push("not steady");
    }
    if r.metrics.get("attached") == Some(&serde_json::Value::Bool(false)) {
        m.push("separated");
    }
    if num(r, "head_over_hd").is_some_and(|h| h > SUCTION_ABOVE)
        && num(r, "crest_pressure_min").is_none_or(|p| p > SUCTION_MIN)
    {
        m.push("no crest suction");
    }
    if num(r, "mass_balance_error").is_none_or(|e| e.abs() > 0.01) {
        m.push("mass balance");
    }
    if m.is_empty() {
        "none".into()
    } else {
        m.join(", ")
    }
}

/// Mean and max of y_s - y_ref over the face, with y_ref interpolated.
pub fn face_excess(sim: &[(f64, f64)], reference: &[(f64, f64)]) -> Option<(f64, f64)> {
    let d: Vec<f64> = sim
        .iter()
        .filter(|p| (FACE.0..=FACE.1).contains(&p.0))
        .filter_map(|&(x, y)| crate::scenes::dam_break::interpolate(reference, x).map(|yr| y - yr))
        .collect();
    if d.is_empty() {
        return None;
    }
    let mean = d.iter().sum::<f64>() / d.len() as f64;
    let max = d.iter().copied().fold(f64::MIN, f64::max);
    Some((mean, max))
}

/// "no", or when and by which rule of §6.5 the run stopped, e.g.
/// "t = 0.61 s (speed)".
fn stop_cell(r: &RunRecord) -> String {
    if !diverged(r) {
        return "no".into();
    }
    let reason = r
        .metrics
        .get("diverged_reason")
        .and_then(|v| v.as_str())
        .unwrap_or("");
    let rule = crate::diagnostics::rule_of(reason);
    match num(r, "diverged_time") {
        Some(t) => format!("t = {t:.2} s ({rule})"),
        None => format!("yes ({rule})"),
    }
}

fn is_wc(r: &RunRecord) -> bool {
    r.metrics
        .get("pressure")
        .and_then(|v| v.as_str())
        .is_some_and(|p| p == "weakly_compressible")
}

/// The wall treatment of a run (`curved`, `staircase`), from metrics.json.
fn wall_of(r: &RunRecord) -> Option<&str> {
    r.metrics.get("wall").and_then(|v| v.as_str())
}

/// The face reference of runs with wall treatment `wall` among `rs` (one
/// case at one resolution): the steady I-MPS run not separated from the
/// wall with the smallest mass-balance error, of the same wall treatment
/// when there is one, else of any, so that a model is compared with the
/// other on the same wall.
fn reference<'a>(rs: &[&'a RunRecord], wall: Option<&str>) -> Option<&'a RunRecord> {
    let candidates: Vec<&RunRecord> = rs
        .iter()
        .copied()
        .filter(|r| {
            !is_wc(r)
                && !diverged(r)
                && r.metrics.get("steady") == Some(&serde_json::Value::Bool(true))
                && r.metrics.get("attached") != Some(&serde_json::Value::Bool(false))
        })
        .collect();
    let same: Vec<&RunRecord> = candidates
        .iter()
        .copied()
        .filter(|r| wall_of(r) == wall)
        .collect();
    let pool = if same.is_empty() { candidates } else { same };
    pool.into_iter().min_by(|a, b| {
        num(a, "mass_balance_error")
            .unwrap_or(f64::MAX)
            .total_cmp(&num(b, "mass_balance_error").unwrap_or(f64::MAX))
    })
}

/// The markdown section, writing its figures through `w`.
pub fn section(
    dir: &Path,
    runs: &[RunRecord],
    w: &dyn Fn(&str, &str) -> Result<(), OutputError>,
) -> Result<String, OutputError> {
    let mut md = String::from(
        "\n## Comparison with the WC-MPS baseline\n\n\
         WC-MPS runs are those with `pressure = weakly_compressible`. Each ogee run is judged \
         on what the physics requires (docs/method.md §9: a steady state, the sheet attached \
         to crest and face, gap below 1.5 l0; above the design head (H/Hd above 1.2 here) a \
         sub-atmospheric crest, crest_pressure_min <= -0.1 rho g Hd, and C above its \
         design-head value (table `C against head`); mass balance within 1 %), not on \
         another run; `misses of §9` lists what a run fails. The straight-face \
         difference is y_s - y_ref over x/Hd in [2.1, 3.2], mean and max, per run; y_ref is the profile of the steady \
         I-MPS run that is not separated from the wall (`attached` not false), with the \
         smallest mass-balance error, of the same case at the same resolution and with the \
         same wall treatment where there is one (named below; no measured profile of this \
         crest is available), so it says how the two models differ, not which is right. \
         What says which is right is `above ideal`: y_s minus the surface of an ideal-fluid \
         sheet with the run's own q and head, its energy above the crest conserved down to \
         the face and the flow there parallel to the bed (the line in the profiles figure \
         is that of the y_ref run); friction can only thicken a real sheet, so a faithful \
         run lies on it or a little above, and a sheet that has separated or come apart \
         lies well above. `sheet n/n0 min` is the lowest mean n*/n0 across the sheet \
         (docs/method.md §6.3; a coherent sheet of four rows or more about 0.85 or more). \
         Wall-pressure roughness is the RMS deviation of p/(rho g Hd) along crest and face \
         from its own moving average over 11 stations (one spacing apart).\n",
    );
    let ogee: Vec<&RunRecord> = runs
        .iter()
        .filter(|r| r.scene == OgeeConfig::INFO.name)
        .collect();
    // One section per case and resolution: (q, l0), both from metrics.json.
    let mut groups: Vec<(f64, f64)> = ogee
        .iter()
        .filter_map(|r| Some((num(r, "q_imposed")?, num(r, "l0")?)))
        .collect();
    groups.sort_by(|a, b| a.0.total_cmp(&b.0).then(b.1.total_cmp(&a.1)));
    groups.dedup();
    for (q, l0) in groups {
        let rs: Vec<&RunRecord> = ogee
            .iter()
            .copied()
            .filter(|r| num(r, "q_imposed") == Some(q) && num(r, "l0") == Some(l0))
            .collect();
        let walls = {
            let mut w: Vec<Option<&str>> = rs.iter().map(|r| wall_of(r)).collect();
            w.sort();
            w.dedup();
            w
        };
        let mm = format!("{:.2}", l0 * 1e3);
        md.push_str(&format!(
            "\n### Ogee, q = {q} m2/s, l0 = {mm} mm ({} runs)\n\n",
            rs.len()
        ));
        // Each run's series from one of its files, labelled, empty ones left out.
        let of = |file: &str| -> Vec<(String, Vec<(f64, f64)>)> {
            rs.iter()
                .map(|r| (label(r), series(dir, r, file)))
                .filter(|l| !l.1.is_empty())
                .collect()
        };
        let mut lines = of("free_surface.csv");
        if let Some(y) = reference(&rs, None) {
            let sheet = ideal_sheet(dir, y);
            if let (false, Some(h)) = (sheet.is_empty(), num(y, "head_over_hd")) {
                lines.push((format!("ideal-fluid sheet at H/Hd = {h:.3}"), sheet));
            }
        }
        let stem = format!(
            "ogee_q{}_l0_{}mm",
            q.to_string().replace('.', "_"),
            mm.replace('.', "_")
        );
        let wall = rs.first().map(|r| outline(dir, r)).unwrap_or_default();
        let figures = [
            (
                "profiles",
                "time-averaged free surfaces over the spillway",
                "y / Hd",
                lines,
                ("spillway", wall.as_slice()),
            ),
            (
                "wall_pressure",
                "time-averaged wall pressure on crest and face",
                "p / (rho g Hd)",
                of("wall_pressure.csv"),
                ("", &[][..]),
            ),
            (
                "gap",
                "separation gap between sheet and wall (attached below 1.5)",
                "gap / l0",
                of("separation_gap.csv"),
                ("", &[][..]),
            ),
        ];
        for (name, what, y_label, lines, reference) in &figures {
            let fig = format!("{stem}_{name}.svg");
            let title = format!("Ogee q = {q} m2/s, l0 = {mm} mm: {what}");
            w(
                &fig,
                &plot::lines_over_points(&title, "x / Hd", y_label, lines, *reference),
            )?;
            md.push_str(&format!("![{name}]({fig})\n"));
        }
        md.push('\n');
        for wall in &walls {
            let named = wall.map_or(String::new(), |w| format!(" for wall = {w}"));
            match reference(&rs, *wall) {
                Some(r) => md.push_str(&format!("y_ref{named}: run `{}` ({}).\n", r.id, label(r))),
                None => md.push_str(&format!(
                    "y_ref{named}: none (no steady, attached I-MPS run of this case at this resolution).\n"
                )),
            }
        }
        md.push('\n');
        md.push_str(
            "| run | WC | diverged | misses of §9 | steady | H/Hd | C | mass balance | attached | gap max /l0 | crest p min /(rho g Hd) | sheet n/n0 min | above ideal mean /Hd | face diff. mean /Hd | face diff. max /Hd | wall p roughness | steps | CPU s |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        );
        for r in &rs {
            let ref_profile = reference(&rs, wall_of(r))
                .map(|y| profile(dir, y))
                .unwrap_or_default();
            let ex = face_excess(&profile(dir, r), &ref_profile);
            let above_ideal = face_excess(&profile(dir, r), &ideal_sheet(dir, r));
            let f = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.4}"));
            md.push_str(&format!(
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                label(r),
                if is_wc(r) { "yes" } else { "no" },
                stop_cell(r),
                misses(r),
                cell(r.metrics.get("steady")),
                f(num(r, "head_over_hd")),
                f(num(r, "discharge_coefficient")),
                f(num(r, "mass_balance_error")),
                cell(r.metrics.get("attached")),
                f(num(r, "separation_gap_max_l0")),
                f(num(r, "crest_pressure_min")),
                f(num(r, "sheet_density_min")),
                f(above_ideal.map(|e| e.0)),
                f(ex.map(|e| e.0)),
                f(ex.map(|e| e.1)),
                f(num(r, "wall_pressure_roughness")),
                cell(r.metrics.get("steps")),
                f(num(r, "cpu_seconds")),
            ));
        }
    }
    md.push_str(&c_with_head(&ogee));
    let tank: Vec<&RunRecord> = runs
        .iter()
        .filter(|r| r.scene == TankConfig::INFO.name)
        .collect();
    if !tank.is_empty() {
        md.push_str("\n### Tank: pressure against the hydrostatic solution, and its noise\n\n| run | WC | diverged | pressure_noise_rel | pressure_l2_rel | steps | CPU s |\n|---|---|---|---|---|---|---|\n");
        for r in tank {
            let f = |k: &str| num(r, k).map_or("-".into(), |v| format!("{v:.4}"));
            md.push_str(&format!(
                "| {} | {} | {} | {} | {} | {} | {} |\n",
                label(r),
                if is_wc(r) { "yes" } else { "no" },
                stop_cell(r),
                f("pressure_noise_rel"),
                f("pressure_l2_rel"),
                cell(r.metrics.get("steps")),
                f("cpu_seconds"),
            ));
        }
    }
    Ok(md)
}

/// C against head (docs/method.md §9: C rises with the head above the
/// design head): per run label and resolution, the steady runs of every
/// case in order of H/Hd, and whether C rose from the lowest head to the
/// highest. Empty when no label has two cases.
fn c_with_head(ogee: &[&RunRecord]) -> String {
    let mut keys: Vec<(String, f64)> = ogee
        .iter()
        .filter_map(|r| Some((label(r), num(r, "l0")?)))
        .collect();
    keys.sort_by(|a, b| a.0.cmp(&b.0).then(b.1.total_cmp(&a.1)));
    keys.dedup();
    let mut rows = String::new();
    for (name, l0) in keys {
        let mut pts: Vec<(f64, f64)> = ogee
            .iter()
            .filter(|r| label(r) == name && num(r, "l0") == Some(l0) && !diverged(r))
            .filter(|r| r.metrics.get("steady") == Some(&serde_json::Value::Bool(true)))
            .filter_map(|r| Some((num(r, "head_over_hd")?, num(r, "discharge_coefficient")?)))
            .collect();
        if pts.len() < 2 {
            continue;
        }
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let list: Vec<String> = pts
            .iter()
            .map(|(h, c)| format!("{c:.3} at {h:.3}"))
            .collect();
        let (lo, hi) = (pts[0].1, pts[pts.len() - 1].1);
        rows.push_str(&format!(
            "| {name} | {:.2} | {} | {} |\n",
            l0 * 1e3,
            list.join("; "),
            if hi > lo { "yes" } else { "no" }
        ));
    }
    if rows.is_empty() {
        return rows;
    }
    format!(
        "\n### Ogee: C against head\n\nSteady runs only. Above the design head C must rise \
         with the head (docs/method.md §9).\n\n| run | l0 (mm) | C at H/Hd | rises |\n\
         |---|---|---|---|\n{rows}"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A steady ogee run of case A as `section` reads it from metrics.json.
    fn ogee_run(id: &str, l0: f64, pressure: &str, attached: bool, mass: f64) -> RunRecord {
        let m = serde_json::json!({
            "q_imposed": 0.0467, "l0": l0, "pressure": pressure,
            "steady": true, "diverged": false, "attached": attached,
            "mass_balance_error": mass,
        });
        RunRecord {
            id: id.into(),
            scene: "ogee".into(),
            point: serde_json::Map::new(),
            metrics: m.as_object().unwrap().clone(),
        }
    }

    /// The face reference is a steady I-MPS run that is attached: a
    /// separated run with a smaller mass-balance error is passed over.
    #[test]
    fn the_face_reference_is_an_attached_run() {
        let run =
            |id: &str, attached: bool, mass: f64| ogee_run(id, 0.005, "implicit", attached, mass);
        let runs = [run("separated", false, 0.001), run("attached", true, 0.01)];
        let md = section(Path::new("/nonexistent"), &runs, &|_, _| Ok(())).unwrap();
        assert!(md.contains("y_ref: run `attached`"), "{md}");
    }

    /// A run is compared with the I-MPS run of its own wall treatment, even
    /// when the other wall's has the smaller mass-balance error.
    #[test]
    fn the_face_reference_has_the_runs_wall() {
        let run = |id: &str, pressure: &str, wall: &str, mass: f64| {
            let mut r = ogee_run(id, 0.005, pressure, true, mass);
            r.metrics.insert("wall".into(), wall.into());
            r
        };
        let curved = run("curved", "implicit", "curved", 0.01);
        let stair = run("stair", "implicit", "staircase", 0.001);
        let wc = run("wc", "weakly_compressible", "curved", 0.001);
        let rs = [&curved, &stair, &wc];
        assert_eq!(
            reference(&rs, Some("curved")).map(|r| r.id.as_str()),
            Some("curved")
        );
        assert_eq!(
            reference(&rs, Some("staircase")).map(|r| r.id.as_str()),
            Some("stair")
        );
        assert_eq!(
            reference(&rs, Some("other")).map(|r| r.id.as_str()),
            Some("stair")
        );
    }

    /// Each resolution of a case has its own section and its own reference:
    /// the coarse WC-MPS run is compared with the coarse I-MPS run.
    #[test]
    fn each_resolution_has_its_own_reference() {
        let run = |id: &str, l0: f64, pressure: &str| ogee_run(id, l0, pressure, true, 0.001);
        let runs = [
            run("fine", 0.00254, "implicit"),
            run("coarse", 0.00508, "implicit"),
            run("wc_coarse", 0.00508, "weakly_compressible"),
        ];
        let md = section(Path::new("/nonexistent"), &runs, &|_, _| Ok(())).unwrap();
        let coarse = md.find("l0 = 5.08 mm (2 runs)").expect("coarse section");
        let fine = md.find("l0 = 2.54 mm (1 runs)").expect("fine section");
        assert!(coarse < fine, "coarse first: {md}");
        assert!(md[coarse..fine].contains("y_ref: run `coarse`"), "{md}");
        assert!(md[fine..].contains("y_ref: run `fine`"), "{md}");
    }

    /// Each requirement of §9 is checked on its own: crest suction only
    /// above SUCTION_ABOVE, so a design-head run at atmospheric crest
    /// pressure misses nothing.
    #[test]
    fn misses_name_each_requirement_a_run_fails() {
        let mut r = ogee_run("a", 0.005, "weakly_compressible", true, 0.002);
        let set = |r: &mut RunRecord, k: &str, v: serde_json::Value| {
            r.metrics.insert(k.into(), v);
        };
        set(&mut r, "head_over_hd", 1.05.into());
        set(&mut r, "crest_pressure_min", 0.0.into());
        assert_eq!(misses(&r), "none");
        set(&mut r, "head_over_hd", 1.5.into());
        assert_eq!(misses(&r), "no crest suction");
        set(&mut r, "crest_pressure_min", (-0.5).into());
        set(&mut r, "attached", false.into());
        set(&mut r, "mass_balance_error", 0.02.into());
        assert_eq!(misses(&r), "separated, mass balance");
        set(&mut r, "diverged", true.into());
        assert_eq!(misses(&r), "diverged");
    }

    /// C against head pairs the cases of one model and resolution, lowest
    /// head first, and says whether C rose.
    #[test]
    fn c_with_head_pairs_the_cases_of_a_model() {
        let run = |id: &str, h: f64, c: f64| {
            let mut r = ogee_run(id, 0.005, "implicit", true, 0.001);
            r.metrics.insert("head_over_hd".into(), h.into());
            r.metrics.insert("discharge_coefficient".into(), c.into());
            r.point.insert(
                "variant".into(),
                id.chars().take(1).collect::<String>().into(),
            );
            r
        };
        let (a, b) = (run("a_high", 1.5, 2.3), run("a_low", 1.0, 2.1));
        let md = c_with_head(&[&a, &b]);
        assert!(
            md.contains("| variant=a | 5.00 | 2.100 at 1.000; 2.300 at 1.500 | yes |"),
            "{md}"
        );
        let falls = run("a_falls", 1.5, 2.0);
        assert!(c_with_head(&[&falls, &b]).contains("| no |"));
        let other = run("o", 1.5, 2.3);
        assert!(c_with_head(&[&other, &b]).is_empty(), "two models: no pair");
        assert!(c_with_head(&[&a]).is_empty(), "one case: no table");
    }

    /// The ideal-fluid depth solves the energy equation and is the
    /// supercritical (shallow, fast) root: below the critical depth, and
    /// thinner where the bed lies lower (more energy above it).
    #[test]
    fn supercritical_depth_solves_the_energy_equation() {
        let (q, theta) = (0.0467, 60f64.to_radians());
        let hc = (q * q / (crate::math::G * theta.cos())).cbrt();
        let energy = |h: f64| h * theta.cos() + q * q / (2.0 * crate::math::G * h * h);
        let h1 = supercritical_depth(0.15, q, theta).unwrap();
        let h2 = supercritical_depth(0.25, q, theta).unwrap();
        assert!(
            (energy(h1) - 0.15).abs() < 1e-12,
            "residual {}",
            energy(h1) - 0.15
        );
        assert!(h1 < hc && h2 < h1, "h1 {h1}, h2 {h2}, hc {hc}");
        assert!(supercritical_depth(1.4 * hc * theta.cos(), q, theta).is_none());
    }

    /// The excess is y_s - y_ref on the face only, interpolated in the reference.
    #[test]
    fn face_excess_uses_the_straight_face_only() {
        let reference = [(0.0, 0.0), (4.0, -4.0)]; // y_ref = -x
        let sim = [(1.0, 5.0), (2.2, -2.1), (3.0, -2.8), (3.5, 9.0)];
        let (mean, max) = face_excess(&sim, &reference).unwrap();
        assert!((mean - 0.15).abs() < 1e-12 && (max - 0.2).abs() < 1e-12);
        assert!(face_excess(&[(1.0, 0.0)], &reference).is_none());
    }
}
