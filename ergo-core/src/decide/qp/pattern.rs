//! The non-zero pattern of the rows of `A`, for products that visit only
//! the non-zeros (see the solver's `sparse` field).

use nalgebra::SMatrix;

use crate::Real;

/// The column indices of the non-zeros of each row of an M×N matrix, in
/// ascending order.
#[derive(Clone, Debug)]
pub(super) struct RowPattern<const M: usize, const N: usize> {
    index: [[u16; N]; M],
    len: [u16; M],
    total: usize,
    /// `0, 1, …, N − 1`: the one index of each bound row `e_i / L_ii`.
    diagonal: [u16; N],
}

impl<const M: usize, const N: usize> RowPattern<M, N> {
    /// Whether the indices fit `u16` (always, for sizes a board can hold).
    const FITS: bool = N <= u16::MAX as usize;

    /// No non-zeros.
    pub(super) fn empty() -> Self {
        Self {
            index: [[0; N]; M],
            len: [0; M],
            total: 0,
            diagonal: core::array::from_fn(|k| k as u16),
        }
    }

    /// Sets the pattern to the exact non-zeros of `a` (column by column, so
    /// that each row's indices come out ascending).
    pub(super) fn set<T: Real>(&mut self, a: &SMatrix<T, M, N>) {
        self.len = [0; M];
        if !Self::FITS {
            self.total = M * N;
            return;
        }
        for (k, column) in a.data.0.iter().enumerate() {
            for (i, &x) in column.iter().enumerate() {
                if x != T::zero() {
                    self.index[i][usize::from(self.len[i])] = k as u16;
                    self.len[i] += 1;
                }
            }
        }
        self.total = self.len.iter().map(|&n| usize::from(n)).sum();
    }

    /// Whether at most `numerator / denominator` of the entries are non-zero.
    pub(super) fn sparser_than(&self, numerator: usize, denominator: usize) -> bool {
        Self::FITS && self.total * denominator <= M * N * numerator
    }

    /// The column indices of row `i`'s non-zeros.
    pub(super) fn row(&self, i: usize) -> &[u16] {
        &self.index[i][..usize::from(self.len[i])]
    }

    /// Row `i`'s non-zeros if they are few enough (a quarter of the row at
    /// most) for a gather to beat the dense, vectorised product.
    pub(super) fn sparse_row(&self, i: usize) -> Option<&[u16]> {
        let row = self.row(i);
        (row.len() * 4 <= N).then_some(row)
    }

    /// The index `i` alone (the non-zero of the bound row `i`).
    pub(super) fn diagonal(&self, i: usize) -> &[u16] {
        &self.diagonal[i..=i]
    }
}

/// `a · b` over the indices `index` (`a` being zero elsewhere).
pub(super) fn gather_dot<T: Real, const N: usize>(index: &[u16], a: &[T; N], b: &[T; N]) -> T {
    index.iter().fold(T::zero(), |s, &k| {
        let k = usize::from(k);
        s + a[k] * b[k]
    })
}
