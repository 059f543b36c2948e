//! The canonical ogee spillway wall (docs/method.md §9,
//! docs/method.md §3.6 "Ogee composite") as a [`Curve`]: WES crest with a
//! vertical upstream face, y UP with the origin at the crest apex (the
//! reference CSV `wes_ogee_crest_profile.csv` uses y DOWN: flip the sign).
//!
//! Arc centres are not taken from the rounded table of
//! `ogee_wes_profile_notes.md` §3 but re-derived from the tangency
//! conditions (so that consecutive arcs join to machine precision):
//! R1 = 0.5 Hd about (0, -0.5) Hd up to x = -0.175 Hd; R2 = 0.2 Hd internally
//! tangent there; 3-arc: R3 = 0.04 Hd with a vertical tangent at
//! x = -0.2818 Hd and internally tangent to R2 (gives R2's end at
//! x = -0.2760 Hd and R3's centre (-0.2418, -0.13599) Hd, as in the notes);
//! 2-arc: R2 runs to x = -0.282 Hd and meets the face with a 27.8° kink.

use std::f64::consts::FRAC_PI_2;

use super::{Curve, CurveError, PowerLaw, Segment, WES_COEFF, WES_EXPONENT};
use crate::math::{add, norm, scale, sub, Real, Vec2};

/// Upstream quadrant of the crest.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CrestKind {
    /// Revised 3-arc crest (R = 0.5, 0.2, 0.04 Hd), smooth into the face (DEFAULT).
    #[default]
    ThreeArc,
    /// 1952 2-arc crest (R = 0.5, 0.2 Hd), a C⁰ kink at the face.
    TwoArc,
}

/// Ogee geometry; all lengths in metres, origin at the crest apex, y up.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OgeeGeometry {
    /// Design head Hd.
    pub hd: Real,
    /// Crest height above the floor and apron P (both at y = -P).
    pub p: Real,
    /// Downstream face angle below horizontal, degrees, in (0, 90).
    pub face_angle_deg: Real,
    pub crest: CrestKind,
    /// Upstream end of the floor (< the face x).
    pub x_start: Real,
    /// Downstream end of the apron (> the toe x).
    pub x_end: Real,
}

impl Default for OgeeGeometry {
    /// docs/method.md §9: Hd = 0.0508 m, P = 4 Hd, 60°, 3-arc, floor from
    /// -7 Hd (the inflow at -6 Hd plus a 1 Hd buffer) to the apron end at 9 Hd.
    fn default() -> Self {
        let hd = 0.0508;
        OgeeGeometry {
            hd,
            p: 4.0 * hd,
            face_angle_deg: 60.0,
            crest: CrestKind::ThreeArc,
            x_start: -7.0 * hd,
            x_end: 9.0 * hd,
        }
    }
}

/// Radii and offsets of the WES upstream quadrant, in Hd (notes §3).
const R1: Real = 0.5;
const R2: Real = 0.2;
const R3: Real = 0.04;
const X12: Real = -0.175;
const X_FACE_3ARC: Real = -0.2818;
const X_FACE_2ARC: Real = -0.282;

impl OgeeGeometry {
    fn bad(msg: String) -> CurveError {
        CurveError::InvalidGeometry(msg)
    }

    /// Checks Hd > 0, angle in (0, 90), P deeper than the tangent point,
    /// x_start upstream of the face and x_end downstream of the toe.
    pub fn validate(&self) -> Result<(), CurveError> {
        if !(self.hd > 0.0 && self.hd.is_finite()) {
            return Err(Self::bad(format!("hd must be > 0, got {}", self.hd)));
        }
        if !(self.face_angle_deg > 0.0 && self.face_angle_deg < 90.0) {
            return Err(Self::bad(format!(
                "face_angle_deg must be in (0, 90), got {}",
                self.face_angle_deg
            )));
        }
        let t = self.tangent_point();
        if !(self.p.is_finite() && self.p > -t[1]) {
            return Err(Self::bad(format!(
                "p = {} must exceed the tangent-point depth {}",
                self.p, -t[1]
            )));
        }
        if self.x_start.is_nan() || self.x_start >= self.face_x() {
            return Err(Self::bad(format!(
                "x_start = {} must be upstream of the face x = {}",
                self.x_start,
                self.face_x()
            )));
        }
        if !(self.x_end.is_finite() && self.x_end > self.toe()[0]) {
            return Err(Self::bad(format!(
                "x_end = {} must be downstream of the toe x = {}",
                self.x_end,
                self.toe()[0]
            )));
        }
        Ok(())
    }

    /// x of the vertical upstream face (-0.2818 Hd 3-arc, -0.282 Hd 2-arc).
    pub fn face_x(&self) -> Real {
        self.hd
            * match self.crest {
                CrestKind::ThreeArc => X_FACE_3ARC,
                CrestKind::TwoArc => X_FACE_2ARC,
            }
    }

    /// Tangent point of the power law with the straight face, from
    /// dy/dx = 0.925 (x/Hd)^0.85 = tan(angle) (notes §2):
    /// (2.091668, -1.958311) Hd for 60°.
    pub fn tangent_point(&self) -> Vec2 {
        let slope = self.face_angle_deg.to_radians().tan();
        let xt = (slope / (WES_COEFF * WES_EXPONENT)).powf(1.0 / (WES_EXPONENT - 1.0));
        [self.hd * xt, -self.hd * WES_COEFF * xt.powf(WES_EXPONENT)]
    }

    /// Toe of the straight face on the apron y = -P (3.2704 Hd for 60°, P = 4 Hd).
    pub fn toe(&self) -> Vec2 {
        let t = self.tangent_point();
        let slope = self.face_angle_deg.to_radians().tan();
        [t[0] + (self.p + t[1]) / slope, -self.p]
    }

    /// The upstream-quadrant arcs in traversal order (up the face, over to
    /// the apex), in Hd units, and the top of the vertical face.
    fn crest_arcs(&self) -> (Vec<(Vec2, Real, Real, Real)>, Real) {
        let c1 = [0.0, -R1];
        let t12 = [X12, -R1 + (R1 * R1 - X12 * X12).sqrt()];
        let u = scale(sub(t12, c1), 1.0 / R1);
        let th12 = u[1].atan2(u[0]);
        let c2 = add(c1, scale(u, R1 - R2));
        let arc1 = (c1, R1, th12, FRAC_PI_2);
        match self.crest {
            CrestKind::ThreeArc => {
                let c3x = X_FACE_3ARC + R3;
                let dx = c3x - c2[0];
                let c3 = [c3x, c2[1] + ((R2 - R3) * (R2 - R3) - dx * dx).sqrt()];
                let dir = scale(sub(c3, c2), 1.0 / norm(sub(c3, c2)));
                let th23 = dir[1].atan2(dir[0]);
                let arcs = vec![
                    (c3, R3, std::f64::consts::PI, th23),
                    (c2, R2, th23, th12),
                    arc1,
                ];
                (arcs, c3[1])
            }
            CrestKind::TwoArc => {
                let thf = ((X_FACE_2ARC - c2[0]) / R2).acos();
                (vec![(c2, R2, thf, th12), arc1], c2[1] + R2 * thf.sin())
            }
        }
    }

    /// The wall, fluid on the left: upstream floor y = -P (+x), vertical
    /// face up, crest arcs, apex, power law to the tangent point, straight
    /// face to the toe, apron (+x) to x_end.
    pub fn curve(&self) -> Result<Curve, CurveError> {
        self.validate()?;
        let (hd, p) = (self.hd, self.p);
        let (xf, (arcs, y_top)) = (self.face_x(), self.crest_arcs());
        let mut segs = vec![
            Segment::Line {
                a: [self.x_start, -p],
                b: [xf, -p],
            },
            Segment::Line {
                a: [xf, -p],
                b: [xf, hd * y_top],
            },
        ];
        for (c, r, t0, t1) in arcs {
            segs.push(Segment::Arc {
                centre: scale(c, hd),
                radius: r * hd,
                theta0: t0,
                theta1: t1,
            });
        }
        let t = self.tangent_point();
        let toe = self.toe();
        segs.push(Segment::PowerLaw(PowerLaw::new(hd, 0.0, t[0])?));
        segs.push(Segment::Line { a: t, b: toe });
        segs.push(Segment::Line {
            a: toe,
            b: [self.x_end, -p],
        });
        Curve::new(segs)
    }
}
