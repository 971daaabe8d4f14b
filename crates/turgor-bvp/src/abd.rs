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
    pub fn factor(&self) -> Result<AbdLu, BvpError> {
        let m = self.m;
        let na = self.na;
        let q = na + m;
        let nblocks = self.nblocks;
        let mut lu = pool::empty(nblocks * q * m);
        let mut u12 = pool::empty(nblocks * m * m);
        let mut piv = vec![0usize; nblocks * m];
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
            }
            for r in 0..na {
                carry[r * m..(r + 1) * m]
                    .copy_from_slice(&panel[(m + r) * 2 * m + m..(m + r + 1) * 2 * m]);
            }
        }
        pool::give(&mut panel);
        // Last square block [carry; bot].
        let mut last = pool::empty(m * m);
        last.extend_from_slice(&carry);
        last.extend_from_slice(&self.bot);
        let mut last_piv = vec![0usize; m];
        eliminate_panel(&mut last, m, m, m, &mut last_piv).map_err(|c| BvpError::Singular {
            row: nblocks * m + c,
        })?;
        Ok(AbdLu {
            m,
            na,
            nblocks,
            lu,
            u12,
            piv,
            last,
            last_piv,
        })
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
        let m = self.m;
        let na = self.na;
        let q = na + m;
        debug_assert_eq!(rhs.len(), self.dim());
        let mut v = vec![0.0; q];
        // Forward elimination. After step i, the transformed pivot-row values of interval i
        // are stored in rhs[i*m .. i*m+m] (these slots are already consumed) and the carry in v.
        let mut carry = rhs[..na].to_vec();
        for i in 0..self.nblocks {
            v[..na].copy_from_slice(&carry);
            v[na..].copy_from_slice(&rhs[na + i * m..na + (i + 1) * m]);
            let l = &self.lu[i * q * m..(i + 1) * q * m];
            let pv = &self.piv[i * m..(i + 1) * m];
            apply_lower(l, m, q, pv, &mut v);
            rhs[i * m..(i + 1) * m].copy_from_slice(&v[..m]);
            carry.copy_from_slice(&v[m..]);
        }
        // Last block.
        let off = self.nblocks * m;
        let mut last_v = vec![0.0; m];
        last_v[..na].copy_from_slice(&carry);
        last_v[na..].copy_from_slice(&rhs[off + na..off + m]);
        apply_lower(&self.last, m, m, &self.last_piv, &mut last_v);
        upper_solve(&self.last, m, &mut last_v);
        rhs[off..off + m].copy_from_slice(&last_v);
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
            upper_solve(l, m, zi);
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
        if vc != 0.0 {
            for r in c + 1..rows {
                v[r] -= lu[r * m + c] * vc;
            }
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
mod tests {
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
