//! The pressure-gradient correction terms (MPS_METHOD.md §1.3, §3.3, §3.5).

use super::{Params, RHO};
use crate::config::DummyPressure;
use crate::kernel::Kernel;
use crate::math::{Real, Vec2};
use crate::operators::{self, DummyGradient, Geometry, GradientForm, DIM};
use crate::particles::Kind;
use crate::wall_contact::WallContact;
use rayon::prelude::*;

/// <grad P>_i for every fluid particle with the pair factor of `G`; dummy
/// neighbours carry P_j = P_i + rho g·r_ij under D1 and are skipped under D0.
/// P̂_i (G1) is the minimum over the F/W/I neighbours within re_grad. With
/// BC-C (`wall`) the wall-weight part is added in the same pass, with the
/// same P̂_i.
pub(crate) fn pressure_gradient<K: Kernel, G: GradientForm>(
    geo: Geometry,
    pressure: &[Real],
    prm: &Params,
    g: Vec2,
    wall: Option<&WallContact>,
    out: &mut [Vec2],
) {
    let dummy = match prm.dummy {
        DummyPressure::Skip => DummyGradient::Skip,
        DummyPressure::Hydrostatic => DummyGradient::Hydrostatic {
            rho: RHO,
            gravity: g,
        },
    };
    let rv = &prm.radii.grad;
    let c = DIM / rv.n0;
    out.par_iter_mut()
        .with_min_len(crate::par::MIN_LEN)
        .enumerate()
        .for_each(|(i, o)| {
            *o = [0.0, 0.0];
            if geo.kind[i] != Kind::Fluid {
                return;
            }
            let (grad, p_hat) = operators::gradient_at::<K, G>(geo, rv, pressure, i, dummy);
            *o = grad;
            if let Some(wc) = wall.filter(|wc| wc.delta[i].is_finite()) {
                let p_i = pressure[i];
                let t = wc.gradient(i, G::pair(p_i, p_i, p_hat), RHO, g);
                o[0] += c * t[0];
                o[1] += c * t[1];
            }
        });
}
