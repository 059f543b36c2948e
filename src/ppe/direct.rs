//! Direct PPE solve by faer's sparse (supernodal) Cholesky factorisation.
//! The reference the iterative solvers are tested against.

use super::{Csr, DirectError, Entry, Layout};
use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::Side;

/// Solves A x = b for symmetric positive definite A; `x` is overwritten.
pub fn solve<V: Entry>(a: &Csr<V>, b: &[f64], x: &mut [f64]) -> Result<(), DirectError> {
    assert_eq!(
        a.layout,
        Layout::Full,
        "the direct solver needs every entry of A"
    );
    if a.n == 0 {
        return Ok(());
    }
    // A is symmetric, so its CSR arrays are also its CSC arrays.
    // faer wants one index type for both arrays; the direct solver is the
    // small-N reference, so a usize copy of the u32 columns (and an f64
    // copy of f32 entries) is cheap here.
    let col: Vec<usize> = a.col.iter().map(|&c| c as usize).collect();
    let symbolic = SymbolicSparseColMatRef::new_checked(a.n, a.n, &a.row_ptr, None, &col);
    let val = V::to_f64(&a.val);
    let mat = SparseColMatRef::new(symbolic, &val);
    let llt = mat
        .sp_cholesky(Side::Lower)
        .map_err(|e| DirectError(format!("{e:?}")))?;
    x.copy_from_slice(b);
    llt.solve_in_place(faer::ColMut::from_slice_mut(x));
    Ok(())
}
