//! The runtime side of BC-C, the wall-weight treatment (docs/method.md §3.5):
//! per step, every F/W/I particle's distance delta to the wall layer and the
//! wall normal, then the missing solid contributions from the tables:
//!
//! ```text
//! n_i     += Z_n(delta_i)
//! b_i     += a_L (g·n̂_i) Z_L1(delta_i)                      (D1 Neumann, PPE RHS)
//! <grad P>_i += (d/n0_grad) [f(P_i, P_i, P̂_i) Z_G1 + rho (g·n̂_i) Z_G2] n̂_i
//! ```
//! with f the pair factor of the gradient form (P_j - P̂_i for G1,
//! P_j + P_i for G2), and the penetration guard: a fluid particle closer
//! than l0/2 to the wall layer and moving toward it is put back at l0/2
//! with its normal velocity reversed and scaled by the restitution e_r.
//! The curvature term of G_n (D2) is not included [PROJ].
//!
//! The wall layer sits at phi = -l0/2 (see `walls`), so delta = phi + l0/2.
//! The domain says which wall faces a particle sees
//! ([`Domain::wall_faces`]): one on a curve, up to two in a corner of the
//! box, where each face adds its terms and the number density takes off the
//! corner's quadrant that both faces' tables hold.

use rayon::prelude::*;

use crate::boundary::wall_model::WallModel;
use crate::boundary::wall_weight::WallWeight;
use crate::boundary::Domain;
use crate::math::{dot, Real, Vec2};
use crate::particles::{Kind, Particles};

/// Tables plus the per-particle wall distance and normal of this step.
pub struct WallContact {
    pub tables: WallWeight,
    /// delta_i: distance to the wall layer (m); +inf when farther than `reach`.
    pub delta: Vec<Real>,
    /// n̂_i: unit wall normal toward the fluid.
    pub normal: Vec<Vec2>,
    /// A second face (delta, n̂) in a corner of the box; delta = +inf when
    /// there is none.
    pub second: Vec<(Real, Vec2)>,
    /// What the second face adds to the number density: its Z_n less the
    /// corner quadrant both faces' tables count (0 with one face).
    pub n_extra: Vec<Real>,
    /// D1 right-hand side per particle, (g·n̂_i) Z_L1(delta_i).
    pub rhs: Vec<Real>,
    /// Distance beyond which the tables vanish (the largest radius).
    pub reach: Real,
    /// Penetration-guard events so far (§6.5 bookkeeping).
    pub guard_events: usize,
}

impl WallContact {
    pub fn new(tables: WallWeight, reach: Real) -> Self {
        WallContact {
            tables,
            delta: Vec::new(),
            normal: Vec::new(),
            second: Vec::new(),
            n_extra: Vec::new(),
            rhs: Vec::new(),
            reach,
            guard_events: 0,
        }
    }

    /// delta and n̂ of every F/W/I particle at the current positions; Wall
    /// particles are on the layer (delta = 0).
    pub fn update<D: Domain>(&mut self, domain: &D, p: &Particles, l0: Real, g: Vec2) {
        let n = p.len();
        self.delta.resize(n, Real::INFINITY);
        self.normal.resize(n, [0.0, 0.0]);
        self.second.resize(n, (Real::INFINITY, [0.0, 0.0]));
        self.n_extra.resize(n, 0.0);
        self.rhs.resize(n, 0.0);
        let reach = self.reach;
        let tables = &self.tables;
        self.delta
            .par_iter_mut()
            .zip(self.normal.par_iter_mut())
            .zip(self.second.par_iter_mut())
            .zip(self.n_extra.par_iter_mut())
            .zip(self.rhs.par_iter_mut())
            .enumerate()
            .with_min_len(crate::par::MIN_LEN)
            .for_each(|(i, ((((d, nn), second), extra), b))| {
                let k = p.kind[i];
                *d = Real::INFINITY;
                *second = (Real::INFINITY, [0.0, 0.0]);
                *extra = 0.0;
                *b = 0.0;
                if !k.has_pressure() {
                    return;
                }
                let faces = domain.wall_faces(p.pos[i], k == Kind::Wall, l0, reach);
                if faces.count == 0 {
                    return;
                }
                (*d, *nn) = faces.face[0];
                *b = dot(g, *nn) * tables.z_l1(*d);
                if faces.count == 2 {
                    let (d2, n2) = faces.face[1];
                    *second = (d2, n2);
                    *b += dot(g, n2) * tables.z_l1(d2);
                    *extra = tables.z_n(d2);
                    if faces.corner {
                        *extra -= tables.corner_n(*d, d2);
                    }
                }
            });
    }

    /// The penetration guard of §3.5 on fluid particles; returns the events.
    pub fn guard<D: Domain>(&mut self, domain: &D, p: &mut Particles, restitution: Real) -> usize {
        let mut events = 0;
        for i in 0..p.len() {
            if p.kind[i] != Kind::Fluid {
                continue;
            }
            let phi = domain.phi(p.pos[i]);
            if phi >= 0.0 {
                continue;
            }
            let nn = domain.normal(p.pos[i]);
            let un = dot(p.vel[i], nn);
            p.pos[i] = [p.pos[i][0] - phi * nn[0], p.pos[i][1] - phi * nn[1]];
            if un < 0.0 {
                let dv = -(1.0 + restitution) * un;
                p.vel[i] = [p.vel[i][0] + dv * nn[0], p.vel[i][1] + dv * nn[1]];
            }
            events += 1;
        }
        self.guard_events += events;
        events
    }
}

/// BC-C's terms (docs/method.md §3.5): the tables read at this step's
/// distances to the wall faces.
impl WallModel for WallContact {
    #[inline]
    fn touches(&self, i: usize) -> bool {
        self.delta[i].is_finite()
    }

    /// Z_n(delta_i), the missing wall's part of n_i (0 away from the wall).
    fn density_term(&self, i: usize) -> Real {
        let d = self.delta[i];
        if d.is_finite() {
            self.tables.z_n(d) + self.n_extra[i]
        } else {
            0.0
        }
    }

    /// The missing-wall part of <grad P>_i (before the d/n0 factor):
    /// [pair Z_G1 + rho (g·n̂) Z_G2] n̂, `pair` = f(P_i, P_i, P̂_i), summed
    /// over the faces.
    #[inline]
    fn gradient(&self, i: usize, pair: Real, rho: Real, g: Vec2) -> Vec2 {
        let d = self.delta[i];
        if !d.is_finite() {
            return [0.0, 0.0];
        }
        let nn = self.normal[i];
        let c = pair * self.tables.z_g1(d) + rho * dot(g, nn) * self.tables.z_g2(d);
        let mut t = [c * nn[0], c * nn[1]];
        let (d2, n2) = self.second[i];
        if d2.is_finite() {
            let c = pair * self.tables.z_g1(d2) + rho * dot(g, n2) * self.tables.z_g2(d2);
            t = [t[0] + c * n2[0], t[1] + c * n2[1]];
        }
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::dummy_layers;
    use crate::kernel::{Kernel, Radii, Standard, Wendland};
    use crate::math::{norm2, sub};
    use crate::scenes::tank::{self, TankConfig};
    use crate::scenes::Scene;

    /// n_i by a direct sum over `p` (plus the wall term of `wc`).
    fn density<K: Kernel>(p: &Particles, i: usize, re: Real, wc: Option<&WallContact>) -> Real {
        let mut n = 0.0;
        for (j, r) in p.pos.iter().enumerate() {
            let d2 = norm2(sub(*r, p.pos[i]));
            if j != i && d2 < re * re {
                n += K::w(d2.sqrt(), re);
            }
        }
        n + wc.map_or(0.0, |w| w.density_term(i))
    }

    /// BC-C on the tank at rest gives every fluid and wall particle below
    /// the surface the number density of the staircase with all its dummies,
    /// corners included. The tolerance, 0.5 % of n0, is twice the tables'
    /// dependence on the tangential offset (below 0.2 % of n0 per face, see
    /// `wall_weight`; the lattice sits at offset 0, the tables average over
    /// all): one face's share each, two in a corner. Returns the largest
    /// corner quadrant (of n0) and the corner fluid particle's n/n0 with
    /// its nearest face alone.
    fn restores_the_staircase<K: Kernel>(re: Real) -> (Real, Real) {
        let c = TankConfig {
            h_over_l0: 10.0,
            ..TankConfig::default()
        };
        let l0 = c.l0();
        let radii = Radii::compute::<K>(re, re, re, l0);
        let nd = dummy_layers(radii.re_max() / l0);
        let full = tank::build(&c, nd, true);
        let ww = tank::build(&c, nd, false);
        assert_eq!(ww.count(Kind::Dummy), 0);
        assert_eq!(ww.count(Kind::Wall), full.count(Kind::Wall));
        let domain = tank::domain(&c, nd);
        let mut wc = WallContact::new(WallWeight::build::<K>(&radii, l0), radii.re_max());
        wc.update(&domain, &ww, l0, [0.0, -9.81]);
        let n0 = radii.n.n0;
        let mut worst: (Real, Vec2) = (0.0, [0.0, 0.0]);
        let mut quadrant_max: Real = 0.0;
        // The same particle in the full set (the dummies interleave the walls).
        let at: std::collections::HashMap<(u64, u64), usize> = (0..full.len())
            .map(|j| ((full.pos[j][0].to_bits(), full.pos[j][1].to_bits()), j))
            .collect();
        for i in 0..ww.len() {
            if ww.pos[i][1] > c.depth - radii.n.re {
                continue;
            }
            let j = at[&(ww.pos[i][0].to_bits(), ww.pos[i][1].to_bits())];
            let a = density::<K>(&full, j, radii.n.re, None);
            let b = density::<K>(&ww, i, radii.n.re, Some(&wc));
            if (a - b).abs() > worst.0 * n0 {
                worst = ((a - b).abs() / n0, ww.pos[i]);
            }
            let (d2, _) = wc.second[i];
            if d2.is_finite() {
                quadrant_max = quadrant_max.max(wc.tables.corner_n(wc.delta[i], d2) / n0);
            }
        }
        assert!(worst.0 < 0.005, "re = {re} l0: |Δn|/n0 = {worst:?}");
        // The fluid particle in the corner, one spacing from both walls.
        let i = (0..ww.len())
            .find(|&i| ww.kind[i] == Kind::Fluid && ww.pos[i] == [0.5 * l0, 0.5 * l0])
            .unwrap();
        let one_face = density::<K>(&ww, i, radii.n.re, Some(&wc)) - wc.n_extra[i];
        (quadrant_max, one_face / n0)
    }

    #[test]
    fn box_wall_weight_restores_the_staircase_number_density() {
        // Measured: the quadrant reaches 0.11 n0 (Standard) and 0.09 n0
        // (Wendland) at the corner wall particle, 20 times the tolerance, so
        // counting it twice fails the comparison; with one face the corner
        // fluid particle reads n/n0 = 0.923 (Standard), a free surface.
        for (quadrant, one_face) in [
            restores_the_staircase::<Standard>(3.1),
            restores_the_staircase::<Wendland>(3.1),
        ] {
            assert!(quadrant > 0.05, "quadrant {quadrant}");
            assert!(one_face < 0.97, "one face: n/n0 = {one_face}");
        }
        // re_n = 2.1 l0 sees one dummy row: no quadrant point within reach
        // of the fluid, the faces alone.
        restores_the_staircase::<Standard>(2.1);
    }
}
