//! Almost-block-diagonal (ABD) linear systems: LU with partial pivoting in O(N) time.
//!
//! Collocation of a BVP with separated boundary conditions gives a Newton matrix of the form
//!
//! ```text
//!     ┌ Ta                    ┐   na rows  (left boundary conditions)
//!     │ A0  B0                │   m rows   (interval 0)
//!     │     A1  B1            │
//!     │         ⋱   ⋱         │
//!     │           A_{N-2} B_{N-2} │
//!     └                  Tb   ┘   nb rows  (right boundary conditions), na + nb = m
//! ```
//!
//! acting on `[z_0, …, z_{N−1}]`, `z_i ∈ ℝᵐ`. It is factored by Gaussian elimination with
//! row pivoting restricted to the rows that can hold a nonzero in the current block column
//! (the `na` rows carried over from the previous step plus the `m` rows of the next interval).
//! That is ordinary partial pivoting on a banded matrix, so it is as stable as dense LU with
//! partial pivoting (no condensation, which would be unstable in boundary layers), and costs
//! `O(N m³)` time and `O(N m²)` memory.

use crate::error::BvpError;
use crate::pool;

/// An ABD matrix, assembled in place and then factored by [`AbdMatrix::factor`].
#[derive(Debug, Clone)]
pub struct AbdMatrix {
    m: usize,
    na: usize,
    nblocks: usize,
    /// Left boundary rows, `na × m`.
    pub(crate) top: Vec<f64>,
    /// Interval rows, `nblocks` blocks of `m × 2m` (`[A_i | B_i]`, row-major).
    pub(crate) blocks: Vec<f64>,
    /// Right boundary rows, `nb × m`.
    pub(crate) bot: Vec<f64>,
}

impl AbdMatrix {
    /// A zero matrix with block size `m`, `na` left rows and `nodes` block columns.
    pub fn zeros(m: usize, na: usize, nodes: usize) -> Self {
        assert!(na <= m && nodes >= 2);
        let nblocks = nodes - 1;
        Self {
            m,
            na,
            nblocks,
            top: vec![0.0; na * m],
            blocks: vec![0.0; nblocks * m * 2 * m],
            bot: vec![0.0; (m - na) * m],
        }
    }

    /// A matrix of this shape with unspecified entries (buffers from [`crate::pool`]): the
    /// caller writes every entry.
    pub(crate) fn uninit(m: usize, na: usize, nodes: usize) -> Self {
        assert!(na <= m && nodes >= 2);
        let nblocks = nodes - 1;
        let buf = |len| {
            let mut v = Vec::new();
            pool::resize(&mut v, len);
            v
        };
        Self {
            m,
            na,
            nblocks,
            top: buf(na * m),
            blocks: buf(nblocks * m * 2 * m),
            bot: buf((m - na) * m),
        }
    }

    /// Block size.
    pub fn block_size(&self) -> usize {
        self.m
    }
    /// Number of block columns (mesh nodes).
    pub fn nodes(&self) -> usize {
        self.nblocks + 1
    }
    /// Total size of the square system.
    pub fn dim(&self) -> usize {
        (self.nblocks + 1) * self.m
    }

    /// Mutable view of interval block `i` (`m × 2m`, row-major, `[A_i | B_i]`).
    pub fn block_mut(&mut self, i: usize) -> &mut [f64] {
        let sz = 2 * self.m * self.m;
        &mut self.blocks[i * sz..(i + 1) * sz]
    }

    /// `y = M x` (for tests and residual checks). `x` has `dim()` entries; `y` is in row
    /// order: left rows, then the interval rows, then the right rows.
    #[allow(clippy::needless_range_loop)] // index loops, as in the formulas
    pub fn mul_vec(&self, x: &[f64]) -> Vec<f64> {
        let m = self.m;
        let na = self.na;
        let nb = m - na;
        let mut y = vec![0.0; self.dim()];
        for r in 0..na {
            y[r] = (0..m).map(|c| self.top[r * m + c] * x[c]).sum();
        }
        for i in 0..self.nblocks {
            let b = &self.blocks[i * 2 * m * m..(i + 1) * 2 * m * m];
            for r in 0..m {
                y[na + i * m + r] = (0..2 * m).map(|c| b[r * 2 * m + c] * x[i * m + c]).sum();
            }
        }
        let off = self.nblocks * m;
        for r in 0..nb {
            y[na + self.nblocks * m + r] = (0..m).map(|c| self.bot[r * m + c] * x[off + c]).sum();
        }
        y
    }

    /// Whether this matrix has the given shape (block size, left rows, block columns).
    pub fn has_shape(&self, m: usize, na: usize, nodes: usize) -> bool {
        self.m == m && self.na == na && self.nblocks + 1 == nodes
    }

    /// Factor the matrix. Fails if a pivot is zero or not finite.
    ///
    /// The shapes `(m, na)` of turgor's problems — (6, 3) the half cell, (5, 3) the moment
    /// response, (11, 6) the whole cell — and (2, 1) (a scalar second-order equation) use a
    /// kernel compiled for that shape (`factor_fixed`); it performs the same
    /// operations in the same order as the general one, so the factors are bitwise the same
    /// (tested).
    pub fn factor(&self) -> Result<AbdLu, BvpError> {
        macro_rules! fixed {
            ($(($m:literal, $na:literal) => $w:literal),*) => {
                match (self.m, self.na) {
                    $(($m, $na) => self.factor_fixed::<$m, $w, $na>(),)*
                    _ => self.factor_general(),
                }
            };
        }
        fixed!((5, 3) => 10, (6, 3) => 12, (11, 6) => 22, (2, 1) => 4)
    }

    /// [`Self::factor`] for block size `M` (`W = 2M`). The panel lives on the stack as
    /// fixed-width rows; eliminated entries are kept as exact zeros (their multipliers go
    /// straight to the factor), so whole rows can be swapped and updated at full width,
    /// which the compiler unrolls and vectorises. Entries left of the pivot column are zero
    /// in every active row, so the full-width update changes nothing there.
    #[allow(clippy::needless_range_loop)] // index loops, as in the formulas
    fn factor_fixed<const M: usize, const W: usize, const NA: usize>(
        &self,
    ) -> Result<AbdLu, BvpError> {
        debug_assert_eq!(W, 2 * M);
        debug_assert_eq!((self.m, self.na), (M, NA));
        let na = NA;
        let q = na + M;
        let nblocks = self.nblocks;
        // Every entry of both is written below (multipliers below the diagonal, U on and
        // above it), so stale pooled contents are fine.
        let (mut lu, mut u12) = (Vec::new(), Vec::new());
        pool::resize(&mut lu, nblocks * q * M);
        pool::resize(&mut u12, nblocks * M * M);
        let mut piv = vec![0usize; nblocks * M];
        let mut inv_diag = vec![0.0; nblocks * M];
        let mut panel = [[0.0f64; W]; W];
        let mut carry = [[0.0f64; M]; M];
        for (r, row) in carry.iter_mut().enumerate().take(na) {
            row.copy_from_slice(&self.top[r * M..(r + 1) * M]);
        }
        for i in 0..nblocks {
            for r in 0..na {
                panel[r][..M].copy_from_slice(&carry[r]);
                panel[r][M..].fill(0.0);
            }
            let b = &self.blocks[i * W * M..(i + 1) * W * M];
            for (r, row) in b.chunks_exact(W).enumerate() {
                panel[na + r].copy_from_slice(row);
            }
            let l = &mut lu[i * q * M..(i + 1) * q * M];
            let pv = &mut piv[i * M..(i + 1) * M];
            let u = &mut u12[i * M * M..(i + 1) * M * M];
            for c in 0..M {
                let mut best = c;
                let mut best_val = panel[c][c].abs();
                for r in c + 1..q {
                    let v = panel[r][c].abs();
                    if v > best_val {
                        best = r;
                        best_val = v;
                    }
                }
                if best_val == 0.0 || !best_val.is_finite() {
                    return Err(BvpError::Singular { row: i * M + c });
                }
                pv[c] = best;
                if best != c {
                    panel.swap(c, best);
                }
                let prow = panel[c];
                let inv = 1.0 / prow[c];
                inv_diag[i * M + c] = inv;
                for (r, row) in panel.iter_mut().enumerate().take(q).skip(c + 1) {
                    let lr = row[c] * inv;
                    l[r * M + c] = lr;
                    if lr != 0.0 {
                        for (x, p) in row.iter_mut().zip(&prow) {
                            *x -= lr * p;
                        }
                    }
                    row[c] = 0.0;
                }
                l[c * M + c..(c + 1) * M].copy_from_slice(&prow[c..M]);
                u[c * M..(c + 1) * M].copy_from_slice(&prow[M..]);
            }
            for r in 0..na {
                carry[r].copy_from_slice(&panel[M + r][M..]);
            }
        }
        let mut flat = pool::empty(na * M);
        for row in carry.iter().take(na) {
            flat.extend_from_slice(row);
        }
        let lu = AbdLu {
            m: M,
            na,
            nblocks,
            lu,
            u12,
            piv,
            inv_diag,
            last: Vec::new(),
            last_piv: Vec::new(),
        };
        let r = lu.with_last_block(&flat, &self.bot);
        pool::give(&mut flat);
        r
    }

    /// The general kernel of [`Self::factor`] (any block size).
    fn factor_general(&self) -> Result<AbdLu, BvpError> {
        let m = self.m;
        let na = self.na;
        let q = na + m;
        let nblocks = self.nblocks;
        let mut lu = pool::empty(nblocks * q * m);
        let mut u12 = pool::empty(nblocks * m * m);
        let mut piv = vec![0usize; nblocks * m];
        let mut inv_diag = Vec::with_capacity(nblocks * m);
        // Working panel: q rows × 2m columns (every entry is written before use).
        let mut panel = pool::empty(q * 2 * m);
        panel.resize(q * 2 * m, 0.0);
        let mut carry = self.top.clone(); // na × m, on the current block column
        for i in 0..nblocks {
            // Assemble [carry | 0 ; A_i | B_i].
            for r in 0..na {
                panel[r * 2 * m..r * 2 * m + m].copy_from_slice(&carry[r * m..(r + 1) * m]);
                panel[r * 2 * m + m..(r + 1) * 2 * m].fill(0.0);
            }
            let b = &self.blocks[i * 2 * m * m..(i + 1) * 2 * m * m];
            panel[na * 2 * m..].copy_from_slice(b);
            let pv = &mut piv[i * m..(i + 1) * m];
            eliminate_panel(&mut panel, q, 2 * m, m, pv)
                .map_err(|c| BvpError::Singular { row: i * m + c })?;
            // Store L\U (left m columns) and U12 (right m columns of the first m rows).
            for r in 0..q {
                lu.extend_from_slice(&panel[r * 2 * m..r * 2 * m + m]);
            }
            for r in 0..m {
                u12.extend_from_slice(&panel[r * 2 * m + m..(r + 1) * 2 * m]);
                inv_diag.push(1.0 / panel[r * 2 * m + r]);
            }
            for r in 0..na {
                carry[r * m..(r + 1) * m]
                    .copy_from_slice(&panel[(m + r) * 2 * m + m..(m + r + 1) * 2 * m]);
            }
        }
        pool::give(&mut panel);
        AbdLu {
            m,
            na,
            nblocks,
            lu,
            u12,
            piv,
            inv_diag,
            last: Vec::new(),
            last_piv: Vec::new(),
        }
        .with_last_block(&carry, &self.bot)
    }
}

impl AbdLu {
    /// The sign of the matrix's determinant (±1): the product of the pivots' signs, negated
    /// for each row interchange. A path of matrices along which it changes passes a singular
    /// one (a fold or a branch point of the equations they linearize).
    pub fn det_sign(&self) -> f64 {
        let m = self.m;
        let mut negative = false;
        for (i, pv) in self.piv.chunks_exact(m).enumerate() {
            for (c, &p) in pv.iter().enumerate() {
                negative ^= (p != c) ^ (self.inv_diag[i * m + c] < 0.0);
            }
        }
        for (c, &p) in self.last_piv.iter().enumerate() {
            negative ^= (p != c) ^ (self.last[c * m + c] < 0.0);
        }
        if negative {
            -1.0
        } else {
            1.0
        }
    }

    /// Factor the last square block `[carry; bot]` (the carried `na × m` rows over the right
    /// boundary rows) into `self`.
    fn with_last_block(mut self, carry: &[f64], bot: &[f64]) -> Result<Self, BvpError> {
        let m = self.m;
        let mut last = pool::empty(m * m);
        last.extend_from_slice(carry);
        last.extend_from_slice(bot);
        let mut last_piv = vec![0usize; m];
        eliminate_panel(&mut last, m, m, m, &mut last_piv).map_err(|c| BvpError::Singular {
            row: self.nblocks * m + c,
        })?;
        self.last = last;
        self.last_piv = last_piv;
        Ok(self)
    }
}

/// Partial-pivot elimination of the first `ncols_elim` columns of a `rows × width` row-major
/// panel. Multipliers are stored below the diagonal. Returns the failing column on a zero or
/// non-finite pivot.
fn eliminate_panel(
    a: &mut [f64],
    rows: usize,
    width: usize,
    ncols_elim: usize,
    piv: &mut [usize],
) -> Result<(), usize> {
    let a = &mut a[..rows * width];
    for c in 0..ncols_elim {
        let mut best = c;
        let mut best_val = a[c * width + c].abs();
        for (r, row) in a.chunks_exact(width).enumerate().skip(c + 1) {
            let v = row[c].abs();
            if v > best_val {
                best = r;
                best_val = v;
            }
        }
        if best_val == 0.0 || !best_val.is_finite() {
            return Err(c);
        }
        piv[c] = best;
        if best != c {
            // Swap only the active columns: multipliers of earlier columns stay where they
            // were computed, which is what the interleaved forward solve expects.
            let (upper, lower) = a.split_at_mut(best * width);
            upper[c * width + c..(c + 1) * width].swap_with_slice(&mut lower[c..width]);
        }
        let inv = 1.0 / a[c * width + c];
        let (head, tail) = a.split_at_mut((c + 1) * width);
        let pivot_tail = &head[c * width + c + 1..];
        for row in tail.chunks_exact_mut(width) {
            let l = row[c] * inv;
            row[c] = l;
            if l != 0.0 {
                for (x, p) in row[c + 1..].iter_mut().zip(pivot_tail) {
                    *x -= l * p;
                }
            }
        }
    }
    Ok(())
}

/// The LU factors of an [`AbdMatrix`]; solves any number of right-hand sides in O(N m²).
#[derive(Debug, Clone)]
pub struct AbdLu {
    m: usize,
    na: usize,
    nblocks: usize,
    lu: Vec<f64>,
    u12: Vec<f64>,
    piv: Vec<usize>,
    /// Reciprocals of the diagonal of each block's `U` (the back substitution multiplies).
    inv_diag: Vec<f64>,
    last: Vec<f64>,
    last_piv: Vec<usize>,
}

impl Drop for AbdMatrix {
    fn drop(&mut self) {
        for v in [&mut self.top, &mut self.blocks, &mut self.bot] {
            pool::give(v);
        }
    }
}

impl Drop for AbdLu {
    fn drop(&mut self) {
        for v in [&mut self.lu, &mut self.u12, &mut self.last] {
            pool::give(v);
        }
    }
}

impl AbdLu {
    /// Total size of the system.
    pub fn dim(&self) -> usize {
        (self.nblocks + 1) * self.m
    }

    /// Solve `M x = rhs` in place: `rhs` (row order: left rows, interval rows, right rows)
    /// is overwritten by `x` (block-column order `z_0 … z_{N−1}`).
    pub fn solve_in_place(&self, rhs: &mut [f64]) {
        macro_rules! fixed {
            ($(($m:literal, $na:literal) => $w:literal),*) => {
                match (self.m, self.na) {
                    $(($m, $na) => self.solve_fixed::<$m, $w, $na>(rhs),)*
                    _ => self.solve_general(rhs),
                }
            };
        }
        fixed!((5, 3) => 10, (6, 3) => 12, (11, 6) => 22, (2, 1) => 4)
    }

    /// Solve `M X = B` in place for the columns of `B`, stored one after another in `cols`
    /// (`dim()` entries each), as [`Self::solve_in_place`] solves each of them (the same
    /// operations in the same order: the same values). For the shapes with a fixed-size kernel, four columns are swept together
    /// (four independent recurrences instead of one). A column whose leading rows are zero
    /// (the right boundary rows of a segment's derivative with respect to the data at its
    /// right end) skips the forward elimination of the blocks it does not reach, and a zero
    /// column is left as it is.
    pub fn solve_columns(&self, cols: &mut [f64]) {
        let dim = self.dim();
        assert_eq!(
            cols.len() % dim.max(1),
            0,
            "solve_columns: not whole columns"
        );
        macro_rules! fixed {
            ($(($m:literal, $na:literal) => $w:literal),*) => {
                match (self.m, self.na) {
                    $(($m, $na) => self.solve_columns_fixed::<$m, $w, $na>(cols),)*
                    _ => {
                        for col in cols.chunks_exact_mut(dim) {
                            if let Some(start) = self.first_block(col) {
                                self.solve_general_from(col, start);
                            }
                        }
                    }
                }
            };
        }
        fixed!((5, 3) => 10, (6, 3) => 12, (11, 6) => 22, (2, 1) => 4)
    }

    /// The first block whose forward elimination sees a nonzero entry of `rhs` (in row
    /// order; every block before it maps zeros to zeros); `None` for a zero `rhs`.
    fn first_block(&self, rhs: &[f64]) -> Option<usize> {
        let first = rhs.iter().position(|v| *v != 0.0)?;
        Some(first.saturating_sub(self.na) / self.m)
    }

    /// [`Self::solve_columns`] for the fixed-size kernels.
    fn solve_columns_fixed<const M: usize, const W: usize, const NA: usize>(
        &self,
        cols: &mut [f64],
    ) {
        let dim = self.dim();
        let mut starts: Vec<(usize, &mut [f64])> = cols
            .chunks_exact_mut(dim)
            .filter_map(|c| self.first_block(c).map(|s| (s, c)))
            .collect();
        let mut groups = starts.chunks_exact_mut(4);
        for group in &mut groups {
            let start = group.iter().map(|(s, _)| *s).min().expect("four columns");
            let [a, b, c, d] = group else {
                unreachable!("chunks of four")
            };
            self.solve_fixed_four::<M, W, NA>([&mut *a.1, &mut *b.1, &mut *c.1, &mut *d.1], start);
        }
        for (start, col) in groups.into_remainder() {
            self.solve_fixed_from::<M, W, NA>(col, *start);
        }
    }

    /// [`Self::solve_in_place`] for block size `M` (`W = 2M`): the same operations in the
    /// same order as the general kernel, on stack vectors with loop bounds known at compile
    /// time.
    fn solve_fixed<const M: usize, const W: usize, const NA: usize>(&self, rhs: &mut [f64]) {
        self.solve_fixed_from::<M, W, NA>(rhs, 0);
    }

    /// [`Self::solve_fixed`] for a right-hand side whose blocks before `start` are zero (see
    /// [`Self::first_block`]): their forward elimination, zeros to zeros, is skipped.
    fn solve_fixed_from<const M: usize, const W: usize, const NA: usize>(
        &self,
        rhs: &mut [f64],
        start: usize,
    ) {
        debug_assert_eq!((self.m, self.na), (M, NA));
        let na = NA;
        let q = na + M;
        debug_assert_eq!(rhs.len(), self.dim());
        let mut v = [0.0f64; W];
        if start == 0 {
            v[..na].copy_from_slice(&rhs[..na]);
        }
        for i in start..self.nblocks {
            v[na..q].copy_from_slice(&rhs[na + i * M..na + (i + 1) * M]);
            let l = &self.lu[i * q * M..(i + 1) * q * M];
            let pv = &self.piv[i * M..(i + 1) * M];
            for c in 0..M {
                v.swap(c, pv[c]);
                let vc = v[c];
                for r in c + 1..q {
                    v[r] -= l[r * M + c] * vc;
                }
            }
            rhs[i * M..(i + 1) * M].copy_from_slice(&v[..M]);
            v.copy_within(M..q, 0);
        }
        self.solve_last_block(&v[..na], rhs, &mut [0.0f64; M]);
        for i in (0..self.nblocks).rev() {
            let (head, tail) = rhs.split_at_mut((i + 1) * M);
            let zi: &mut [f64; M] = (&mut head[i * M..]).try_into().expect("block of M entries");
            let znext: &[f64; M] = tail[..M].try_into().expect("block of M entries");
            let u = &self.u12[i * M * M..(i + 1) * M * M];
            for r in 0..M {
                let s: f64 = u[r * M..(r + 1) * M]
                    .iter()
                    .zip(znext)
                    .map(|(a, b)| a * b)
                    .sum();
                zi[r] -= s;
            }
            let l = &self.lu[i * q * M..(i + 1) * q * M];
            let inv = &self.inv_diag[i * M..(i + 1) * M];
            // Newest unknown last: only the final term waits for the previous row.
            for r in (0..M).rev() {
                let mut s = zi[r];
                for c in (r + 1..M).rev() {
                    s -= l[r * M + c] * zi[c];
                }
                zi[r] = s * inv[r];
            }
        }
    }

    /// [`Self::solve_fixed_from`] for four columns at once, interleaved: per column the same
    /// operations in the same order.
    fn solve_fixed_four<const M: usize, const W: usize, const NA: usize>(
        &self,
        mut cols: [&mut [f64]; 4],
        start: usize,
    ) {
        const K: usize = 4;
        let na = NA;
        let q = na + M;
        let mut v = [[0.0f64; K]; W];
        if start == 0 {
            for (r, row) in v.iter_mut().enumerate().take(na) {
                for (x, col) in row.iter_mut().zip(&cols) {
                    *x = col[r];
                }
            }
        }
        for i in start..self.nblocks {
            for (r, row) in v.iter_mut().enumerate().take(q).skip(na) {
                for (x, col) in row.iter_mut().zip(&cols) {
                    *x = col[i * M + r];
                }
            }
            let l = &self.lu[i * q * M..(i + 1) * q * M];
            let pv = &self.piv[i * M..(i + 1) * M];
            for c in 0..M {
                v.swap(c, pv[c]);
                let vc = v[c];
                for r in c + 1..q {
                    let lr = l[r * M + c];
                    for (x, y) in v[r].iter_mut().zip(&vc) {
                        *x -= lr * y;
                    }
                }
            }
            for (r, row) in v.iter().enumerate().take(M) {
                for (x, col) in row.iter().zip(cols.iter_mut()) {
                    col[i * M + r] = *x;
                }
            }
            v.copy_within(M..q, 0);
        }
        let mut scratch = [0.0f64; M];
        for (k, col) in cols.iter_mut().enumerate() {
            let carry: [f64; NA] = std::array::from_fn(|r| v[r][k]);
            self.solve_last_block(&carry, col, &mut scratch);
        }
        let mut zi = [[0.0f64; K]; M];
        let mut znext = [[0.0f64; K]; M];
        let off = self.nblocks * M;
        for (r, row) in znext.iter_mut().enumerate() {
            for (x, col) in row.iter_mut().zip(&cols) {
                *x = col[off + r];
            }
        }
        for i in (0..self.nblocks).rev() {
            for (r, row) in zi.iter_mut().enumerate() {
                for (x, col) in row.iter_mut().zip(&cols) {
                    *x = col[i * M + r];
                }
            }
            let u = &self.u12[i * M * M..(i + 1) * M * M];
            for r in 0..M {
                // −0.0: the neutral element `f64::sum` starts from (signed zeros agree too).
                let mut s = [-0.0f64; K];
                for (c, zc) in znext.iter().enumerate() {
                    let a = u[r * M + c];
                    for (x, z) in s.iter_mut().zip(zc) {
                        *x += a * z;
                    }
                }
                for (x, y) in zi[r].iter_mut().zip(&s) {
                    *x -= y;
                }
            }
            let l = &self.lu[i * q * M..(i + 1) * q * M];
            let inv = &self.inv_diag[i * M..(i + 1) * M];
            for r in (0..M).rev() {
                let mut s = zi[r];
                for c in (r + 1..M).rev() {
                    let a = l[r * M + c];
                    for (x, z) in s.iter_mut().zip(&zi[c]) {
                        *x -= a * z;
                    }
                }
                for (x, y) in zi[r].iter_mut().zip(&s) {
                    *x = y * inv[r];
                }
            }
            for (r, row) in zi.iter().enumerate() {
                for (x, col) in row.iter().zip(cols.iter_mut()) {
                    col[i * M + r] = *x;
                }
            }
            znext = zi;
        }
    }

    /// The last square block of both kernels: `[carry; right rows]` solved into the last
    /// block column of `rhs` (`scratch`: `m` entries).
    fn solve_last_block(&self, carry: &[f64], rhs: &mut [f64], scratch: &mut [f64]) {
        let (m, na) = (self.m, self.na);
        let off = self.nblocks * m;
        scratch[..na].copy_from_slice(carry);
        scratch[na..].copy_from_slice(&rhs[off + na..off + m]);
        apply_lower(&self.last, m, m, &self.last_piv, scratch);
        upper_solve(&self.last, m, scratch);
        rhs[off..off + m].copy_from_slice(scratch);
    }

    /// The general kernel of [`Self::solve_in_place`] (any block size).
    fn solve_general(&self, rhs: &mut [f64]) {
        self.solve_general_from(rhs, 0);
    }

    /// [`Self::solve_general`] for a right-hand side whose blocks before `start` are zero
    /// (their forward elimination skipped, as in [`Self::solve_fixed_from`]).
    fn solve_general_from(&self, rhs: &mut [f64], start: usize) {
        let m = self.m;
        let na = self.na;
        let q = na + m;
        debug_assert_eq!(rhs.len(), self.dim());
        let mut v = vec![0.0; q];
        // Forward elimination. After step i, the transformed pivot-row values of interval i
        // are stored in rhs[i*m .. i*m+m] (these slots are already consumed) and the carry in v.
        let mut carry = if start == 0 {
            rhs[..na].to_vec()
        } else {
            vec![0.0; na]
        };
        for i in start..self.nblocks {
            v[..na].copy_from_slice(&carry);
            v[na..].copy_from_slice(&rhs[na + i * m..na + (i + 1) * m]);
            let l = &self.lu[i * q * m..(i + 1) * q * m];
            let pv = &self.piv[i * m..(i + 1) * m];
            apply_lower(l, m, q, pv, &mut v);
            rhs[i * m..(i + 1) * m].copy_from_slice(&v[..m]);
            carry.copy_from_slice(&v[m..]);
        }
        self.solve_last_block(&carry, rhs, &mut vec![0.0; m]);
        // Back substitution.
        for i in (0..self.nblocks).rev() {
            let (head, tail) = rhs.split_at_mut((i + 1) * m);
            let zi = &mut head[i * m..];
            let znext = &tail[..m];
            let u = &self.u12[i * m * m..(i + 1) * m * m];
            for r in 0..m {
                let s: f64 = u[r * m..(r + 1) * m]
                    .iter()
                    .zip(znext)
                    .map(|(a, b)| a * b)
                    .sum();
                zi[r] -= s;
            }
            let l = &self.lu[i * q * m..(i + 1) * q * m];
            for r in (0..m).rev() {
                let mut s = zi[r];
                for c in (r + 1..m).rev() {
                    s -= l[r * m + c] * zi[c];
                }
                zi[r] = s * self.inv_diag[i * m + r];
            }
        }
    }
}

/// Solve a small dense system `A x = b` (row-major `n × n`) by LU with partial pivoting, in
/// place (`a` is overwritten by its factors, `b` by `x`). Fails on a zero or non-finite pivot.
pub fn dense_solve(a: &mut [f64], b: &mut [f64]) -> Result<(), BvpError> {
    let n = b.len();
    assert_eq!(a.len(), n * n, "dense_solve: matrix is not n × n");
    let mut piv = vec![0usize; n];
    eliminate_panel(a, n, n, n, &mut piv).map_err(|row| BvpError::Singular { row })?;
    apply_lower(a, n, n, &piv, b);
    upper_solve(a, n, b);
    Ok(())
}

/// Apply the row swaps and unit-lower multipliers of a `rows × m` factored panel to `v`.
fn apply_lower(lu: &[f64], m: usize, rows: usize, piv: &[usize], v: &mut [f64]) {
    for c in 0..m {
        let p = piv[c];
        if p != c {
            v.swap(c, p);
        }
        let vc = v[c];
        for r in c + 1..rows {
            v[r] -= lu[r * m + c] * vc;
        }
    }
}

/// Solve `U x = v` with the upper triangle of the leading `m × m` part of `lu` (row stride m).
fn upper_solve(lu: &[f64], m: usize, v: &mut [f64]) {
    for r in (0..m).rev() {
        let mut s = v[r];
        for c in r + 1..m {
            s -= lu[r * m + c] * v[c];
        }
        v[r] = s / lu[r * m + r];
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Deterministic pseudo-random numbers (xorshift) for test matrices.
    fn rng(seed: &mut u64) -> f64 {
        *seed ^= *seed << 13;
        *seed ^= *seed >> 7;
        *seed ^= *seed << 17;
        (*seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }

    fn random_abd(m: usize, na: usize, nodes: usize, seed: &mut u64) -> AbdMatrix {
        let mut a = AbdMatrix::zeros(m, na, nodes);
        for v in a.top.iter_mut() {
            *v = rng(seed);
        }
        for v in a.blocks.iter_mut() {
            *v = rng(seed);
        }
        for v in a.bot.iter_mut() {
            *v = rng(seed);
        }
        a
    }

    #[test]
    fn solves_random_abd_systems() {
        let mut seed = 0x1234_5678_9abc_def0;
        for &(m, na, nodes) in &[
            (1, 0, 2),
            (2, 1, 5),
            (4, 2, 30),
            (11, 6, 50),
            (5, 5, 7),
            (3, 0, 9),
        ] {
            let a = random_abd(m, na, nodes, &mut seed);
            let x: Vec<f64> = (0..a.dim()).map(|_| rng(&mut seed)).collect();
            let b = a.mul_vec(&x);
            let lu = a.clone().factor().expect("random matrix is regular");
            let mut sol = b.clone();
            lu.solve_in_place(&mut sol);
            let err = x
                .iter()
                .zip(&sol)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            // Random ABD matrices of this size have condition numbers up to ~1e6.
            assert!(err < 1e-8, "m={m} na={na} nodes={nodes} err={err}");
        }
    }

    /// The determinant of a dense row-major `n × n` matrix (Gaussian elimination with
    /// partial pivoting).
    pub(crate) fn dense_det(mut a: Vec<f64>, n: usize) -> f64 {
        let mut det = 1.0;
        for c in 0..n {
            let p = (c..n)
                .max_by(|&i, &j| a[i * n + c].abs().total_cmp(&a[j * n + c].abs()))
                .unwrap();
            if p != c {
                for j in 0..n {
                    a.swap(c * n + j, p * n + j);
                }
                det = -det;
            }
            det *= a[c * n + c];
            for r in c + 1..n {
                let l = a[r * n + c] / a[c * n + c];
                for j in c..n {
                    a[r * n + j] -= l * a[c * n + j];
                }
            }
        }
        det
    }

    #[test]
    fn the_determinant_sign_is_the_dense_matrix_s() {
        let mut seed = 0x5eed_0123_4567_89ab;
        let mut negative = 0;
        for &(m, na, nodes) in &[(2, 1, 4), (3, 0, 5), (4, 2, 6), (6, 3, 5), (5, 5, 3)] {
            for _ in 0..8 {
                let a = random_abd(m, na, nodes, &mut seed);
                let n = a.dim();
                let mut dense = vec![0.0; n * n];
                for j in 0..n {
                    let mut e = vec![0.0; n];
                    e[j] = 1.0;
                    for (i, v) in a.mul_vec(&e).into_iter().enumerate() {
                        dense[i * n + j] = v;
                    }
                }
                let det = dense_det(dense, n);
                let general = a.factor_general().unwrap().det_sign();
                let fixed = a.factor().unwrap().det_sign();
                assert_eq!(
                    fixed,
                    det.signum(),
                    "m={m} na={na} nodes={nodes}: det {det:e}"
                );
                assert_eq!(general, fixed);
                negative += usize::from(det < 0.0);
            }
        }
        // Both signs occur among the 40 matrices.
        assert!(negative > 5 && negative < 35, "{negative}");
    }

    #[test]
    fn fixed_size_kernels_are_bitwise_the_general_ones() {
        let mut seed = 0x0fed_cba9_8765_4321;
        for &(m, na, nodes) in &[(2, 1, 4), (5, 3, 40), (6, 3, 33), (11, 6, 20)] {
            let mut a = random_abd(m, na, nodes, &mut seed);
            // Structural zeros (as in collocation Jacobians) exercise the skipped updates.
            for (k, v) in a.blocks.iter_mut().enumerate() {
                if k % 7 == 3 {
                    *v = 0.0;
                }
            }
            let fixed = a.factor().expect("regular");
            let general = a.factor_general().expect("regular");
            assert_eq!(fixed.piv, general.piv, "m={m}");
            assert_eq!(fixed.last_piv, general.last_piv, "m={m}");
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&fixed.lu), bits(&general.lu), "m={m}");
            assert_eq!(bits(&fixed.u12), bits(&general.u12), "m={m}");
            assert_eq!(bits(&fixed.inv_diag), bits(&general.inv_diag), "m={m}");
            assert_eq!(bits(&fixed.last), bits(&general.last), "m={m}");
            let b: Vec<f64> = (0..a.dim()).map(|_| rng(&mut seed)).collect();
            let (mut x1, mut x2) = (b.clone(), b);
            fixed.solve_in_place(&mut x1);
            general.solve_general(&mut x2);
            assert_eq!(bits(&x1), bits(&x2), "m={m}");
        }
    }

    #[test]
    fn column_solves_are_single_solves() {
        let mut seed = 0x5eed_0123_4567_89ab;
        for &(m, na, nodes) in &[(6, 3, 17), (5, 3, 9), (4, 2, 12), (2, 1, 6)] {
            let a = random_abd(m, na, nodes, &mut seed);
            let lu = a.factor().expect("regular");
            let dim = a.dim();
            // Nine columns (two groups of four and one more): dense, zero, and nonzero only
            // from some row on (the forward elimination skips the blocks before it).
            let mut cols = vec![0.0; 9 * dim];
            for (k, col) in cols.chunks_exact_mut(dim).enumerate() {
                let first = match k {
                    1 => dim,
                    2 => dim - (m - na),
                    3 => na + m + 1,
                    5 => dim / 2,
                    _ => 0,
                };
                for v in &mut col[first..] {
                    *v = rng(&mut seed);
                }
            }
            let mut single = cols.clone();
            for col in single.chunks_exact_mut(dim) {
                lu.solve_in_place(col);
            }
            lu.solve_columns(&mut cols);
            // The same values (a zero column skipped stays +0 where its solve gives −0).
            assert_eq!(cols, single, "m={m}");
        }
    }

    #[test]
    fn needs_pivoting_and_gets_it() {
        // A matrix whose natural pivots are zero: identity blocks placed so that the first
        // candidate pivot in every column vanishes.
        let m = 2;
        let mut a = AbdMatrix::zeros(m, 1, 3);
        a.top.copy_from_slice(&[0.0, 1.0]);
        for i in 0..2 {
            let b = a.block_mut(i);
            // rows: [1 0 | -1 0], [0 0 | 0 1]... make it regular
            b.copy_from_slice(&[1.0, 0.0, 0.0, -1.0, 0.0, 2.0, 1.0, 0.0]);
        }
        a.bot.copy_from_slice(&[1.0, 1.0]);
        let x = vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let b = a.mul_vec(&x);
        let lu = a.factor().unwrap();
        let mut s = b;
        lu.solve_in_place(&mut s);
        for (u, v) in x.iter().zip(&s) {
            assert!((u - v).abs() < 1e-12);
        }
    }

    #[test]
    fn dense_solve_small_system() {
        let mut a = vec![0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        let x = [1.0, -2.0, 0.5];
        let mut b = vec![2.0 * x[1] + x[2], x[0] + x[1], 3.0 * x[0] + x[2]];
        dense_solve(&mut a, &mut b).unwrap();
        for (u, v) in x.iter().zip(&b) {
            assert!((u - v).abs() < 1e-14);
        }
    }

    #[test]
    fn singular_matrix_is_reported() {
        let a = AbdMatrix::zeros(2, 1, 3);
        assert!(matches!(a.factor(), Err(BvpError::Singular { .. })));
    }
}
