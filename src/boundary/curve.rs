//! Boundaries as parametric composite curves (docs/method.md §3.6), for the
//! curve-conforming walls BC-B and BC-C of §3.5 and the fluid layers of §3.7.
//!
//! A [`Curve`] is a chain of smooth [`Segment`]s joined end to end and
//! parametrised by the total arc length s ∈ [0, L]. The fluid is on the LEFT
//! of increasing s, so the normal n̂ = (-t_y, t_x) points into the fluid and
//! the signed distance φ is > 0 there. Signed curvature κ = -dθ/ds is > 0
//! where the curve turns toward the solid (the convex crest) and < 0 where
//! it turns toward the fluid (concave).
//!
//! **Beyond the two ends** the curve is continued by the half-lines along
//! its end tangents (for the ogee both ends are horizontal floor lines, so
//! this is just the floor extended): `point`, `tangent`, ... accept s < 0 and
//! s > L, and [`Curve::closest`] may return such an s.
//!
//! ```
//! use mpsbench::boundary::curve::{Curve, Segment};
//! let floor = Curve::new(vec![Segment::Line { a: [0.0, 0.0], b: [1.0, 0.0] }]).unwrap();
//! assert!((floor.phi([0.5, 0.25]) - 0.25).abs() < 1e-15); // fluid above
//! ```

mod grid;
mod offset;
mod ogee;
mod segment;

pub use grid::PhiGrid;
pub use offset::LayerPoint;
pub use ogee::{CrestKind, OgeeGeometry};
pub use segment::{PowerLaw, Segment, WES_COEFF, WES_EXPONENT};

use std::f64::consts::{PI, TAU};

use crate::math::{add, dot, norm, scale, sub, Real, Vec2};
use segment::At;

/// A curve that cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CurveError {
    #[error("a curve needs at least one segment")]
    Empty,
    #[error("segments {index} and {next} do not join: gap {gap:e} (tolerance {tol:e})", next = .index + 1)]
    Gap { index: usize, gap: Real, tol: Real },
    #[error("invalid segment: {0}")]
    InvalidSegment(String),
    #[error("invalid geometry: {0}")]
    InvalidGeometry(String),
}

/// Foot of the perpendicular from a point onto the curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Foot {
    /// Curve parameter of the foot (< 0 or > L on the extended end lines).
    pub s: Real,
    /// The foot point.
    pub point: Vec2,
    /// Signed distance, > 0 on the fluid side.
    pub distance: Real,
    /// Unit normal at the foot toward the fluid side. At a corner vertex it
    /// is sign(φ) (p - vertex)/|p - vertex|, the direction consistent with
    /// the angle bisector (the bisector itself when p is the vertex).
    pub normal: Vec2,
}

/// A C⁰ corner of the curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Joint {
    /// Curve parameter of the corner.
    pub s: Real,
    pub point: Vec2,
    /// Signed turning angle of the tangent (radians), > 0 = turns left,
    /// toward the fluid (concave, e.g. the toe), < 0 toward the solid.
    pub turn: Real,
}

/// A composite boundary curve, fluid on the left (docs/method.md §3.6).
#[derive(Clone, Debug)]
pub struct Curve {
    segs: Vec<Segment>,
    /// Arc length at the start of each segment, and L at the end.
    s0: Vec<Real>,
    /// Unwrapped tangent angle at the start of each segment.
    theta0: Vec<Real>,
    /// Vertex v (0..=nseg): point and bisector pseudo-normal. Vertices 0
    /// and nseg join the end segments to their extension lines.
    vtx: Vec<Vec2>,
    vtx_normal: Vec<Vec2>,
    bbox: Vec<(Vec2, Vec2)>,
}

fn angle(t: Vec2) -> Real {
    t[1].atan2(t[0])
}

/// Wraps an angle to (-π, π].
fn wrap(a: Real) -> Real {
    let w = (a + PI).rem_euclid(TAU) - PI;
    if w <= -PI {
        w + TAU
    } else {
        w
    }
}

fn perp(t: Vec2) -> Vec2 {
    [-t[1], t[0]]
}

fn unit(v: Vec2) -> Vec2 {
    scale(v, 1.0 / norm(v))
}

fn bbox_dist(p: Vec2, (lo, hi): (Vec2, Vec2)) -> Real {
    let dx = (lo[0] - p[0]).max(p[0] - hi[0]).max(0.0);
    let dy = (lo[1] - p[1]).max(p[1] - hi[1]).max(0.0);
    (dx * dx + dy * dy).sqrt()
}

impl Curve {
    /// Joins `segments` end to end; consecutive segments must meet within
    /// 1e-9 relative to the larger of their lengths and the point's size.
    pub fn new(segments: Vec<Segment>) -> Result<Curve, CurveError> {
        if segments.is_empty() {
            return Err(CurveError::Empty);
        }
        for s in &segments {
            s.validate()?;
        }
        let n = segments.len();
        let mut s0 = vec![0.0];
        let mut theta0 = vec![angle(segments[0].tangent(0.0))];
        let mut vtx = vec![segments[0].point(0.0)];
        let mut vtx_normal = vec![perp(segments[0].tangent(0.0))];
        for i in 0..n {
            let (a, b) = (&segments[i], segments.get(i + 1));
            let (la, end) = (a.length(), a.point(a.length()));
            s0.push(s0[i] + la);
            let t_end = a.tangent(la);
            let th_end = theta0[i] + a.turning(la);
            let Some(b) = b else {
                vtx.push(end);
                vtx_normal.push(perp(t_end));
                break;
            };
            let start = b.point(0.0);
            let gap = norm(sub(start, end));
            let tol = 1e-9 * la.max(b.length()).max(norm(end));
            if gap > tol {
                return Err(CurveError::Gap { index: i, gap, tol });
            }
            let t_start = b.tangent(0.0);
            theta0.push(th_end + wrap(angle(t_start) - angle(t_end)));
            vtx.push(end);
            let bis = add(perp(t_end), perp(t_start));
            vtx_normal.push(if norm(bis) > 1e-12 {
                unit(bis)
            } else {
                t_start // a cusp: the new direction is the only usable one
            });
        }
        let bbox = segments.iter().map(Segment::bbox).collect();
        Ok(Curve {
            segs: segments,
            s0,
            theta0,
            vtx,
            vtx_normal,
            bbox,
        })
    }

    /// The segments, in order.
    pub fn segments(&self) -> &[Segment] {
        &self.segs
    }

    /// Total arc length L.
    pub fn length(&self) -> Real {
        self.s0[self.segs.len()]
    }

    /// Segment index and local s; s outside [0, L] gives (None, excess).
    fn locate(&self, s: Real) -> (Option<usize>, Real) {
        let l = self.length();
        if s < 0.0 {
            return (None, s);
        }
        if s > l {
            return (None, s - l);
        }
        let i = self
            .s0
            .partition_point(|&v| v <= s)
            .clamp(1, self.segs.len())
            - 1;
        (Some(i), (s - self.s0[i]).min(self.segs[i].length()))
    }

    /// Point C(s).
    pub fn point(&self, s: Real) -> Vec2 {
        match self.locate(s) {
            (Some(i), ls) => self.segs[i].point(ls),
            (None, e) if e < 0.0 => add(self.vtx[0], scale(self.tangent(0.0), e)),
            (None, e) => add(
                self.vtx[self.segs.len()],
                scale(self.tangent(self.length()), e),
            ),
        }
    }

    /// Unit tangent t̂(s).
    pub fn tangent(&self, s: Real) -> Vec2 {
        let l = self.length();
        match self.locate(s.clamp(0.0, l)) {
            (Some(i), ls) => self.segs[i].tangent(ls),
            (None, _) => unreachable!("clamped"),
        }
    }

    /// Unit normal n̂(s) = (-t_y, t_x), into the fluid.
    pub fn normal(&self, s: Real) -> Vec2 {
        perp(self.tangent(s))
    }

    /// Exact curvature κ(s) = -dθ/ds (docs/method.md §3.6): > 0 convex
    /// (turning toward the solid), < 0 concave. +inf at the crest apex of
    /// the power law; prefer [`Curve::curvature_avg`] there. At a joint it
    /// is the value of the segment that starts there.
    pub fn curvature(&self, s: Real) -> Real {
        match self.locate(s) {
            (Some(i), ls) => self.segs[i].curvature(ls),
            (None, _) => 0.0,
        }
    }

    /// Unwrapped tangent angle θ(s), corners included (constant beyond the ends).
    pub fn theta(&self, s: Real) -> Real {
        let l = self.length();
        match self.locate(s.clamp(0.0, l)) {
            (Some(i), ls) => self.theta0[i] + self.segs[i].turning(ls),
            (None, _) => unreachable!("clamped"),
        }
    }

    /// Chord-averaged curvature κ̄ = -(θ(s + h/2) - θ(s - h/2))/h
    /// (docs/method.md §3.6, "always use the chord-averaged curvature"), same
    /// sign convention as [`Curve::curvature`]; a corner inside the window
    /// contributes -turn/h. Finite at the singular crest apex.
    pub fn curvature_avg(&self, s: Real, h: Real) -> Real {
        -(self.theta(s + 0.5 * h) - self.theta(s - 0.5 * h)) / h
    }

    /// The C⁰ corners (|turn| > 1e-6 rad).
    pub fn joints(&self) -> Vec<Joint> {
        (1..self.segs.len())
            .filter_map(|v| {
                let i = v - 1;
                let th_end = self.theta0[i] + self.segs[i].turning(self.segs[i].length());
                let turn = self.theta0[v] - th_end;
                (turn.abs() > 1e-6).then_some(Joint {
                    s: self.s0[v],
                    point: self.vtx[v],
                    turn,
                })
            })
            .collect()
    }

    /// Wall-layer parameters (BC-B layer k = 0, docs/method.md §3.5 point 2):
    /// s_m = m Δs, Δs = L/round(L/spacing), m = 0..=round(L/spacing), over
    /// the whole curve at once so joints get no double particles.
    pub fn sample(&self, spacing: Real) -> Vec<Real> {
        let l = self.length();
        let n = (l / spacing).round().max(1.0) as usize;
        (0..=n).map(|m| l * m as Real / n as Real).collect()
    }

    /// Closest point and signed distance (docs/method.md §3.6). The sign is
    /// that of (p - foot)·n̂ at an interior foot; at a vertex it comes from the
    /// bisector of the two adjacent normals (the 2-D pseudo-normal), which is
    /// exact for every point whose nearest curve point is that vertex.
    pub fn closest(&self, p: Vec2) -> Foot {
        let nseg = self.segs.len();
        // The two end extensions first (half-lines along the end tangents).
        let l = self.length();
        let mut best = {
            let (t0, t1) = (self.tangent(0.0), self.tangent(l));
            let e0 = dot(sub(p, self.vtx[0]), t0).min(0.0);
            let e1 = dot(sub(p, self.vtx[nseg]), t1).max(0.0);
            let (q0, q1) = (
                add(self.vtx[0], scale(t0, e0)),
                add(self.vtx[nseg], scale(t1, e1)),
            );
            let (d0, d1) = (norm(sub(p, q0)), norm(sub(p, q1)));
            if d0 <= d1 {
                (d0, e0, q0, if e0 < 0.0 { None } else { Some(0) })
            } else {
                (d1, l + e1, q1, if e1 > 0.0 { None } else { Some(nseg) })
            }
        };
        // (distance, s, point, vertex index if the foot is a vertex)
        for (i, seg) in self.segs.iter().enumerate() {
            if bbox_dist(p, self.bbox[i]) >= best.0 {
                continue;
            }
            let f = seg.closest(p);
            if f.dist < best.0 {
                let v = match f.at {
                    At::Interior => None,
                    At::Start => Some(i),
                    At::End => Some(i + 1),
                };
                best = (f.dist, self.s0[i] + f.s, f.point, v);
            }
        }
        let (d, s, q, v) = best;
        let (n_ref, dir) = match v {
            Some(v) => (self.vtx_normal[v], sub(p, self.vtx[v])),
            None => (self.normal(s), sub(p, q)),
        };
        let sign = if dot(dir, n_ref) >= 0.0 { 1.0 } else { -1.0 };
        let normal = match v {
            Some(_) if d > 1e-14 * (1.0 + norm(q)) => scale(dir, sign / d),
            _ => n_ref,
        };
        Foot {
            s,
            point: q,
            distance: sign * d,
            normal,
        }
    }

    /// Signed distance φ(p) > 0 in the fluid (the [`crate::boundary::Domain`] convention).
    pub fn phi(&self, p: Vec2) -> Real {
        self.closest(p).distance
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_is_half_open() {
        assert!((wrap(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap(-PI) - PI).abs() < 1e-12);
        assert!(wrap(0.5).abs() - 0.5 < 1e-15);
    }

    #[test]
    fn gap_is_an_error() {
        let r = Curve::new(vec![
            Segment::Line {
                a: [0.0, 0.0],
                b: [1.0, 0.0],
            },
            Segment::Line {
                a: [1.0, 1e-6],
                b: [2.0, 0.0],
            },
        ]);
        assert!(matches!(r, Err(CurveError::Gap { index: 0, .. })));
        assert!(matches!(Curve::new(vec![]), Err(CurveError::Empty)));
    }

    #[test]
    fn corner_sign_uses_the_bisector() {
        // Floor then a wall going up: a concave (toward-the-fluid) corner.
        let c = Curve::new(vec![
            Segment::Line {
                a: [-1.0, 0.0],
                b: [0.0, 0.0],
            },
            Segment::Line {
                a: [0.0, 0.0],
                b: [0.0, 1.0],
            },
        ])
        .unwrap();
        assert!(c.phi([-0.1, 0.1]) > 0.0);
        let f = c.closest([0.3, -0.4]); // in the solid corner region
        assert!((f.distance + 0.5).abs() < 1e-14);
        assert!((f.normal[0] + 0.6).abs() < 1e-14 && (f.normal[1] - 0.8).abs() < 1e-14);
        assert_eq!(c.joints().len(), 1);
        assert!((c.joints()[0].turn - PI / 2.0).abs() < 1e-14);
    }
}
