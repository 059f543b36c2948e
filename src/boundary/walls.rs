//! Boundary particles for walls made of curves (docs/method.md §3.2, §3.5,
//! §3.7): the staircase lattice (BC-A), curve-conforming wall and dummy
//! layers (BC-B, `curved`) and the single curve-conforming layer of the
//! wall-weight treatment (BC-C, `wall_weight`), the fluid next to them, and
//! the build-time number-density check of §3.5 item 6.
//!
//! Convention [PROJ]: the curve is the physical wall surface, and particle
//! layers sit at half-integer distances from it: boundary layer k at
//! phi = -(k + 1/2) l0, fluid from phi = +l0/2. This is how the staircase of
//! a lattice aligned with a flat wall already sits, so BC-A and BC-B give the
//! same particles on flat walls (§3.5, last line) and every treatment sees
//! the same geometry. (§3.5 item 2 puts layer 0 on the curve itself; that
//! would move the curved walls half a spacing into the fluid relative to the
//! staircase.)

use std::collections::HashMap;

use crate::boundary::curve::{Curve, PhiGrid};
use crate::boundary::wall_weight::WallWeight;
use crate::boundary::Domain;
use crate::kernel::{Kernel, Radii};
use crate::math::{norm2, sub, Real, Vec2};
use crate::particles::{Kind, Particles};

/// A domain bounded by one composite curve, with its signed distance cached
/// on a background grid (§3.6).
pub struct CurveDomain {
    pub curve: Curve,
    pub grid: PhiGrid,
    /// Outside this box a particle counts as lost (§6.5).
    pub bounds: (Vec2, Vec2),
}

impl Domain for CurveDomain {
    fn phi(&self, p: Vec2) -> Real {
        self.grid.phi(p)
    }

    fn bounds(&self) -> (Vec2, Vec2) {
        self.bounds
    }

    fn wall_frame(&self, p: Vec2, h: Real) -> (Real, Vec2) {
        let foot = self.curve.closest(p);
        (self.curve.curvature_avg(foot.s, h), foot.normal)
    }
}

/// Points of a uniform square lattice `origin + (i, j) l0` inside the box.
pub fn lattice(origin: Vec2, l0: Real, (lo, hi): (Vec2, Vec2)) -> Vec<Vec2> {
    let i0 = ((lo[0] - origin[0]) / l0).ceil() as i64;
    let i1 = ((hi[0] - origin[0]) / l0).floor() as i64;
    let j0 = ((lo[1] - origin[1]) / l0).ceil() as i64;
    let j1 = ((hi[1] - origin[1]) / l0).floor() as i64;
    let mut out = Vec::new();
    for j in j0..=j1 {
        for i in i0..=i1 {
            out.push([origin[0] + i as Real * l0, origin[1] + j as Real * l0]);
        }
    }
    out
}

/// A hash grid of accepted points answering "is any point closer than d?".
pub(crate) struct PointSet {
    cell: Real,
    map: HashMap<(i64, i64), Vec<Vec2>>,
}

impl PointSet {
    pub(crate) fn new(cell: Real) -> Self {
        PointSet {
            cell,
            map: HashMap::new(),
        }
    }

    fn key(&self, p: Vec2) -> (i64, i64) {
        (
            (p[0] / self.cell).floor() as i64,
            (p[1] / self.cell).floor() as i64,
        )
    }

    /// Any stored point closer than `d` (d <= cell).
    pub(crate) fn near(&self, p: Vec2, d: Real) -> bool {
        let (ci, cj) = self.key(p);
        (-1..=1).any(|di| {
            (-1..=1).any(|dj| {
                self.map
                    .get(&(ci + di, cj + dj))
                    .is_some_and(|v| v.iter().any(|q| norm2(sub(*q, p)) < d * d))
            })
        })
    }

    pub(crate) fn insert(&mut self, p: Vec2) {
        let k = self.key(p);
        self.map.entry(k).or_default().push(p);
    }
}

/// BC-B (`curved`, `layers` = N_d) and BC-C (`wall_weight`, `layers` = 0):
/// layer 0 (Wall) at phi = -l0/2 and layers k = 1..N_d (Dummy) at
/// phi = -(k + 1/2) l0, each resampled by its own arc length (§3.5 items
/// 2-5); a point closer than 0.6 l0 to an accepted one (layers processed
/// from k = 0 outward) is dropped. `keep` may exclude points (the box of the
/// scene). Returns (walls, dummies) added.
pub fn curved_layers(
    curve: &Curve,
    l0: Real,
    layers: usize,
    keep: impl Fn(Vec2) -> bool,
    out: &mut Particles,
) -> (usize, usize) {
    let mut accepted = PointSet::new(l0);
    let (mut walls, mut dummies) = (0, 0);
    for k in 0..=layers {
        let d = -(k as Real + 0.5) * l0;
        for lp in curve.offset_layer(d, l0) {
            if !keep(lp.pos) || accepted.near(lp.pos, 0.6 * l0) {
                continue;
            }
            accepted.insert(lp.pos);
            if k == 0 {
                out.push(lp.pos, Kind::Wall);
                walls += 1;
            } else {
                out.push(lp.pos, Kind::Dummy);
                dummies += 1;
            }
        }
    }
    (walls, dummies)
}

/// Fluid positions in a region next to a curve (§3.7): the lattice points
/// with phi > 0 (BC-A) or, for curve-conforming walls, the lattice points
/// with phi >= l0/2 thinned to make room for `layers` fluid offset layers
/// at phi = (k + 1/2) l0 (lattice points closer than 0.8 l0 to a layer
/// point are removed). `inside` selects the region to fill.
///
/// §3.7 asks for 2 layers; measured on a convex wall of radius 12 l0 with
/// re = 3.1 l0, 2 layers leave n/n0 = 0.962 one spacing off the wall (the
/// gap between the second layer and the lattice is within re), so callers
/// pass ceil(re_max/l0) + 1 layers, enough for the first layer not to see
/// the lattice [PROJ].
pub fn fluid_next_to(
    domain: &CurveDomain,
    l0: Real,
    lattice_points: &[Vec2],
    conforming: bool,
    layers: usize,
    inside: impl Fn(Vec2) -> bool,
) -> Vec<Vec2> {
    if !conforming {
        return lattice_points
            .iter()
            .copied()
            .filter(|&p| inside(p) && domain.phi(p) > 0.0)
            .collect();
    }
    let mut layer = PointSet::new(l0);
    let mut out = Vec::new();
    for k in 0..layers {
        let d = (k as Real + 0.5) * l0;
        for lp in domain.curve.offset_layer(d, l0) {
            if inside(lp.pos) && !layer.near(lp.pos, 0.6 * l0) {
                layer.insert(lp.pos);
                out.push(lp.pos);
            }
        }
    }
    out.extend(lattice_points.iter().copied().filter(|&p| {
        inside(p) && domain.phi(p) >= 0.5 * l0 - 1e-9 * l0 && !layer.near(p, 0.8 * l0)
    }));
    out
}

/// The number-density check of §3.5 item 6: n/n0 of the fluid particle
/// nearest to (within 0.75 l0) C(s) + (l0/2) n̂ (one spacing off the wall layer), every 2 l0
/// along the curve, with the ideal fluid of §3.7 around it.
#[derive(Clone, Copy, Debug, Default, serde::Serialize, PartialEq)]
pub struct DensityCheck {
    pub probes: usize,
    pub min: Real,
    pub max: Real,
    /// RMS of n/n0 - 1.
    pub rms: Real,
    /// The same over probes farther than re_max from a corner or tight arc.
    pub probes_smooth: usize,
    pub min_smooth: Real,
    pub max_smooth: Real,
    pub rms_smooth: Real,
}

/// Runs the check for boundary particles `boundary` (W and D only are read)
/// and fluid `fluid` that fill a band along the curve; `wall_weight` adds the
/// tables' Z_n(delta) (BC-C). `select` limits the probes (e.g. to the part
/// of the curve the fluid fills).
pub fn density_check<K: Kernel>(
    domain: &CurveDomain,
    boundary: &Particles,
    fluid: &[Vec2],
    radii: &Radii,
    l0: Real,
    wall_weight: Option<&WallWeight>,
    select: impl Fn(Vec2) -> bool,
) -> DensityCheck {
    let curve = &domain.curve;
    let re = radii.n.re;
    let re_max = radii.re_max();
    let n0 = radii.n.n0;
    let mut all = PointSet::new(re);
    for (r, k) in boundary.pos.iter().zip(&boundary.kind) {
        if matches!(k, Kind::Wall | Kind::Dummy) {
            all.insert(*r);
        }
    }
    for r in fluid {
        all.insert(*r);
    }
    let mut nearest = PointSet::new(0.75 * l0);
    for r in fluid {
        nearest.insert(*r);
    }
    // Corners and arcs too tight for the offsets (kappa l0 > 1/2): the
    // probes near them are reported separately.
    let joints: Vec<Real> = curve.joints().iter().map(|j| j.s).collect();
    let len = curve.length();
    let steps = (len / (2.0 * l0)).floor() as usize;
    let (mut all_v, mut smooth_v) = (Vec::new(), Vec::new());
    for m in 0..=steps {
        let s = m as Real * 2.0 * l0;
        let c = curve.point(s);
        let nn = curve.normal(s);
        let target = [c[0] + 0.5 * l0 * nn[0], c[1] + 0.5 * l0 * nn[1]];
        if !select(target) {
            continue;
        }
        // The fluid particle nearest to the target point, within l0/2.
        // (0.75 l0 reaches the nearest lattice point of a staircase too.)
        let Some(pi) = nearest_point(&nearest, target, 0.75 * l0) else {
            continue;
        };
        let mut n = 0.0;
        let (ci, cj) = all.key(pi);
        for di in -1..=1 {
            for dj in -1..=1 {
                if let Some(v) = all.map.get(&(ci + di, cj + dj)) {
                    for q in v {
                        let r2 = norm2(sub(*q, pi));
                        if r2 > 0.0 && r2 < re * re {
                            n += K::w(r2.sqrt(), re);
                        }
                    }
                }
            }
        }
        if let Some(ww) = wall_weight {
            n += ww.z_n(domain.phi(pi) + 0.5 * l0);
        }
        let v = n / n0;
        all_v.push(v);
        let tight = curve.curvature_avg(s, l0).abs() * l0 > 0.5;
        let near_joint = joints.iter().any(|&sj| (sj - s).abs() < re_max);
        if !tight && !near_joint {
            smooth_v.push(v);
        }
    }
    let stats = |v: &[Real]| {
        if v.is_empty() {
            return (0, Real::NAN, Real::NAN, Real::NAN);
        }
        let min = v.iter().copied().fold(Real::MAX, Real::min);
        let max = v.iter().copied().fold(Real::MIN, Real::max);
        let rms = (v.iter().map(|x| (x - 1.0).powi(2)).sum::<Real>() / v.len() as Real).sqrt();
        (v.len(), min, max, rms)
    };
    let (probes, min, max, rms) = stats(&all_v);
    let (probes_smooth, min_smooth, max_smooth, rms_smooth) = stats(&smooth_v);
    DensityCheck {
        probes,
        min,
        max,
        rms,
        probes_smooth,
        min_smooth,
        max_smooth,
        rms_smooth,
    }
}

fn nearest_point(set: &PointSet, p: Vec2, d: Real) -> Option<Vec2> {
    let (ci, cj) = set.key(p);
    let mut best: Option<(Real, Vec2)> = None;
    for di in -1..=1 {
        for dj in -1..=1 {
            if let Some(v) = set.map.get(&(ci + di, cj + dj)) {
                for q in v {
                    let r2 = norm2(sub(*q, p));
                    if r2 < d * d && best.is_none_or(|b| r2 < b.0) {
                        best = Some((r2, *q));
                    }
                }
            }
        }
    }
    best.map(|b| b.1)
}
