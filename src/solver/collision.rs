//! The collision model (MPS_METHOD.md §2.3).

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
