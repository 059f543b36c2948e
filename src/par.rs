//! Small helpers for deterministic, allocation-free parallel loops.

use rayon::prelude::*;

/// A raw pointer that rayon tasks share to write disjoint index ranges of
/// one buffer (rows of a CSR structure whose offsets were summed beforehand).
#[derive(Clone, Copy)]
pub struct Disjoint<T>(*mut T);

// SAFETY: users write only disjoint ranges, see `Disjoint::range`.
unsafe impl<T: Send> Send for Disjoint<T> {}
unsafe impl<T: Send> Sync for Disjoint<T> {}

impl<T> Disjoint<T> {
    pub fn new(buf: &mut [T]) -> Self {
        Disjoint(buf.as_mut_ptr())
    }

    /// The sub-slice `a..b`.
    ///
    /// # Safety
    /// `a..b` must lie inside the buffer this was made from, the buffer must
    /// outlive the use, and no two live calls may return overlapping ranges.
    #[inline(always)]
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn range(&self, a: usize, b: usize) -> &mut [T] {
        std::slice::from_raw_parts_mut(self.0.add(a), b - a)
    }
}

/// Chunk length of the deterministic reductions.
const CHUNK: usize = 4096;

/// Dot product with a fixed reduction order (chunks of fixed size summed in
/// order), so PCG iterates do not depend on the thread count.
pub fn dot(a: &[f64], b: &[f64], partials: &mut Vec<f64>) -> f64 {
    let chunks = a.len().div_ceil(CHUNK);
    partials.resize(chunks, 0.0);
    partials
        .par_iter_mut()
        .zip(a.par_chunks(CHUNK).zip(b.par_chunks(CHUNK)))
        .for_each(|(p, (x, y))| *p = x.iter().zip(y).map(|(u, v)| u * v).sum());
    partials.iter().sum()
}

/// Prefix sum of per-row counts into CSR offsets (`offsets.len() == counts.len() + 1`).
pub fn offsets_from_counts(counts: &[usize], offsets: &mut Vec<usize>) {
    offsets.resize(counts.len() + 1, 0);
    offsets[0] = 0;
    for (i, c) in counts.iter().enumerate() {
        offsets[i + 1] = offsets[i] + c;
    }
}

/// y += alpha x, in fixed chunks.
pub fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    y.par_chunks_mut(CHUNK)
        .zip(x.par_chunks(CHUNK))
        .for_each(|(y, x)| y.iter_mut().zip(x).for_each(|(y, x)| *y += alpha * x));
}

/// y = x + beta y, in fixed chunks.
pub fn xpby(x: &[f64], beta: f64, y: &mut [f64]) {
    y.par_chunks_mut(CHUNK)
        .zip(x.par_chunks(CHUNK))
        .for_each(|(y, x)| y.iter_mut().zip(x).for_each(|(y, x)| *y = x + beta * *y));
}

/// Minimum rows per rayon task in per-particle loops: below this, splitting
/// costs more than it saves.
pub const MIN_LEN: usize = 256;

/// Asks the CPU to bring the cache line holding `v[k]` into L1 ahead of
/// its use; nothing happens where `k` is out of bounds or the target has no
/// prefetch instruction. For streams the hardware prefetcher did not keep
/// ahead of (measured: `ppe::PREFETCH_ENTRIES`,
/// `neighbors::PREFETCH_PAIRS`).
#[inline(always)]
pub fn prefetch<T>(v: &[T], k: usize) {
    #[cfg(target_arch = "x86_64")]
    if k < v.len() {
        // SAFETY: the pointer is in bounds, and a prefetch neither reads
        // into the program nor faults.
        unsafe {
            use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
            _mm_prefetch(v.as_ptr().add(k) as *const i8, _MM_HINT_T0);
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (v, k);
}
