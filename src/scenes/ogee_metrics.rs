//! Measurements of the ogee run (docs/method.md §6.3, docs/method.md §9): the
//! free-surface profile, the steady-state test and its averaging window,
//! the wall pressure along crest and face, and their figures.

use serde::{Deserialize, Serialize};

use super::ogee::{Crest, OgeeConfig};
use crate::boundary::curve::Curve;
use crate::math::{norm, Real, G};
use crate::particles::{Kind, Particles};
use crate::plot;
use crate::solver::RHO;

/// Free-surface bins of width l0 centred at x0 + k l0 (§6.3).
#[derive(Serialize, Deserialize)]
pub struct Profile {
    x0: Real,
    l0: Real,
    bins: usize,
    sum: Vec<Real>,
    count: Vec<usize>,
    scratch: Vec<Vec<Real>>,
}

impl Profile {
    pub fn new(x0: Real, x1: Real, l0: Real) -> Self {
        let bins = ((x1 - x0) / l0).round() as usize + 1;
        Profile {
            x0,
            l0,
            bins,
            sum: vec![0.0; bins],
            count: vec![0; bins],
            scratch: vec![Vec::new(); bins],
        }
    }

    /// y_s per bin: the upper envelope max y + l0/2 of main-cluster fluid
    /// particles (against spray, see the note inside), then a 3-bin median
    /// filter. NaN where a bin is empty.
    pub fn measure(&mut self, p: &Particles, cluster: &[bool], l0: Real) -> Vec<Real> {
        for b in &mut self.scratch {
            b.clear();
        }
        for (i, r) in p.pos.iter().enumerate() {
            if !cluster[i] || p.kind[i] != Kind::Fluid {
                continue;
            }
            let k = ((r[0] - self.x0) / self.l0 + 0.5).floor();
            if k >= 0.0 && (k as usize) < self.bins {
                self.scratch[k as usize].push(r[1]);
            }
        }
        let raw: Vec<Real> = self
            .scratch
            .iter_mut()
            .map(|ys| {
                if ys.is_empty() {
                    return Real::NAN;
                }
                ys.sort_by(|a, b| b.total_cmp(a));
                // §6.3 takes the 2nd-highest particle when the bin holds
                // more than 10; in a bin one spacing wide that is the row
                // below the surface, a bias of -l0 (measured: the initial
                // reservoir read 0.9 Hd for a 1.0 Hd head at Hd/l0 = 10).
                // [PROJ] Here the highest is dropped only when it is more
                // than 1.5 l0 above the next one (a drop the main-cluster
                // filter let through).
                let top = if ys.len() > 10 && ys[0] - ys[1] > 1.5 * l0 {
                    ys[1]
                } else {
                    ys[0]
                };
                top + 0.5 * l0
            })
            .collect();
        (0..raw.len())
            .map(|k| {
                let mut w: Vec<Real> = raw[k.saturating_sub(1)..(k + 2).min(raw.len())]
                    .iter()
                    .copied()
                    .filter(|v| v.is_finite())
                    .collect();
                if !raw[k].is_finite() || w.is_empty() {
                    return Real::NAN;
                }
                w.sort_by(Real::total_cmp);
                if w.len() == 2 {
                    0.5 * (w[0] + w[1])
                } else {
                    w[w.len() / 2]
                }
            })
            .collect()
    }

    /// Adds one measured profile to the time average.
    pub fn accumulate(&mut self, y: &[Real]) {
        for (k, v) in y.iter().enumerate() {
            if v.is_finite() {
                self.sum[k] += v;
                self.count[k] += 1;
            }
        }
    }

    /// The time-averaged profile as (x, y) in metres, bins with data only.
    pub fn average(&self) -> Vec<(Real, Real)> {
        (0..self.bins)
            .filter(|&k| self.count[k] > 0)
            .map(|k| {
                (
                    self.x0 + k as Real * self.l0,
                    self.sum[k] / self.count[k] as Real,
                )
            })
            .collect()
    }
}

/// The steady-state test: windows of `steady_window` s, steady when the
/// mean head and the discharges through x = 0 and 2 Hd change by less than
/// the tolerance between two consecutive windows, and the fluid stored in
/// the domain changes by less than the tolerance times q; then `average_window`
/// seconds of averaging. A run that never gets steady averages over its
/// last `average_window` (and says so). The head's standard error comes
/// from batch means: the window is cut into [`BATCHES`] equal parts in time
/// and SE = sd(batch means) / sqrt(batches), which holds while a batch is
/// longer than the correlation time of the head (docs/method.md §9).
#[derive(Serialize, Deserialize)]
pub struct Steady {
    window: Real,
    tol: Real,
    min_time: Real,
    avg_len: Real,
    t_end: Real,
    q: Real,
    win_start: Real,
    head_sum: Real,
    head_n: usize,
    cross_start: [i64; 2],
    fluid_start: usize,
    prev: Option<(Real, [Real; 2])>,
    steady_time: Option<Real>,
    avg: Option<(Real, [i64; 2], usize)>,
    avg_head: (Real, usize),
    /// Sum and count of the head samples in each batch of the window.
    #[serde(default)]
    batches: [(Real, usize); BATCHES],
    last_t: Real,
}

/// Batches of the averaging window for the head's standard error.
pub const BATCHES: usize = 4;

/// What the averaging window gave.
#[derive(Clone, Debug, Default)]
pub struct Window {
    pub steady: bool,
    pub steady_time: Option<Real>,
    pub from: Option<Real>,
    pub to: Option<Real>,
    /// Mean head H over the window (m).
    pub head: Option<Real>,
    /// Standard error of `head` from the batch means (m); None with fewer
    /// than two batches holding samples.
    pub head_se: Option<Real>,
    /// Counted discharges through x = 0 and x = 2 Hd (m²/s).
    pub q_sections: [Option<Real>; 2],
    /// Discharge converted from the inflow buffer over the window (m²/s).
    pub q_inflow: Option<Real>,
}

impl Steady {
    pub fn new(c: &OgeeConfig, q: Real) -> Self {
        Steady {
            window: c.steady_window,
            tol: c.steady_tolerance,
            min_time: c.steady_min_time,
            avg_len: c.average_window,
            t_end: c.t_end,
            q,
            win_start: 0.0,
            head_sum: 0.0,
            head_n: 0,
            cross_start: [0, 0],
            fluid_start: 0,
            prev: None,
            steady_time: None,
            avg: None,
            avg_head: (0.0, 0),
            batches: [(0.0, 0); BATCHES],
            last_t: 0.0,
        }
    }

    pub fn sample(
        &mut self,
        t: Real,
        head: Real,
        crossings: &[i64],
        converted: usize,
        fluid: usize,
        l0: Real,
    ) {
        self.last_t = t;
        let cross = [crossings[0], crossings[1]];
        if self.steady_time.is_none() {
            if head.is_finite() {
                self.head_sum += head;
                self.head_n += 1;
            }
            if t - self.win_start >= self.window - 1e-9 {
                let span = t - self.win_start;
                let h = self.head_sum / self.head_n.max(1) as Real;
                let qs = [0, 1].map(|k| (cross[k] - self.cross_start[k]) as Real * l0 * l0 / span);
                // The storage rate: fluid gained or lost per unit time, as a discharge.
                let storage = (fluid as Real - self.fluid_start as Real) * l0 * l0 / span;
                if let Some((h0, q0)) = self.prev {
                    let still = (h - h0).abs() <= self.tol * h.abs()
                        && (0..2).all(|k| (qs[k] - q0[k]).abs() <= self.tol * self.q)
                        && storage.abs() <= self.tol * self.q;
                    if still && t >= self.min_time && self.head_n > 0 {
                        self.steady_time = Some(t);
                    }
                }
                self.prev = Some((h, qs));
                self.win_start = t;
                self.head_sum = 0.0;
                self.head_n = 0;
                self.cross_start = cross;
                self.fluid_start = fluid;
            }
        }
        let start_avg = self.steady_time.is_some() || t >= self.t_end - self.avg_len;
        if start_avg && self.avg.is_none() {
            self.avg = Some((t, cross, converted));
            return;
        }
        if let (Some((from, ..)), true) = (self.avg, head.is_finite()) {
            self.avg_head.0 += head;
            self.avg_head.1 += 1;
            let k = ((t - from) / self.avg_len * BATCHES as Real).floor();
            let b = &mut self.batches[(k.max(0.0) as usize).min(BATCHES - 1)];
            b.0 += head;
            b.1 += 1;
        }
    }

    /// True while samples belong to the averaging window.
    pub fn averaging(&self) -> bool {
        self.avg.is_some()
    }

    /// Steady state plus the averaging window reached.
    pub fn done(&self, t: Real) -> bool {
        self.steady_time
            .is_some_and(|ts| t >= ts + self.avg_len - 1e-9)
    }

    pub fn result(&self, crossings: &[i64], converted: usize, l0: Real) -> Window {
        let Some((from, c0, conv0)) = self.avg else {
            return Window::default();
        };
        let span = self.last_t - from;
        let ok = span > 0.0;
        let rate = |n: i64| (ok).then(|| n as Real * l0 * l0 / span);
        Window {
            steady: self.steady_time.is_some(),
            steady_time: self.steady_time,
            from: Some(from),
            to: Some(self.last_t),
            head: (self.avg_head.1 > 0).then(|| self.avg_head.0 / self.avg_head.1 as Real),
            head_se: batch_se(&self.batches),
            q_sections: [rate(crossings[0] - c0[0]), rate(crossings[1] - c0[1])],
            q_inflow: rate(converted as i64 - conv0 as i64),
        }
    }
}

/// Stations every l0 of arc length along the crest and the face, from the
/// top of the vertical upstream face to the toe.
pub struct WallStations {
    s: Vec<Real>,
    x_over_hd: Vec<Real>,
    hd: Real,
}

/// Running sums of the station pressures.
#[derive(Serialize, Deserialize)]
pub struct WallAverage {
    x_over_hd: Vec<Real>,
    sum: Vec<Real>,
    count: Vec<usize>,
}

impl WallStations {
    pub fn new(curve: &Curve, c: &OgeeConfig, l0: Real) -> Self {
        let hd = c.hd;
        let face_top = match c.crest {
            Crest::ThreeArc => [c.x_face(), -0.13599 * hd],
            Crest::TwoArc => [c.x_face(), -0.12586 * hd],
        };
        let toe = c.geometry(-10.0 * hd, 10.0 * hd).toe();
        let (s0, s1) = (curve.closest(face_top).s, curve.closest(toe).s);
        let n = ((s1 - s0) / l0).floor() as usize + 1;
        let s: Vec<Real> = (0..n).map(|k| s0 + k as Real * l0).collect();
        let x_over_hd = s.iter().map(|&s| curve.point(s)[0] / hd).collect();
        WallStations { s, x_over_hd, hd }
    }

    pub fn accumulator(&self) -> WallAverage {
        WallAverage {
            x_over_hd: self.x_over_hd.clone(),
            sum: vec![0.0; self.s.len()],
            count: vec![0; self.s.len()],
        }
    }

    /// p/(rho g Hd) at each station: Wall-particle pressures averaged along
    /// s with the hat weight 1 - |s_i - s_k|/l0 (§6.3 "kernel-averaged over
    /// ±l0"); NaN where no wall particle is near.
    pub fn measure(&self, p: &Particles, curve: &Curve, l0: Real) -> Vec<Real> {
        let (lo, hi) = (self.s[0] - l0, self.s[self.s.len() - 1] + l0);
        let walls: Vec<(Real, Real)> = (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Wall)
            .filter_map(|i| {
                let f = curve.closest(p.pos[i]);
                (f.s > lo && f.s < hi).then_some((f.s, p.pressure[i]))
            })
            .collect();
        self.s
            .iter()
            .map(|&sk| {
                let (mut pw, mut ww) = (0.0, 0.0);
                for &(s, pr) in &walls {
                    let w = 1.0 - (s - sk).abs() / l0;
                    if w > 0.0 {
                        pw += w * pr;
                        ww += w;
                    }
                }
                if ww > 0.0 {
                    pw / ww / (RHO * G * self.hd)
                } else {
                    Real::NAN
                }
            })
            .collect()
    }
}

impl WallAverage {
    pub fn add(&mut self, v: &[Real]) {
        for (k, x) in v.iter().enumerate() {
            if x.is_finite() {
                self.sum[k] += x;
                self.count[k] += 1;
            }
        }
    }

    /// (x/Hd, p/(rho g Hd)) at stations with data.
    pub fn average(&self) -> Vec<(Real, Real)> {
        (0..self.sum.len())
            .filter(|&k| self.count[k] > 0)
            .map(|k| (self.x_over_hd[k], self.sum[k] / self.count[k] as Real))
            .collect()
    }
}

/// RMS deviation of a series from its own centred moving average over
/// ±`half` points (the wall-pressure smoothness of issue 6); None if too short.
pub fn roughness(series: &[(Real, Real)], half: usize) -> Option<Real> {
    let n = series.len();
    if n < 2 * half + 1 {
        return None;
    }
    let dev: Vec<Real> = (half..n - half)
        .map(|k| {
            let avg = series[k - half..=k + half]
                .iter()
                .map(|v| v.1)
                .sum::<Real>()
                / (2 * half + 1) as Real;
            series[k].1 - avg
        })
        .collect();
    Some((dev.iter().map(|d| d * d).sum::<Real>() / dev.len() as Real).sqrt())
}

/// Profile errors against a reference (x/Hd, y/Hd), §6.3.
#[derive(Clone, Debug, Default)]
pub struct ProfileError {
    pub rmse: Option<Real>,
    /// max |y_s - y_ref| over the straight face x/Hd in [2.1, 3.2].
    pub face_max: Option<Real>,
    /// mean of y_s - y_ref there (> 0: the simulation is too high).
    pub face_mean: Option<Real>,
    pub points: usize,
}

/// `profile` in (x/Hd, y/Hd), sorted by x; reference points outside its
/// range are not used.
pub fn profile_error(profile: &[(Real, Real)], reference: &[(Real, Real)]) -> ProfileError {
    let diffs: Vec<(Real, Real)> = reference
        .iter()
        .filter_map(|&(x, y)| super::dam_break::interpolate(profile, x).map(|ys| (x, ys - y)))
        .collect();
    if diffs.is_empty() {
        return ProfileError::default();
    }
    let rmse = (diffs.iter().map(|d| d.1 * d.1).sum::<Real>() / diffs.len() as Real).sqrt();
    let face: Vec<Real> = diffs
        .iter()
        .filter(|d| (2.1..=3.2).contains(&d.0))
        .map(|d| d.1)
        .collect();
    ProfileError {
        rmse: Some(rmse),
        face_max: (!face.is_empty()).then(|| face.iter().map(|d| d.abs()).fold(0.0, Real::max)),
        face_mean: (!face.is_empty()).then(|| face.iter().sum::<Real>() / face.len() as Real),
        points: diffs.len(),
    }
}

/// Points of the wall curve with x in [x0, x1], in units of Hd.
pub fn outline(curve: &Curve, hd: Real, x0: Real, x1: Real) -> Vec<(Real, Real)> {
    let n = (curve.length() / (0.02 * hd)).ceil() as usize;
    (0..=n)
        .map(|k| curve.point(curve.length() * k as Real / n as Real))
        .filter(|r| r[0] >= x0 && r[0] <= x1)
        .map(|r| (r[0] / hd, r[1] / hd))
        .collect()
}

/// Standard error of the mean from batch (sum, count) pairs: the sample
/// standard deviation of the batch means over sqrt(number of batches),
/// empty batches left out; None below two batches.
pub fn batch_se(batches: &[(Real, usize)]) -> Option<Real> {
    let means: Vec<Real> = batches
        .iter()
        .filter(|b| b.1 > 0)
        .map(|b| b.0 / b.1 as Real)
        .collect();
    let m = means.len();
    (m >= 2).then(|| {
        let mean = means.iter().sum::<Real>() / m as Real;
        let var = means.iter().map(|v| (v - mean).powi(2)).sum::<Real>() / (m - 1) as Real;
        (var / m as Real).sqrt()
    })
}

/// A two-column CSV with a header line.
pub fn xy_csv(header: &str, pts: &[(Real, Real)]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut rows = vec![header.split(',').map(str::to_string).collect::<Vec<_>>()];
    rows.extend(
        pts.iter()
            .map(|(x, y)| vec![format!("{x:.6}"), format!("{y:.6}")]),
    );
    for row in rows {
        w.write_record(&row).expect("a CSV row writes to memory");
    }
    String::from_utf8(w.into_inner().expect("a CSV flushes to memory")).expect("CSV of ASCII")
}

/// The averaged profile over the spillway outline, with the reference.
pub fn profile_figure(
    profile: &[(Real, Real)],
    outline: &[(Real, Real)],
    reference: Option<&[(Real, Real)]>,
    w: &Window,
) -> String {
    let label = match (w.from, w.to, w.steady) {
        (Some(a), Some(b), true) => format!("MPS, mean over t = {a:.2}-{b:.2} s (steady)"),
        (Some(a), Some(b), false) => format!("MPS, mean over t = {a:.2}-{b:.2} s (NOT steady)"),
        _ => "MPS (no averaging window)".into(),
    };
    plot::lines_over_points(
        "Ogee spillway: time-averaged free surface",
        "x / Hd",
        "y / Hd",
        &[
            (label, profile.to_vec()),
            ("spillway".into(), outline.to_vec()),
        ],
        ("reference", reference.unwrap_or(&[])),
    )
}

pub fn wall_pressure_figure(wall: &[(Real, Real)]) -> String {
    plot::lines_over_points(
        "Ogee spillway: wall pressure along crest and face (time-averaged)",
        "x / Hd",
        "p / (rho g Hd)",
        &[(
            "wall particles, averaged over ±l0 of arc".into(),
            wall.to_vec(),
        )],
        ("", &[]),
    )
}

pub fn sheet_density_figure(density: &[(Real, Real)]) -> String {
    plot::lines_over_points(
        "Ogee spillway: sheet density along crest and face (time-averaged)",
        "x / Hd",
        "mean n* / n0 of the fluid over each wall station",
        &[(
            "fluid in the strip of each station".into(),
            density.to_vec(),
        )],
        ("", &[]),
    )
}

/// Fluid particles (x, y, p, |u|) and wall positions at one time.
#[derive(Serialize, Deserialize)]
pub struct Snapshot {
    t: Real,
    fluid: Vec<(Real, Real, Real, Real)>,
    walls: Vec<(Real, Real)>,
}

impl Snapshot {
    pub fn capture(t: Real, p: &Particles) -> Self {
        Snapshot {
            t,
            fluid: (0..p.len())
                .filter(|&i| matches!(p.kind[i], Kind::Fluid | Kind::Inflow))
                .map(|i| (p.pos[i][0], p.pos[i][1], p.pressure[i], norm(p.vel[i])))
                .collect(),
            walls: (0..p.len())
                .filter(|&i| p.kind[i] == Kind::Wall)
                .map(|i| (p.pos[i][0], p.pos[i][1]))
                .collect(),
        }
    }

    /// Pressure and speed pictures (the seed's Figs. 2-3), colour ranges
    /// 0..rho g (P + H0) and 0..sqrt(2 g (P + H0)).
    pub fn figures(&self, drop: Real, u_ref: Real) -> Vec<(String, String)> {
        let name = format!("{:.2}", self.t).replace('.', "_");
        let pts = |f: fn(&(Real, Real, Real, Real)) -> Real| -> Vec<(Real, Real, Real)> {
            self.fluid.iter().map(|v| (v.0, v.1, f(v))).collect()
        };
        vec![
            (
                format!("snapshot_t{name}_pressure.svg"),
                plot::particles_coloured(
                    &format!("Ogee at t = {:.2} s: pressure", self.t),
                    &pts(|v| v.2),
                    &self.walls,
                    0.0,
                    RHO * G * drop,
                    "pressure (Pa)",
                ),
            ),
            (
                format!("snapshot_t{name}_speed.svg"),
                plot::particles_coloured(
                    &format!("Ogee at t = {:.2} s: speed", self.t),
                    &pts(|v| v.3),
                    &self.walls,
                    0.0,
                    u_ref,
                    "|u| (m/s)",
                ),
            ),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RMSE over the reference points inside the profile's range, and the
    /// face errors over x/Hd in [2.1, 3.2] only.
    #[test]
    fn profile_error_against_a_reference() {
        let profile = [(0.0, 0.0), (2.0, 0.0), (4.0, 0.0)];
        let reference = [(1.0, 0.1), (2.5, -0.2), (3.0, -0.4), (9.0, 5.0)];
        let e = profile_error(&profile, &reference);
        assert_eq!(e.points, 3);
        let rmse = ((0.01 + 0.04 + 0.16) / 3.0f64).sqrt();
        assert!((e.rmse.unwrap() - rmse).abs() < 1e-12);
        assert!((e.face_max.unwrap() - 0.4).abs() < 1e-12);
        assert!((e.face_mean.unwrap() - 0.3).abs() < 1e-12);
    }

    /// Batch means 1, 2, 3, 4 (sd sqrt(5/3)) give SE sqrt(5/3)/2; an empty
    /// batch is left out, and one batch has no SE.
    #[test]
    fn batch_standard_error() {
        let b = [(2.0, 2), (6.0, 3), (3.0, 1), (16.0, 4)];
        let se = batch_se(&b).unwrap();
        assert!((se - (5.0f64 / 3.0).sqrt() / 2.0).abs() < 1e-12, "{se}");
        let se = batch_se(&[(2.0, 2), (0.0, 0), (9.0, 3)]).unwrap();
        assert!((se - 1.0).abs() < 1e-12, "{se}");
        assert!(batch_se(&[(2.0, 2), (0.0, 0)]).is_none());
    }

    /// A flat head series gets steady after two windows; then each quarter
    /// of the averaging window holds one level 1.00, 1.01, 1.02, 1.03: the
    /// window mean is the mean of its samples, and its SE that of the four
    /// batch means, sd/2 = 0.01 sqrt(5/3)/2.
    #[test]
    fn steady_window_mean_and_batch_se() {
        let c = OgeeConfig {
            steady_min_time: 0.0,
            steady_window: 0.25,
            average_window: 1.0,
            ..OgeeConfig::default()
        };
        let mut st = Steady::new(&c, 0.02);
        let (mut t, mut from, mut sum, mut n): (Real, Option<Real>, Real, usize) =
            (0.0, None, 0.0, 0);
        for k in 1..=200 {
            t = k as Real * 0.01;
            let head = match from {
                Some(t0) => 1.0 + 0.01 * ((t - t0) / 0.25).floor().min(3.0),
                None => 1.0,
            };
            if from.is_some() {
                sum += head;
                n += 1;
            }
            st.sample(t, head, &[0, 0], 0, 100, 0.01);
            if from.is_none() && st.averaging() {
                from = Some(t);
            }
            if st.done(t) {
                break;
            }
        }
        let w = st.result(&[0, 0], 0, 0.01);
        assert!(
            w.steady && (t - from.unwrap() - 1.0).abs() < 1e-9,
            "t = {t}"
        );
        assert!(
            (w.head.unwrap() - sum / n as Real).abs() < 1e-12,
            "{:?}",
            w.head
        );
        let se = 0.01 * (5.0f64 / 3.0).sqrt() / 2.0;
        assert!((w.head_se.unwrap() - se).abs() < 1e-12, "{:?}", w.head_se);
    }

    /// The moving-average roughness of a straight line is zero, of a
    /// zig-zag its amplitude plus the window mean it leaves.
    #[test]
    fn roughness_of_line_and_zigzag() {
        let line: Vec<(f64, f64)> = (0..20).map(|k| (k as f64, 2.0 * k as f64)).collect();
        assert!(roughness(&line, 5).unwrap() < 1e-12);
        let zig: Vec<(f64, f64)> = (0..40)
            .map(|k| (k as f64, if k % 2 == 0 { 1.0 } else { -1.0 }))
            .collect();
        let r = roughness(&zig, 5).unwrap();
        // An 11-point window centred on +1 holds six -1 and five +1.
        assert!((r - (1.0 + 1.0 / 11.0)).abs() < 1e-9, "{r}");
        assert!(roughness(&zig[..5], 5).is_none());
    }
}
