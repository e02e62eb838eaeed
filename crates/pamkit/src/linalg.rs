//! Small dense factorisations in place on preallocated storage, for allocation-free
//! dynamics (nalgebra's decompositions take their matrix by value).

use nalgebra::DMatrix;

/// The matrix handed to [`cholesky_in_place`] was not positive definite.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("matrix is not positive definite (pivot {pivot} = {value:e})")]
pub struct NotPositiveDefinite {
    /// Row of the failing pivot.
    pub pivot: usize,
    /// Its value before the square root.
    pub value: f64,
}

/// Cholesky factor `A = L Lᵀ` of the leading n × n block, L written to the lower triangle.
/// Right-looking, column by column, so the inner loops run over contiguous memory.
pub fn cholesky_in_place(a: &mut DMatrix<f64>, n: usize) -> Result<(), NotPositiveDefinite> {
    let ld = a.nrows();
    let m = a.as_mut_slice();
    for j in 0..n {
        let d = m[j + j * ld];
        if d.is_nan() || d <= 0.0 || d.is_infinite() {
            return Err(NotPositiveDefinite { pivot: j, value: d });
        }
        eliminate_column(m, ld, j, n, d);
    }
    Ok(())
}

/// One right-looking Cholesky step on column j (pivot value `d` > 0): L[j, j] = √d, scale
/// the column below it, and update the trailing lower triangle
/// `A[i, c] −= L[i, j] L[c, j]` for c > j, i ≥ c. Column-major, contiguous inner loops.
fn eliminate_column(m: &mut [f64], ld: usize, j: usize, n: usize, d: f64) {
    let d = d.sqrt();
    m[j + j * ld] = d;
    let inv = 1.0 / d;
    for x in &mut m[j * ld + j + 1..j * ld + n] {
        *x *= inv;
    }
    for c in j + 1..n {
        let lcj = m[c + j * ld];
        if lcj == 0.0 {
            continue;
        }
        let (left, right) = m.split_at_mut(c * ld);
        for (x, &l) in right[c..n].iter_mut().zip(&left[j * ld + c..j * ld + n]) {
            *x -= l * lcj;
        }
    }
}

/// Solve `L y = b` in place with L from [`cholesky_in_place`] (column-oriented).
pub fn forward_substitute(l: &DMatrix<f64>, n: usize, b: &mut [f64]) {
    let ld = l.nrows();
    let m = l.as_slice();
    for k in 0..n {
        let bk = b[k] / m[k + k * ld];
        b[k] = bk;
        // Contact Jacobian rows are sparse (a foot moves with its own leg's joints only).
        if bk == 0.0 {
            continue;
        }
        for (x, &lik) in b[k + 1..n].iter_mut().zip(&m[k * ld + k + 1..k * ld + n]) {
            *x -= lik * bk;
        }
    }
}

/// Solve `Lᵀ x = y` in place (dot products down the columns of L).
pub fn backward_substitute(l: &DMatrix<f64>, n: usize, b: &mut [f64]) {
    let ld = l.nrows();
    let m = l.as_slice();
    for i in (0..n).rev() {
        let dot: f64 = m[i * ld + i + 1..i * ld + n]
            .iter()
            .zip(&b[i + 1..n])
            .map(|(a, c)| a * c)
            .sum();
        b[i] = (b[i] - dot) / m[i + i * ld];
    }
}

/// Solve `A x = b` in place given the Cholesky factor of A.
pub fn cholesky_solve(l: &DMatrix<f64>, n: usize, b: &mut [f64]) {
    forward_substitute(l, n, b);
    backward_substitute(l, n, b);
}

/// Solve `K x = b` for a symmetric positive semi-definite K (leading n × n block of the
/// lower triangle, overwritten) by Cholesky with zero-pivot deletion: a pivot below
/// `rel_tol` × the largest diagonal marks a row that depends on earlier ones (in exact
/// arithmetic its whole column is then zero); its unknown is set to 0. This gives an
/// exact solution when b lies in the range of K (redundant constraints, such as both feet
/// of a planar robot pinned in 3-D). Returns the numerical rank. `b` is overwritten with x.
pub fn semidefinite_solve(k: &mut DMatrix<f64>, n: usize, b: &mut [f64], rel_tol: f64) -> usize {
    let ld = k.nrows();
    let m = k.as_mut_slice();
    let max_diag = (0..n).map(|i| m[i + i * ld]).fold(0.0_f64, f64::max);
    let tol = rel_tol * max_diag;
    let mut keep = [true; 64];
    assert!(n <= keep.len(), "semidefinite_solve supports at most 64 unknowns");
    let mut rank = 0;
    for j in 0..n {
        let d = m[j + j * ld];
        if d.is_nan() || d <= tol {
            keep[j] = false;
            for x in &mut m[j * ld + j..j * ld + n] {
                *x = 0.0;
            }
            continue;
        }
        rank += 1;
        eliminate_column(m, ld, j, n, d);
    }
    for j in 0..n {
        if !keep[j] {
            b[j] = 0.0;
            continue;
        }
        let bj = b[j] / m[j + j * ld];
        b[j] = bj;
        for (x, &l) in b[j + 1..n].iter_mut().zip(&m[j * ld + j + 1..j * ld + n]) {
            *x -= l * bj;
        }
    }
    for i in (0..n).rev() {
        if !keep[i] {
            b[i] = 0.0;
            continue;
        }
        let dot: f64 = m[i * ld + i + 1..i * ld + n]
            .iter()
            .zip(&b[i + 1..n])
            .map(|(a, c)| a * c)
            .sum();
        b[i] = (b[i] - dot) / m[i + i * ld];
    }
    rank
}

/// Solve `K x = b` for a general square K (leading n × n block, overwritten) by Gaussian
/// elimination with complete pivoting, stopping when the largest remaining pivot is below
/// `rel_tol` × the largest entry: the unknowns of the dropped columns are set to 0. This gives
/// an exact solution of a consistent rank-deficient system (redundant contact rows whose
/// Schur complement is not symmetric, as with sliding contacts). Returns the numerical rank;
/// `b` is overwritten with x. Allocation-free, at most 64 unknowns.
pub fn pivoted_solve(k: &mut DMatrix<f64>, n: usize, b: &mut [f64], rel_tol: f64) -> usize {
    assert!(n <= 64, "pivoted_solve supports at most 64 unknowns");
    let mut col = [0usize; 64];
    for (j, c) in col.iter_mut().enumerate().take(n) {
        *c = j;
    }
    let scale = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .map(|(i, j)| k[(i, j)].abs())
        .fold(0.0_f64, f64::max);
    let tol = rel_tol * scale;
    let mut rank = 0;
    while rank < n {
        let (mut pi, mut pj, mut best) = (rank, rank, -1.0);
        for j in rank..n {
            for i in rank..n {
                let a = k[(i, j)].abs();
                if a > best {
                    (pi, pj, best) = (i, j, a);
                }
            }
        }
        if best.is_nan() || best <= tol {
            break;
        }
        k.swap_rows(rank, pi);
        b.swap(rank, pi);
        k.swap_columns(rank, pj);
        col.swap(rank, pj);
        let d = k[(rank, rank)];
        for i in rank + 1..n {
            let f = k[(i, rank)] / d;
            if f == 0.0 {
                continue;
            }
            for j in rank + 1..n {
                k[(i, j)] -= f * k[(rank, j)];
            }
            k[(i, rank)] = 0.0;
            b[i] -= f * b[rank];
        }
        rank += 1;
    }
    let mut y = [0.0; 64];
    for i in (0..rank).rev() {
        let mut s = b[i];
        for j in i + 1..rank {
            s -= k[(i, j)] * y[j];
        }
        y[i] = s / k[(i, i)];
    }
    for j in 0..n {
        b[col[j]] = y[j];
    }
    rank
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn cholesky_solves_spd_system() {
        let a = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0]);
        let x = [1.0, -2.0, 0.5];
        let b = &a * DMatrix::from_column_slice(3, 1, &x);
        let mut l = a.clone();
        cholesky_in_place(&mut l, 3).unwrap();
        let mut y = [b[0], b[1], b[2]];
        cholesky_solve(&l, 3, &mut y);
        for i in 0..3 {
            assert_relative_eq!(y[i], x[i], epsilon = 1e-12);
        }
    }

    #[test]
    fn cholesky_rejects_indefinite() {
        let mut a = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert_eq!(cholesky_in_place(&mut a, 2).unwrap_err().pivot, 1);
    }

    #[test]
    fn semidefinite_solve_handles_redundant_rows() {
        // K = J Jᵀ with J having a repeated row: rank 2 of 3.
        let j = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 2.0, 1.0, 0.0]);
        let k = &j * j.transpose();
        let x_true = DMatrix::from_column_slice(3, 1, &[0.3, -0.7, 0.0]);
        let b = &k * &x_true;
        let mut kk = k.clone();
        let mut x = [b[0], b[1], b[2]];
        let rank = semidefinite_solve(&mut kk, 3, &mut x, 1e-10);
        assert_eq!(rank, 2);
        let xs = DMatrix::from_column_slice(3, 1, &x);
        assert_relative_eq!(&k * xs, b, epsilon = 1e-12);
    }

    #[test]
    fn pivoted_solve_handles_general_and_redundant_systems() {
        // A non-symmetric well-posed system.
        let a = DMatrix::from_row_slice(3, 3, &[2.0, -1.0, 0.5, 0.3, 4.0, 1.0, -1.0, 0.2, 3.0]);
        let x_true = [0.7, -1.2, 2.5];
        let b = &a * DMatrix::from_column_slice(3, 1, &x_true);
        let mut k = a.clone();
        let mut x = [b[0], b[1], b[2]];
        assert_eq!(pivoted_solve(&mut k, 3, &mut x, 1e-12), 3);
        for i in 0..3 {
            assert_relative_eq!(x[i], x_true[i], epsilon = 1e-12);
        }
        // K = C Wᵀ with C having a repeated row and W ≠ C: rank 2, consistent right-hand side.
        let c = DMatrix::from_row_slice(3, 2, &[1.0, 0.5, 0.0, 2.0, 1.0, 0.5]);
        let w = DMatrix::from_row_slice(3, 2, &[1.0, -0.3, 0.0, 2.0, 1.0, 0.5]);
        let k0 = &c * w.transpose();
        let lam = DMatrix::from_column_slice(3, 1, &[0.3, -0.7, 0.4]);
        let b = &k0 * &lam;
        let mut k = k0.clone();
        let mut x = [b[0], b[1], b[2]];
        assert_eq!(pivoted_solve(&mut k, 3, &mut x, 1e-10), 2);
        let xs = DMatrix::from_column_slice(3, 1, &x);
        assert_relative_eq!(&k0 * xs, b, epsilon = 1e-12);
    }
}
