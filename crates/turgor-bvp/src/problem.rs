//! The problem side of the solver: what a two-point boundary-value problem must provide.
//!
//! A problem is the first-order system
//!
//! ```text
//!     y'(s) = f(s, y, p),        s ∈ [a, b],   y ∈ ℝⁿ,  p ∈ ℝᵏ (unknown parameters)
//!     g_a(y(a), p) = 0           (n_left rows)
//!     g_b(y(b), p) = 0           (n + k − n_left rows)
//! ```
//!
//! with **separated** boundary conditions: every row involves the states at one end only
//! (and any of the parameters). Rows that involve only the parameters may be put at either end.
//! Separation is what lets the Newton matrix be factored in time linear in the number of
//! mesh nodes (see [`crate::abd`]).
//!
//! All Jacobians are analytic and supplied by the problem; [`check_jacobians`] compares them
//! with central finite differences and is meant for the problem's own tests.

/// A two-point boundary-value problem with unknown parameters and separated boundary conditions.
///
/// Matrices are dense, row-major: `dfdy[i * n + j] = ∂f_i/∂y_j`, `dfdp[i * k + j] = ∂f_i/∂p_j`.
pub trait BvpProblem {
    /// Number of ODE states `n`.
    fn n_states(&self) -> usize;
    /// Number of unknown scalar parameters `k`.
    fn n_params(&self) -> usize;
    /// Number of boundary-condition rows at the left end `a` (the other `n + k − n_left` are at `b`).
    fn n_left(&self) -> usize;

    /// Right-hand side `f(s, y, p)`: must write all `n` entries of `f` (the buffer may hold
    /// values from an earlier call).
    fn rhs(&self, s: f64, y: &[f64], p: &[f64], f: &mut [f64]);
    /// `∂f/∂y` (n×n) and `∂f/∂p` (n×k). Both buffers arrive zeroed.
    fn rhs_jacobian(&self, s: f64, y: &[f64], p: &[f64], dfdy: &mut [f64], dfdp: &mut [f64]);

    /// Left boundary residual `g_a(y(a), p)` (n_left rows).
    fn bc_left(&self, ya: &[f64], p: &[f64], g: &mut [f64]);
    /// `∂g_a/∂y(a)` (n_left×n) and `∂g_a/∂p` (n_left×k). Both buffers arrive zeroed.
    fn bc_left_jacobian(&self, ya: &[f64], p: &[f64], dgdy: &mut [f64], dgdp: &mut [f64]);
    /// Right boundary residual `g_b(y(b), p)` (n + k − n_left rows).
    fn bc_right(&self, yb: &[f64], p: &[f64], g: &mut [f64]);
    /// `∂g_b/∂y(b)` and `∂g_b/∂p`. Both buffers arrive zeroed.
    fn bc_right_jacobian(&self, yb: &[f64], p: &[f64], dgdy: &mut [f64], dgdp: &mut [f64]);

    /// `f` at the points `s` (ascending), all with the parameters `p`: `y` and `f` hold `n`
    /// entries per point, point after point. The collocation evaluates all mesh nodes with one
    /// call and all interval midpoints with another (as scipy's vectorised `fun`). The default
    /// calls [`Self::rhs`] per point; override it when `f` needs set-up that depends on `p`
    /// only (loads from closing relations, a table walk…).
    fn rhs_batch(&self, s: &[f64], y: &[f64], p: &[f64], f: &mut [f64]) {
        let n = self.n_states();
        for (j, &sj) in s.iter().enumerate() {
            self.rhs(sj, &y[j * n..(j + 1) * n], p, &mut f[j * n..(j + 1) * n]);
        }
    }
    /// [`Self::rhs_jacobian`] at the points `s` (ascending, as [`Self::rhs_batch`]): `n × n`
    /// and `n × k` blocks per point, point after point, arriving zeroed (unless
    /// [`Self::jacobian_writes_every_entry`]).
    fn rhs_jacobian_batch(
        &self,
        s: &[f64],
        y: &[f64],
        p: &[f64],
        dfdy: &mut [f64],
        dfdp: &mut [f64],
    ) {
        let (n, k) = (self.n_states(), self.n_params());
        for (j, &sj) in s.iter().enumerate() {
            self.rhs_jacobian(
                sj,
                &y[j * n..(j + 1) * n],
                p,
                &mut dfdy[j * n * n..(j + 1) * n * n],
                &mut dfdp[j * n * k..(j + 1) * n * k],
            );
        }
    }
    /// Whether [`Self::rhs_jacobian_batch`] writes every entry of `dfdy` (its structural
    /// zeros too): the solver then leaves its Jacobian buffers unzeroed before the call (a
    /// chain of rods: 3–5 % of a solve's instructions). Debug builds fill them with NaN
    /// instead, so that an entry left unwritten shows. `dfdp` still arrives zeroed.
    fn jacobian_writes_every_entry(&self) -> bool {
        false
    }

    /// `∂f/∂s` at `(s, y, p)` (n entries): zero for an autonomous system. The default takes
    /// central differences (relative error ~1e-10); override it when `f` does not depend on
    /// `s` or the derivative is known. Used for second derivatives `y'' = ∂f/∂y f + ∂f/∂s`
    /// ([`crate::mirk6::Linearization6::second_derivatives`]).
    fn rhs_ds(&self, s: f64, y: &[f64], p: &[f64], out: &mut [f64]) {
        let n = self.n_states();
        let h = 1e-5 * (1.0 + s.abs());
        let mut fm = vec![0.0; n];
        self.rhs(s + h, y, p, out);
        self.rhs(s - h, y, p, &mut fm);
        for (o, m) in out.iter_mut().zip(&fm) {
            *o = (*o - m) / (2.0 * h);
        }
    }

    /// Number of boundary rows at the right end.
    fn n_right(&self) -> usize {
        self.n_states() + self.n_params() - self.n_left()
    }
}

/// The derivative of a problem with respect to one of its fixed data `q` (a load, a modulus…).
///
/// Used for the tangent predictor of continuation and for exact sensitivities of the solution
/// (`J · dZ/dq = −∂F/∂q`, one linear solve with the converged Newton matrix).
pub trait DataDerivative {
    /// `∂f/∂q` at `(s, y, p)` (n entries, arrive zeroed).
    fn rhs_dq(&self, s: f64, y: &[f64], p: &[f64], out: &mut [f64]);
    /// [`Self::rhs_dq`] at the points `s` (ascending, as [`BvpProblem::rhs_batch`]): `n`
    /// entries of `y` and of `out` per point (`n = out.len() / s.len()`), arriving zeroed.
    fn rhs_dq_batch(&self, s: &[f64], y: &[f64], p: &[f64], out: &mut [f64]) {
        let n = out.len() / s.len().max(1);
        for (j, &sj) in s.iter().enumerate() {
            self.rhs_dq(sj, &y[j * n..(j + 1) * n], p, &mut out[j * n..(j + 1) * n]);
        }
    }
    /// `∂g_a/∂q` (n_left entries, arrive zeroed).
    fn bc_left_dq(&self, ya: &[f64], p: &[f64], out: &mut [f64]);
    /// `∂g_b/∂q` (n_right entries, arrive zeroed).
    fn bc_right_dq(&self, yb: &[f64], p: &[f64], out: &mut [f64]);
}

/// Largest relative discrepancy between a problem's analytic Jacobians and central finite
/// differences at `(s, y, p)`, over the RHS and both boundary conditions.
///
/// The discrepancy of entry `J_ij` is `|J_ij − FD_ij| / (1 + |FD_ij|)`; analytic Jacobians
/// typically agree to 1e-7 with the default step.
pub fn check_jacobians<P: BvpProblem + ?Sized>(problem: &P, s: f64, y: &[f64], p: &[f64]) -> f64 {
    let n = problem.n_states();
    let k = problem.n_params();
    let nl = problem.n_left();
    let nr = problem.n_right();
    let mut worst: f64 = 0.0;
    let mut compare = |analytic: f64, fd: f64| {
        worst = worst.max((analytic - fd).abs() / (1.0 + fd.abs()));
    };

    // Helper evaluating a residual function with perturbed arguments.
    let fd_step = |v: f64| 1e-6 * (1.0 + v.abs());

    // RHS
    let mut dfdy = vec![0.0; n * n];
    let mut dfdp = vec![0.0; n * k];
    problem.rhs_jacobian(s, y, p, &mut dfdy, &mut dfdp);
    let mut fp = vec![0.0; n];
    let mut fm = vec![0.0; n];
    for j in 0..n {
        let h = fd_step(y[j]);
        let mut yp = y.to_vec();
        yp[j] += h;
        problem.rhs(s, &yp, p, &mut fp);
        yp[j] -= 2.0 * h;
        problem.rhs(s, &yp, p, &mut fm);
        for i in 0..n {
            compare(dfdy[i * n + j], (fp[i] - fm[i]) / (2.0 * h));
        }
    }
    for j in 0..k {
        let h = fd_step(p[j]);
        let mut pp = p.to_vec();
        pp[j] += h;
        problem.rhs(s, y, &pp, &mut fp);
        pp[j] -= 2.0 * h;
        problem.rhs(s, y, &pp, &mut fm);
        for i in 0..n {
            compare(dfdp[i * k + j], (fp[i] - fm[i]) / (2.0 * h));
        }
    }

    // Boundary conditions, both ends.
    for left in [true, false] {
        let rows = if left { nl } else { nr };
        let mut dgdy = vec![0.0; rows * n];
        let mut dgdp = vec![0.0; rows * k];
        let eval = |yy: &[f64], pp: &[f64], g: &mut [f64]| {
            if left {
                problem.bc_left(yy, pp, g)
            } else {
                problem.bc_right(yy, pp, g)
            }
        };
        if left {
            problem.bc_left_jacobian(y, p, &mut dgdy, &mut dgdp);
        } else {
            problem.bc_right_jacobian(y, p, &mut dgdy, &mut dgdp);
        }
        let mut gp = vec![0.0; rows];
        let mut gm = vec![0.0; rows];
        for j in 0..n {
            let h = fd_step(y[j]);
            let mut yp = y.to_vec();
            yp[j] += h;
            eval(&yp, p, &mut gp);
            yp[j] -= 2.0 * h;
            eval(&yp, p, &mut gm);
            for i in 0..rows {
                compare(dgdy[i * n + j], (gp[i] - gm[i]) / (2.0 * h));
            }
        }
        for j in 0..k {
            let h = fd_step(p[j]);
            let mut pp = p.to_vec();
            pp[j] += h;
            eval(y, &pp, &mut gp);
            pp[j] -= 2.0 * h;
            eval(y, &pp, &mut gm);
            for i in 0..rows {
                compare(dgdp[i * k + j], (gp[i] - gm[i]) / (2.0 * h));
            }
        }
    }
    worst
}

/// Clear `buf`, `dfdy` buffer(s) for `problem`'s [`BvpProblem::rhs_jacobian_batch`]: zeroed,
/// unless the problem writes every entry (then left as they are; NaN in debug builds, so that
/// an entry it leaves unwritten shows).
pub(crate) fn clear_jacobian<P: BvpProblem + ?Sized>(problem: &P, buf: &mut [f64]) {
    if !problem.jacobian_writes_every_entry() {
        buf.fill(0.0);
    } else if cfg!(debug_assertions) {
        buf.fill(f64::NAN);
    }
}

/// Resize the `dfdy` buffer `buf` to `len` for `problem` ([`clear_jacobian`]), taking a pooled
/// buffer first if it has none.
pub(crate) fn jacobian_buffer<P: BvpProblem + ?Sized>(problem: &P, buf: &mut Vec<f64>, len: usize) {
    if problem.jacobian_writes_every_entry() {
        crate::pool::resize(buf, len);
        clear_jacobian(problem, buf);
    } else {
        crate::pool::zeroed(buf, len);
    }
}
