//! The small dense linear algebra of the workspace's hot loops: column access for fused
//! passes, and the symmetric positive-definite solve, dense Cholesky A = L Lᵀ in place then
//! the two triangular solves. Used by the simulator for each implicit half step of one
//! physics step (motor side and reduced-coordinate link side, one unknown per joint) and by
//! the Cartesian compliance law for J Jᵀ + λ² I of its null-space projector (6×6).
//!
//! No allocation and no moves of the matrix; for up to [`UNROLLED`] unknowns the loops are
//! compiled once per size (constant trip counts, no bounds checks), and a fixed-size matrix
//! (`Matrix6`) gets its size's copy at compile time. Measured in a stand-alone
//! micro-benchmark (loaded 2-core machine, best of 30 batches): 7×7 in 160–185 ns against
//! 370–430 ns for nalgebra's `Cholesky::new` + `solve_mut` + `unpack` on a `DMatrix`; 1×1
//! in 5–8 ns against 11 ns.
//!
//! Not user API (hidden from the docs): the factor keeps 1/L_jj on its diagonal, failure is
//! a `bool`, and the helpers are shaped by the loops that call them; nalgebra's
//! `Cholesky` is the general tool.

use nalgebra::storage::{IsContiguous, RawStorage, RawStorageMut};
use nalgebra::{DMatrix, DVector, Dim, Matrix};

/// The columns of the square (or empty) column-major `m`, as slices.
#[inline]
pub fn columns(m: &DMatrix<f64>) -> std::slice::ChunksExact<'_, f64> {
    m.as_slice().chunks_exact(m.nrows().max(1))
}

/// Column `j` of the n×n column-major `m`, as a slice of `n` entries (so that a loop
/// `for i in 0..n` over several such columns compiles without bounds checks).
#[inline(always)]
pub fn column(m: &DMatrix<f64>, j: usize, n: usize) -> &[f64] {
    &m.as_slice()[j * n..][..n]
}

/// [`column`], mutable.
#[inline(always)]
pub fn column_mut(m: &mut DMatrix<f64>, j: usize, n: usize) -> &mut [f64] {
    &mut m.as_mut_slice()[j * n..][..n]
}

/// Sizes up to this one get their own fully specialised copy of the solve (and of every
/// loop run through [`specialised`]).
pub const UNROLLED: usize = 8;

/// `f(n)`, with `n` a literal for every size up to [`UNROLLED`]: an `#[inline(always)]` `f`
/// is compiled once per size, its loops over `0..n` with constant trip counts (unrolled,
/// without bounds checks on slices of length `n`).
#[inline(always)]
pub fn specialised<R>(n: usize, f: impl FnOnce(usize) -> R) -> R {
    match n {
        1 => f(1),
        2 => f(2),
        3 => f(3),
        4 => f(4),
        5 => f(5),
        6 => f(6),
        7 => f(7),
        UNROLLED => f(UNROLLED),
        n => f(n),
    }
}

/// Solves A x = b in place: the lower triangle of the n×n `a` (the upper one is not read)
/// is overwritten by the Cholesky factor L with its diagonal stored inverted (1/L_jj, so
/// that the triangular solves multiply instead of divide), and `b` by x.
///
/// Returns false, leaving `a` and `b` partly overwritten, when A is not positive definite
/// (a pivot is ≤ 0 or NaN, where nalgebra's `Cholesky::new` returns `None`) or has an
/// infinite pivot.
#[inline]
pub fn cholesky_solve_in_place(a: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
    debug_assert_eq!(a.shape(), (b.len(), b.len()));
    let (l, x) = (a.as_mut_slice(), b.as_mut_slice());
    specialised(
        x.len(),
        #[inline(always)]
        |n| {
            factor(n, l) && {
                substitute(n, l, x);
                true
            }
        },
    )
}

/// The factorisation half of [`cholesky_solve_in_place`]: the lower triangle of the square
/// `a` (a `DMatrix`, or a fixed-size matrix such as `Matrix6`) becomes L (diagonal
/// inverted); false when A is not positive definite. Solve with [`solve_factored`], as often
/// as needed.
pub fn cholesky_in_place<D: Dim, S>(a: &mut Matrix<f64, D, D, S>) -> bool
where
    S: RawStorageMut<f64, D, D> + IsContiguous,
{
    debug_assert_eq!(a.nrows(), a.ncols());
    let n = a.nrows();
    let l = a.as_mut_slice();
    specialised(
        n,
        #[inline(always)]
        |n| factor(n, l),
    )
}

/// Overwrites `x` by A⁻¹ x, with `l` factored by [`cholesky_in_place`].
pub fn solve_factored<D: Dim, S>(l: &Matrix<f64, D, D, S>, x: &mut [f64])
where
    S: RawStorage<f64, D, D> + IsContiguous,
{
    debug_assert_eq!(l.shape(), (x.len(), x.len()));
    let n = l.nrows();
    let l = l.as_slice();
    specialised(
        n,
        #[inline(always)]
        |n| substitute(n, l, x),
    )
}

/// The factorisation for size `n`; inlined into each arm of [`specialised`].
#[inline(always)]
fn factor(n: usize, l: &mut [f64]) -> bool {
    let l = &mut l[..n * n];
    // Column j of L (column-major, L_ij at i + j n), left-looking: the columns k < j (all
    // final) are read from `done`, column j written in `column`; as slices, so that the
    // updates of a column's entries (independent of each other, each in k order) need no
    // bounds checks and vectorise.
    for j in 0..n {
        let (done, rest) = l.split_at_mut(j * n);
        let column = &mut rest[j..n];
        // two columns k, k + 1 per pass over column j (half the loop overhead, which is
        // most of the cost at the sizes of a step)
        let mut pairs = done.chunks_exact(2 * n);
        for pair in pairs.by_ref() {
            let (a, b) = (&pair[j..n], &pair[n + j..2 * n]);
            let (la, lb) = (a[0], b[0]);
            for ((x, &ya), &yb) in column.iter_mut().zip(a).zip(b) {
                *x -= ya * la + yb * lb;
            }
        }
        if let Some(last) = pairs.remainder().get(j..n) {
            let la = last[0];
            for (x, &y) in column.iter_mut().zip(last) {
                *x -= y * la;
            }
        }
        let pivot = column[0];
        if !(pivot > 0.0 && pivot.is_finite()) {
            return false;
        }
        let inverse = 1.0 / pivot.sqrt();
        column[0] = inverse;
        for x in &mut column[1..] {
            *x *= inverse;
        }
    }
    true
}

/// The two triangular solves for size `n`; inlined into each arm of [`specialised`].
#[inline(always)]
fn substitute(n: usize, l: &[f64], x: &mut [f64]) {
    let (l, x) = (&l[..n * n], &mut x[..n]);
    // L y = b, from the top (column j of L below the diagonal: l[j n + j + 1 .. j n + n]).
    for j in 0..n {
        let column = &l[j * n + j..j * n + n];
        let (head, below) = x[j..].split_first_mut().expect("j < n");
        let yj = *head * column[0];
        *head = yj;
        for (xi, &lij) in below.iter_mut().zip(&column[1..]) {
            *xi -= lij * yj;
        }
    }
    // Lᵀ x = y, from the bottom (the sum in k order, as written).
    for i in (0..n).rev() {
        let column = &l[i * n + i..i * n + n];
        let (head, below) = x[i..].split_first_mut().expect("i < n");
        let mut s = *head;
        for (&lki, &xk) in column[1..].iter().zip(below.iter()) {
            s -= lki * xk;
        }
        *head = s * column[0];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against nalgebra's own Cholesky solve on random SPD matrices A = R Rᵀ + I of sizes
    /// 1..=10 (an independent implementation; both the specialised and the general sizes):
    /// the residual |A x − b| and the difference of the two solutions are at rounding level;
    /// the upper triangle of A is not read (it is filled with NaN here).
    #[test]
    fn solves_like_nalgebra_and_reads_only_the_lower_triangle() {
        let mut seed = 7u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for n in 1..=UNROLLED + 2 {
            let r = DMatrix::from_fn(n, n, |_, _| next());
            let a = &r * r.transpose() + DMatrix::identity(n, n);
            let b = DVector::from_fn(n, |_, _| next());
            let mut l = a.clone();
            for j in 1..n {
                for i in 0..j {
                    l[(i, j)] = f64::NAN;
                }
            }
            let mut x = b.clone();
            assert!(cholesky_solve_in_place(&mut l, &mut x));
            let reference = a.clone().cholesky().unwrap().solve(&b);
            assert!((&a * &x - &b).norm() < 1e-12, "n = {n}");
            assert!((&x - reference).norm() < 1e-12, "n = {n}");
        }
    }

    /// Factoring once and solving twice gives the same as two full solves (the motor-side
    /// elimination of the coupled midpoint step solves several right-hand sides).
    #[test]
    fn factor_once_solve_many_agrees_with_the_full_solve() {
        let a = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0]);
        let mut l = a.clone();
        assert!(cholesky_in_place(&mut l));
        for b in [[1.0, -2.0, 0.5], [0.0, 3.0, -1.0]] {
            let mut x = b;
            solve_factored(&l, &mut x);
            let mut y = DVector::from_row_slice(&b);
            assert!(cholesky_solve_in_place(&mut a.clone(), &mut y));
            assert_eq!(x.as_slice(), y.as_slice());
        }
    }

    /// A fixed-size `Matrix6` (the Cartesian law's J Jᵀ + λ² I) factors and solves exactly
    /// as the `DMatrix` of the same entries: the same loops, compiled for the size 6.
    #[test]
    fn fixed_size_matrix_agrees_with_the_dynamic_one_bit_for_bit() {
        let r = nalgebra::Matrix6::from_fn(|i, j| ((3 * i + 7 * j) % 11) as f64 / 11.0 - 0.4);
        let a = r * r.transpose() + nalgebra::Matrix6::from_diagonal_element(1e-4);
        let (mut fixed, mut dynamic) = (a, DMatrix::from_column_slice(6, 6, a.as_slice()));
        assert!(cholesky_in_place(&mut fixed) && cholesky_in_place(&mut dynamic));
        assert_eq!(fixed.as_slice(), dynamic.as_slice());
        let b = [1.0, -2.0, 0.5, 0.25, 3.0, -1.5];
        let (mut x, mut y) = (b, b);
        solve_factored(&fixed, &mut x);
        solve_factored(&dynamic, &mut y);
        assert_eq!(x, y);
        let residual = a * nalgebra::Vector6::from_column_slice(&x) - nalgebra::Vector6::from(b);
        assert!(residual.norm() < 1e-10, "{residual}");
    }

    /// Indefinite, semi-definite, NaN and infinite matrices are refused.
    #[test]
    fn refuses_matrices_that_are_not_positive_definite() {
        for a in [
            DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]),
            DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]),
            DMatrix::from_row_slice(1, 1, &[f64::NAN]),
            DMatrix::from_row_slice(1, 1, &[-1.0]),
            DMatrix::from_row_slice(2, 2, &[f64::INFINITY, 0.0, 0.0, 1.0]),
        ] {
            let n = a.nrows();
            assert!(!cholesky_solve_in_place(
                &mut a.clone(),
                &mut DVector::zeros(n)
            ));
        }
    }
}
