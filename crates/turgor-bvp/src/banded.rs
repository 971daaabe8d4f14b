//! Banded LU with partial pivoting (the algorithm of LAPACK's `dgbtrf`/`dgbtrs`), for the
//! reduced systems of [`crate::multiseg`]: a matrix with `kl` sub- and `ku` super-diagonals is
//! factored in `O(n kl (kl + ku))` time and `O(n (2 kl + ku))` memory; row interchanges can
//! widen the upper band to `kl + ku`, for which room is kept.
//!
//! A matrix that is not banded in the given ordering is still solved correctly, with the
//! band as wide as the matrix (dense LU).

use crate::error::BvpError;

/// A square matrix in band storage, assembled by [`BandMatrix::add`] and factored by
/// [`BandMatrix::factor`].
#[derive(Debug, Clone, PartialEq)]
pub struct BandMatrix {
    n: usize,
    kl: usize,
    ku: usize,
    /// Row-major band rows: entry `(i, j)` at `i * width + (j + kl − i)` … with the extra
    /// `kl` columns to the right for the fill-in of pivoting (`width = 2 kl + ku + 1`).
    data: Vec<f64>,
}

impl BandMatrix {
    /// A zero `n × n` matrix with `kl` sub-diagonals and `ku` super-diagonals.
    pub fn zeros(n: usize, kl: usize, ku: usize) -> Self {
        let (kl, ku) = (kl.min(n.saturating_sub(1)), ku.min(n.saturating_sub(1)));
        Self {
            n,
            kl,
            ku,
            data: vec![0.0; n * (2 * kl + ku + 1)],
        }
    }

    /// The band needed by entries at `(row, col)` pairs: `(kl, ku)`.
    pub fn bandwidths(entries: impl IntoIterator<Item = (usize, usize)>) -> (usize, usize) {
        entries.into_iter().fold((0, 0), |(kl, ku), (i, j)| {
            if i > j {
                (kl.max(i - j), ku)
            } else {
                (kl, ku.max(j - i))
            }
        })
    }

    /// Order of the matrix.
    pub fn dim(&self) -> usize {
        self.n
    }

    fn width(&self) -> usize {
        2 * self.kl + self.ku + 1
    }

    /// Index of `(i, j)` in the band storage (`j − i ∈ [−kl, ku + kl]`).
    #[inline]
    fn at(&self, i: usize, j: usize) -> usize {
        debug_assert!(j + self.kl >= i && j <= i + self.ku + self.kl);
        i * self.width() + (j + self.kl - i)
    }

    /// `A[i][j] += v`. Panics if `(i, j)` is outside the band.
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        assert!(
            j + self.kl >= i && j <= i + self.ku,
            "entry ({i}, {j}) outside the band (kl {}, ku {})",
            self.kl,
            self.ku
        );
        let k = self.at(i, j);
        self.data[k] += v;
    }

    /// `y = A x` (before factoring).
    pub fn mul_vec(&self, x: &[f64]) -> Vec<f64> {
        (0..self.n)
            .map(|i| {
                let lo = i.saturating_sub(self.kl);
                let hi = (i + self.ku).min(self.n - 1);
                (lo..=hi).map(|j| self.data[self.at(i, j)] * x[j]).sum()
            })
            .collect()
    }

    /// Factor by Gaussian elimination with partial (row) pivoting. Fails on a zero or
    /// non-finite pivot.
    #[allow(clippy::needless_range_loop)] // index loops, as in the formulas
    pub fn factor(mut self) -> Result<BandLu, BvpError> {
        let (n, kl, ku) = (self.n, self.kl, self.ku);
        let mut piv = vec![0usize; n];
        for c in 0..n {
            // Pivot among rows c..=c+kl.
            let last = (c + kl).min(n - 1);
            let mut p = c;
            let mut best = self.data[self.at(c, c)].abs();
            for r in c + 1..=last {
                let v = self.data[self.at(r, c)].abs();
                if v > best {
                    best = v;
                    p = r;
                }
            }
            if !(best > 0.0 && best.is_finite()) {
                return Err(BvpError::Singular { row: c });
            }
            piv[c] = p;
            // Columns c..=c+ku+kl may be non-zero in rows c..=last after earlier swaps.
            let right = (c + ku + kl).min(n - 1);
            if p != c {
                for j in c..=right {
                    let (a, b) = (self.at(c, j), self.at(p, j));
                    self.data.swap(a, b);
                }
            }
            let inv = 1.0 / self.data[self.at(c, c)];
            for r in c + 1..=last {
                let k = self.at(r, c);
                let l = self.data[k] * inv;
                self.data[k] = l;
                if l != 0.0 {
                    for j in c + 1..=right {
                        let (a, b) = (self.at(r, j), self.at(c, j));
                        self.data[a] -= l * self.data[b];
                    }
                }
            }
        }
        Ok(BandLu { m: self, piv })
    }
}

/// A factored [`BandMatrix`].
#[derive(Debug, Clone)]
pub struct BandLu {
    m: BandMatrix,
    piv: Vec<usize>,
}

impl BandLu {
    /// Order of the matrix.
    pub fn dim(&self) -> usize {
        self.m.n
    }

    /// The sign of the matrix's determinant (±1): the product of the pivots' signs, negated
    /// for each row interchange.
    pub fn det_sign(&self) -> f64 {
        let negative = self.piv.iter().enumerate().fold(false, |neg, (c, &p)| {
            neg ^ (p != c) ^ (self.m.data[self.m.at(c, c)] < 0.0)
        });
        if negative {
            -1.0
        } else {
            1.0
        }
    }

    /// Solve `A x = b` in place.
    #[allow(clippy::needless_range_loop)] // index loops, as in the formulas
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let m = &self.m;
        let (n, kl, ku) = (m.n, m.kl, m.ku);
        for c in 0..n {
            let p = self.piv[c];
            if p != c {
                b.swap(c, p);
            }
            let last = (c + kl).min(n - 1);
            for r in c + 1..=last {
                b[r] -= m.data[m.at(r, c)] * b[c];
            }
        }
        for c in (0..n).rev() {
            let right = (c + ku + kl).min(n - 1);
            let mut s = b[c];
            for j in c + 1..=right {
                s -= m.data[m.at(c, j)] * b[j];
            }
            b[c] = s / m.data[m.at(c, c)];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic pseudo-random numbers in [−½, ½) (a linear congruential generator).
    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 33) as f64 / (1u64 << 31) as f64) - 0.5
    }

    #[test]
    fn banded_lu_solves_a_system_that_needs_pivoting() {
        // A pentadiagonal-ish matrix with a zero diagonal entry (pivoting required).
        let n = 9;
        let (kl, ku) = (2, 1);
        let mut a = BandMatrix::zeros(n, kl, ku);
        let mut seed = 7u64;
        let mut rng = || lcg(&mut seed);
        for i in 0..n {
            for j in i.saturating_sub(kl)..=(i + ku).min(n - 1) {
                let v = if i == j && i == 3 { 0.0 } else { rng() };
                a.add(i, j, v);
            }
        }
        let x: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
        let b = a.mul_vec(&x);
        let lu = a.clone().factor().unwrap();
        let mut sol = b.clone();
        lu.solve_in_place(&mut sol);
        for (s, e) in sol.iter().zip(&x) {
            assert!((s - e).abs() < 1e-10, "{s} vs {e}");
        }
        assert_eq!(BandMatrix::bandwidths([(3, 1), (0, 2), (5, 5)]), (2, 2));
    }

    #[test]
    fn the_determinant_sign_is_the_dense_matrix_s() {
        let mut seed = 11u64;
        let mut rng = || lcg(&mut seed);
        let mut negative = 0;
        for _ in 0..40 {
            let (n, kl, ku) = (7, 2, 1);
            let mut a = BandMatrix::zeros(n, kl, ku);
            let mut dense = vec![0.0; n * n];
            for i in 0..n {
                for j in i.saturating_sub(kl)..=(i + ku).min(n - 1) {
                    let v = rng();
                    a.add(i, j, v);
                    dense[i * n + j] = v;
                }
            }
            let det = crate::abd::tests::dense_det(dense, n);
            assert_eq!(a.factor().unwrap().det_sign(), det.signum(), "det {det:e}");
            negative += usize::from(det < 0.0);
        }
        assert!(negative > 5 && negative < 35, "{negative}");
    }

    #[test]
    fn singular_band_is_an_error() {
        let a = BandMatrix::zeros(3, 1, 1);
        assert!(a.factor().is_err());
    }
}
