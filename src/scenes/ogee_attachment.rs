//! Whether the flow over the ogee stays on the crest and the face: the
//! separation gap and the crest suction (docs/method.md §6.3).
//!
//! Above the design head the crest pressure is sub-atmospheric and the
//! sheet follows the crest (docs/method.md §9, what the physics requires);
//! a solver that cannot carry suction lets the sheet leave the crest as a
//! free jet. These metrics make that visible:
//!
//! * `separation_gap_max_l0`: at stations every l0 of arc length along the
//!   crest and the face, the distance along the wall normal from the wall
//!   surface (the curve) to the nearest fluid particle in a strip of
//!   half-width l0 about the normal, time-averaged over the averaging
//!   window, in units of l0; its maximum and where (x/Hd). An attached
//!   flow keeps its first particle row at about l0/2 (the fluid lattice
//!   starts half a spacing off the curve).
//! * `attached`: that maximum stays below 1.5 l0 (one spacing more than an
//!   attached first row).
//! * `crest_pressure_min`: the minimum of the time-averaged wall pressure
//!   p/(rho g Hd) over the crest, x/Hd in [-0.3, 2.09], and its x/Hd.
//! * `sheet_density_min`: at the same stations, the mean n*/n0 of the
//!   fluid particles in the strip (from the wall out to the cap), averaged
//!   over the window (all particles of all samples together); its minimum
//!   and where. An incompressible sheet keeps its particles at n0 inside
//!   and its two rows under the free surface at 0.92 and 0.64 n0 (re_n =
//!   3.1 l0, a flat surface), so a sheet of k >= 4 rows on a wall averages
//!   at least about 0.85; a sheet whose particles have drifted apart into
//!   a spray (each one Surface, at P = 0, so nothing pulls them together
//!   again) averages far less, and the spray stands that much higher
//!   above the face.

use serde::{Deserialize, Serialize};

use crate::boundary::curve::Curve;
use crate::math::{dot, sub, Real, Vec2};
use crate::particles::Kind;

/// Gap stations and their running sums.
#[derive(Serialize, Deserialize)]
pub struct GapStations {
    foot: Vec<Vec2>,
    normal: Vec<Vec2>,
    tangent: Vec<Vec2>,
    x_over_hd: Vec<Real>,
    sum: Vec<Real>,
    samples: usize,
    /// Per station: sum of n*/n0 and number of fluid particles in the strip.
    density_sum: Vec<Real>,
    density_count: Vec<usize>,
    /// Gap recorded where no fluid particle is in the strip (m).
    cap: Real,
    l0: Real,
}

/// The time-averaged gap, reduced to what `metrics.json` reports.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GapResult {
    /// Largest time-averaged gap over the stations, in units of l0.
    pub max_l0: Real,
    /// x/Hd of that station.
    pub x_over_hd: Real,
    /// max_l0 < [`ATTACHED_GAP_L0`].
    pub attached: bool,
}

/// A gap below this many l0 counts as attached.
pub const ATTACHED_GAP_L0: Real = 1.5;

impl GapStations {
    /// Stations every l0 of arc length from the foot of `from` to the foot
    /// of `to` on `curve`; `cap` is the gap recorded at a station with no
    /// fluid in its strip.
    pub fn new(curve: &Curve, from: Vec2, to: Vec2, hd: Real, l0: Real, cap: Real) -> Self {
        let (s0, s1) = (curve.closest(from).s, curve.closest(to).s);
        let n = ((s1 - s0) / l0).floor().max(0.0) as usize + 1;
        let s: Vec<Real> = (0..n).map(|k| s0 + k as Real * l0).collect();
        GapStations {
            foot: s.iter().map(|&s| curve.point(s)).collect(),
            normal: s.iter().map(|&s| curve.normal(s)).collect(),
            tangent: s.iter().map(|&s| curve.tangent(s)).collect(),
            x_over_hd: s.iter().map(|&s| curve.point(s)[0] / hd).collect(),
            sum: vec![0.0; n],
            samples: 0,
            density_sum: vec![0.0; n],
            density_count: vec![0; n],
            cap,
            l0,
        }
    }

    /// The gap (m) at every station for these particles: the smallest
    /// normal distance d of a fluid particle with |tangential offset| <= l0
    /// and -l0 < d < cap (a particle slightly behind the curve counts as
    /// gap 0), or `cap`.
    pub fn measure(&self, pos: &[Vec2], kind: &[Kind]) -> Vec<Real> {
        let mut gap = vec![self.cap; self.foot.len()];
        for (r, _) in pos.iter().zip(kind).filter(|(_, k)| **k == Kind::Fluid) {
            for (k, g) in gap.iter_mut().enumerate() {
                match self.strip_offset(k, *r) {
                    Some(d) if d < *g => *g = d.max(0.0),
                    _ => {}
                }
            }
        }
        gap
    }

    /// The normal distance from station `k`'s wall point to `r` when `r`
    /// lies in the station's strip (|tangential offset| <= l0) and less than
    /// l0 behind the wall.
    fn strip_offset(&self, k: usize, r: Vec2) -> Option<Real> {
        let rel = sub(r, self.foot[k]);
        let d = dot(rel, self.normal[k]);
        (d > -self.l0 && dot(rel, self.tangent[k]).abs() <= self.l0).then_some(d)
    }

    /// Adds one sample of the sheet density: every fluid particle in a
    /// station's strip (|tangential offset| <= l0, normal distance in
    /// [-l0, cap)) adds its n*/n0 (`n` the number densities, `n0` their
    /// reference) to that station.
    pub fn add_density(&mut self, pos: &[Vec2], kind: &[Kind], n: &[Real], n0: Real) {
        for ((r, _), &ni) in pos
            .iter()
            .zip(kind)
            .zip(n)
            .filter(|((_, k), _)| **k == Kind::Fluid)
        {
            for k in 0..self.foot.len() {
                if self.strip_offset(k, *r).is_some_and(|d| d < self.cap) {
                    self.density_sum[k] += ni / n0;
                    self.density_count[k] += 1;
                }
            }
        }
    }

    /// (x/Hd, mean n*/n0 in the strip) per station that saw fluid.
    pub fn density_average(&self) -> Vec<(Real, Real)> {
        self.x_over_hd
            .iter()
            .zip(self.density_sum.iter().zip(&self.density_count))
            .filter(|(_, (_, &c))| c > 0)
            .map(|(&x, (&s, &c))| (x, s / c as Real))
            .collect()
    }

    /// The lowest mean sheet density and its x/Hd; `None` without samples.
    pub fn density_min(&self) -> Option<(Real, Real)> {
        self.density_average()
            .into_iter()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(x, d)| (d, x))
    }

    /// Adds one sample of [`GapStations::measure`].
    pub fn add(&mut self, gap: &[Real]) {
        for (s, g) in self.sum.iter_mut().zip(gap) {
            *s += g;
        }
        self.samples += 1;
    }

    /// (x/Hd, time-averaged gap / l0) per station; empty before any sample.
    pub fn average(&self) -> Vec<(Real, Real)> {
        if self.samples == 0 {
            return Vec::new();
        }
        let n = self.samples as Real;
        self.x_over_hd
            .iter()
            .zip(&self.sum)
            .map(|(&x, &s)| (x, s / n / self.l0))
            .collect()
    }

    /// The largest time-averaged gap and where; `None` before any sample.
    pub fn result(&self) -> Option<GapResult> {
        let (x, max_l0) = self
            .average()
            .into_iter()
            .max_by(|a, b| a.1.total_cmp(&b.1))?;
        Some(GapResult {
            max_l0,
            x_over_hd: x,
            attached: max_l0 < ATTACHED_GAP_L0,
        })
    }
}

/// The minimum of a wall-pressure series (x/Hd, p/(rho g Hd)) over
/// x/Hd in [x0, x1], and its x/Hd; `None` if no station lies there.
pub fn pressure_min(series: &[(Real, Real)], x0: Real, x1: Real) -> Option<(Real, Real)> {
    series
        .iter()
        .filter(|(x, p)| *x >= x0 && *x <= x1 && p.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|&(x, p)| (p, x))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::curve::Segment;

    /// A flat wall y = 0 from x = 0 to 10 (fluid above) and a sheet of
    /// fluid rows starting at height `gap` above it, with one row lifted
    /// over x in [4, 6): the measured gap is the known row height.
    #[test]
    fn gap_of_a_sheet_with_a_known_lift() {
        let l0 = 0.1;
        let wall = Curve::new(vec![Segment::Line {
            a: [0.0, 0.0],
            b: [10.0, 0.0],
        }])
        .unwrap();
        let mut st = GapStations::new(&wall, [0.0, 0.0], [10.0, 0.0], 1.0, l0, 50.0 * l0);
        let (mut pos, mut kind) = (Vec::new(), Vec::new());
        for i in 0..100 {
            let x = (i as Real + 0.5) * l0;
            // Lifted by 2.5 l0 over [4, 6): a separation bubble.
            let y0 = if (4.0..6.0).contains(&x) {
                3.0 * l0
            } else {
                0.5 * l0
            };
            for j in 0..4 {
                pos.push([x, y0 + j as Real * l0]);
                kind.push(Kind::Fluid);
            }
            // Walls and dummies below do not count.
            pos.push([x, -0.5 * l0]);
            kind.push(Kind::Wall);
        }
        let g = st.measure(&pos, &kind);
        assert!(g.len() >= 100);
        // Stations on an attached stretch see the first row at l0/2.
        assert!((g[10] - 0.5 * l0).abs() < 1e-12);
        assert!((g[50] - 3.0 * l0).abs() < 1e-12);
        st.add(&g);
        st.add(&g);
        let r = st.result().unwrap();
        assert!((r.max_l0 - 3.0).abs() < 1e-9, "{r:?}");
        assert!((4.0..=6.0).contains(&r.x_over_hd));
        assert!(!r.attached);
        // Without the lift the sheet is attached: gap 0.5 l0 everywhere
        // except the two end stations, whose strip is half empty but still
        // holds the first row.
        for (p, k) in pos.iter_mut().zip(&kind) {
            if *k == Kind::Fluid && (4.0..6.0).contains(&p[0]) {
                p[1] -= 2.5 * l0;
            }
        }
        let mut st2 = GapStations::new(&wall, [0.0, 0.0], [10.0, 0.0], 1.0, l0, 50.0 * l0);
        st2.add(&st2.measure(&pos, &kind));
        let r2 = st2.result().unwrap();
        assert!((r2.max_l0 - 0.5).abs() < 1e-9, "{r2:?}");
        assert!(r2.attached);
    }

    /// A sheet of 6 lattice rows on a flat wall whose particles carry
    /// n*/n0 = 1, except a stretch x in [4, 6) where the sheet has spread
    /// into a spray at 0.4: the mean per station is the known value, the
    /// minimum lies in the spray, and particles beyond the cap, behind the
    /// wall or of another kind do not count.
    #[test]
    fn sheet_density_of_a_sheet_with_a_spray() {
        let l0 = 0.1;
        let wall = Curve::new(vec![Segment::Line {
            a: [0.0, 0.0],
            b: [10.0, 0.0],
        }])
        .unwrap();
        let mut st = GapStations::new(&wall, [0.0, 0.0], [10.0, 0.0], 1.0, l0, 20.0 * l0);
        let (mut pos, mut kind, mut n) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..100 {
            let x = (i as Real + 0.5) * l0;
            let spray = (4.0..6.0).contains(&x);
            for j in 0..6 {
                pos.push([x, (0.5 + j as Real) * l0]);
                kind.push(Kind::Fluid);
                n.push(if spray { 0.4 } else { 1.0 } * 2.0);
            }
            // Beyond the cap, behind the wall, a wall particle: ignored.
            for (y, k) in [
                (25.0 * l0, Kind::Fluid),
                (-2.0 * l0, Kind::Fluid),
                (-0.5 * l0, Kind::Wall),
            ] {
                pos.push([x, y]);
                kind.push(k);
                n.push(0.1);
            }
        }
        st.add_density(&pos, &kind, &n, 2.0);
        st.add_density(&pos, &kind, &n, 2.0);
        let avg = st.density_average();
        let at = |x: Real| avg.iter().find(|(xs, _)| (xs - x).abs() < 1e-9).unwrap().1;
        assert!((at(2.0) - 1.0).abs() < 1e-12, "{}", at(2.0));
        assert!((at(5.0) - 0.4).abs() < 1e-12, "{}", at(5.0));
        let (d, x) = st.density_min().unwrap();
        assert!(
            (d - 0.4).abs() < 1e-12 && (4.0..6.0).contains(&x),
            "{d} at {x}"
        );
        // Without samples there is nothing to report.
        let empty = GapStations::new(&wall, [0.0, 0.0], [10.0, 0.0], 1.0, l0, 20.0 * l0);
        assert!(empty.density_min().is_none());
    }

    /// No fluid over part of the wall: those stations record the cap.
    #[test]
    fn a_dry_wall_records_the_cap() {
        let l0 = 0.1;
        let wall = Curve::new(vec![Segment::Line {
            a: [0.0, 0.0],
            b: [1.0, 0.0],
        }])
        .unwrap();
        let mut st = GapStations::new(&wall, [0.0, 0.0], [1.0, 0.0], 1.0, l0, 7.0 * l0);
        let pos = vec![[0.05, 0.05]];
        st.add(&st.measure(&pos, &[Kind::Fluid]));
        let r = st.result().unwrap();
        assert!((r.max_l0 - 7.0).abs() < 1e-9);
        assert!(r.x_over_hd > 0.1);
    }

    /// A wall-pressure field with a known minimum inside the window and a
    /// lower value outside it.
    #[test]
    fn pressure_min_in_a_window() {
        let series: Vec<(Real, Real)> = (0..=50)
            .map(|k| {
                let x = -1.0 + 0.1 * k as Real;
                (
                    x,
                    (x - 0.7).powi(2) - 0.25 - if x > 3.0 { 5.0 } else { 0.0 },
                )
            })
            .collect();
        let (p, x) = pressure_min(&series, -0.3, 2.09).unwrap();
        assert!(
            (x - 0.7).abs() < 1e-9 && (p + 0.25).abs() < 1e-9,
            "{p} at {x}"
        );
        assert!(pressure_min(&series, 5.0, 6.0).is_none());
    }
}
