//! Structure-of-arrays particle store (docs/method.md §0).
//!
//! Kinds are fixed for a particle's lifetime (`Inflow` may later turn into
//! `Fluid`). The per-step state flag says how the particle enters the PPE.

use serde::{Deserialize, Serialize};

use crate::math::{Real, Vec2};

/// What a particle is (docs/method.md §0 table).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[repr(u8)]
pub enum Kind {
    /// Moves; in number density; PPE unknown unless Surface.
    Fluid = 0,
    /// First boundary layer: fixed, in number density, PPE unknown unless Surface/Ignored.
    Wall = 1,
    /// Inner boundary layers: fixed, in number density, never a PPE unknown.
    Dummy = 2,
    /// Inflow buffer with prescribed velocity (reserved for the ogee scene).
    Inflow = 3,
}

impl Kind {
    /// Particles that carry a PPE row and a pressure of their own.
    #[inline(always)]
    pub fn has_pressure(self) -> bool {
        !matches!(self, Kind::Dummy)
    }
}

/// Per-step state of F, W and I particles (docs/method.md §0).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[repr(u8)]
pub enum Flag {
    /// A PPE unknown.
    Inner = 0,
    /// Free surface: Dirichlet P = 0.
    Surface = 1,
    /// A wall particle with no fluid within re_lap: P = 0, no PPE row.
    Ignored = 2,
}

/// Positions, velocities and pressures of all particles, one array per field.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Particles {
    pub pos: Vec<Vec2>,
    pub vel: Vec<Vec2>,
    pub pressure: Vec<Real>,
    /// Number density n_i (docs/method.md §1.3), at the predicted positions r*.
    pub n: Vec<Real>,
    /// WC-MPS with density diffusion only (docs/method.md §5.2): the number
    /// density advanced by the continuity equation, carried from step to
    /// step; 0 until the step first sets it (at the summed n).
    pub n_cont: Vec<Real>,
    pub kind: Vec<Kind>,
    pub flag: Vec<Flag>,
}

impl Particles {
    pub fn with_capacity(cap: usize) -> Self {
        Particles {
            pos: Vec::with_capacity(cap),
            vel: Vec::with_capacity(cap),
            pressure: Vec::with_capacity(cap),
            n: Vec::with_capacity(cap),
            n_cont: Vec::with_capacity(cap),
            kind: Vec::with_capacity(cap),
            flag: Vec::with_capacity(cap),
        }
    }

    pub fn push(&mut self, pos: Vec2, kind: Kind) {
        self.pos.push(pos);
        self.vel.push([0.0, 0.0]);
        self.pressure.push(0.0);
        self.n.push(0.0);
        self.n_cont.push(0.0);
        self.kind.push(kind);
        self.flag.push(Flag::Inner);
    }

    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Keeps the particles for which `keep(position, kind)` holds, in order
    /// (stable, so runs stay deterministic).
    pub fn retain(&mut self, keep: impl Fn(Vec2, Kind) -> bool) {
        let mut w = 0;
        for i in 0..self.len() {
            if keep(self.pos[i], self.kind[i]) {
                self.pos[w] = self.pos[i];
                self.vel[w] = self.vel[i];
                self.pressure[w] = self.pressure[i];
                self.n[w] = self.n[i];
                self.n_cont[w] = self.n_cont[i];
                self.kind[w] = self.kind[i];
                self.flag[w] = self.flag[i];
                w += 1;
            }
        }
        self.pos.truncate(w);
        self.vel.truncate(w);
        self.pressure.truncate(w);
        self.n.truncate(w);
        self.n_cont.truncate(w);
        self.kind.truncate(w);
        self.flag.truncate(w);
    }

    /// Number of particles of one kind.
    pub fn count(&self, kind: Kind) -> usize {
        self.kind.iter().filter(|&&k| k == kind).count()
    }

    /// Reorders every per-particle field so that new particle k is old
    /// particle `order[k]`; `order` must be a permutation of `0..len()`.
    /// The fields are gathered into `scratch` and swapped with it, so once
    /// its buffers have grown to the particle count no call allocates.
    pub fn permute(&mut self, order: &[u32], scratch: &mut PermuteScratch) {
        assert_eq!(order.len(), self.len(), "a permutation of every particle");
        gather(&mut self.pos, order, &mut scratch.vec2);
        gather(&mut self.vel, order, &mut scratch.vec2);
        gather(&mut self.pressure, order, &mut scratch.real);
        gather(&mut self.n, order, &mut scratch.real);
        gather(&mut self.n_cont, order, &mut scratch.real);
        gather(&mut self.kind, order, &mut scratch.kind);
        gather(&mut self.flag, order, &mut scratch.flag);
    }
}

/// Reusable buffers of [`Particles::permute`], one per field type.
#[derive(Clone, Debug, Default)]
pub struct PermuteScratch {
    vec2: Vec<Vec2>,
    real: Vec<Real>,
    kind: Vec<Kind>,
    flag: Vec<Flag>,
}

/// `field <- field[order]` through `scratch` (which gets the old buffer).
fn gather<T: Copy>(field: &mut Vec<T>, order: &[u32], scratch: &mut Vec<T>) {
    scratch.clear();
    scratch.extend(order.iter().map(|&i| field[i as usize]));
    std::mem::swap(field, scratch);
}

/// SplitMix64: a small, seeded, platform-independent generator, so a
/// perturbed initial state is the same on every machine.
#[derive(Clone, Debug)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [-1, 1).
    pub fn symmetric(&mut self) -> Real {
        (self.next_u64() >> 11) as Real / (1u64 << 53) as Real * 2.0 - 1.0
    }
}

impl Particles {
    /// Moves every fluid particle by a uniform random offset in
    /// [-amplitude, amplitude) per component (stress tests of §6.5).
    pub fn perturb_fluid(&mut self, amplitude: Real, seed: u64) {
        if amplitude <= 0.0 {
            return;
        }
        let mut rng = SplitMix64(seed);
        for (r, k) in self.pos.iter_mut().zip(&self.kind) {
            if *k == Kind::Fluid {
                r[0] += amplitude * rng.symmetric();
                r[1] += amplitude * rng.symmetric();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A few particles of every kind with distinct values in every field.
    fn sample(n: usize) -> Particles {
        let mut p = Particles::default();
        let kinds = [Kind::Fluid, Kind::Wall, Kind::Dummy, Kind::Inflow];
        let flags = [Flag::Inner, Flag::Surface, Flag::Ignored];
        for i in 0..n {
            let x = i as Real;
            p.push([x, 2.0 * x], kinds[i % 4]);
            p.vel[i] = [3.0 * x, -x];
            p.pressure[i] = 10.0 * x;
            p.n[i] = 0.5 * x;
            p.n_cont[i] = 0.25 * x;
            p.flag[i] = flags[i % 3];
        }
        p
    }

    #[test]
    fn permute_moves_every_field_and_keeps_the_particle_set() {
        let n = 37;
        let before = sample(n);
        let mut rng = SplitMix64(7);
        // Fisher-Yates shuffle of 0..n.
        let mut order: Vec<u32> = (0..n as u32).collect();
        for k in (1..n).rev() {
            let j = (rng.next_u64() % (k as u64 + 1)) as usize;
            order.swap(k, j);
        }
        let mut p = before.clone();
        let mut scratch = PermuteScratch::default();
        p.permute(&order, &mut scratch);
        assert_eq!(p.len(), n);
        for (k, &i) in order.iter().enumerate() {
            let i = i as usize;
            assert_eq!(p.pos[k], before.pos[i]);
            assert_eq!(p.vel[k], before.vel[i]);
            assert_eq!(p.pressure[k], before.pressure[i]);
            assert_eq!(p.n[k], before.n[i]);
            assert_eq!(p.kind[k], before.kind[i]);
            assert_eq!(p.flag[k], before.flag[i]);
        }
        // The same set: every old particle appears exactly once.
        let mut seen = vec![false; n];
        for r in &p.pos {
            let i = r[0] as usize;
            assert!(!seen[i]);
            seen[i] = true;
        }
        assert!(seen.iter().all(|&s| s));
        for k in [Kind::Fluid, Kind::Wall, Kind::Dummy, Kind::Inflow] {
            assert_eq!(p.count(k), before.count(k));
        }
        // The inverse permutation restores the original state exactly.
        let mut inverse = vec![0u32; n];
        for (k, &i) in order.iter().enumerate() {
            inverse[i as usize] = k as u32;
        }
        p.permute(&inverse, &mut scratch);
        assert_eq!(p.pos, before.pos);
        assert_eq!(p.vel, before.vel);
        assert_eq!(p.pressure, before.pressure);
        assert_eq!(p.kind, before.kind);
        assert_eq!(p.flag, before.flag);
    }
}
