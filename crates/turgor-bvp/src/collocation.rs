//! Three-stage Lobatto IIIA collocation (4th order, C¹ cubic Hermite interpolant): the
//! discretisation of MATLAB's `bvp4c` and scipy's `solve_bvp`.
//!
//! On each interval `[s_i, s_{i+1}]`, `h = s_{i+1} − s_i`, the collocation residual is
//!
//! ```text
//!   y_mid = (y_i + y_{i+1})/2 − h/8 (f_{i+1} − f_i)
//!   r_i   = y_{i+1} − y_i − h/6 (f_i + 4 f(s_mid, y_mid) + f_{i+1})
//! ```
//!
//! The unknown parameters are carried as constant states (`p_{i+1} − p_i = 0` rows), so that the
//! Newton matrix is almost block diagonal with block size `m = n + k` ([`crate::abd`]).

use crate::abd::AbdMatrix;
use crate::pool;
use crate::problem::{BvpProblem, DataDerivative};
use crate::stages::Stages;

/// Scratch buffers for one mesh; reused across Newton iterations (no allocation in the loop).
#[derive(Debug, Default, Clone)]
pub struct Workspace {
    /// `f` at the nodes, N×n.
    pub f: Vec<f64>,
    /// The interval midpoints, N−1.
    pub xmid: Vec<f64>,
    /// `y` at the interval midpoints, (N−1)×n.
    pub ymid: Vec<f64>,
    /// `f` at the interval midpoints, (N−1)×n.
    pub fmid: Vec<f64>,
    jy_node: Vec<f64>,
    jp_node: Vec<f64>,
    /// `∂f/∂y` at every interval midpoint, (N−1)×n×n, from the last [`jacobian`].
    jy_mid: Vec<f64>,
    /// `∂f/∂p` at every interval midpoint, (N−1)×n×k.
    jp_mid: Vec<f64>,
    /// Whether `jy_mid`/`jp_mid` belong to the current point (set by [`jacobian`], cleared by
    /// [`residual`]).
    mid_jacobians_valid: bool,
    /// A Newton matrix of the current mesh's shape, handed back by [`Workspace::recycle`]: its
    /// structural zeros stay zero, so the next [`jacobian`] need not clear it.
    spare: Option<AbdMatrix>,
    tmp: Vec<f64>,
}

impl Drop for Workspace {
    fn drop(&mut self) {
        for v in [
            &mut self.f,
            &mut self.xmid,
            &mut self.ymid,
            &mut self.fmid,
            &mut self.jy_node,
            &mut self.jp_node,
            &mut self.jy_mid,
            &mut self.jp_mid,
            &mut self.tmp,
        ] {
            pool::give(v);
        }
    }
}

impl Workspace {
    /// Give a Newton matrix back for reuse by the next [`jacobian`] on the same mesh.
    pub fn recycle(&mut self, a: AbdMatrix) {
        self.spare = Some(a);
    }

    fn ensure(&mut self, nodes: usize, n: usize, k: usize) {
        pool::resize(&mut self.f, nodes * n);
        pool::resize(&mut self.xmid, nodes - 1);
        pool::resize(&mut self.ymid, (nodes - 1) * n);
        pool::resize(&mut self.fmid, (nodes - 1) * n);
        pool::resize(&mut self.jy_node, nodes * n * n);
        pool::resize(&mut self.jp_node, nodes * n * k);
        pool::resize(&mut self.jy_mid, (nodes - 1) * n * n);
        pool::resize(&mut self.jp_mid, (nodes - 1) * n * k);
        // The interval products (≤ 3 n × max(n, k)) and the boundary rows ((n + k)²).
        pool::resize(
            &mut self.tmp,
            (4 * n * n.max(k).max(1)).max((n + k) * (n + k)),
        );
    }
}

/// Fill `ws` as [`residual`] would at `Z = 0` for a homogeneous linear problem
/// (`f(s, 0, 0) = 0`): zero slopes and stages, without evaluating `f`.
pub fn zero_state<P: BvpProblem + ?Sized>(problem: &P, x: &[f64], ws: &mut Workspace) {
    let n = problem.n_states();
    let nodes = x.len();
    ws.ensure(nodes, n, problem.n_params());
    ws.f.fill(0.0);
    ws.ymid.fill(0.0);
    ws.fmid.fill(0.0);
    for i in 0..nodes - 1 {
        ws.xmid[i] = x[i] + 0.5 * (x[i + 1] - x[i]);
    }
    ws.mid_jacobians_valid = false;
}

/// The Lobatto IIIA stage value at the midpoint of an interval of length `h`,
/// `y_m = (y_i + y_{i+1})/2 − h/8 (f_{i+1} − f_i)`, into `out`. It is linear, so given the
/// derivatives of `y` and `f` it gives the stage's derivative.
#[inline]
pub fn stage_value(h: f64, yi: &[f64], yj: &[f64], fi: &[f64], fj: &[f64], out: &mut [f64]) {
    for (c, o) in out.iter_mut().enumerate() {
        *o = 0.5 * (yi[c] + yj[c]) - 0.125 * h * (fj[c] - fi[c]);
    }
}

/// Size of the residual / unknown vector for `nodes` mesh nodes.
pub fn system_size<P: BvpProblem + ?Sized>(problem: &P, nodes: usize) -> usize {
    nodes * (problem.n_states() + problem.n_params())
}

/// Evaluate the collocation residual in ABD row order (left BCs, then per interval `n`
/// collocation rows and `k` zero parameter rows, then right BCs). Fills `ws.f`, `ws.xmid`,
/// `ws.ymid`, `ws.fmid`. Returns `false` if any value is not finite.
pub fn residual<P: BvpProblem + ?Sized>(
    problem: &P,
    x: &[f64],
    y: &[f64],
    p: &[f64],
    ws: &mut Workspace,
    out: &mut [f64],
) -> bool {
    let n = problem.n_states();
    let k = problem.n_params();
    let m = n + k;
    let na = problem.n_left();
    let nodes = x.len();
    ws.ensure(nodes, n, k);
    problem.rhs_batch(x, y, p, &mut ws.f);
    for i in 0..nodes - 1 {
        let h = x[i + 1] - x[i];
        let yi = &y[i * n..(i + 1) * n];
        let yj = &y[(i + 1) * n..(i + 2) * n];
        let fi = &ws.f[i * n..(i + 1) * n];
        let fj = &ws.f[(i + 1) * n..(i + 2) * n];
        stage_value(h, yi, yj, fi, fj, &mut ws.ymid[i * n..(i + 1) * n]);
        ws.xmid[i] = x[i] + 0.5 * h;
    }
    problem.rhs_batch(&ws.xmid, &ws.ymid, p, &mut ws.fmid);
    problem.bc_left(&y[..n], p, &mut out[..na]);
    for i in 0..nodes - 1 {
        let h = x[i + 1] - x[i];
        let yi = &y[i * n..(i + 1) * n];
        let yj = &y[(i + 1) * n..(i + 2) * n];
        let fi = &ws.f[i * n..(i + 1) * n];
        let fj = &ws.f[(i + 1) * n..(i + 2) * n];
        let fm = &ws.fmid[i * n..(i + 1) * n];
        let r = &mut out[na + i * m..na + i * m + m];
        for c in 0..n {
            r[c] = yj[c] - yi[c] - h / 6.0 * (fi[c] + 4.0 * fm[c] + fj[c]);
        }
        r[n..].fill(0.0);
    }
    let off = na + (nodes - 1) * m;
    problem.bc_right(&y[(nodes - 1) * n..], p, &mut out[off..]);
    out.iter().all(|v| v.is_finite())
}

/// Assemble the Newton matrix at `(y, p)`. Requires `ws.f`, `ws.xmid`, `ws.ymid` from
/// [`residual`] at the same point.
pub fn jacobian<P: BvpProblem + ?Sized>(
    problem: &P,
    x: &[f64],
    y: &[f64],
    p: &[f64],
    ws: &mut Workspace,
) -> AbdMatrix {
    let n = problem.n_states();
    let k = problem.n_params();
    let m = n + k;
    let na = problem.n_left();
    let nodes = x.len();
    ws.ensure(nodes, n, k);
    // Every entry, structural zeros included, is written below (the matrix's buffers may be
    // a recycled matrix's or pooled).
    let mut a = match ws.spare.take() {
        Some(a) if a.has_shape(m, na, nodes) => a,
        _ => AbdMatrix::uninit(m, na, nodes),
    };

    boundary_rows(problem, y, p, &mut ws.tmp, &mut a);

    crate::problem::clear_jacobian(problem, &mut ws.jy_node);
    ws.jp_node.fill(0.0);
    problem.rhs_jacobian_batch(x, y, p, &mut ws.jy_node, &mut ws.jp_node);
    mid_jacobians(problem, p, ws);

    match (n, k) {
        (4, 2) => interval_blocks(Fixed::<4, 2>, x, ws, &mut a),
        (4, 1) => interval_blocks(Fixed::<4, 1>, x, ws, &mut a),
        (8, 3) => interval_blocks(Fixed::<8, 3>, x, ws, &mut a),
        (6, 0) => interval_blocks(Fixed::<6, 0>, x, ws, &mut a),
        _ => interval_blocks(Dynamic { n, k }, x, ws, &mut a),
    }
    a
}

/// The boundary rows of a Newton matrix (any scheme's: they do not depend on it), with
/// `scratch` (room for `(n + k)²` entries) for the problem's Jacobians.
pub(crate) fn boundary_rows<P: BvpProblem + ?Sized>(
    problem: &P,
    y: &[f64],
    p: &[f64],
    scratch: &mut [f64],
    a: &mut AbdMatrix,
) {
    let (n, k) = (problem.n_states(), problem.n_params());
    let m = n + k;
    let na = problem.n_left();
    let nodes = y.len() / n;
    for (rows, at_left) in [(na, true), (m - na, false)] {
        let (gy, rest) = scratch.split_at_mut(m * n);
        let (gy, gp) = (&mut gy[..rows * n], &mut rest[..rows * k]);
        gy.fill(0.0);
        gp.fill(0.0);
        let target = if at_left {
            problem.bc_left_jacobian(&y[..n], p, gy, gp);
            &mut a.top
        } else {
            problem.bc_right_jacobian(&y[(nodes - 1) * n..], p, gy, gp);
            &mut a.bot
        };
        for r in 0..rows {
            target[r * m..r * m + n].copy_from_slice(&gy[r * n..(r + 1) * n]);
            target[r * m + n..(r + 1) * m].copy_from_slice(&gp[r * k..(r + 1) * k]);
        }
    }
}

/// The state and parameter counts of a kernel: known at compile time for the shapes turgor
/// uses (the compiler then unrolls the short loops of the one body), at run time otherwise.
pub(crate) trait Shape: Copy {
    fn n(self) -> usize;
    fn k(self) -> usize;
}

#[derive(Clone, Copy)]
pub(crate) struct Fixed<const N: usize, const K: usize>;

impl<const N: usize, const K: usize> Shape for Fixed<N, K> {
    #[inline(always)]
    fn n(self) -> usize {
        N
    }
    #[inline(always)]
    fn k(self) -> usize {
        K
    }
}

#[derive(Clone, Copy)]
pub(crate) struct Dynamic {
    pub(crate) n: usize,
    pub(crate) k: usize,
}

impl Shape for Dynamic {
    fn n(self) -> usize {
        self.n
    }
    fn k(self) -> usize {
        self.k
    }
}

/// The interval blocks `[A_i | B_i]` of the Newton matrix from the node and midpoint
/// Jacobians in `ws`: `dy_m/dy_i = I/2 + h/8 J_i`, `dy_m/dy_{i+1} = I/2 − h/8 J_{i+1}`,
/// `dy_m/dp = −h/8 (F_p,i+1 − F_p,i)`.
#[inline(always)]
fn interval_blocks<S: Shape>(shape: S, x: &[f64], ws: &Workspace, a: &mut AbdMatrix) {
    let (n, k) = (shape.n(), shape.k());
    let m = n + k;
    let nodes = x.len();
    // Scratch for the products: on the stack for the small blocks of every problem here.
    let (mut stack_l, mut stack_r, mut stack_p) = ([0.0; 64], [0.0; 64], [0.0; 32]);
    let mut heap = Vec::new();
    let (t_left, t_right, t_p): (&mut [f64], &mut [f64], &mut [f64]) = if n * n <= 64 && n * k <= 32
    {
        (
            &mut stack_l[..n * n],
            &mut stack_r[..n * n],
            &mut stack_p[..n * k],
        )
    } else {
        heap.resize(2 * n * n + n * k, 0.0);
        let (l, rest) = heap.split_at_mut(n * n);
        let (r, p) = rest.split_at_mut(n * n);
        (l, r, p)
    };
    for i in 0..nodes - 1 {
        let h = x[i + 1] - x[i];
        let ji = &ws.jy_node[i * n * n..(i + 1) * n * n];
        let jj = &ws.jy_node[(i + 1) * n * n..(i + 2) * n * n];
        let pi = &ws.jp_node[i * n * k..(i + 1) * n * k];
        let pj = &ws.jp_node[(i + 1) * n * k..(i + 2) * n * k];
        let jm = &ws.jy_mid[i * n * n..(i + 1) * n * n];
        let pm = &ws.jp_mid[i * n * k..(i + 1) * n * k];
        // t_left = Jm (I/2 + h/8 Ji), t_right = Jm (I/2 − h/8 Jj), t_p = Jm dym_dp
        // Row-oriented, skipping zero entries of Jm (Jacobians of coupled subsystems are
        // block-sparse), with contiguous inner loops.
        for r in 0..n {
            let tl = &mut t_left[r * n..(r + 1) * n];
            let tr = &mut t_right[r * n..(r + 1) * n];
            for c in 0..n {
                tl[c] = 0.5 * jm[r * n + c];
                tr[c] = tl[c];
            }
            for l in 0..n {
                let v = 0.125 * h * jm[r * n + l];
                if v != 0.0 {
                    let (ri, rj) = (&ji[l * n..(l + 1) * n], &jj[l * n..(l + 1) * n]);
                    for c in 0..n {
                        tl[c] += v * ri[c];
                        tr[c] -= v * rj[c];
                    }
                }
            }
            for c in 0..k {
                let mut s = 0.0;
                for l in 0..n {
                    s += jm[r * n + l] * (-0.125 * h) * (pj[l * k + c] - pi[l * k + c]);
                }
                t_p[r * k + c] = s;
            }
        }
        let blk = a.block_mut(i);
        let w = 2 * m;
        let c6 = h / 6.0;
        for r in 0..n {
            for c in 0..n {
                blk[r * w + c] = -c6 * (ji[r * n + c] + 4.0 * t_left[r * n + c]);
                blk[r * w + m + c] = -c6 * (jj[r * n + c] + 4.0 * t_right[r * n + c]);
            }
            blk[r * w + r] -= 1.0;
            blk[r * w + m + r] += 1.0;
            for c in 0..k {
                blk[r * w + n + c] =
                    -c6 * (pi[r * k + c] + 4.0 * (pm[r * k + c] + t_p[r * k + c]) + pj[r * k + c]);
                blk[r * w + m + n + c] = 0.0;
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

/// `∂f/∂y`, `∂f/∂p` at the interval midpoints of the last [`residual`] into `ws`.
fn mid_jacobians<P: BvpProblem + ?Sized>(problem: &P, p: &[f64], ws: &mut Workspace) {
    crate::problem::clear_jacobian(problem, &mut ws.jy_mid);
    ws.jp_mid.fill(0.0);
    problem.rhs_jacobian_batch(&ws.xmid, &ws.ymid, p, &mut ws.jy_mid, &mut ws.jp_mid);
    ws.mid_jacobians_valid = true;
}

/// Make sure `ws` holds `∂f/∂y` at the interval midpoints of the current point (computed by
/// [`jacobian`], else evaluated here). Requires `ws.xmid`, `ws.ymid` from [`residual`].
pub(crate) fn ensure_mid_jacobians<P: BvpProblem + ?Sized>(
    problem: &P,
    p: &[f64],
    ws: &mut Workspace,
) {
    let (n, nodes) = (problem.n_states(), ws.xmid.len() + 1);
    if !(ws.mid_jacobians_valid && ws.jy_mid.len() == (nodes - 1) * n * n) {
        mid_jacobians(problem, p, ws);
    }
}

/// The interval rows of `∂F/∂q` for a datum whose `∂f/∂q` is `fq` at the nodes and `fq_mid`
/// at the interval midpoints: `−h/6 (fq_i + 4 (fq_m + J_m ∂y_m/∂q) + fq_{i+1})` with
/// `∂y_m/∂q = −h/8 (fq_{i+1} − fq_i)`, written into the interval rows of `out` (ABD order,
/// block size `m`, `na` left rows; the `m − n` parameter rows of each block untouched).
/// `ws` must hold the midpoint Jacobians ([`ensure_mid_jacobians`]).
#[allow(clippy::too_many_arguments)]
pub(crate) fn interval_data_rows(
    n: usize,
    m: usize,
    na: usize,
    x: &[f64],
    ws: &Workspace,
    fq: &[f64],
    fq_mid: &[f64],
    out: &mut [f64],
) {
    for i in 0..x.len() - 1 {
        let h = x[i + 1] - x[i];
        let jm = &ws.jy_mid[i * n * n..(i + 1) * n * n];
        let fqm = &fq_mid[i * n..(i + 1) * n];
        let fi = &fq[i * n..(i + 1) * n];
        let fj = &fq[(i + 1) * n..(i + 2) * n];
        let r = &mut out[na + i * m..na + i * m + n];
        for row in 0..n {
            // d ym/dq = −h/8 (fq_j − fq_i)
            let mut jm_dym = 0.0;
            for l in 0..n {
                jm_dym += jm[row * n + l] * (-0.125 * h) * (fj[l] - fi[l]);
            }
            r[row] = -h / 6.0 * (fi[row] + 4.0 * (fqm[row] + jm_dym) + fj[row]);
        }
    }
}

/// `∂F/∂q` of the collocation system (in ABD row order), with the `∂f/∂q` it was built from.
#[derive(Debug, Clone, PartialEq)]
pub struct DataTerms {
    /// `∂F/∂q`, ABD row order (empty once a sensitivity solve has consumed it).
    pub rows: Vec<f64>,
    /// `∂f/∂q` at the nodes, node-major.
    pub at_nodes: Vec<f64>,
    /// `∂f/∂q` at the interval midpoints (stage values), interval-major.
    pub at_midpoints: Vec<f64>,
}

/// `∂F/∂q` of the collocation system with respect to one datum `q`.
/// Requires `ws.xmid`, `ws.ymid` from [`residual`] at the same point.
pub fn data_derivative<P: BvpProblem + ?Sized, D: DataDerivative + ?Sized>(
    problem: &P,
    d: &D,
    x: &[f64],
    y: &[f64],
    p: &[f64],
    ws: &mut Workspace,
) -> DataTerms {
    let (rows, at_nodes, mut at_stages) =
        crate::solver::data_terms::<crate::solver::Lobatto4, P, D>(problem, d, x, y, p, ws);
    DataTerms {
        rows,
        at_nodes,
        at_midpoints: at_stages.swap_remove(0),
    }
}

/// The derivative, along a solution derivative `(dy, dp)` with respect to a datum `q`, of the
/// discrete solution's slopes and stages: `df_i = J_i dy_i + J_p,i dp + ∂f/∂q` at the nodes,
/// the stage value `dy_m = (dy_i + dy_{i+1})/2 − h/8 (df_{i+1} − df_i)` and
/// `df_m = J_m dy_m + J_p,m dp + ∂f/∂q` at the midpoints (`terms` from [`data_derivative`];
/// `ws` from the [`jacobian`] at the same point).
pub fn stage_derivatives(
    x: &[f64],
    n: usize,
    k: usize,
    dy: &[f64],
    dp: &[f64],
    terms: &DataTerms,
    ws: &Workspace,
) -> Stages {
    match (n, k) {
        (4, 2) => stage_derivatives_of(Fixed::<4, 2>, x, dy, dp, terms, ws),
        (8, 3) => stage_derivatives_of(Fixed::<8, 3>, x, dy, dp, terms, ws),
        (6, 0) => stage_derivatives_of(Fixed::<6, 0>, x, dy, dp, terms, ws),
        _ => stage_derivatives_of(Dynamic { n, k }, x, dy, dp, terms, ws),
    }
}

#[inline(always)]
fn stage_derivatives_of<S: Shape>(
    shape: S,
    x: &[f64],
    dy: &[f64],
    dp: &[f64],
    terms: &DataTerms,
    ws: &Workspace,
) -> Stages {
    let (n, k) = (shape.n(), shape.k());
    let nodes = x.len();
    let tangent = |jy: &[f64], jp: &[f64], dy: &[f64], fq: &[f64], out: &mut [f64]| {
        for (r, o) in out.iter_mut().enumerate() {
            let mut s = fq[r];
            for (a, b) in jy[r * n..(r + 1) * n].iter().zip(dy) {
                s += a * b;
            }
            for (a, b) in jp[r * k..(r + 1) * k].iter().zip(dp) {
                s += a * b;
            }
            *o = s;
        }
    };
    let mut df = vec![0.0; nodes * n];
    for i in 0..nodes {
        let (a, b) = (i * n, (i + 1) * n);
        tangent(
            &ws.jy_node[a * n..b * n],
            &ws.jp_node[i * n * k..(i + 1) * n * k],
            &dy[a..b],
            &terms.at_nodes[a..b],
            &mut df[a..b],
        );
    }
    let mut dym = vec![0.0; (nodes - 1) * n];
    let mut dfm = vec![0.0; (nodes - 1) * n];
    for i in 0..nodes - 1 {
        let h = x[i + 1] - x[i];
        let (a, b, e) = (i * n, (i + 1) * n, (i + 2) * n);
        stage_value(
            h,
            &dy[a..b],
            &dy[b..e],
            &df[a..b],
            &df[b..e],
            &mut dym[a..b],
        );
        tangent(
            &ws.jy_mid[a * n..b * n],
            &ws.jp_mid[i * n * k..(i + 1) * n * k],
            &dym[a..b],
            &terms.at_midpoints[a..b],
            &mut dfm[a..b],
        );
    }
    Stages {
        f_nodes: df,
        y: vec![dym],
        f: vec![dfm],
    }
}

/// Cubic Hermite interpolation of `(y, f)` (`n` states per node) on interval `i` at relative
/// position `t ∈ [0, 1]`: writes the value into `val` and the derivative into `der`, for the
/// first `val.len()` (≤ `n`) states.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn hermite(
    x: &[f64],
    y: &[f64],
    f: &[f64],
    n: usize,
    i: usize,
    t: f64,
    val: &mut [f64],
    der: &mut [f64],
) {
    let h = x[i + 1] - x[i];
    let t2 = t * t;
    let t3 = t2 * t;
    let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
    let h10 = t3 - 2.0 * t2 + t;
    let h01 = -2.0 * t3 + 3.0 * t2;
    let h11 = t3 - t2;
    let d00 = (6.0 * t2 - 6.0 * t) / h;
    let d10 = 3.0 * t2 - 4.0 * t + 1.0;
    let d11 = 3.0 * t2 - 2.0 * t;
    let used = val.len();
    debug_assert!(used <= n && der.len() >= used);
    for c in 0..used {
        let yi = y[i * n + c];
        let yj = y[(i + 1) * n + c];
        let fi = f[i * n + c];
        let fj = f[(i + 1) * n + c];
        val[c] = h00 * yi + h10 * h * fi + h01 * yj + h11 * h * fj;
        der[c] = d00 * (yi - yj) + d10 * fi + d11 * fj;
    }
}

/// RMS of the relative ODE residual `(S' − f(s, S)) / (1 + |f|)` of the cubic interpolant on
/// each interval, by 5-point Lobatto quadrature (as scipy's `solve_bvp`). `colres` holds the
/// collocation residual from [`residual`] (ABD row order) at the same point.
pub fn rms_residuals<P: BvpProblem + ?Sized>(
    problem: &P,
    x: &[f64],
    y: &[f64],
    p: &[f64],
    ws: &Workspace,
    colres: &[f64],
) -> Vec<f64> {
    let n = problem.n_states();
    let m = n + problem.n_params();
    let na = problem.n_left();
    let nodes = x.len();
    let mut out = Vec::with_capacity(nodes - 1);
    // The interpolant and its derivative at the two interior Lobatto points of every interval.
    let s = 0.5 * (3.0f64 / 7.0).sqrt();
    let npts = 2 * (nodes - 1);
    let mut pts = Vec::with_capacity(npts);
    let mut v = vec![0.0; npts * n];
    let mut d = vec![0.0; npts * n];
    for i in 0..nodes - 1 {
        let h = x[i + 1] - x[i];
        for (j, t) in [0.5 - s, 0.5 + s].into_iter().enumerate() {
            let q = (2 * i + j) * n;
            hermite(x, y, &ws.f, n, i, t, &mut v[q..q + n], &mut d[q..q + n]);
            pts.push(x[i] + t * h);
        }
    }
    let mut fv = vec![0.0; npts * n];
    problem.rhs_batch(&pts, &v, p, &mut fv);
    for i in 0..nodes - 1 {
        let h = x[i + 1] - x[i];
        let mut rmid = 0.0;
        for c in 0..n {
            let r = 1.5 * colres[na + i * m + c] / h / (1.0 + ws.fmid[i * n + c].abs());
            rmid += r * r;
        }
        let mut rs = [0.0; 2];
        for (j, r2) in rs.iter_mut().enumerate() {
            let q = (2 * i + j) * n;
            for c in 0..n {
                let r = (d[q + c] - fv[q + c]) / (1.0 + fv[q + c].abs());
                *r2 += r * r;
            }
        }
        out.push((0.5 * (32.0 / 45.0 * rmid + 49.0 / 90.0 * (rs[0] + rs[1]))).sqrt());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compiled_shapes_give_bitwise_the_run_time_blocks() {
        // Random node and midpoint Jacobians (with zeros, as in block-sparse problems).
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut rng = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let v = (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            if v.abs() < 0.1 {
                0.0
            } else {
                v
            }
        };
        for (n, k) in [(4, 2), (4, 1), (8, 3), (6, 0)] {
            let nodes = 7;
            let x: Vec<f64> = (0..nodes).map(|i| (i as f64 / 6.0).powf(1.2)).collect();
            let mut ws = Workspace::default();
            ws.ensure(nodes, n, k);
            for v in [
                &mut ws.jy_node,
                &mut ws.jp_node,
                &mut ws.jy_mid,
                &mut ws.jp_mid,
            ] {
                v.iter_mut().for_each(|e| *e = rng());
            }
            let na = (n + k) / 2;
            let (mut fixed, mut run_time) = (
                AbdMatrix::zeros(n + k, na, nodes),
                AbdMatrix::zeros(n + k, na, nodes),
            );
            match (n, k) {
                (4, 2) => interval_blocks(Fixed::<4, 2>, &x, &ws, &mut fixed),
                (4, 1) => interval_blocks(Fixed::<4, 1>, &x, &ws, &mut fixed),
                (6, 0) => interval_blocks(Fixed::<6, 0>, &x, &ws, &mut fixed),
                _ => interval_blocks(Fixed::<8, 3>, &x, &ws, &mut fixed),
            }
            interval_blocks(Dynamic { n, k }, &x, &ws, &mut run_time);
            let bits = |a: &AbdMatrix| a.blocks.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&fixed), bits(&run_time), "n = {n}, k = {k}");
        }
    }
}
