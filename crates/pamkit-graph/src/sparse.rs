//! Sparse normal equations `(JᵀJ + λD) h = −Jᵀr` of a factor graph and their Cholesky solve.
//!
//! The sparsity pattern (upper triangle, CSC) follows from which variables share a factor and
//! never changes, so it is built once together with each factor's *scatter map* (where each
//! entry of its local `JᵢᵀJᵢ` lands) and faer's symbolic Cholesky analysis (AMD ordering).
//! Each iteration only refills values: assembly runs in factor order (deterministic sums) and
//! the numeric factorization reuses the symbolic one with preallocated storage and scratch.
//! faer runs sequentially (`Par::Seq`) so results are bit-identical for any thread count.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par, Side};

use super::error::GraphError;
use super::factor::Linearize;
use super::factor_graph::Graph;
use super::lm::Damping;
use super::variables::{Key, Values};

/// Marker for a lower-triangle entry that a factor's scatter map skips.
const SKIP: usize = usize::MAX;

/// Where each variable's tangent block sits in the stacked tangent vector.
#[derive(Debug, Clone)]
pub(crate) struct Layout {
    /// Tangent offset of each variable (by index in [`Values`]); `None` if no factor uses it.
    pub offsets: Vec<Option<usize>>,
    /// Indices of the variables that appear in some factor, ascending.
    pub used: Vec<usize>,
    /// Total tangent dimension of the used variables.
    pub dim: usize,
}

/// One factor's preallocated linearization storage and its place in the normal equations.
#[derive(Debug)]
pub(crate) struct FactorSlot {
    /// The factor's keys when the structure was built, to detect a changed graph.
    pub keys: Vec<Key>,
    /// Residual dimension.
    pub m: usize,
    /// Tangent dimension.
    pub k: usize,
    /// Global tangent index of each local tangent column.
    pub cols: Vec<usize>,
    /// `k × k` positions in the CSC values of `H[cols[p], cols[q]]`, or [`SKIP`] below the diagonal.
    pub scatter: Vec<usize>,
    /// Whitened residual at the current values.
    pub r: Vec<f64>,
    /// Whitened Jacobian at the current values, row-major `m × k`.
    pub jac: Vec<f64>,
    /// `½‖r‖²` at the current values.
    pub error: f64,
    /// Whitened residual at the trial values.
    pub r_trial: Vec<f64>,
    /// `½‖r_trial‖²`.
    pub trial_error: f64,
    /// Whether the last linearization produced a non-finite residual or Jacobian entry.
    pub non_finite: bool,
    /// Error raised by the factor during the last parallel pass, reported in factor order.
    pub failure: Option<GraphError>,
}

impl FactorSlot {
    /// Linearize `f` at `values` into this slot, whitening by its noise model.
    pub fn linearize(&mut self, f: &dyn Linearize, values: &Values) {
        if let Err(e) = f.linearize(values, &mut self.r, &mut self.jac) {
            self.failure = Some(e);
            return;
        }
        let noise = f.noise();
        let mut err = 0.0;
        for i in 0..self.m {
            let w = noise.inv_sigma(i);
            self.r[i] *= w;
            err += self.r[i] * self.r[i];
            for x in &mut self.jac[i * self.k..(i + 1) * self.k] {
                *x *= w;
            }
        }
        self.error = 0.5 * err;
        self.non_finite = !self.error.is_finite() || self.jac.iter().any(|x| !x.is_finite());
    }

    /// Evaluate `f` at the trial `values` into `r_trial` and `trial_error`.
    pub fn evaluate_trial(&mut self, f: &dyn Linearize, values: &Values) {
        if let Err(e) = f.evaluate(values, &mut self.r_trial) {
            self.failure = Some(e);
            return;
        }
        f.noise().whiten(&mut self.r_trial);
        self.trial_error = 0.5 * self.r_trial.iter().map(|x| x * x).sum::<f64>();
    }
}

/// The normal equations' pattern, values and Cholesky machinery.
pub(crate) struct NormalEquations {
    /// System size (total tangent dimension).
    pub n: usize,
    pattern: SymbolicSparseColMat<usize>,
    /// Values of `JᵀJ` (upper triangle, CSC order).
    hessian: Vec<f64>,
    /// Values of `JᵀJ + λD`.
    damped: Vec<f64>,
    /// Position of each diagonal entry in the values.
    diag_pos: Vec<usize>,
    /// The damping diagonal D of the last [`NormalEquations::factorize`].
    pub scaling: Vec<f64>,
    /// Gradient `g = Jᵀr` (whitened).
    pub gradient: Vec<f64>,
    symbolic: Option<SymbolicCholesky<usize>>,
    l_values: Vec<f64>,
    mem: MemBuffer,
    /// Symbolic analyses performed (one per structure).
    pub analyses: usize,
    /// Numeric factorizations attempted.
    pub factorizations: usize,
}

impl std::fmt::Debug for NormalEquations {
    /// Size and non-zero count.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NormalEquations")
            .field("n", &self.n)
            .field("nnz", &self.hessian.len())
            .field("l_nnz", &self.l_values.len())
            .finish()
    }
}

/// Build the layout, one slot per factor and the normal equations with their symbolic
/// Cholesky analysis, after validating the graph against `values`.
pub(crate) fn build(graph: &Graph, values: &Values) -> Result<(Layout, Vec<FactorSlot>, NormalEquations), GraphError> {
    graph.validate(values)?;
    let nvars = values.len();
    let mut is_used = vec![false; nvars];
    for f in graph.factors() {
        for k in f.keys() {
            is_used[k.index()] = true;
        }
    }
    let vars = values.variables();
    let mut offsets = vec![None; nvars];
    let mut used = Vec::new();
    let mut compact = vec![usize::MAX; nvars];
    let mut dim = 0;
    for i in 0..nvars {
        if is_used[i] {
            offsets[i] = Some(dim);
            compact[i] = used.len();
            used.push(i);
            dim += vars[i].tangent_dim();
        }
    }
    let block_off: Vec<usize> = used.iter().map(|&i| offsets[i].unwrap_or(0)).collect();
    let block_dim: Vec<usize> = used.iter().map(|&i| vars[i].tangent_dim()).collect();

    // Block pattern: (column block, row block) with row ≤ column, from every factor's key pairs.
    let mut pairs = Vec::new();
    for f in graph.factors() {
        let ks = f.keys();
        for a in ks {
            for b in ks {
                let (ca, cb) = (compact[a.index()], compact[b.index()]);
                if ca <= cb {
                    pairs.push((cb, ca));
                }
            }
        }
    }
    pairs.sort_unstable();
    pairs.dedup();
    // For each column block: its row blocks (ascending) and their starting row rank.
    let nb = used.len();
    let mut col_rows: Vec<Vec<(usize, usize)>> = vec![Vec::new(); nb];
    for &(cb, rb) in &pairs {
        let start = col_rows[cb].last().map_or(0, |&(prev, s)| s + block_dim[prev]);
        col_rows[cb].push((rb, start));
    }

    let mut col_ptr = Vec::with_capacity(dim + 1);
    let mut row_idx = Vec::new();
    let mut diag_pos = vec![0; dim];
    col_ptr.push(0);
    for b in 0..nb {
        for j in 0..block_dim[b] {
            for &(a, _) in &col_rows[b] {
                if a == b {
                    diag_pos[block_off[b] + j] = row_idx.len() + j;
                    row_idx.extend(block_off[b]..=block_off[b] + j);
                } else {
                    row_idx.extend(block_off[a]..block_off[a] + block_dim[a]);
                }
            }
            col_ptr.push(row_idx.len());
        }
    }
    let nnz = row_idx.len();

    // Scatter maps: local (p, q) → CSC position of (cols[p], cols[q]) when cols[p] ≤ cols[q].
    let mut slots = Vec::with_capacity(graph.len());
    for f in graph.factors() {
        let ks = f.keys();
        let (m, k) = (f.residual_dim(), f.tangent_dim());
        let mut cols = Vec::with_capacity(k);
        let mut local = Vec::with_capacity(k);
        for key in ks {
            let b = compact[key.index()];
            for j in 0..key.tangent_dim() {
                cols.push(block_off[b] + j);
                local.push((b, j));
            }
        }
        let mut scatter = vec![SKIP; k * k];
        for p in 0..k {
            for q in 0..k {
                if cols[p] > cols[q] {
                    continue;
                }
                let ((bp, ip), (bq, _)) = (local[p], local[q]);
                let rows = &col_rows[bq];
                let start = rows
                    .binary_search_by_key(&bp, |&(rb, _)| rb)
                    .map(|i| rows[i].1)
                    .map_err(|_| GraphError::Symbolic {
                        reason: format!("block ({bp}, {bq}) missing from the pattern of factor `{}`", f.kind()),
                    })?;
                scatter[p * k + q] = col_ptr[cols[q]] + start + ip;
            }
        }
        slots.push(FactorSlot {
            keys: ks.to_vec(),
            m,
            k,
            cols,
            scatter,
            r: vec![0.0; m],
            jac: vec![0.0; m * k],
            error: 0.0,
            r_trial: vec![0.0; m],
            trial_error: 0.0,
            non_finite: false,
            failure: None,
        });
    }

    let pattern = SymbolicSparseColMat::new_checked(dim, dim, col_ptr, None, row_idx);
    let (symbolic, mem, l_len, analyses) = if dim == 0 {
        (None, MemBuffer::new(StackReq::EMPTY), 0, 0)
    } else {
        let sym = factorize_symbolic_cholesky(
            pattern.as_ref(),
            Side::Upper,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .map_err(|e| GraphError::Symbolic {
            reason: format!("{e:?}"),
        })?;
        let req = StackReq::any_of(&[
            sym.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
            sym.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        let mem = MemBuffer::try_new(req).map_err(|_| GraphError::Symbolic {
            reason: "out of memory for the Cholesky workspace".into(),
        })?;
        let l_len = sym.len_val();
        (Some(sym), mem, l_len, 1)
    };
    let normal = NormalEquations {
        n: dim,
        pattern,
        hessian: vec![0.0; nnz],
        damped: vec![0.0; nnz],
        diag_pos,
        scaling: vec![0.0; dim],
        gradient: vec![0.0; dim],
        symbolic,
        l_values: vec![0.0; l_len],
        mem,
        analyses,
        factorizations: 0,
    };
    Ok((Layout { offsets, used, dim }, slots, normal))
}

impl NormalEquations {
    /// Assemble `H = Σ JᵢᵀJᵢ` and `g = Σ Jᵢᵀrᵢ` from the slots, in factor order.
    pub fn assemble(&mut self, slots: &[FactorSlot]) {
        self.hessian.fill(0.0);
        self.gradient.fill(0.0);
        for s in slots {
            let k = s.k;
            for p in 0..k {
                let mut g = 0.0;
                for i in 0..s.m {
                    g += s.jac[i * k + p] * s.r[i];
                }
                self.gradient[s.cols[p]] += g;
                for q in 0..k {
                    let pos = s.scatter[p * k + q];
                    if pos == SKIP {
                        continue;
                    }
                    let mut h = 0.0;
                    for i in 0..s.m {
                        h += s.jac[i * k + p] * s.jac[i * k + q];
                    }
                    self.hessian[pos] += h;
                }
            }
        }
    }

    /// Factorize `H + λD` with `D = I` ([`Damping::Identity`]) or `D = clamp(diag H)`
    /// ([`Damping::Marquardt`]); `false` if it is not numerically positive definite.
    pub fn factorize(&mut self, lambda: f64, damping: Damping) -> bool {
        self.damped.copy_from_slice(&self.hessian);
        for (i, &pos) in self.diag_pos.iter().enumerate() {
            let d = match damping {
                Damping::Identity => 1.0,
                Damping::Marquardt {
                    min_diagonal,
                    max_diagonal,
                } => self.hessian[pos].clamp(min_diagonal, max_diagonal),
            };
            self.scaling[i] = d;
            self.damped[pos] += lambda * d;
        }
        let Some(sym) = &self.symbolic else {
            return true;
        };
        self.factorizations += 1;
        let a = SparseColMatRef::new(self.pattern.as_ref(), &self.damped);
        sym.factorize_numeric_llt::<f64>(
            &mut self.l_values,
            a,
            Side::Upper,
            LltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut self.mem),
            Default::default(),
        )
        .is_ok()
    }

    /// Solve `(H + λD) x = rhs` in place with the last successful factorization.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) {
        let Some(sym) = &self.symbolic else {
            return;
        };
        let n = self.n;
        LltRef::new(sym, &self.l_values).solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(rhs, n, 1),
            Par::Seq,
            MemStack::new(&mut self.mem),
        );
    }

    /// Number of stored non-zeros of the upper triangle of `H`.
    pub fn nnz(&self) -> usize {
        self.hessian.len()
    }

    /// Dense copy of the symmetric `H`, for tests.
    #[cfg(test)]
    pub fn dense_hessian(&self) -> nalgebra::DMatrix<f64> {
        let mut h = nalgebra::DMatrix::zeros(self.n, self.n);
        let (cp, ri) = (self.pattern.col_ptr(), self.pattern.row_idx());
        for c in 0..self.n {
            for pos in cp[c]..cp[c + 1] {
                h[(ri[pos], c)] = self.hessian[pos];
                h[(c, ri[pos])] = self.hessian[pos];
            }
        }
        h
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Noise;
    use crate::factors::{BetweenPose, BetweenScalar, PriorScalar};
    use nalgebra::DMatrix;
    use pamkit_spatial::Pose;

    /// The sparse assembly equals the dense `JᵀJ` and `Jᵀr` of the stacked Jacobian.
    #[test]
    fn assembled_normal_equations_equal_dense_jtj() {
        let mut v = Values::new();
        let a = v.add_scalar(1.0);
        let unused = v.add_scalar(7.0);
        let p = v.add_pose(Pose::identity());
        let q = v.add_pose(Pose::from_translation(nalgebra::Vector3::new(1.0, 0.5, 0.0)));
        let b = v.add_scalar(-2.0);
        let mut g = Graph::new();
        g.add(PriorScalar::new(a, 0.5, Noise::isotropic(1, 0.5).unwrap()).unwrap());
        g.add(BetweenScalar::new(b, a, 1.0, Noise::unit(1)).unwrap());
        let z = Pose::from_xyz_rpy(
            nalgebra::Vector3::new(1.0, 0.0, 0.0),
            nalgebra::Vector3::new(0.0, 0.0, 0.3),
        );
        g.add(BetweenPose::new(p, q, z, Noise::unit(6)).unwrap());
        let (layout, mut slots, mut ne) = build(&g, &v).unwrap();
        assert_eq!(layout.dim, 1 + 6 + 6 + 1);
        assert_eq!(layout.offsets[Key::from(unused).index()], None);
        for (s, f) in slots.iter_mut().zip(g.factors()) {
            s.linearize(f.as_ref(), &v);
        }
        ne.assemble(&slots);
        // Dense J (whitened) stacked from the slots.
        let rows: usize = slots.iter().map(|s| s.m).sum();
        let mut j = DMatrix::zeros(rows, layout.dim);
        let mut r = nalgebra::DVector::zeros(rows);
        let mut row = 0;
        for s in &slots {
            for i in 0..s.m {
                r[row + i] = s.r[i];
                for p in 0..s.k {
                    j[(row + i, s.cols[p])] = s.jac[i * s.k + p];
                }
            }
            row += s.m;
        }
        let h = j.transpose() * &j;
        assert!((ne.dense_hessian() - &h).norm() < 1e-12);
        let grad = j.transpose() * r;
        for i in 0..layout.dim {
            assert!((ne.gradient[i] - grad[i]).abs() < 1e-12);
        }
        assert_eq!(ne.analyses, 1);
        assert!(ne.nnz() < layout.dim * layout.dim);
    }
}
