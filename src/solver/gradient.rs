//! The pressure-gradient correction terms (docs/method.md §1.3, §3.3, §3.5).

use super::{Params, RHO};
use crate::boundary::wall_model::WallModel;
use crate::config::{DummyPressure, PHat};
use crate::diagnostics::Proximity;
use crate::kernel::Kernel;
use crate::math::{Real, Vec2};
use crate::operators::{self, Centripetal, DummyGradient, Geometry, GradientForm, PHatRule, DIM};
use crate::particles::{Flag, Kind};
use rayon::prelude::*;

/// What the walls add to [`pressure_gradient`]: the BC-C wall-weight part
/// and D2's centripetal term per particle.
pub(crate) struct WallTerms<'a, W: WallModel> {
    pub contact: &'a W,
    pub centripetal: &'a Centripetal,
}

/// Where [`pressure_gradient`] writes its proximity measurements.
pub(crate) struct ProximityOut<'a> {
    /// The free-surface flags at r* (the interior test reads them).
    pub flag: &'a [Flag],
    /// Squared nearest-neighbour distance, `Real::MAX` for none.
    pub near: &'a mut [Real],
    pub interior: &'a mut [bool],
}

/// <grad P>_i for every fluid particle with the pair factor of `G`; dummy
/// neighbours carry P_j = P_i + rho g·r_ij under D1 and are skipped under D0.
/// P̂_i (G1) is the minimum over the F/W/I neighbours within re_grad (F/I
/// only under `p_hat = "fluid"`). With
/// BC-C (`wall`) the wall-weight part is added in the same pass, with the
/// same P̂_i.
///
/// The same pass also measures, for every fluid particle, its nearest
/// neighbour within re_grad and whether it is interior (the neighbour part
/// of [`Proximity`]), into `prox`; other particles get `Real::MAX` and
/// false.
pub(crate) fn pressure_gradient<K: Kernel, G: GradientForm, W: WallModel>(
    geo: Geometry,
    pressure: &[Real],
    prm: &Params,
    g: Vec2,
    walls: WallTerms<W>,
    out: &mut [Vec2],
    prox: ProximityOut,
) {
    let ProximityOut {
        flag,
        near,
        interior,
    } = prox;
    let WallTerms {
        contact: wall,
        centripetal: frame,
    } = walls;
    let dummy = match prm.dummy {
        DummyPressure::Skip => DummyGradient::Skip,
        DummyPressure::Hydrostatic => DummyGradient::Hydrostatic {
            rho: RHO,
            gravity: g,
        },
        DummyPressure::Centripetal => DummyGradient::Centripetal {
            rho: RHO,
            gravity: g,
            frame,
        },
    };
    let rule = match prm.p_hat {
        PHat::All => PHatRule::All,
        PHat::Fluid => PHatRule::Fluid,
        PHat::SurfaceZero => PHatRule::SurfaceZero(flag),
        PHat::SurfaceOnly => PHatRule::SurfaceOnly(flag),
    };
    let rv = &prm.radii.grad;
    let c = DIM / rv.n0;
    out.par_iter_mut()
        .zip(near.par_iter_mut().zip(interior.par_iter_mut()))
        .with_min_len(crate::par::MIN_LEN)
        .enumerate()
        .for_each(|(i, (o, (near, int)))| {
            *o = [0.0, 0.0];
            (*near, *int) = (Real::MAX, false);
            if geo.kind[i] != Kind::Fluid {
                return;
            }
            let mut prox = Proximity::new(prm.l0);
            let seen = |j: usize, d2: Real| prox.pair(d2, geo.kind[j], flag[j]);
            let (grad, p_hat) =
                operators::gradient_at::<K, G>(geo, rv, pressure, i, dummy, rule, seen);
            *o = grad;
            (*near, *int) = (prox.d2min, flag[i] == Flag::Inner && !prox.boundary_near);
            if wall.touches(i) {
                let p_i = pressure[i];
                let t = wall.gradient(i, G::pair(p_i, p_i, p_hat), RHO, g);
                o[0] += c * t[0];
                o[1] += c * t[1];
            }
        });
}
