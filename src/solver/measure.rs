//! The end of a step (either pressure model): the checks of
//! docs/method.md §6.5 measured over the particles, the step's statistics,
//! the divergence guard and the next dt.

use super::{Solver, StepStats, RHO};
use crate::boundary::Domain;
use crate::config::PressureKind;
use crate::diagnostics::{Checks, Divergence, Proximity};
use crate::kernel::Kernel;
use crate::math::{norm, norm2, sub, Real};
use crate::operators::GradientForm;
use crate::particles::{Flag, Kind};
use crate::ppe::SolveStats;
use rayon::prelude::*;

impl<K: Kernel, G: GradientForm, D: Domain> Solver<K, G, D> {
    /// Ends a step of length `dt` (either pressure model): advances the
    /// clock, measures the checks of §6.5, records [`StepStats`], applies the
    /// guard and picks the next dt. `unknowns` are the particles that got a
    /// pressure (PPE unknowns, or Inner particles under the EOS).
    pub(super) fn finish_step(
        &mut self,
        dt: Real,
        solve: SolveStats,
        unknowns: usize,
        clamped: usize,
        collisions: usize,
    ) -> Option<Divergence> {
        self.t += dt;
        self.step += 1;
        let mut checks = self.measure();
        checks.ppe_converged = solve.converged;
        checks.clamped = clamped;
        checks.inner = unknowns;
        checks.courant = checks.max_speed * dt / self.params.l0;
        let p = &self.particles;
        self.last = StepStats {
            dt,
            ppe_iterations: solve.iterations,
            ppe_residual: solve.relative_residual,
            ppe_converged: solve.converged,
            ppe_unknowns: unknowns,
            clamped,
            surface: p
                .flag
                .iter()
                .zip(&p.kind)
                .filter(|(f, k)| **f == Flag::Surface && **k == Kind::Fluid)
                .count(),
            collisions,
            max_speed: checks.max_speed,
            kinetic_energy: checks.kinetic_energy,
            density_drift: checks.density_drift,
        };
        let verdict = self.guard.check(&checks, &self.limits, self.step, self.t);
        self.dt = self.next_dt();
        verdict
    }

    /// The per-step measurements of §6.5 (and the interior set of §6), in
    /// one parallel pass over the particles: chunks of fixed size measure
    /// their particles, and the chunks are merged in order, so the sums do
    /// not depend on the thread count.
    ///
    /// The nearest-neighbour distance and the interior set come, for I-MPS,
    /// from the gradient pass at r* (`near`, `interior`), one pass over the
    /// neighbours fewer; n* and the flags they go with are of r* too. The
    /// correction then moves particles by |dt u'|, whose largest value in a
    /// step has a median of 0.002 l0 (see [`Params::skin`]), against the
    /// 0.3 l0 and 0.05 l0 of the close-pair rule. [PROJ] WC-MPS moves
    /// particles by up to 0.2 l0 after its gradient, so it measures them
    /// here, at the end of the step.
    fn measure(&mut self) -> Checks {
        const CHUNK: usize = 1024;
        let p = &self.particles;
        let l0 = self.params.l0;
        let (lo, hi) = self.domain.bounds();
        let domain = &self.domain;
        let nbr = &self.nbr;
        let n0 = self.params.radii.n.n0;
        let at_rstar = self.params.pressure != PressureKind::WeaklyCompressible;
        let near = &self.near;
        self.interior
            .par_chunks_mut(CHUNK)
            .enumerate()
            .map(|(ch, interior)| {
                let mut c = Checks {
                    min_phi: Real::MAX,
                    min_distance: Real::MAX,
                    ..Checks::default()
                };
                let (mut nsum, mut ncount) = (0.0, 0usize);
                for (k, int) in interior.iter_mut().enumerate() {
                    let i = ch * CHUNK + k;
                    let (r, u) = (p.pos[i], p.vel[i]);
                    let finite = r[0].is_finite()
                        && r[1].is_finite()
                        && u[0].is_finite()
                        && u[1].is_finite();
                    if !(finite && p.pressure[i].is_finite()) {
                        c.non_finite = true;
                    }
                    if p.kind[i] != Kind::Fluid {
                        *int = false;
                        continue;
                    }
                    c.fluid += 1;
                    let speed = norm(u);
                    c.max_speed = c.max_speed.max(speed);
                    c.kinetic_energy += 0.5 * RHO * l0 * l0 * speed * speed;
                    // A particle that went over a wall and out of the domain
                    // is lost, not deep inside the wall.
                    let outside = domain.outside_walls(r);
                    if !outside {
                        let phi = domain.phi(r);
                        c.min_phi = c.min_phi.min(phi);
                        if phi < 0.0 {
                            c.penetrating += 1;
                        }
                    }
                    if outside || r[0] < lo[0] || r[1] < lo[1] || r[0] > hi[0] || r[1] > hi[1] {
                        c.lost += 1;
                    }
                    let d2min = if at_rstar {
                        near[i]
                    } else {
                        let mut prox = Proximity::new(l0);
                        for &j in nbr.of(i) {
                            let j = j as usize;
                            prox.pair(norm2(sub(p.pos[j], r)), p.kind[j], p.flag[j]);
                        }
                        *int = p.flag[i] == Flag::Inner && !prox.boundary_near;
                        prox.d2min
                    };
                    let dmin = d2min.sqrt() / l0;
                    c.min_distance = c.min_distance.min(dmin);
                    if dmin < crate::diagnostics::threshold::CLOSE_PAIR {
                        c.close_pairs += 1;
                    }
                    if *int {
                        nsum += p.n[i] / n0;
                        ncount += 1;
                    }
                }
                (c, nsum, ncount)
            })
            .collect_into_vec(&mut self.measure_chunks);
        let mut c = Checks {
            min_phi: Real::MAX,
            min_distance: Real::MAX,
            ..Checks::default()
        };
        let (mut nsum, mut ncount) = (0.0, 0usize);
        for (m, s, k) in &self.measure_chunks {
            c.non_finite |= m.non_finite;
            c.fluid += m.fluid;
            c.max_speed = c.max_speed.max(m.max_speed);
            c.kinetic_energy += m.kinetic_energy;
            c.min_phi = c.min_phi.min(m.min_phi);
            c.penetrating += m.penetrating;
            c.lost += m.lost;
            c.min_distance = c.min_distance.min(m.min_distance);
            c.close_pairs += m.close_pairs;
            nsum += s;
            ncount += k;
        }
        c.density_drift = if ncount > 0 {
            nsum / ncount as Real - 1.0
        } else {
            0.0
        };
        c
    }
}
