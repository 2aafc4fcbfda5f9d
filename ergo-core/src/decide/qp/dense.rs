//! Small dense kernels on fixed-length columns, written so that they
//! vectorise: dot products, column combinations, back-substitution steps.

use nalgebra::{SMatrix, SVector};

use crate::Real;

/// One step of back substitution with a lower-triangular `L` (`Lᵀ x = b`),
/// by rows of `L`: `x_k` is final and is taken off every entry above it,
/// `x_i −= L_ki x_k` for `i < k`. The updates of one step are independent,
/// unlike the chain of dependent sums of the dot-product form.
pub(super) fn take_off_above<T: Real, const P: usize>(
    x: &mut [T; P],
    l: &SMatrix<T, P, P>,
    k: usize,
) {
    let xk = x[k];
    if xk != T::zero() {
        for (xi, column) in x[..k].iter_mut().zip(&l.data.0) {
            *xi -= column[k] * xk;
        }
    }
}

/// `a · b` for fixed-length arrays, summed in four interleaved partial sums
/// so that it vectorises (a plain running sum cannot be reordered by the
/// compiler) and unrolls.
pub(super) fn dot<T: Real, const K: usize>(a: &[T; K], b: &[T; K]) -> T {
    let split = K - K % 4;
    let mut acc = [T::zero(); 4];
    for (x, y) in a[..split].chunks_exact(4).zip(b[..split].chunks_exact(4)) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    let rest = a[split..]
        .iter()
        .zip(&b[split..])
        .fold(T::zero(), |s, (&x, &y)| s + x * y);
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + rest
}

/// `B v` from the contiguous fixed-length columns of `B` (see
/// [`add_combination`]): `A x` and `H x` of the solution, and the row values
/// of each iterate.
pub(super) fn columns_times<T: Real, const R: usize, const C: usize>(
    b: &SMatrix<T, R, C>,
    v: &SVector<T, C>,
) -> SVector<T, R> {
    let mut out = [T::zero(); R];
    add_combination(&mut out, &b.data.0, v.as_slice());
    SVector::from(out)
}

/// `target += Σ_k w_k c_k` over fixed-length columns `c_k`, four columns at
/// a time (one pass over `target` per four columns, which vectorises).
pub(super) fn add_combination<T: Real, const R: usize>(
    target: &mut [T; R],
    columns: &[[T; R]],
    w: &[T],
) {
    let mut blocks = columns.chunks_exact(4);
    let mut weights = w.chunks_exact(4);
    for (c, w) in (&mut blocks).zip(&mut weights) {
        for i in 0..R {
            target[i] += (c[0][i] * w[0] + c[1][i] * w[1]) + (c[2][i] * w[2] + c[3][i] * w[3]);
        }
    }
    for (c, &w) in blocks.remainder().iter().zip(weights.remainder()) {
        for i in 0..R {
            target[i] += c[i] * w;
        }
    }
}
