//! The spec's matrices `K_j`, `D_j`, `B`: the permutation of `matrices.joints` into model
//! order, shape and finiteness, symmetry, definiteness block by block (the blocks of
//! joints coupled by non-zero off-diagonal entries, so that an error names the joints of
//! the offending block), and the block-by-block inverse.

use std::collections::HashMap;
use std::fmt::Write as _;

use nalgebra::DMatrix;

use crate::error::{closest, fmt_num, quote_list, SeaSpecError};

/// Relative tolerance of the symmetry check: `|A_ij − A_ji| ≤ SYMMETRY_TOLERANCE · max |A|`.
/// Also the tolerance on negative eigenvalues of the positive semi-definite `D_j`.
pub const SYMMETRY_TOLERANCE: f64 = 1e-9;

/// A symmetric block counts as singular (not positive definite) when its smallest
/// eigenvalue is at most `SINGULARITY_TOLERANCE` times its largest.
pub const SINGULARITY_TOLERANCE: f64 = 1e-12;

/// True when every off-diagonal entry of each of the square `matrices` is exactly zero.
pub(super) fn are_diagonal(matrices: &[&DMatrix<f64>]) -> bool {
    matrices.iter().all(|m| {
        m.iter()
            .enumerate()
            .all(|(k, &x)| x == 0.0 || k % m.nrows() == k / m.nrows())
    })
}

/// `perm[r]` = model index of `matrices.joints[r]`.
pub(super) fn matrix_permutation(
    order: &[String],
    names: &[String],
    index: &HashMap<&str, usize>,
) -> Result<Vec<usize>, SeaSpecError> {
    let mut seen = vec![false; names.len()];
    let mut perm = Vec::with_capacity(order.len());
    for name in order {
        let Some(&i) = index.get(name.as_str()) else {
            let mut reason = format!("'{name}' is not a movable joint of the model");
            if let Some(best) = closest(name, names) {
                let _ = write!(reason, " (did you mean '{best}'?)");
            }
            return Err(SeaSpecError::MatrixJoints { reason });
        };
        if std::mem::replace(&mut seen[i], true) {
            return Err(SeaSpecError::MatrixJoints {
                reason: format!("'{name}' is listed more than once"),
            });
        }
        perm.push(i);
    }
    let absent: Vec<String> = names
        .iter()
        .zip(&seen)
        .filter(|(_, s)| !**s)
        .map(|(n, _)| n.clone())
        .collect();
    if !absent.is_empty() {
        return Err(SeaSpecError::MatrixJoints {
            reason: format!(
                "must list every model joint exactly once; missing {}",
                quote_list(&absent)
            ),
        });
    }
    Ok(perm)
}

/// Check shape and finiteness of a full matrix given in `matrices.joints` order and place it
/// in model order.
pub(super) fn place_matrix(
    field: &str,
    rows: &[Vec<f64>],
    perm: &[usize],
    names: &[String],
) -> Result<DMatrix<f64>, SeaSpecError> {
    let n = perm.len();
    if rows.len() != n {
        let cols = rows.first().map_or(0, Vec::len);
        return Err(SeaSpecError::MatrixShape {
            field: field.into(),
            expected: (n, n),
            got: (rows.len(), cols),
        });
    }
    if let Some(bad) = rows.iter().find(|r| r.len() != n) {
        return Err(SeaSpecError::MatrixShape {
            field: field.into(),
            expected: (n, n),
            got: (rows.len(), bad.len()),
        });
    }
    let mut m = DMatrix::zeros(n, n);
    for (r, row) in rows.iter().enumerate() {
        for (c, &value) in row.iter().enumerate() {
            let (i, j) = (perm[r], perm[c]);
            if !value.is_finite() {
                return Err(SeaSpecError::NotFinite {
                    joint: format!("{}' / '{}", names[i], names[j]),
                    field: format!("{field}[{r}][{c}]"),
                    value,
                });
            }
            m[(i, j)] = value;
        }
    }
    Ok(m)
}

/// What [`definite`] requires of a matrix.
#[derive(Clone, Copy, PartialEq)]
pub(super) enum Definiteness {
    Positive,
    SemiPositive,
}

/// Check symmetry and definiteness block by block; return the symmetrized matrix.
pub(super) fn definite(
    field: &str,
    m: DMatrix<f64>,
    names: &[String],
    kind: Definiteness,
) -> Result<DMatrix<f64>, SeaSpecError> {
    let n = m.nrows();
    let scale = m.amax();
    for i in 0..n {
        for j in (i + 1)..n {
            let (a, b) = (m[(i, j)], m[(j, i)]);
            if (a - b).abs() > SYMMETRY_TOLERANCE * scale {
                return Err(SeaSpecError::NotSymmetricPositiveDefinite {
                    field: field.into(),
                    joints: vec![names[i].clone(), names[j].clone()],
                    reason: format!(
                        "not symmetric: entry ('{}', '{}') = {a} but ('{}', '{}') = {b}",
                        names[i], names[j], names[j], names[i]
                    ),
                });
            }
        }
    }
    let m = (&m + m.transpose()) * 0.5;
    for block in blocks(&m) {
        let reason = match eigen_range(&submatrix(&m, &block)) {
            Some((lo, hi)) => {
                let ok = match kind {
                    Definiteness::Positive => hi > 0.0 && lo > SINGULARITY_TOLERANCE * hi,
                    Definiteness::SemiPositive => lo >= -SYMMETRY_TOLERANCE * hi.max(0.0),
                };
                (!ok).then(|| {
                    format!(
                        "its smallest eigenvalue is {} (largest {})",
                        fmt_num(lo),
                        fmt_num(hi)
                    )
                })
            }
            None => Some("its eigenvalues could not be computed".to_owned()),
        };
        if let Some(reason) = reason {
            return Err(SeaSpecError::NotSymmetricPositiveDefinite {
                field: field.into(),
                joints: block.iter().map(|&i| names[i].clone()).collect(),
                reason,
            });
        }
    }
    Ok(m)
}

/// Groups of indices coupled by non-zero off-diagonal entries (connected components), each
/// sorted, ordered by their first index.
fn blocks(m: &DMatrix<f64>) -> Vec<Vec<usize>> {
    let n = m.nrows().min(m.ncols());
    let mut block_of = vec![usize::MAX; n];
    let mut out: Vec<Vec<usize>> = Vec::new();
    for start in 0..n {
        if block_of[start] != usize::MAX {
            continue;
        }
        let id = out.len();
        let mut members = vec![start];
        block_of[start] = id;
        let mut k = 0;
        while k < members.len() {
            let i = members[k];
            for j in 0..n {
                if block_of[j] == usize::MAX && (m[(i, j)] != 0.0 || m[(j, i)] != 0.0) {
                    block_of[j] = id;
                    members.push(j);
                }
            }
            k += 1;
        }
        members.sort_unstable();
        out.push(members);
    }
    out
}

/// Smallest and largest eigenvalue of a symmetric matrix; `None` when an entry is not
/// finite or the iteration does not converge (never loops forever, never panics).
fn eigen_range(m: &DMatrix<f64>) -> Option<(f64, f64)> {
    if !m.iter().all(|x| x.is_finite()) {
        return None;
    }
    let eig = nalgebra::SymmetricEigen::try_new(m.clone(), f64::EPSILON, 10_000)?.eigenvalues;
    Some((eig.min(), eig.max()))
}

fn submatrix(m: &DMatrix<f64>, idx: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(idx.len(), idx.len(), |r, c| m[(idx[r], idx[c])])
}

/// Inverse of a square matrix assumed symmetric, block by block (1×1 blocks exactly). On
/// failure, the indices of the singular (or not positive definite) blocks.
pub(super) fn block_inverse(m: &DMatrix<f64>) -> Result<DMatrix<f64>, Vec<usize>> {
    let n = m.nrows();
    let mut inv = DMatrix::zeros(n, n);
    let mut bad = Vec::new();
    for block in blocks(m) {
        if let [i] = block[..] {
            let v = m[(i, i)];
            if v > 0.0 && v.is_finite() {
                inv[(i, i)] = 1.0 / v;
            } else {
                bad.push(i);
            }
            continue;
        }
        let sub = submatrix(m, &block);
        let sym = (&sub + sub.transpose()) * 0.5;
        let chol = match eigen_range(&sym) {
            Some((lo, hi)) if hi > 0.0 && lo > SINGULARITY_TOLERANCE * hi => sym.cholesky(),
            _ => None,
        };
        match chol {
            Some(chol) => {
                let sub_inv = chol.inverse();
                for (r, &i) in block.iter().enumerate() {
                    for (c, &j) in block.iter().enumerate() {
                        inv[(i, j)] = sub_inv[(r, c)];
                    }
                }
            }
            None => bad.extend_from_slice(&block),
        }
    }
    if bad.is_empty() {
        Ok(inv)
    } else {
        bad.sort_unstable();
        Err(bad)
    }
}
