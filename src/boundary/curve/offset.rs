//! Offset layers of a curve, resampled by their own arc length: the BC-B
//! dummy layers C(s) - k l0 n̂(s) (docs/method.md §3.5 points 3-5) and the
//! fluid-initialisation layers C(s) + k l0 n̂(s) (§3.7 point 2).
//!
//! A layer is the iso-contour φ = d of the signed distance, built as
//! 1. a dense offset polyline C(s) + d n̂(s) (≈ spacing/16 apart along the
//!    offset), with a circular round join of radius |d| about every C⁰
//!    corner whose offsets leave a gap;
//! 2. every dense point with |φ(p) - d| > 1e-6 spacing dropped: this trims
//!    overlapping offsets at their intersection (miter/trim) and removes the
//!    collapsed inner offset of tight arcs (1 - κ|d| < 0, and the region
//!    just past the trim where 1 - κ|d| < 0.3 of §3.5 point 4 would put
//!    points closer than |d| to the curve);
//! 3. the surviving runs, consecutive runs closer than one spacing being
//!    joined (the two sides of a trimmed corner), resampled at equal
//!    arc length ≈ spacing, both ends included;
//! 4. any point closer than 0.6 spacing to an already accepted one removed
//!    (§3.5 point 5).
//!
//! **Which corners get a round join** (checked here, it differs from the
//! wording of §3.5 point 5): the offset on the RIGHT of the curve (d < 0,
//! into the solid) has a GAP where the curve turns LEFT (turn > 0, toward
//! the fluid: a concave corner such as the ogee toe or the floor/face
//! corner), because that side is the outside of the turn. It OVERLAPS where
//! the curve turns right (toward the solid: the convex 2-arc kink, the
//! crest). So for the dummy layers it is the concave corners that get the
//! round join and the convex ones that are trimmed; "convex gets the round
//! join" holds for the fluid-side layers (d > 0). In general: gap iff
//! turn · d < 0.

use rayon::prelude::*;
use std::collections::HashMap;

use super::Curve;
use crate::math::{add, norm, scale, sub, Real, Vec2};

/// One point of an offset layer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LayerPoint {
    pub pos: Vec2,
    /// Root parameter: s of the curve point this layer point was offset
    /// from (the corner's s on a round join).
    pub s: Real,
}

impl Curve {
    /// Points on the iso-contour φ = d (d < 0: into the solid, dummy layer
    /// k at d = -k l0; d > 0: into the fluid), resampled by the offset's own
    /// arc length at ≈ `spacing` (docs/method.md §3.5 points 3-5, §3.7). See
    /// the module documentation for the corner treatment. `d == 0` gives
    /// the wall layer of [`Curve::sample`]. Returns an empty layer for a
    /// non-positive or non-finite `spacing`.
    pub fn offset_layer(&self, d: Real, spacing: Real) -> Vec<LayerPoint> {
        if !(spacing > 0.0 && spacing.is_finite() && d.is_finite()) {
            return Vec::new();
        }
        if d == 0.0 {
            return self
                .sample(spacing)
                .into_iter()
                .map(|s| LayerPoint {
                    pos: self.point(s),
                    s,
                })
                .collect();
        }
        let dense = self.dense_offset(d, spacing / 16.0);
        let tol = 1e-6 * spacing;
        let keep: Vec<bool> = dense
            .par_iter()
            .map(|q| (self.phi(q.pos) - d).abs() <= tol)
            .collect();
        // Runs of kept points (with their dense index), joining consecutive
        // runs less than a spacing apart: the two sides of a trimmed corner.
        let mut runs: Vec<Vec<(usize, LayerPoint)>> = Vec::new();
        let mut open = false;
        for (i, (q, k)) in dense.iter().zip(&keep).enumerate() {
            if !*k {
                open = false;
                continue;
            }
            if !open {
                let join = runs
                    .last()
                    .and_then(|r| r.last())
                    .is_some_and(|l| norm(sub(l.1.pos, q.pos)) < spacing);
                if !join {
                    runs.push(Vec::new());
                }
                open = true;
            }
            if let Some(r) = runs.last_mut() {
                r.push((i, *q));
            }
        }
        let pts: Vec<LayerPoint> = runs.iter().flat_map(|r| resample(r, spacing)).collect();
        thin(pts, 0.6 * spacing)
    }

    /// Dense offset polyline with round joins at gap corners.
    fn dense_offset(&self, d: Real, step: Real) -> Vec<LayerPoint> {
        let mut out: Vec<LayerPoint> = Vec::new();
        let joints = self.joints();
        for (i, seg) in self.segments().iter().enumerate() {
            let s0 = self.s0[i];
            if i > 0 {
                if let Some(j) = joints.iter().find(|j| (j.s - s0).abs() <= 0.0) {
                    if j.turn * d < 0.0 {
                        // Gap side: round join about the corner, radius |d|.
                        let n_in = self.normal_end(i - 1);
                        let a0 = (d.signum() * n_in[1]).atan2(d.signum() * n_in[0]);
                        let m = ((j.turn.abs() * d.abs()) / step).ceil().max(1.0) as usize;
                        for k in 1..m {
                            let a = a0 + j.turn * k as Real / m as Real;
                            out.push(LayerPoint {
                                pos: add(j.point, scale([a.cos(), a.sin()], d.abs())),
                                s: s0,
                            });
                        }
                    }
                    // A corner: the segment's own first point is distinct.
                    out.push(self.offset_at(i, 0.0, d));
                }
            } else {
                out.push(self.offset_at(i, 0.0, d));
            }
            let len = seg.length();
            let n = ((len + d.abs() * seg.total_turn()) / step).ceil().max(2.0) as usize;
            for k in 1..=n {
                out.push(self.offset_at(i, len * k as Real / n as Real, d));
            }
        }
        out
    }

    fn normal_end(&self, i: usize) -> Vec2 {
        let t = self.segments()[i].tangent(self.segments()[i].length());
        [-t[1], t[0]]
    }

    fn offset_at(&self, i: usize, ls: Real, d: Real) -> LayerPoint {
        let seg = &self.segments()[i];
        let t = seg.tangent(ls);
        LayerPoint {
            pos: add(seg.point(ls), scale([-t[1], t[0]], d)),
            s: self.s0[i] + ls,
        }
    }
}

/// Equal-arc-length resampling of a polyline run, both ends included (a run
/// shorter than half a spacing gives its middle point). The root s is
/// interpolated between consecutive dense points; across a trim (dense
/// indices not consecutive) it is the nearer point's s, so that every root
/// stays within |d| + one dense step of its layer point.
fn resample(run: &[(usize, LayerPoint)], spacing: Real) -> Vec<LayerPoint> {
    if run.is_empty() {
        return Vec::new();
    }
    let mut cum = vec![0.0];
    for w in run.windows(2) {
        let l = cum[cum.len() - 1] + norm(sub(w[1].1.pos, w[0].1.pos));
        cum.push(l);
    }
    let total = cum[cum.len() - 1];
    let n = (total / spacing).round() as usize;
    let targets: Vec<Real> = if n == 0 {
        vec![0.5 * total]
    } else {
        (0..=n).map(|j| total * j as Real / n as Real).collect()
    };
    let mut out = Vec::with_capacity(targets.len());
    let mut k = 0;
    for t in targets {
        while k + 2 < cum.len() && cum[k + 1] < t {
            k += 1;
        }
        if run.len() == 1 {
            out.push(run[0].1);
            continue;
        }
        let ((ia, a), (ib, b)) = (run[k], run[k + 1]);
        let seg = cum[k + 1] - cum[k];
        let f = if seg > 0.0 {
            ((t - cum[k]) / seg).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let s = if ib == ia + 1 {
            a.s + f * (b.s - a.s)
        } else if f < 0.5 {
            a.s
        } else {
            b.s
        };
        out.push(LayerPoint {
            pos: add(a.pos, scale(sub(b.pos, a.pos), f)),
            s,
        });
    }
    out
}

/// Keeps points in order, dropping any closer than `min_dist` to a kept one.
fn thin(pts: Vec<LayerPoint>, min_dist: Real) -> Vec<LayerPoint> {
    let cell = |p: Vec2| {
        (
            (p[0] / min_dist).floor() as i64,
            (p[1] / min_dist).floor() as i64,
        )
    };
    let mut grid: HashMap<(i64, i64), Vec<Vec2>> = HashMap::new();
    let mut out = Vec::with_capacity(pts.len());
    for q in pts {
        let (cx, cy) = cell(q.pos);
        let close = (-1..=1).any(|dx| {
            (-1..=1).any(|dy| {
                grid.get(&(cx + dx, cy + dy))
                    .is_some_and(|v| v.iter().any(|p| norm(sub(*p, q.pos)) < min_dist))
            })
        });
        if !close {
            grid.entry((cx, cy)).or_default().push(q.pos);
            out.push(q);
        }
    }
    out
}
