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
/// P̂_i (G1) is the minimum over the F/W/I neighbours within re_grad.
pub(crate) fn pressure_gradient<K: Kernel, G: GradientForm>(
    geo: Geometry,
    pressure: &[Real],
    prm: &Params,
    g: Vec2,
    out: &mut [Vec2],
) {
    let dummy = match prm.dummy {
        DummyPressure::Skip => DummyGradient::Skip,
        DummyPressure::Hydrostatic => DummyGradient::Hydrostatic {
            rho: RHO,
            gravity: g,
        },
    };
    out.par_iter_mut()
        .with_min_len(crate::par::MIN_LEN)
        .enumerate()
        .for_each(|(i, o)| {
            *o = if geo.kind[i] == Kind::Fluid {
                operators::gradient_at::<K, G>(geo, &prm.radii.grad, pressure, i, dummy)
            } else {
                [0.0, 0.0]
            };
        });
}

/// Adds the wall-weight part of <grad P>_i (`wall_contact`) for fluid particles.
pub(crate) fn wall_gradient<G: GradientForm>(
    geo: Geometry,
    wc: &WallContact,
    pressure: &[Real],
    prm: &Params,
    g: Vec2,
    out: &mut [Vec2],
) {
    let rv = &prm.radii.grad;
    let c = DIM / rv.n0;
    out.par_iter_mut()
        .with_min_len(crate::par::MIN_LEN)
        .enumerate()
        .for_each(|(i, o)| {
            if geo.kind[i] != Kind::Fluid || !wc.delta[i].is_finite() {
                return;
            }
            let p_i = pressure[i];
            let p_hat = if G::USES_MIN {
                operators::min_pressure_at(geo, rv, pressure, i)
            } else {
                p_i
            };
            let t = wc.gradient(i, G::pair(p_i, p_i, p_hat), RHO, g);
            o[0] += c * t[0];
            o[1] += c * t[1];
        });
}
