//! The collision model (docs/method.md §2.3).

use crate::boundary::Domain;
use crate::config::Collision;
use crate::math::{dot, norm2, scale, sub, Real};
use crate::neighbors::NeighborList;
use crate::particles::{Kind, Particles};

/// Collision model of §2.3 on the predicted state, pairs in a fixed order
/// (i ascending, j > i for fluid pairs); walls have infinite mass. Positions
/// follow the velocity change, r* += dt du. Returns the number of impulses.
pub(crate) fn collide(
    p: &mut Particles,
    nbr: &NeighborList,
    c: &Collision,
    l0: Real,
    dt: Real,
) -> usize {
    let lim2 = (c.distance * l0).powi(2);
    let mut count = 0;
    for i in 0..p.len() {
        if p.kind[i] != Kind::Fluid {
            continue;
        }
        for &j in nbr.of(i) {
            let j = j as usize;
            let fluid_j = p.kind[j] == Kind::Fluid;
            if fluid_j && j < i {
                continue;
            }
            let r = sub(p.pos[j], p.pos[i]);
            let r2 = norm2(r);
            if r2 >= lim2 || r2 == 0.0 {
                continue;
            }
            let e = scale(r, 1.0 / r2.sqrt());
            let vn = dot(sub(p.vel[j], p.vel[i]), e);
            if vn >= 0.0 {
                continue;
            }
            count += 1;
            let mu_j = if fluid_j { 0.5 } else { 1.0 };
            let di = scale(e, (1.0 + c.restitution) * mu_j * vn);
            p.vel[i] = [p.vel[i][0] + di[0], p.vel[i][1] + di[1]];
            p.pos[i] = [p.pos[i][0] + dt * di[0], p.pos[i][1] + dt * di[1]];
            if fluid_j {
                let dj = scale(e, -(1.0 + c.restitution) * 0.5 * vn);
                p.vel[j] = [p.vel[j][0] + dj[0], p.vel[j][1] + dj[1]];
                p.pos[j] = [p.pos[j][0] + dt * dj[0], p.pos[j][1] + dt * dj[1]];
            }
        }
    }
    count
}

/// The wall-surface collision of `Collision::walls`: every fluid particle
/// at phi(r*) < 0 whose velocity points into the wall (u·n < 0, n the wall
/// normal toward the fluid) gets du = -(1 + e_r)(u·n) n and r* += dt du,
/// the impulse of a pair collision with a wall particle of infinite mass
/// (fixed walls). A particle beside or under the tank (it went over a wall,
/// [`Domain::outside_walls`]) is lost, not in the wall, and is left alone.
/// Returns the number of impulses.
pub(crate) fn collide_walls<D: Domain>(
    p: &mut Particles,
    domain: &D,
    c: &Collision,
    dt: Real,
) -> usize {
    let mut count = 0;
    for i in 0..p.len() {
        if p.kind[i] != Kind::Fluid || domain.phi(p.pos[i]) >= 0.0 || domain.outside_walls(p.pos[i])
        {
            continue;
        }
        let n = domain.normal(p.pos[i]);
        let vn = dot(p.vel[i], n);
        if vn >= 0.0 {
            continue;
        }
        count += 1;
        let du = scale(n, -(1.0 + c.restitution) * vn);
        p.vel[i] = [p.vel[i][0] + du[0], p.vel[i][1] + du[1]];
        p.pos[i] = [p.pos[i][0] + dt * du[0], p.pos[i][1] + dt * du[1]];
    }
    count
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::BoxDomain;

    /// A particle just through the floor of a tank and moving down gets its
    /// normal velocity reversed and scaled by e_r; one moving up, one above
    /// the floor, a wall particle and one that flew over the left wall and
    /// fell beside the tank (lost, 0.5 outside it) are left alone.
    #[test]
    fn the_wall_surface_reflects_what_crosses_it() {
        let tank = BoxDomain {
            width: 1.0,
            top: 1.0,
            thickness: 0.1,
        };
        let mut p = Particles::default();
        for (r, u, k) in [
            ([0.5, -0.01], [0.3, -2.0], Kind::Fluid),
            ([0.6, -0.01], [0.0, 1.0], Kind::Fluid),
            ([0.7, 0.05], [0.0, -2.0], Kind::Fluid),
            ([0.8, -0.01], [0.0, -2.0], Kind::Wall),
            ([-0.5, 0.3], [-1.0, -2.0], Kind::Fluid),
        ] {
            p.push(r, k);
            let last = p.len() - 1;
            p.vel[last] = u;
        }
        let c = Collision::default();
        let n = collide_walls(&mut p, &tank, &c, 1e-3);
        assert_eq!(n, 1);
        assert!(
            (p.vel[0][1] - 2.0 * c.restitution).abs() < 1e-9,
            "{:?}",
            p.vel[0]
        );
        assert!((p.vel[0][0] - 0.3).abs() < 1e-9);
        assert!((p.pos[0][1] - (-0.01 + 1e-3 * 2.0 * (1.0 + c.restitution))).abs() < 1e-9);
        assert_eq!(p.vel[1], [0.0, 1.0]);
        assert_eq!(p.vel[2], [0.0, -2.0]);
        assert_eq!(p.vel[3], [0.0, -2.0]);
        assert!(tank.phi(p.pos[4]) < 0.0 && tank.outside_walls(p.pos[4]));
        assert_eq!(p.vel[4], [-1.0, -2.0]);
    }
}
