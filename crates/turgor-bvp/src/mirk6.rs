//! Sixth-order mono-implicit Runge–Kutta collocation (MIRK6, Cash & Singhal 1982; the
//! 6th-order scheme of `TWPBVP` and `BVP_SOLVER`).
//!
//! On each interval `[s_i, s_{i+1}]`, `h = s_{i+1} − s_i`, with `f_i = f(s_i, y_i)`, the stages
//! are explicit in the node values:
//!
//! ```text
//!   Y₁ = 27/32 y_i +  5/32 y_{i+1} + h (9/64 f_i − 3/64 f_{i+1})          at s_i + h/4
//!   Y₂ =  5/32 y_i + 27/32 y_{i+1} + h (3/64 f_i − 9/64 f_{i+1})          at s_i + 3h/4
//!   Y₃ = (y_i + y_{i+1})/2 + h (5/24 (f_{i+1} − f_i) + 2/3 (F₁ − F₂))    at s_i + h/2
//!   r_i = y_{i+1} − y_i − h (7/90 (f_i + f_{i+1}) + 16/45 (F₁ + F₂) + 2/15 F₃),   F_r = f(Y_r)
//! ```
//!
//! (`Y₁, Y₂` are the cubic Hermite interpolant's values; the weights are Boole's rule). Like
//! the 3-stage Lobatto IIIA scheme of [`crate::collocation`] it couples neighbouring nodes
//! only, so its Newton matrix has the same almost-block-diagonal shape ([`crate::abd`]), but
//! its error is `O(h⁶)`: on the cell's meshes it reaches a given accuracy with 2–5× fewer
//! nodes. Being a Runge–Kutta scheme, its linearization is the scheme applied to the
//! linearized equations, so the sensitivities here ([`Linearization6`]) are the exact
//! derivatives of the discrete solution, and a functional integrated as an extra state
//! (`a' = g(s, y)`: `Σ h Σ b_r g(Y_r)`, [`WEIGHTS`]) is 6th-order accurate too.
//!
//! turgor uses it to finish a solution found on a mesh adapted with the 4th-order
//! scheme: [`solve_fixed_mesh_linearized`] starts Newton from that solution.

use crate::abd::{AbdLu, AbdMatrix};
use crate::collocation::{boundary_rows, Dynamic, Fixed, Shape};
use crate::error::BvpError;
use crate::pool;
use crate::problem::{jacobian_buffer, BvpProblem, DataDerivative};
use crate::solver::{Sensitivity, Solution, SolverOptions};
use crate::stages::{Linearized, StageScheme, Stages};

/// Positions of the three interior stages in an interval (fractions of `h`), in the order
/// of [`Stages`]: `1/4`, `3/4`, `1/2`.
pub const ABSCISSAE: [f64; 3] = [0.25, 0.75, 0.5];

/// Quadrature weights (fractions of `h`) of the node values `[f_i, f_{i+1}]` and of the
/// stages `[F₁, F₂, F₃]` (Boole's rule; [`crate::stages::MIRK6`]).
pub const WEIGHTS: ([f64; 2], [f64; 3]) = (
    [7.0 / 90.0, 7.0 / 90.0],
    [16.0 / 45.0, 16.0 / 45.0, 2.0 / 15.0],
);

const _: () = assert!(
    ABSCISSAE[0] == crate::stages::MIRK6.abscissae[0]
        && ABSCISSAE[1] == crate::stages::MIRK6.abscissae[1]
        && ABSCISSAE[2] == crate::stages::MIRK6.abscissae[2]
        && WEIGHTS.0[0] == crate::stages::MIRK6.node_weights[0]
        && WEIGHTS.1[0] == crate::stages::MIRK6.stage_weights[0]
        && WEIGHTS.1[2] == crate::stages::MIRK6.stage_weights[2]
);

/// Stage `r`'s coefficients `(a, b, c, d)`: `Y_r = a y_i + b y_{i+1} + h (c f_i + d f_{i+1})`
/// (+ `2h/3 (F₁ − F₂)` for `Y₃`), so `S_r = [a I + h c J_i, b I + h d J_{i+1}, …]`.
const STAGE_COEFFICIENTS: [(f64, f64, f64, f64); 3] = [
    (27.0 / 32.0, 5.0 / 32.0, 9.0 / 64.0, -3.0 / 64.0),
    (5.0 / 32.0, 27.0 / 32.0, 3.0 / 64.0, -9.0 / 64.0),
    (0.5, 0.5, -5.0 / 24.0, 5.0 / 24.0),
];

/// Stage `Y₁` (`which = 0`) or `Y₂` (`which = 1`) from the interval's node values and slopes.
#[inline]
fn outer_stage(
    which: usize,
    h: f64,
    yi: &[f64],
    yj: &[f64],
    fi: &[f64],
    fj: &[f64],
    out: &mut [f64],
) {
    let (a, b, c, d) = STAGE_COEFFICIENTS[which];
    for (k, o) in out.iter_mut().enumerate() {
        *o = a * yi[k] + b * yj[k] + h * (c * fi[k] + d * fj[k]);
    }
}

/// Stage `Y₃` from the node values and slopes and `F₁`, `F₂`.
#[inline]
#[allow(clippy::too_many_arguments)]
fn middle_stage(
    h: f64,
    yi: &[f64],
    yj: &[f64],
    fi: &[f64],
    fj: &[f64],
    f1: &[f64],
    f2: &[f64],
    out: &mut [f64],
) {
    let (a, b, c, d) = STAGE_COEFFICIENTS[2];
    for (k, o) in out.iter_mut().enumerate() {
        *o = a * yi[k] + b * yj[k] + h * (c * fi[k] + d * fj[k] + 2.0 / 3.0 * (f1[k] - f2[k]));
    }
}

/// `h Σ b f` over the interval: the quadrature of the slopes.
#[inline]
fn quadrature(h: f64, fi: f64, fj: f64, f1: f64, f2: f64, f3: f64) -> f64 {
    let ([wi, wj], [w1, w2, w3]) = WEIGHTS;
    h * (wi * fi + wj * fj + w1 * f1 + w2 * f2 + w3 * f3)
}

/// Scratch and evaluations of one point `(y, p)` on one mesh.
#[derive(Debug, Default, Clone)]
pub struct Workspace {
    /// Stage abscissae, (N−1) each.
    xs: [Vec<f64>; 3],
    /// Slopes at the nodes, stage values and slopes.
    stages: Stages,
    /// `∂f/∂y`, `∂f/∂p` at the nodes and at the stages (filled by [`jacobian`]).
    jy_node: Vec<f64>,
    jp_node: Vec<f64>,
    jy_stage: [Vec<f64>; 3],
    jp_stage: [Vec<f64>; 3],
    /// Whether the Jacobians belong to the current point (set by [`jacobian`], cleared by
    /// [`residual`]).
    jacobians_valid: bool,
}

impl Drop for Workspace {
    fn drop(&mut self) {
        let st = &mut self.stages;
        for v in self
            .xs
            .iter_mut()
            .chain(&mut self.jy_stage)
            .chain(&mut self.jp_stage)
        {
            pool::give(v);
        }
        for v in st.y.iter_mut().chain(&mut st.f) {
            pool::give(v);
        }
        for v in [&mut st.f_nodes, &mut self.jy_node, &mut self.jp_node] {
            pool::give(v);
        }
    }
}

impl Workspace {
    /// Size the stage buffers for `nodes` nodes and `n` states and set the stage abscissae
    /// (entries otherwise stale: every user writes them).
    fn prepare(&mut self, x: &[f64], n: usize) {
        let nodes = x.len();
        let intervals = nodes - 1;
        let st = &mut self.stages;
        pool::resize(&mut st.f_nodes, nodes * n);
        st.y.resize_with(3, Vec::new);
        st.f.resize_with(3, Vec::new);
        for (r, (xs, c)) in self.xs.iter_mut().zip(ABSCISSAE).enumerate() {
            pool::resize(xs, intervals);
            pool::resize(&mut st.y[r], intervals * n);
            pool::resize(&mut st.f[r], intervals * n);
            for (xi, w) in xs.iter_mut().zip(x.windows(2)) {
                *xi = w[0] + c * (w[1] - w[0]);
            }
        }
    }

    /// The node slopes, stage values and stage slopes of the last [`residual`].
    pub fn stages(&self) -> &Stages {
        &self.stages
    }
    /// `f` at the nodes, from the last [`residual`].
    pub fn slopes(&self) -> &[f64] {
        &self.stages.f_nodes
    }
    /// The abscissae and values of the three stages of the last [`residual`].
    pub fn stage_points(&self) -> Vec<(&[f64], &[f64])> {
        (0..3)
            .map(|r| (&self.xs[r][..], &self.stages.y[r][..]))
            .collect()
    }
}

/// Evaluate the MIRK6 residual in ABD row order (left BCs, then per interval `n` rows and `k`
/// zero parameter rows, then right BCs), as [`crate::collocation::residual`]. Returns `false`
/// if any value is not finite.
pub fn residual<P: BvpProblem + ?Sized>(
    problem: &P,
    x: &[f64],
    y: &[f64],
    p: &[f64],
    ws: &mut Workspace,
    out: &mut [f64],
) -> bool {
    let (n, k) = (problem.n_states(), problem.n_params());
    let m = n + k;
    let na = problem.n_left();
    let nodes = x.len();
    let intervals = nodes - 1;
    ws.prepare(x, n);
    ws.jacobians_valid = false;
    problem.rhs_batch(x, y, p, &mut ws.stages.f_nodes);
    let st = &mut ws.stages;
    let f = &st.f_nodes;
    for which in 0..2 {
        for i in 0..intervals {
            let (a, b, e) = (i * n, (i + 1) * n, (i + 2) * n);
            let h = x[i + 1] - x[i];
            outer_stage(
                which,
                h,
                &y[a..b],
                &y[b..e],
                &f[a..b],
                &f[b..e],
                &mut st.y[which][a..b],
            );
        }
        problem.rhs_batch(&ws.xs[which], &st.y[which], p, &mut st.f[which]);
    }
    for i in 0..intervals {
        let (a, b, e) = (i * n, (i + 1) * n, (i + 2) * n);
        let h = x[i + 1] - x[i];
        let (f1, f2) = (&st.f[0][a..b], &st.f[1][a..b]);
        middle_stage(
            h,
            &y[a..b],
            &y[b..e],
            &f[a..b],
            &f[b..e],
            f1,
            f2,
            &mut st.y[2][a..b],
        );
    }
    problem.rhs_batch(&ws.xs[2], &st.y[2], p, &mut st.f[2]);
    problem.bc_left(&y[..n], p, &mut out[..na]);
    for i in 0..intervals {
        let (a, b) = (i * n, (i + 1) * n);
        let h = x[i + 1] - x[i];
        let r = &mut out[na + i * m..na + (i + 1) * m];
        for c in 0..n {
            let q = quadrature(
                h,
                f[a + c],
                f[b + c],
                st.f[0][a + c],
                st.f[1][a + c],
                st.f[2][a + c],
            );
            r[c] = y[b + c] - y[a + c] - q;
        }
        r[n..].fill(0.0);
    }
    problem.bc_right(&y[(nodes - 1) * n..], p, &mut out[na + intervals * m..]);
    out.iter().all(|v| v.is_finite())
}

/// Assemble the MIRK6 Newton matrix at `(y, p)`; `ws` must hold [`residual`] at that point.
///
/// With `S_r = ∂Y_r/∂(y_i, y_{i+1}, p)` and `D_r = J_r S_r (+ ∂f/∂p)` the slopes' derivatives,
/// `S₁ = [27/32 I + 9h/64 J_i, 5/32 I − 3h/64 J_{i+1}, h(9/64 P_i − 3/64 P_{i+1})]` (`S₂`
/// likewise), `S₃ = [I/2 − 5h/24 J_i, I/2 + 5h/24 J_{i+1}, 5h/24 (P_{i+1} − P_i)] + 2h/3 (D₁ − D₂)`,
/// and the block is `[−I, I, 0] − h (7/90 [J_i, J_{i+1}, P_i + P_{i+1}] + 16/45 (D₁ + D₂) + 2/15 D₃)`.
pub fn jacobian<P: BvpProblem + ?Sized>(
    problem: &P,
    x: &[f64],
    y: &[f64],
    p: &[f64],
    ws: &mut Workspace,
) -> AbdMatrix {
    let (n, k) = (problem.n_states(), problem.n_params());
    let m = n + k;
    let na = problem.n_left();
    let nodes = x.len();
    // Every entry is written below (the buffers are pooled).
    let mut a = AbdMatrix::uninit(m, na, nodes);
    let mut scratch = vec![0.0; m * m];
    boundary_rows(problem, y, p, &mut scratch, &mut a);
    fill_jacobians(problem, x, y, p, ws);
    match (n, k) {
        (4, 2) => interval_blocks(Fixed::<4, 2>, x, ws, &mut a),
        (4, 1) => interval_blocks(Fixed::<4, 1>, x, ws, &mut a),
        (8, 3) => interval_blocks(Fixed::<8, 3>, x, ws, &mut a),
        (6, 0) => interval_blocks(Fixed::<6, 0>, x, ws, &mut a),
        _ => interval_blocks(Dynamic { n, k }, x, ws, &mut a),
    }
    a
}

/// The interval blocks of [`jacobian`] (one body, compiled for the shapes turgor uses).
#[inline(always)]
fn interval_blocks<S: Shape>(shape: S, x: &[f64], ws: &Workspace, a: &mut AbdMatrix) {
    let (n, k) = (shape.n(), shape.k());
    let m = n + k;
    let wd = 2 * n + k;
    // S and D of the three stages, columns [y_i | y_{i+1} | p] (width 2n + k).
    let mut s = vec![0.0; n * wd];
    let mut d = vec![0.0; 3 * n * wd];
    for i in 0..x.len() - 1 {
        let h = x[i + 1] - x[i];
        let ji = &ws.jy_node[i * n * n..(i + 1) * n * n];
        let jj = &ws.jy_node[(i + 1) * n * n..(i + 2) * n * n];
        let pi = &ws.jp_node[i * n * k..(i + 1) * n * k];
        let pj = &ws.jp_node[(i + 1) * n * k..(i + 2) * n * k];
        for (r, &(ca, cb, cc, cd)) in STAGE_COEFFICIENTS.iter().enumerate() {
            let (prev, rest) = d.split_at_mut(r * n * wd);
            let dr = &mut rest[..n * wd];
            for row in 0..n {
                let sr = &mut s[row * wd..(row + 1) * wd];
                for c in 0..n {
                    sr[c] = h * cc * ji[row * n + c];
                    sr[n + c] = h * cd * jj[row * n + c];
                }
                sr[row] += ca;
                sr[n + row] += cb;
                for c in 0..k {
                    sr[2 * n + c] = h * (cc * pi[row * k + c] + cd * pj[row * k + c]);
                }
                if r == 2 {
                    let (d1, d2) = (
                        &prev[row * wd..(row + 1) * wd],
                        &prev[(n + row) * wd..(n + row + 1) * wd],
                    );
                    for c in 0..wd {
                        sr[c] += 2.0 / 3.0 * h * (d1[c] - d2[c]);
                    }
                }
            }
            // D_r = J_r S_r + [0, 0, P_r]
            let jr = &ws.jy_stage[r][i * n * n..(i + 1) * n * n];
            let pr = &ws.jp_stage[r][i * n * k..(i + 1) * n * k];
            for row in 0..n {
                let o = &mut dr[row * wd..(row + 1) * wd];
                o.fill(0.0);
                for l in 0..n {
                    let v = jr[row * n + l];
                    if v != 0.0 {
                        for (oc, sc) in o.iter_mut().zip(&s[l * wd..(l + 1) * wd]) {
                            *oc += v * sc;
                        }
                    }
                }
                for c in 0..k {
                    o[2 * n + c] += pr[row * k + c];
                }
            }
        }
        let ([b0, _], [b1, _, b3]) = WEIGHTS;
        let blk = a.block_mut(i);
        let w = 2 * m;
        for row in 0..n {
            let stage = |c: usize| {
                b1 * (d[row * wd + c] + d[(n + row) * wd + c]) + b3 * d[(2 * n + row) * wd + c]
            };
            let br = &mut blk[row * w..(row + 1) * w];
            for c in 0..n {
                br[c] = -h * (b0 * ji[row * n + c] + stage(c));
                br[m + c] = -h * (b0 * jj[row * n + c] + stage(n + c));
            }
            br[row] -= 1.0;
            br[m + row] += 1.0;
            for c in 0..k {
                br[n + c] = -h * (b0 * (pi[row * k + c] + pj[row * k + c]) + stage(2 * n + c));
                br[m + n + c] = 0.0;
            }
        }
        // Parameter-continuity rows: p_{i+1} − p_i.
        for r in 0..k {
            let row = &mut blk[(n + r) * w..(n + r + 1) * w];
            row.fill(0.0);
            row[n + r] = -1.0;
            row[m + n + r] = 1.0;
        }
    }
}

/// `∂f/∂y`, `∂f/∂p` at the nodes and stages of the last [`residual`].
fn fill_jacobians<P: BvpProblem + ?Sized>(
    problem: &P,
    x: &[f64],
    y: &[f64],
    p: &[f64],
    ws: &mut Workspace,
) {
    let (n, k) = (problem.n_states(), problem.n_params());
    let nodes = x.len();
    // The Jacobians must arrive zeroed (`dfdy` unless the problem writes every entry).
    jacobian_buffer(problem, &mut ws.jy_node, nodes * n * n);
    pool::zeroed(&mut ws.jp_node, nodes * n * k);
    problem.rhs_jacobian_batch(x, y, p, &mut ws.jy_node, &mut ws.jp_node);
    for r in 0..3 {
        jacobian_buffer(problem, &mut ws.jy_stage[r], (nodes - 1) * n * n);
        pool::zeroed(&mut ws.jp_stage[r], (nodes - 1) * n * k);
        problem.rhs_jacobian_batch(
            &ws.xs[r],
            &ws.stages.y[r],
            p,
            &mut ws.jy_stage[r],
            &mut ws.jp_stage[r],
        );
    }
    ws.jacobians_valid = true;
}

/// Make sure `ws` holds `∂f/∂y`, `∂f/∂p` at the nodes and stages of its last [`residual`]
/// (computed by [`jacobian`], else evaluated here).
pub(crate) fn ensure_jacobians<P: BvpProblem + ?Sized>(
    problem: &P,
    x: &[f64],
    y: &[f64],
    p: &[f64],
    ws: &mut Workspace,
) {
    if !ws.jacobians_valid {
        fill_jacobians(problem, x, y, p, ws);
    }
}

/// The interval rows of `∂F/∂q` of the MIRK6 residual (ABD row order, block size `n + k`; the
/// boundary rows and the parameter rows untouched) for a datum whose `∂f/∂q` is `fq` at the
/// nodes and `fq_stages[r]` at stage `r`: the residual's derivative at fixed `(y, p)`, i.e.
/// the stage formulas applied to the forcing alone (`dY₁ = h(9/64 fq_i − 3/64 fq_{i+1})`,
/// `dF₁ = J₁ dY₁ + fq₁`, …) and `−h Σ b_r dF_r`. `ws` holds the Jacobians at the point
/// ([`ensure_jacobians`]).
pub(crate) fn interval_data_rows<P: BvpProblem + ?Sized>(
    problem: &P,
    x: &[f64],
    ws: &Workspace,
    fq: &[f64],
    fq_stages: &[Vec<f64>],
    out: &mut [f64],
) {
    let (n, k) = (problem.n_states(), problem.n_params());
    let m = n + k;
    let na = problem.n_left();
    let zero = vec![0.0; 2 * n];
    let mut scratch = vec![0.0; 6 * n];
    for i in 0..x.len() - 1 {
        let (a, b, e) = (i * n, (i + 1) * n, (i + 2) * n);
        let h = x[i + 1] - x[i];
        let (dys, dfs) = scratch.split_at_mut(3 * n);
        let (fi, fj) = (&fq[a..b], &fq[b..e]);
        for r in 0..3 {
            let (done, rest) = dfs.split_at_mut(r * n);
            let (dy, df) = (&mut dys[r * n..(r + 1) * n], &mut rest[..n]);
            if r < 2 {
                outer_stage(r, h, &zero[..n], &zero[n..], fi, fj, dy);
            } else {
                let (f1, f2) = (&done[..n], &done[n..2 * n]);
                middle_stage(h, &zero[..n], &zero[n..], fi, fj, f1, f2, dy);
            }
            df.copy_from_slice(&fq_stages[r][a..b]);
            mat_vec_add(&ws.jy_stage[r][a * n..b * n], dy, df);
        }
        for c in 0..n {
            out[na + i * m + c] = -quadrature(h, fi[c], fj[c], dfs[c], dfs[n + c], dfs[2 * n + c]);
        }
    }
}

/// `out += J v` for a row-major `J` (`out.len()` × `v.len()`).
#[inline(always)]
fn mat_vec_add(j: &[f64], v: &[f64], out: &mut [f64]) {
    let c = v.len();
    for (r, o) in out.iter_mut().enumerate() {
        *o += j[r * c..(r + 1) * c]
            .iter()
            .zip(v)
            .map(|(a, b)| a * b)
            .sum::<f64>();
    }
}

/// The derivative of the slopes and stages along a direction `(dy, dp)` and a datum's direct
/// forcing (`∂f/∂q` at the nodes, `fq_nodes`, and at the stages, `fq_stages`, consumed): the
/// scheme's stage formulas applied to the linearized equations. `ws` from [`jacobian`] at the
/// point.
pub(crate) fn tangent_stages(
    x: &[f64],
    (n, k): (usize, usize),
    (dy, dp): (&[f64], &[f64]),
    fq_nodes: Vec<f64>,
    fq_stages: Vec<Vec<f64>>,
    ws: &Workspace,
) -> Stages {
    let nodes = x.len();
    let mut out = Stages {
        f_nodes: fq_nodes,
        y: vec![vec![0.0; (nodes - 1) * n]; 3],
        f: fq_stages,
    };
    for i in 0..nodes {
        let (a, b) = (i * n, (i + 1) * n);
        mat_vec_add(&ws.jy_node[a * n..b * n], &dy[a..b], &mut out.f_nodes[a..b]);
        mat_vec_add(
            &ws.jp_node[i * n * k..(i + 1) * n * k],
            dp,
            &mut out.f_nodes[a..b],
        );
    }
    let df = &out.f_nodes;
    for i in 0..nodes - 1 {
        let (a, b, e) = (i * n, (i + 1) * n, (i + 2) * n);
        let h = x[i + 1] - x[i];
        for r in 0..3 {
            let (head, tail) = out.f.split_at_mut(2);
            if r < 2 {
                outer_stage(
                    r,
                    h,
                    &dy[a..b],
                    &dy[b..e],
                    &df[a..b],
                    &df[b..e],
                    &mut out.y[r][a..b],
                );
            } else {
                let (f1, f2) = (&head[0][a..b], &head[1][a..b]);
                middle_stage(
                    h,
                    &dy[a..b],
                    &dy[b..e],
                    &df[a..b],
                    &df[b..e],
                    f1,
                    f2,
                    &mut out.y[2][a..b],
                );
            }
            let fr = if r < 2 {
                &mut head[r][a..b]
            } else {
                &mut tail[0][a..b]
            };
            mat_vec_add(&ws.jy_stage[r][a * n..b * n], &out.y[r][a..b], fr);
            mat_vec_add(&ws.jp_stage[r][i * n * k..(i + 1) * n * k], dp, fr);
        }
    }
    out
}

/// A converged MIRK6 solution's factored Newton matrix, for exact derivatives of the discrete
/// solution (as [`crate::Linearization`] for the 4th-order scheme).
pub struct Linearization6 {
    x: Vec<f64>,
    y: Vec<f64>,
    p: Vec<f64>,
    ws: Workspace,
    lu: AbdLu,
}

impl Linearization6 {
    /// Factor the Newton matrix of `problem` at `sol`.
    pub fn new<P: BvpProblem + ?Sized>(problem: &P, sol: &Solution) -> Result<Self, BvpError> {
        let mut ws = Workspace::default();
        let mut res = vec![0.0; sol.nodes() * (problem.n_states() + problem.n_params())];
        if !residual(problem, &sol.x, &sol.y, &sol.p, &mut ws, &mut res) {
            return Err(BvpError::NonFinite);
        }
        Self::at(problem, sol, ws)
    }

    /// [`Self::new`] with `ws` holding the residual at `sol`.
    fn at<P: BvpProblem + ?Sized>(
        problem: &P,
        sol: &Solution,
        mut ws: Workspace,
    ) -> Result<Self, BvpError> {
        let lu = jacobian(problem, &sol.x, &sol.y, &sol.p, &mut ws).factor()?;
        Ok(Self {
            x: sol.x.clone(),
            y: sol.y.clone(),
            p: sol.p.clone(),
            ws,
            lu,
        })
    }

    /// `dZ/dq` for one datum, with the forcing `∂f/∂q` it was built from.
    fn solve<P: BvpProblem + ?Sized, D: DataDerivative + ?Sized>(
        &mut self,
        problem: &P,
        d: &D,
    ) -> (Sensitivity, (Vec<f64>, Vec<Vec<f64>>)) {
        let (n, k) = (problem.n_states(), problem.n_params());
        let m = n + k;
        let nodes = self.x.len();
        // −∂F/∂q: the residual's derivative at fixed (y, p), negated — the stage formulas
        // applied to the forcing alone ([`interval_data_rows`]).
        let (mut rhs, fq, fq_stages) = crate::solver::data_terms::<crate::solver::Mirk6, _, _>(
            problem,
            d,
            &self.x,
            &self.y,
            &self.p,
            &mut self.ws,
        );
        rhs.iter_mut().for_each(|v| *v = -*v);
        self.lu.solve_in_place(&mut rhs);
        let mut dy = vec![0.0; nodes * n];
        for i in 0..nodes {
            dy[i * n..(i + 1) * n].copy_from_slice(&rhs[i * m..i * m + n]);
        }
        let dp = rhs[n..m].to_vec();
        (Sensitivity { dy, dp }, (fq, fq_stages))
    }

    /// `dZ/dq` for one datum.
    pub fn sensitivity<P: BvpProblem + ?Sized, D: DataDerivative + ?Sized>(
        &mut self,
        problem: &P,
        d: &D,
    ) -> Sensitivity {
        self.solve(problem, d).0
    }

    /// [`Self::sensitivity`] and the derivatives of the slopes and stages along it (for exact
    /// derivatives of functionals computed by the scheme's quadrature).
    pub fn sensitivity_with_stages<P: BvpProblem + ?Sized, D: DataDerivative + ?Sized>(
        &mut self,
        problem: &P,
        d: &D,
    ) -> (Sensitivity, Stages) {
        let (sens, (fq, fq_stages)) = self.solve(problem, d);
        let dims = (problem.n_states(), problem.n_params());
        let stages = tangent_stages(&self.x, dims, (&sens.dy, &sens.dp), fq, fq_stages, &self.ws);
        (sens, stages)
    }

    /// The node slopes, stage values and stage slopes of the solution.
    pub fn stages(&self) -> &Stages {
        self.ws.stages()
    }

    /// `y'' = ∂f/∂y f + ∂f/∂s` at the nodes (node-major), for the quintic Hermite interpolant
    /// ([`quintic_hermite`]); `∂f/∂s` from [`BvpProblem::rhs_ds`].
    pub fn second_derivatives<P: BvpProblem + ?Sized>(&self, problem: &P) -> Vec<f64> {
        second_derivatives_of(problem, &self.x, &self.y, &self.p, &self.ws)
    }
}

/// `y'' = ∂f/∂y f + ∂f/∂s` at the nodes (node-major) of the solution `(x, y, p)` whose
/// residual and Jacobians `ws` holds ([`ensure_jacobians`]).
pub(crate) fn second_derivatives_of<P: BvpProblem + ?Sized>(
    problem: &P,
    x: &[f64],
    y: &[f64],
    p: &[f64],
    ws: &Workspace,
) -> Vec<f64> {
    let n = problem.n_states();
    let mut out = vec![0.0; y.len()];
    let f = ws.slopes();
    for (i, &s) in x.iter().enumerate() {
        let (a, b) = (i * n, (i + 1) * n);
        problem.rhs_ds(s, &y[a..b], p, &mut out[a..b]);
        mat_vec_add(&ws.jy_node[a * n..b * n], &f[a..b], &mut out[a..b]);
    }
    out
}

impl Linearized for Linearization6 {
    const SCHEME: StageScheme = crate::stages::MIRK6;
    fn solve_fixed_mesh<P: BvpProblem + ?Sized>(
        problem: &P,
        guess: Solution,
        opts: &SolverOptions,
    ) -> Result<(Solution, Self), BvpError> {
        solve_fixed_mesh_linearized(problem, guess, opts)
    }
    fn new<P: BvpProblem + ?Sized>(problem: &P, sol: &Solution) -> Result<Self, BvpError> {
        Linearization6::new(problem, sol)
    }
    fn of_linear_problem<P: BvpProblem + ?Sized>(
        problem: &P,
        zero: &Solution,
    ) -> Result<Self, BvpError> {
        // At Z = 0 of a linear homogeneous problem the slopes and stages are zero: `f` is not
        // evaluated (as `collocation::zero_state`).
        debug_assert!(zero.y.iter().chain(&zero.p).all(|v| *v == 0.0));
        let mut ws = Workspace::default();
        ws.prepare(&zero.x, problem.n_states());
        let st = &mut ws.stages;
        st.f_nodes.fill(0.0);
        for v in st.y.iter_mut().chain(&mut st.f) {
            v.fill(0.0);
        }
        Linearization6::at(problem, zero, ws)
    }
    fn stages(&self) -> &Stages {
        Linearization6::stages(self)
    }
    fn sensitivity<P: BvpProblem + ?Sized, D: DataDerivative + ?Sized>(
        &mut self,
        problem: &P,
        d: &D,
    ) -> Sensitivity {
        Linearization6::sensitivity(self, problem, d)
    }
    fn sensitivity_with_stages<P: BvpProblem + ?Sized, D: DataDerivative + ?Sized>(
        &mut self,
        problem: &P,
        d: &D,
    ) -> (Sensitivity, Stages) {
        Linearization6::sensitivity_with_stages(self, problem, d)
    }
    fn second_derivatives<P: BvpProblem + ?Sized>(&self, problem: &P) -> Option<Vec<f64>> {
        Some(Linearization6::second_derivatives(self, problem))
    }
}

/// Solve the MIRK6 equations on the mesh of `guess` (damped Newton, as [`crate::newton`]),
/// and factor the Newton matrix at the solution. `guess` is typically the 4th-order solution
/// on the same mesh, or a MIRK6 solution interpolated onto a refined one.
pub fn solve_fixed_mesh_linearized<P: BvpProblem + ?Sized>(
    problem: &P,
    guess: Solution,
    opts: &SolverOptions,
) -> Result<(Solution, Linearization6), BvpError> {
    let mut sol = guess;
    let (ws, iters) =
        crate::solver::newton_with::<crate::solver::Mirk6, P>(problem, &mut sol, opts)?;
    sol.newton_iterations = iters;
    sol.max_residual = f64::NAN;
    let lin = Linearization6::at(problem, &sol, ws)?;
    Ok((sol, lin))
}

/// Quintic Hermite interpolation on interval `i` at relative position `t ∈ [0, 1]` from the
/// node values `y`, slopes `f` and second derivatives `ypp` (`n` states per node): the value
/// into `val` for the first `val.len()` states. Its error is `O(h⁶)`, that of the MIRK6
/// node values.
#[allow(clippy::too_many_arguments)]
pub fn quintic_hermite(
    x: &[f64],
    y: &[f64],
    f: &[f64],
    ypp: &[f64],
    n: usize,
    i: usize,
    t: f64,
    val: &mut [f64],
) {
    let h = x[i + 1] - x[i];
    let (t2, t3) = (t * t, t * t * t);
    let (t4, t5) = (t3 * t, t3 * t2);
    let h0 = 1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5;
    let h1 = t - 6.0 * t3 + 8.0 * t4 - 3.0 * t5;
    let h2 = 0.5 * (t2 - 3.0 * t3 + 3.0 * t4 - t5);
    let h3 = 10.0 * t3 - 15.0 * t4 + 6.0 * t5;
    let h4 = -4.0 * t3 + 7.0 * t4 - 3.0 * t5;
    let h5 = 0.5 * (t3 - 2.0 * t4 + t5);
    for (c, v) in val.iter_mut().enumerate() {
        let (a, b) = (i * n + c, (i + 1) * n + c);
        *v = h0 * y[a]
            + h * h1 * f[a]
            + h * h * h2 * ypp[a]
            + h3 * y[b]
            + h * h4 * f[b]
            + h * h * h5 * ypp[b];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::test_problems::{bratu_exact, Bratu, BratuDlambda, Eigen};

    fn uniform(nodes: usize) -> Vec<f64> {
        (0..nodes).map(|i| i as f64 / (nodes - 1) as f64).collect()
    }

    fn solve6<P: BvpProblem>(problem: &P, guess: Solution) -> (Solution, Linearization6) {
        let opts = SolverOptions {
            newton_tol: 1e-13,
            ..Default::default()
        };
        solve_fixed_mesh_linearized(problem, guess, &opts).unwrap()
    }

    /// The error falls 64× per halving of h (Bratu, λ = 1, against the exact solution).
    #[test]
    fn sixth_order_on_bratu() {
        let p = Bratu { lambda: 1.0 };
        let mut errs = vec![];
        for nodes in [5, 9, 17] {
            let x = uniform(nodes);
            let guess = Solution::guess(x.clone(), vec![0.0; 2 * nodes], vec![], 2).unwrap();
            let (sol, _) = solve6(&p, guess);
            let e = (0..nodes)
                .map(|i| (sol.y[2 * i] - bratu_exact(x[i])).abs())
                .fold(0.0, f64::max);
            errs.push(e);
        }
        for w in errs.windows(2) {
            let ratio = w[0] / w[1];
            assert!(
                (55.0..75.0).contains(&ratio),
                "ratio {ratio} errors {errs:?}"
            );
        }
        assert!(errs[2] < 1e-9, "{errs:?}");
    }

    /// An unknown parameter (the eigenvalue π²) converges at 6th order too.
    #[test]
    fn sixth_order_eigenvalue() {
        let mut errs = vec![];
        for nodes in [5, 9, 17] {
            let x = uniform(nodes);
            let y: Vec<f64> = x
                .iter()
                .flat_map(|&s| [(3.0 * s).sin() / 3.0, s.cos()])
                .collect();
            let guess = Solution::guess(x, y, vec![9.0], 2).unwrap();
            let (sol, _) = solve6(&Eigen, guess);
            errs.push((sol.p[0] - std::f64::consts::PI.powi(2)).abs());
        }
        for w in errs.windows(2) {
            let ratio = w[0] / w[1];
            assert!(
                (50.0..80.0).contains(&ratio),
                "ratio {ratio} errors {errs:?}"
            );
        }
    }

    /// The analytic Newton matrix equals central differences of the residual.
    #[test]
    fn jacobian_matches_finite_differences() {
        let x = vec![0.0, 0.3, 0.45, 1.0];
        let y: Vec<f64> = x
            .iter()
            .flat_map(|&s: &f64| [(3.0 * s).sin() / 3.0 + 0.1, s.cos()])
            .collect();
        let p = vec![8.0];
        let size = x.len() * 3;
        let mut ws = Workspace::default();
        let mut r0 = vec![0.0; size];
        residual(&Eigen, &x, &y, &p, &mut ws, &mut r0);
        let a = jacobian(&Eigen, &x, &y, &p, &mut ws);
        let mut worst: f64 = 0.0;
        for col in 0..size {
            let (node, c) = (col / 3, col % 3);
            let mut e = vec![0.0; size];
            e[col] = 1.0;
            // A parameter column perturbs the one parameter (its copies at every node).
            if c == 2 && node > 0 {
                continue;
            }
            let step = 1e-6;
            let eval = |sgn: f64| {
                let (mut yy, mut pp) = (y.clone(), p.clone());
                if c < 2 {
                    yy[node * 2 + c] += sgn * step;
                } else {
                    pp[0] += sgn * step;
                }
                let mut r = vec![0.0; size];
                residual(&Eigen, &x, &yy, &pp, &mut Workspace::default(), &mut r);
                r
            };
            let (rp, rm) = (eval(1.0), eval(-1.0));
            let mut z = vec![0.0; size];
            if c < 2 {
                z[col] = 1.0;
            } else {
                for i in 0..x.len() {
                    z[i * 3 + 2] = 1.0;
                }
            }
            let az = a.mul_vec(&z);
            for r in 0..size {
                // The parameter-continuity rows are not the residual's (it stores p once).
                let fd = (rp[r] - rm[r]) / (2.0 * step);
                if r >= 1 && r < 1 + 3 * (x.len() - 1) && (r - 1) % 3 == 2 {
                    continue;
                }
                worst = worst.max((az[r] - fd).abs());
            }
        }
        assert!(worst < 1e-7, "{worst}");
    }

    /// Sensitivities are the derivatives of the discrete solution (central differences of
    /// solves), and the stage derivatives those of the stages.
    #[test]
    fn sensitivity_is_the_discrete_derivative() {
        let x = uniform(9);
        let guess = |l: f64| {
            let y: Vec<f64> = x
                .iter()
                .flat_map(|&s| [l * s * (1.0 - s) / 2.0, l * (0.5 - s)])
                .collect();
            Solution::guess(x.clone(), y, vec![], 2).unwrap()
        };
        let (sol, mut lin) = solve6(&Bratu { lambda: 1.0 }, guess(1.0));
        let (d, st) = lin.sensitivity_with_stages(&Bratu { lambda: 1.0 }, &BratuDlambda);
        let step = 1e-5;
        let (sp, lp) = solve6(&Bratu { lambda: 1.0 + step }, guess(1.0));
        let (sm, lm) = solve6(&Bratu { lambda: 1.0 - step }, guess(1.0));
        let mut worst: f64 = 0.0;
        for j in 0..sol.y.len() {
            worst = worst.max((d.dy[j] - (sp.y[j] - sm.y[j]) / (2.0 * step)).abs());
        }
        let (stp, stm) = (lp.stages(), lm.stages());
        for r in 0..3 {
            for j in 0..st.y[r].len() {
                worst = worst.max((st.y[r][j] - (stp.y[r][j] - stm.y[r][j]) / (2.0 * step)).abs());
                worst = worst.max((st.f[r][j] - (stp.f[r][j] - stm.f[r][j]) / (2.0 * step)).abs());
            }
        }
        assert!(worst < 1e-8, "{worst}");
    }

    /// `y' = cos s`, `y(0) = 0`: a non-autonomous problem, for `∂f/∂s` by differences.
    struct Cosine;
    impl BvpProblem for Cosine {
        fn n_states(&self) -> usize {
            1
        }
        fn n_params(&self) -> usize {
            0
        }
        fn n_left(&self) -> usize {
            1
        }
        fn rhs(&self, s: f64, _y: &[f64], _p: &[f64], f: &mut [f64]) {
            f[0] = s.cos();
        }
        fn rhs_jacobian(&self, _s: f64, _y: &[f64], _p: &[f64], _j: &mut [f64], _jp: &mut [f64]) {}
        fn bc_left(&self, ya: &[f64], _p: &[f64], g: &mut [f64]) {
            g[0] = ya[0];
        }
        fn bc_left_jacobian(&self, _ya: &[f64], _p: &[f64], gy: &mut [f64], _gp: &mut [f64]) {
            gy[0] = 1.0;
        }
        fn bc_right(&self, _yb: &[f64], _p: &[f64], _g: &mut [f64]) {}
        fn bc_right_jacobian(&self, _yb: &[f64], _p: &[f64], _gy: &mut [f64], _gp: &mut [f64]) {}
    }

    /// Second derivatives include `∂f/∂s` (the trait's central differences by default).
    #[test]
    fn second_derivatives_of_a_non_autonomous_problem() {
        let x = uniform(6);
        let guess =
            Solution::guess(x.clone(), x.iter().map(|s| s.sin()).collect(), vec![], 1).unwrap();
        let (_, lin) = solve6(&Cosine, guess);
        let ypp = lin.second_derivatives(&Cosine);
        for (s, v) in x.iter().zip(&ypp) {
            assert!((v + s.sin()).abs() < 1e-9, "{s}: {v}");
        }
    }

    /// The quintic Hermite interpolant of a MIRK6 solution is 6th-order accurate between nodes.
    #[test]
    fn quintic_interpolant_is_sixth_order() {
        let p = Bratu { lambda: 1.0 };
        let mut errs = vec![];
        for nodes in [5, 9, 17] {
            let x = uniform(nodes);
            let guess = Solution::guess(x.clone(), vec![0.0; 2 * nodes], vec![], 2).unwrap();
            let (sol, lin) = solve6(&p, guess);
            let ypp = lin.second_derivatives(&p);
            let mut v = [0.0];
            let mut e: f64 = 0.0;
            for i in 0..nodes - 1 {
                for t in [0.3, 0.7] {
                    quintic_hermite(&sol.x, &sol.y, &sol.f, &ypp, 2, i, t, &mut v);
                    e = e.max((v[0] - bratu_exact(x[i] + t * (x[i + 1] - x[i]))).abs());
                }
            }
            errs.push(e);
        }
        for w in errs.windows(2) {
            assert!(w[0] / w[1] > 45.0, "{errs:?}");
        }
    }

    /// Bratu with a Jacobian that writes its structural zeros (`dense`) or not, declaring
    /// that it writes every entry either way.
    struct Declared {
        bratu: Bratu,
        dense: bool,
    }
    impl BvpProblem for Declared {
        fn n_states(&self) -> usize {
            2
        }
        fn n_params(&self) -> usize {
            0
        }
        fn n_left(&self) -> usize {
            1
        }
        fn rhs(&self, s: f64, y: &[f64], p: &[f64], f: &mut [f64]) {
            self.bratu.rhs(s, y, p, f);
        }
        fn rhs_jacobian(&self, s: f64, y: &[f64], p: &[f64], j: &mut [f64], jp: &mut [f64]) {
            if self.dense {
                j.fill(0.0);
            }
            self.bratu.rhs_jacobian(s, y, p, j, jp);
        }
        fn jacobian_writes_every_entry(&self) -> bool {
            true
        }
        fn bc_left(&self, ya: &[f64], p: &[f64], g: &mut [f64]) {
            self.bratu.bc_left(ya, p, g);
        }
        fn bc_left_jacobian(&self, ya: &[f64], p: &[f64], gy: &mut [f64], gp: &mut [f64]) {
            self.bratu.bc_left_jacobian(ya, p, gy, gp);
        }
        fn bc_right(&self, yb: &[f64], p: &[f64], g: &mut [f64]) {
            self.bratu.bc_right(yb, p, g);
        }
        fn bc_right_jacobian(&self, yb: &[f64], p: &[f64], gy: &mut [f64], gp: &mut [f64]) {
            self.bratu.bc_right_jacobian(yb, p, gy, gp);
        }
    }

    /// A problem whose Jacobian writes every entry gets unzeroed buffers, and the same
    /// solution, bit for bit, under both schemes; one that only claims to shows in debug
    /// builds, whose buffers arrive NaN-filled (the solve fails).
    #[test]
    fn a_jacobian_that_writes_every_entry_gets_unzeroed_buffers() {
        let x = uniform(9);
        let guess = || Solution::guess(x.clone(), vec![0.0; 18], vec![], 2).unwrap();
        let opts = SolverOptions::default();
        let bratu = || Bratu { lambda: 1.0 };
        let dense = Declared {
            bratu: bratu(),
            dense: true,
        };
        let (a, _) = solve6(&bratu(), guess());
        let (b, _) = solve6(&dense, guess());
        assert_eq!(a.y, b.y);
        let a = crate::solver::solve_fixed_mesh(&bratu(), guess(), &opts).unwrap();
        let b = crate::solver::solve_fixed_mesh(&dense, guess(), &opts).unwrap();
        assert_eq!(a.y, b.y);
        if cfg!(debug_assertions) {
            let sparse = Declared {
                bratu: bratu(),
                dense: false,
            };
            assert!(solve_fixed_mesh_linearized(&sparse, guess(), &opts).is_err());
            assert!(crate::solver::solve_fixed_mesh(&sparse, guess(), &opts).is_err());
        }
    }
}
