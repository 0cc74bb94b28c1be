//! The sparse pencil `T(s) = K + s·C + s²·M` of a model's matrices (pattern: the union of K, M
//! and C, column-major) with faer's sparse LU: the symbolic factorisation (fill-reducing ordering,
//! elimination structure) once, only the numeric factorisation per value of `s`. The frequency
//! response solves it at `s = jω` per frequency (`frequency/sparse.rs`), the modes below a
//! frequency refine their roots on it (`modal/below.rs`). For a chain of n bodies the pencil is
//! tridiagonal: a factorisation costs O(n) instead of the dense O(n³).

// Column loops over the compressed pattern index the vectors by column, as the formulas do.
#![allow(clippy::needless_range_loop)]

use faer::linalg::solvers::SolveCore;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{c64, Conj, Mat, MatMut};

/// A real sparse matrix in compressed columns: rows sorted within each column, no duplicates,
/// no stored zeros. The model layer holds M, K, C and the road-input matrices this way
/// ([`crate::model::Model::stiffness_sparse`] …), built from each element's non-zero entries.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Csc {
    nrows: usize,
    ncols: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
}

impl Csc {
    /// The `nrows × ncols` matrix of the entries `(row, col, value)`; duplicates are summed in
    /// the order given (a stable sort), entries summing to exactly zero are dropped.
    pub fn from_triplets(nrows: usize, ncols: usize, mut t: Vec<(usize, usize, f64)>) -> Csc {
        t.sort_by_key(|&(i, j, _)| (j, i));
        let mut col_ptr = vec![0usize; ncols + 1];
        let mut row_idx = Vec::with_capacity(t.len());
        let mut values = Vec::with_capacity(t.len());
        let mut k = 0;
        while k < t.len() {
            let (i, j, mut v) = t[k];
            k += 1;
            while k < t.len() && t[k].0 == i && t[k].1 == j {
                v += t[k].2;
                k += 1;
            }
            if v != 0.0 {
                assert!(i < nrows && j < ncols, "entry ({i}, {j}) out of range");
                row_idx.push(i);
                values.push(v);
                col_ptr[j + 1] += 1;
            }
        }
        for j in 0..ncols {
            col_ptr[j + 1] += col_ptr[j];
        }
        Csc {
            nrows,
            ncols,
            col_ptr,
            row_idx,
            values,
        }
    }

    /// The symmetric `n × n` matrix of its lower-triangle entries `(row ≥ col)`, duplicates
    /// summed in the order given; the upper triangle is the mirror (exactly symmetric).
    pub fn symmetric_from_lower(n: usize, lower: Vec<(usize, usize, f64)>) -> Csc {
        let low = Csc::from_triplets(n, n, lower);
        let mut full = Vec::with_capacity(2 * low.nnz());
        for (i, j, v) in low.iter() {
            debug_assert!(i >= j, "upper entry ({i}, {j}) given as lower");
            full.push((i, j, v));
            if i != j {
                full.push((j, i, v));
            }
        }
        Csc::from_triplets(n, n, full)
    }

    /// The non-zero entries of a dense matrix.
    pub fn from_dense(a: &Mat<f64>) -> Csc {
        let (nrows, ncols) = (a.nrows(), a.ncols());
        let mut col_ptr = Vec::with_capacity(ncols + 1);
        let (mut row_idx, mut values) = (Vec::new(), Vec::new());
        col_ptr.push(0);
        for j in 0..ncols {
            for i in 0..nrows {
                let v = a[(i, j)];
                if v != 0.0 {
                    row_idx.push(i);
                    values.push(v);
                }
            }
            col_ptr.push(row_idx.len());
        }
        Csc {
            nrows,
            ncols,
            col_ptr,
            row_idx,
            values,
        }
    }

    /// The dense matrix.
    pub fn to_dense(&self) -> Mat<f64> {
        let mut a = Mat::<f64>::zeros(self.nrows, self.ncols);
        for (i, j, v) in self.iter() {
            a[(i, j)] = v;
        }
        a
    }

    /// Number of rows.
    pub fn nrows(&self) -> usize {
        self.nrows
    }

    /// Number of columns.
    pub fn ncols(&self) -> usize {
        self.ncols
    }

    /// Number of stored (non-zero) entries.
    pub fn nnz(&self) -> usize {
        self.values.len()
    }

    /// Column pointers (`ncols + 1`).
    pub fn col_ptr(&self) -> &[usize] {
        &self.col_ptr
    }

    /// Row indices of the stored entries, column by column.
    pub fn row_idx(&self) -> &[usize] {
        &self.row_idx
    }

    /// Values of the stored entries, column by column.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The stored entries of column `j`: `(row, value)`.
    pub fn col(&self, j: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let r = self.col_ptr[j]..self.col_ptr[j + 1];
        self.row_idx[r.clone()]
            .iter()
            .copied()
            .zip(self.values[r].iter().copied())
    }

    /// Every stored entry `(row, col, value)`, column by column.
    pub fn iter(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        (0..self.ncols).flat_map(move |j| self.col(j).map(move |(i, v)| (i, j, v)))
    }

    /// Entry `(i, j)` (zero when not stored).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let r = self.col_ptr[j]..self.col_ptr[j + 1];
        match self.row_idx[r.clone()].binary_search(&i) {
            Ok(k) => self.values[r.start + k],
            Err(_) => 0.0,
        }
    }

    /// The diagonal entries (`min(nrows, ncols)` values).
    pub fn diagonal(&self) -> Vec<f64> {
        (0..self.nrows.min(self.ncols))
            .map(|i| self.get(i, i))
            .collect()
    }

    /// Whether every stored entry is on the diagonal.
    pub fn is_diagonal(&self) -> bool {
        self.iter().all(|(i, j, _)| i == j)
    }

    /// The transpose (its column `i` is row `i` of this matrix).
    pub fn transpose(&self) -> Csc {
        Csc::from_triplets(
            self.ncols,
            self.nrows,
            self.iter().map(|(i, j, v)| (j, i, v)).collect(),
        )
    }

    /// `A·X` for a dense `X` (`O(nnz · X.ncols())`; the dense product is `O(n² · X.ncols())`).
    pub fn mul_dense(&self, x: faer::MatRef<'_, f64>) -> Mat<f64> {
        assert_eq!(x.nrows(), self.ncols);
        let mut y = Mat::<f64>::zeros(self.nrows, x.ncols());
        for c in 0..x.ncols() {
            let xc = x.col(c);
            let mut yc = y.col_mut(c);
            self.accumulate(|j| xc[j], |i, v| yc[i] += v);
        }
        y
    }

    /// `y = A·x`.
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        y.fill(0.0);
        self.accumulate(|j| x[j], |i, v| y[i] += v);
    }

    /// `add(i, a_ij·x_j)` for every stored `a_ij` (columns with `x_j = 0` skipped).
    fn accumulate(&self, x: impl Fn(usize) -> f64, mut add: impl FnMut(usize, f64)) {
        for j in 0..self.ncols {
            let xj = x(j);
            if xj == 0.0 {
                continue;
            }
            for (i, v) in self.col(j) {
                add(i, v * xj);
            }
        }
    }
}

/// The pencil's pattern with the values of K, C and M on it, and the symbolic LU.
pub struct SparsePencil {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    k: Vec<f64>,
    m: Vec<f64>,
    c: Vec<f64>,
    symbolic: SymbolicLu<usize>,
}

/// A numeric factorisation of `T(s)`.
pub struct Factor(Lu<usize, c64>);

impl Factor {
    /// Solve `T(s) x = b` in place.
    pub fn solve_in_place(&self, b: &mut [c64]) {
        let n = b.len();
        let rhs = MatMut::from_column_major_slice_mut(b, n, 1);
        self.0.solve_in_place_with_conj(Conj::No, rhs);
    }

    /// Solve `T(s)ᴴ x = b` in place.
    pub fn solve_adjoint_in_place(&self, b: &mut [c64]) {
        let n = b.len();
        let rhs = MatMut::from_column_major_slice_mut(b, n, 1);
        self.0.solve_transpose_in_place_with_conj(Conj::Yes, rhs);
    }
}

impl SparsePencil {
    /// The pencil of dense K, M, C (square, same size), or `None` when more than `density` of
    /// the entries are non-zero (the dense kernels are then the better choice) or the symbolic
    /// factorisation fails.
    pub fn new(k: &Mat<f64>, m: &Mat<f64>, c: &Mat<f64>, density: f64) -> Option<SparsePencil> {
        SparsePencil::from_sparse(
            &Csc::from_dense(k),
            &Csc::from_dense(m),
            &Csc::from_dense(c),
            density,
        )
    }

    /// The pencil of sparse K, M, C (square, same size): their union pattern, plus the diagonal;
    /// `None` as for [`SparsePencil::new`].
    pub fn from_sparse(k: &Csc, m: &Csc, c: &Csc, density: f64) -> Option<SparsePencil> {
        let n = k.nrows();
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        let (mut kv, mut mv, mut cv) = (Vec::new(), Vec::new(), Vec::new());
        col_ptr.push(0);
        let mut rows: Vec<usize> = Vec::new();
        for j in 0..n {
            // The diagonal always, so the pattern is never structurally singular.
            rows.clear();
            rows.push(j);
            rows.extend(k.col(j).chain(m.col(j)).chain(c.col(j)).map(|(i, _)| i));
            rows.sort_unstable();
            rows.dedup();
            for &i in &rows {
                row_idx.push(i);
                kv.push(k.get(i, j));
                mv.push(m.get(i, j));
                cv.push(c.get(i, j));
            }
            col_ptr.push(row_idx.len());
        }
        if row_idx.len() as f64 > density * (n * n) as f64 {
            return None;
        }
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
        let symbolic = SymbolicLu::try_new(sym).ok()?;
        Some(SparsePencil {
            n,
            col_ptr,
            row_idx,
            k: kv,
            m: mv,
            c: cv,
            symbolic,
        })
    }

    /// The lower triangle `(row, col, value)` of the real symmetric `a·M + b·C + c·K` on the
    /// pencil's pattern: Newmark's effective stiffness, for [`ProfileLlt`] or [`SparseLlt`].
    pub fn real_lower(&self, a: f64, b: f64, c: f64) -> Vec<(usize, usize, f64)> {
        let mut lower = Vec::with_capacity(self.nnz());
        for j in 0..self.n {
            for e in self.col_ptr[j]..self.col_ptr[j + 1] {
                let i = self.row_idx[e];
                if i >= j {
                    lower.push((i, j, a * self.m[e] + b * self.c[e] + c * self.k[e]));
                }
            }
        }
        lower
    }

    /// `M·x` for a real `x`, into a real `y`.
    pub fn mass_times_real(&self, x: &[f64], y: &mut [f64]) {
        y.fill(0.0);
        for j in 0..self.n {
            let xj = x[j];
            if xj == 0.0 {
                continue;
            }
            for e in self.col_ptr[j]..self.col_ptr[j + 1] {
                y[self.row_idx[e]] += self.m[e] * xj;
            }
        }
    }

    /// Size of the matrices.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// The values of `T(s) = K + s·C + s²·M` on the pattern, into `vals`.
    pub fn values_into(&self, s: c64, vals: &mut Vec<c64>) {
        let s2 = s * s;
        vals.clear();
        vals.extend((0..self.k.len()).map(|e| s2 * self.m[e] + s * self.c[e] + self.k[e]));
    }

    /// The values at `s = jω` (`K − ω²M + jωC`), without complex products.
    fn values_jw_into(&self, w: f64, vals: &mut Vec<c64>) {
        vals.clear();
        vals.extend(
            (0..self.k.len()).map(|e| c64::new(self.k[e] - w * w * self.m[e], w * self.c[e])),
        );
    }

    /// `T(s)·x`.
    pub fn apply(&self, s: c64, x: &[c64]) -> Vec<c64> {
        let s2 = s * s;
        let mut y = vec![c64::new(0.0, 0.0); self.n];
        for j in 0..self.n {
            for e in self.col_ptr[j]..self.col_ptr[j + 1] {
                y[self.row_idx[e]] += (s2 * self.m[e] + s * self.c[e] + self.k[e]) * x[j];
            }
        }
        y
    }

    /// `T'(s)·x = (2s·M + C)·x`, the derivative of the pencil in `s` applied to `x`.
    pub fn apply_derivative(&self, s: c64, x: &[c64]) -> Vec<c64> {
        let s2 = s + s;
        let mut y = vec![c64::new(0.0, 0.0); self.n];
        for j in 0..self.n {
            for e in self.col_ptr[j]..self.col_ptr[j + 1] {
                y[self.row_idx[e]] += (s2 * self.m[e] + self.c[e]) * x[j];
            }
        }
        y
    }

    /// `(s·M + C)·x + M·v`: the right-hand side of `T(s)·x' = …` in one step of inverse
    /// iteration at `s` on the state `(x, v)` of `M ẍ + C ẋ + K x = 0` (`v' = s·x' − x` then
    /// completes `(sI − A)⁻¹` applied to the state).
    pub fn state_rhs(&self, s: c64, x: &[c64], v: &[c64]) -> Vec<c64> {
        let mut y = vec![c64::new(0.0, 0.0); self.n];
        for j in 0..self.n {
            for e in self.col_ptr[j]..self.col_ptr[j + 1] {
                y[self.row_idx[e]] += (s * self.m[e] + self.c[e]) * x[j] + self.m[e] * v[j];
            }
        }
        y
    }

    /// The largest absolute column sums of K, C and M (their 1-norms).
    pub fn norms(&self) -> [f64; 3] {
        let mut out = [0.0f64; 3];
        for j in 0..self.n {
            let r = self.col_ptr[j]..self.col_ptr[j + 1];
            out[0] = out[0].max(self.k[r.clone()].iter().map(|v| v.abs()).sum());
            out[1] = out[1].max(self.c[r.clone()].iter().map(|v| v.abs()).sum());
            out[2] = out[2].max(self.m[r].iter().map(|v| v.abs()).sum());
        }
        out
    }

    /// `M·x` for a real `x`, into `y` (complex, the right-hand side of a solve).
    pub fn mass_times(&self, x: &[f64], y: &mut [c64]) {
        y.fill(c64::new(0.0, 0.0));
        for j in 0..self.n {
            let xj = x[j];
            if xj == 0.0 {
                continue;
            }
            for e in self.col_ptr[j]..self.col_ptr[j + 1] {
                y[self.row_idx[e]].re += self.m[e] * xj;
            }
        }
    }

    /// `xᵀ K x, xᵀ C x, xᵀ M x` (transposes, not adjoints: the pencil is complex symmetric).
    pub fn forms(&self, x: &[c64]) -> [c64; 3] {
        self.forms_between(x, x)
    }

    /// `xᵀ K y, xᵀ C y, xᵀ M y` (transposes, not adjoints): the entries of a projected pencil.
    pub fn forms_between(&self, x: &[c64], y: &[c64]) -> [c64; 3] {
        let mut f = [c64::new(0.0, 0.0); 3];
        for j in 0..self.n {
            for e in self.col_ptr[j]..self.col_ptr[j + 1] {
                let p = x[self.row_idx[e]] * y[j];
                f[0] += p * self.k[e];
                f[1] += p * self.c[e];
                f[2] += p * self.m[e];
            }
        }
        f
    }

    /// Factorise the values `vals` (from [`values_into`](Self::values_into)); `None` if the
    /// matrix is singular or the factorisation fails.
    pub fn factor_values(&self, vals: &[c64]) -> Option<Factor> {
        let sym = SymbolicSparseColMatRef::new_checked(
            self.n,
            self.n,
            &self.col_ptr,
            None,
            &self.row_idx,
        );
        let mat = SparseColMatRef::new(sym, vals);
        Lu::try_new_with_symbolic(self.symbolic.clone(), mat)
            .ok()
            .map(Factor)
    }

    /// Solve `(K − ω²M + jωC) x = b` in place (`vals`: scratch for the values). A singular
    /// pencil (an undamped resonance) gives non-finite values, as the dense solve does.
    pub fn solve_jw_in_place(&self, w: f64, vals: &mut Vec<c64>, b: &mut [c64]) {
        self.values_jw_into(w, vals);
        match self.factor_values(vals) {
            Some(f) => f.solve_in_place(b),
            None => b.fill(c64::new(f64::NAN, f64::NAN)),
        }
    }

    /// Estimate of the 1-norm condition number of `K − ω²M + jωC` (Hager's method with Higham's
    /// extra vector: a lower bound, in practice within a small factor of the true value) from
    /// one sparse LU and a few solves, where the exact value needs the `O(n³)` inverse. `∞` if
    /// singular.
    pub fn condition_estimate_jw(&self, w: f64) -> f64 {
        let n = self.n;
        let mut vals = Vec::new();
        self.values_jw_into(w, &mut vals);
        if vals.iter().any(|v| !(v.re.is_finite() && v.im.is_finite())) {
            return f64::INFINITY;
        }
        let mut norm_a = 0.0f64;
        for j in 0..n {
            let s: f64 = vals[self.col_ptr[j]..self.col_ptr[j + 1]]
                .iter()
                .map(|v| v.norm())
                .sum();
            norm_a = norm_a.max(s);
        }
        let Some(lu) = self.factor_values(&vals) else {
            return f64::INFINITY;
        };
        let norm1 = |x: &[c64]| x.iter().map(|v| v.norm()).sum::<f64>();
        let mut x = vec![c64::new(1.0 / n as f64, 0.0); n];
        let mut est = 0.0f64;
        for _ in 0..5 {
            let mut y = x.clone();
            lu.solve_in_place(&mut y);
            est = est.max(norm1(&y));
            let mut z: Vec<c64> = y
                .iter()
                .map(|v| {
                    if v.norm() > 0.0 {
                        v / v.norm()
                    } else {
                        c64::new(1.0, 0.0)
                    }
                })
                .collect();
            lu.solve_adjoint_in_place(&mut z);
            let (j, zmax) = z
                .iter()
                .enumerate()
                .map(|(i, v)| (i, v.norm()))
                .fold((0, -1.0), |a, b| if b.1 > a.1 { b } else { a });
            let ztx: f64 = z.iter().zip(&x).map(|(a, b)| (a.conj() * b).re).sum();
            if zmax <= ztx {
                break;
            }
            x = vec![c64::new(0.0, 0.0); n];
            x[j] = c64::new(1.0, 0.0);
        }
        // Higham's alternating vector guards against the estimator's known blind spots.
        let mut v: Vec<c64> = (0..n)
            .map(|i| {
                let s = if i % 2 == 0 { 1.0 } else { -1.0 };
                c64::new(s * (1.0 + i as f64 / (n.max(2) - 1) as f64), 0.0)
            })
            .collect();
        lu.solve_in_place(&mut v);
        est = est.max(2.0 * norm1(&v) / (3.0 * n as f64));
        let k = norm_a * est;
        if k.is_finite() {
            k
        } else {
            f64::INFINITY
        }
    }
}

/// Cholesky of a real symmetric matrix given by its lower-triangle entries `(row, col, value)`,
/// `row ≥ col`, duplicates summed (the element-by-element assembly of `Σₑ kₑ·gₑ·gₑᵀ`): faer's
/// sparse Cholesky with its fill-reducing ordering, O(n) for a chain instead of the dense n³/3.
/// `None` if the matrix is not positive definite (or an entry is out of range).
pub struct SparseLlt(faer::sparse::linalg::solvers::Llt<usize, f64>);

impl SparseLlt {
    /// Factorise the `n × n` matrix of `lower` (entries on and below the diagonal).
    pub fn new(n: usize, lower: &[(usize, usize, f64)]) -> Option<SparseLlt> {
        use faer::sparse::{SparseColMat, Triplet};
        let mut t: Vec<Triplet<usize, usize, f64>> = lower
            .iter()
            .filter(|&&(i, j, _)| i >= j && i < n)
            .map(|&(i, j, v)| Triplet::new(i, j, v))
            .collect();
        // The diagonal always, so a DOF without stiffness is a failed factorisation (not
        // structurally singular) and every column exists.
        t.extend((0..n).map(|i| Triplet::new(i, i, 0.0)));
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &t).ok()?;
        a.sp_cholesky(faer::Side::Lower).ok().map(SparseLlt)
    }

    /// Solve `A x = b` in place.
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let n = b.len();
        let rhs = MatMut::from_column_major_slice_mut(b, n, 1);
        self.0.solve_in_place_with_conj(Conj::No, rhs);
    }
}

/// Cholesky `A = L·Lᵀ` (kept as `L'·D·L'ᵀ`, `L'` unit) of a real symmetric positive definite
/// matrix in its natural order, stored by rows over each row's profile (from its first non-zero column to the diagonal, contiguous):
/// the banded matrices of chains and ladders of bodies factor in O(n·b²) and solve in O(n·b)
/// with contiguous dot products and no permutation or scratch allocation, which matters when
/// one factor is solved at every time step (Newmark). [`ProfileLlt::new`] declines a matrix
/// whose profile is much larger than its non-zeros (use [`SparseLlt`], with its fill-reducing
/// ordering, then).
pub struct ProfileLlt {
    first: Vec<usize>,
    start: Vec<usize>,
    /// The unit lower factor's rows over their profiles (the diagonal slot unused).
    l: Vec<f64>,
    /// `D⁻¹`.
    inv_d: Vec<f64>,
    /// For a tridiagonal matrix (every row's profile one entry left of the diagonal at most),
    /// `L'ᵢ,ᵢ₋₁` for i = 0..=n (zero at both ends): its substitutions keep the previous value
    /// in a register instead of reading it back from memory. Empty otherwise.
    sub: Vec<f64>,
}

impl ProfileLlt {
    /// Factorise the `n × n` matrix of `lower` (entries `(row, col, value)` on and below the
    /// diagonal, duplicates summed). `None` if it is not positive definite, or if its profile
    /// exceeds `8·(n + non-zeros)` entries (a matrix far from banded).
    pub fn new(n: usize, lower: &[(usize, usize, f64)]) -> Option<ProfileLlt> {
        let mut first: Vec<usize> = (0..n).collect();
        for &(i, j, _) in lower {
            if i >= n || j > i {
                return None;
            }
            first[i] = first[i].min(j);
        }
        let mut start = Vec::with_capacity(n + 1);
        start.push(0);
        for i in 0..n {
            start.push(start[i] + (i - first[i] + 1));
        }
        if start[n] > 8 * (n + lower.len()) {
            return None;
        }
        let mut l = vec![0.0; start[n]];
        for &(i, j, v) in lower {
            l[start[i] + (j - first[i])] += v;
        }
        let mut inv_diag = vec![0.0; n];
        for i in 0..n {
            let (fi, si) = (first[i], start[i]);
            for j in fi..i {
                let (fj, sj) = (first[j], start[j]);
                let k0 = fi.max(fj);
                let mut s = l[si + (j - fi)];
                for k in k0..j {
                    s -= l[si + (k - fi)] * l[sj + (k - fj)];
                }
                l[si + (j - fi)] = s * inv_diag[j];
            }
            let mut d = l[si + (i - fi)];
            for k in fi..i {
                let x = l[si + (k - fi)];
                d -= x * x;
            }
            if d.is_nan() || d <= 0.0 || !d.is_finite() {
                return None;
            }
            let r = d.sqrt();
            l[si + (i - fi)] = r;
            inv_diag[i] = 1.0 / r;
        }
        // As L·D·Lᵀ with a unit L (L'ᵢⱼ = Lᵢⱼ/Lⱼⱼ, D = diag(L)²): each substitution is then
        // one multiply-add per entry on the chain of dependent rows, the scaling by D⁻¹ a
        // separate (vectorised) pass.
        for i in 0..n {
            let (fi, si) = (first[i], start[i]);
            for j in fi..i {
                l[si + (j - fi)] *= inv_diag[j];
            }
        }
        let inv_d = inv_diag.iter().map(|x| x * x).collect();
        let sub = if (0..n).all(|i| i - first[i] <= 1) {
            (0..=n)
                .map(|i| {
                    if i > 0 && i < n && first[i] + 1 == i {
                        l[start[i]]
                    } else {
                        0.0
                    }
                })
                .collect()
        } else {
            Vec::new()
        };
        Some(ProfileLlt {
            first,
            start,
            l,
            inv_d,
            sub,
        })
    }

    /// Solve `A x = b` in place.
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let n = self.inv_d.len();
        assert_eq!(b.len(), n, "right-hand side of the wrong length");
        if !self.sub.is_empty() {
            let sub = &self.sub[..n + 1];
            let mut prev = 0.0;
            for (x, l) in b.iter_mut().zip(sub) {
                prev = *x - l * prev;
                *x = prev;
            }
            for (x, d) in b.iter_mut().zip(&self.inv_d) {
                *x *= d;
            }
            let mut next = 0.0;
            for (x, l) in b.iter_mut().zip(&sub[1..]).rev() {
                next = *x - l * next;
                *x = next;
            }
            return;
        }
        // L' y = b, row by row (dot products over the profile).
        for i in 0..n {
            let (fi, si) = (self.first[i], self.start[i]);
            let row = &self.l[si..si + (i - fi)];
            let mut s = b[i];
            for (x, y) in row.iter().zip(&b[fi..i]) {
                s -= x * y;
            }
            b[i] = s;
        }
        for (x, d) in b.iter_mut().zip(&self.inv_d) {
            *x *= d;
        }
        // L'ᵀ x = D⁻¹ y, column by column of L'ᵀ (row i of L' scattered upwards).
        for i in (0..n).rev() {
            let xi = b[i];
            let (fi, si) = (self.first[i], self.start[i]);
            let row = &self.l[si..si + (i - fi)];
            for (y, x) in b[fi..i].iter_mut().zip(row) {
                *y -= x * xi;
            }
        }
    }
}

/// Whether `A − τ·I` is positive definite, for a symmetric `A` (its lower triangle is read):
/// faer's sparse Cholesky when `A` is large and sparse (from 64 rows and at most a quarter of
/// the entries non-zero: O(n) for a chain), the dense Cholesky otherwise.
pub fn shifted_is_positive_definite(a: &Mat<f64>, tau: f64) -> bool {
    let n = a.nrows();
    let shift = |i: usize, j: usize| a[(i, j)] - if i == j { tau } else { 0.0 };
    if n >= 64 {
        let mut lower = Vec::new();
        for j in 0..n {
            for i in j..n {
                let v = shift(i, j);
                if v != 0.0 {
                    lower.push((i, j, v));
                }
            }
        }
        if (2 * lower.len()) as f64 <= 0.25 * (n * n) as f64 {
            return SparseLlt::new(n, &lower).is_some();
        }
    }
    Mat::<f64>::from_fn(n, n, shift)
        .llt(faer::Side::Lower)
        .is_ok()
}

#[cfg(test)]
mod llt_tests {
    /// A tridiagonal SPD matrix (the stiffness of a fixed–free chain of unit springs): the
    /// solution of `A x = e_last` is `x_i = i + 1` (closed form: the flexibility of the chain).
    #[test]
    fn sparse_cholesky_solves_a_chain() {
        let n = 50;
        let mut lower = Vec::new();
        for i in 0..n {
            // Spring i joins DOF i−1 (or ground) to DOF i.
            lower.push((i, i, 1.0));
            if i > 0 {
                lower.push((i - 1, i - 1, 1.0));
                lower.push((i, i - 1, -1.0));
            }
        }
        let llt = super::SparseLlt::new(n, &lower).expect("positive definite");
        let mut b = vec![0.0; n];
        b[n - 1] = 1.0;
        llt.solve_in_place(&mut b);
        for (i, x) in b.iter().enumerate() {
            assert!((x - (i + 1) as f64).abs() < 1e-12 * n as f64, "{i}: {x}");
        }
        // A free chain (no ground spring) is singular: refused.
        let free: Vec<_> = lower.into_iter().skip(1).collect();
        assert!(super::SparseLlt::new(n, &free).is_none());
    }

    /// The profile Cholesky solves what the dense LU solves (residual and solution to 1e-12)
    /// for a tridiagonal (the register path), a pentadiagonal and an irregular banded matrix;
    /// it declines an indefinite matrix and one far from banded (an arrow pointing left: the
    /// profile is n²/2 for 2n non-zeros).
    #[test]
    fn profile_cholesky_equals_the_dense_solve() {
        use faer::linalg::solvers::Solve;
        let n = 120;
        for band in [1usize, 2, 5] {
            let mut lower = Vec::new();
            for i in 0..n {
                // Diagonally dominant: SPD.
                lower.push((i, i, 10.0 + (i % 7) as f64));
                for d in 1..=band.min(i) {
                    // Irregular profile for band 5: some entries absent.
                    if band == 5 && (i + d) % 3 == 0 {
                        continue;
                    }
                    lower.push((i, i - d, -1.0 + 0.1 * ((i * d) % 5) as f64));
                }
            }
            let llt = super::ProfileLlt::new(n, &lower).expect("banded SPD");
            assert_eq!(llt.sub.is_empty(), band != 1);
            let mut a = faer::Mat::<f64>::zeros(n, n);
            for &(i, j, v) in &lower {
                a[(i, j)] += v;
                if i != j {
                    a[(j, i)] += v;
                }
            }
            let b: Vec<f64> = (0..n).map(|i| ((i * 13) % 17) as f64 - 8.0).collect();
            let mut x = b.clone();
            llt.solve_in_place(&mut x);
            let rhs = faer::Mat::<f64>::from_fn(n, 1, |i, _| b[i]);
            let y = a.partial_piv_lu().solve(&rhs);
            for i in 0..n {
                let r: f64 = (0..n).map(|j| a[(i, j)] * x[j]).sum::<f64>() - b[i];
                assert!(
                    r.abs() < 1e-12 * 20.0 * 8.0,
                    "band {band} residual {i}: {r}"
                );
                assert!((x[i] - y[(i, 0)]).abs() < 1e-12, "band {band} x{i}");
            }
        }
        // Indefinite.
        let bad = [(0, 0, 1.0), (1, 0, 2.0), (1, 1, 1.0)];
        assert!(super::ProfileLlt::new(2, &bad).is_none());
        // An arrow: every row coupled to DOF 0.
        let mut arrow: Vec<_> = (0..n).map(|i| (i, i, 4.0 * n as f64)).collect();
        arrow.extend((1..n).map(|i| (i, 0, 1.0)));
        assert!(super::ProfileLlt::new(n, &arrow).is_none());
        assert!(super::SparseLlt::new(n, &arrow).is_some());
    }
}
