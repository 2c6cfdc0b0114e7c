//! The joint-space matrices of the torque loops (K_j, B, B D_j⁻¹, D_j B⁻¹, …), kept as
//! their diagonal when they are diagonal (every SEA spec without coupled matrices), so
//! that y ← α A x + β y costs n products instead of n².

use nalgebra::{DMatrix, DVector};

/// A square joint-space matrix.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum JointMatrix {
    /// The diagonal of a diagonal matrix.
    Diagonal(DVector<f64>),
    /// Any other.
    Dense(DMatrix<f64>),
}

impl JointMatrix {
    /// `m`, as its diagonal if every off-diagonal entry is exactly zero.
    pub fn new(m: DMatrix<f64>) -> Self {
        let n = m.nrows();
        let diagonal = m
            .iter()
            .enumerate()
            .all(|(k, &x)| x == 0.0 || k % n.max(1) == k / n.max(1));
        if diagonal {
            JointMatrix::Diagonal(m.diagonal())
        } else {
            JointMatrix::Dense(m)
        }
    }

    /// y ← α A x + β y. The diagonal form computes each entry as nalgebra's `gemv` does,
    /// (α A_ii) x_i + β y_i (without β y_i for β = 0): the off-diagonal zeros of the dense
    /// product add nothing to a finite sum, so both give the same numbers.
    #[inline]
    pub fn gemv(&self, y: &mut DVector<f64>, alpha: f64, x: &DVector<f64>, beta: f64) {
        match self {
            JointMatrix::Dense(m) => y.gemv(alpha, m, x, beta),
            JointMatrix::Diagonal(d) => {
                let (y, x, d) = (y.as_mut_slice(), x.as_slice(), d.as_slice());
                let n = d.len();
                let (y, x) = (&mut y[..n], &x[..n]);
                if beta == 0.0 {
                    for i in 0..n {
                        y[i] = alpha * d[i] * x[i];
                    }
                } else {
                    for i in 0..n {
                        y[i] = alpha * d[i] * x[i] + beta * y[i];
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a diagonal matrix the short form gives nalgebra's dense gemv bit for bit, for
    /// the α and β the loops use; a coupled matrix stays dense.
    #[test]
    fn diagonal_gemv_equals_the_dense_one() {
        let m = DMatrix::from_diagonal(&DVector::from_vec(vec![3.7, 0.011, 1250.0, 2.0]));
        let x = DVector::from_vec(vec![0.3, -1e-3, 7.25, -0.1]);
        let a = JointMatrix::new(m.clone());
        assert!(matches!(a, JointMatrix::Diagonal(_)));
        for (alpha, beta) in [(1.0, 0.0), (-1.0, 1.0), (1.0, 1.0), (0.5, 2.0)] {
            let mut y1 = DVector::from_vec(vec![1.0, -2.0, 0.125, 9.0]);
            let mut y2 = y1.clone();
            y1.gemv(alpha, &m, &x, beta);
            a.gemv(&mut y2, alpha, &x, beta);
            assert_eq!(y1, y2, "α = {alpha}, β = {beta}");
        }
        let mut coupled = m;
        coupled[(0, 1)] = 1e-300;
        assert!(matches!(JointMatrix::new(coupled), JointMatrix::Dense(_)));
    }
}
