//! Multi-segment boundary-value problems: several two-point problems (segments), each on its
//! own interval and its own adaptive mesh, coupled through **global unknowns** and
//! **coupling equations** — a network of rods joined at junctions, a piecewise-defined
//! problem, a chain of cells.
//!
//! ```text
//!   segment k:   y_k' = f_k(s, y_k, g_k),   g_a,k(y_k(a_k), g_k) = 0,   g_b,k(y_k(b_k), g_k) = 0
//!   coupling:    G(y_1(a_1), y_1(b_1), …, y_K(a_K), y_K(b_K), g) = 0      (one row per global)
//! ```
//!
//! Each segment has as many boundary rows as states (`n_left` at its left end, the rest at its
//! right end) and depends on the globals `g` only through a few of them, `g_k` (its
//! [`MultiSegmentProblem::segment_globals`]): for fixed globals every segment is a well-posed
//! two-point problem of its own. The coupling equations close the system on the globals.
//!
//! **Linear algebra.** Each segment is discretized by the 3-stage Lobatto IIIA collocation of
//! [`crate::collocation`] (with its almost-block-diagonal Newton matrix `A_k`, factored in
//! `O(nodes)` by [`crate::abd`]). A Newton step condenses every segment onto its globals:
//! `δy_k = δ⁰_k + X_k δg_k` with `δ⁰_k = −A_k⁻¹ F_k` and `X_k = −A_k⁻¹ ∂F_k/∂g_k` (one solve per
//! local global); the coupling equations, linearised in the segments' end values, then become
//! a system for `δg` alone, `S δg = −G − J_e δ⁰_end`, `S = J_g + J_e X_end`. When every coupling
//! row and every segment touch globals that are close in the problem's ordering (a chain: each
//! junction touches its neighbours), `S` is banded and is factored by [`crate::banded`]: the
//! cost of a Newton step is linear in the total number of nodes and in the number of segments.
//!
//! Newton's method is damped with Deuflhard's natural monotonicity test, as for one segment
//! ([`crate::solver`]), and continues with chord steps on the same factorization while they
//! contract fast; the mesh of each segment is refined where its residual exceeds the
//! tolerance (scipy's rule). A continuation's corrector gives up as soon as its Newton
//! corrections stop shrinking (`crate::newton::Persistence::Corrector`): the continuation then
//! retries a shorter step, which costs less than damped iterations to the budget. Exact derivatives with respect to the problem's data use the same
//! factorization ([`MultiLinearization::sensitivity`]).

use crate::abd::AbdLu;
use crate::banded::{BandLu, BandMatrix};
use crate::collocation;
use crate::continuation::{
    defect_ratio, follow, path_defect_terms, ContinuationError, ContinuationOptions, Path,
};
use crate::error::BvpError;
use crate::newton::{damped_newton, rescale_weights, NewtonSystem, Persistence};
use crate::problem::{BvpProblem, DataDerivative};
use crate::solver::{Lobatto4, Scheme, Sensitivity, Solution, SolverOptions};
use crate::stages::Stages;

/// A multi-segment problem (module documentation). Matrices are dense, row-major, per point
/// for the right-hand sides; `g` arguments of segment methods are the segment's **local**
/// globals (the values of [`Self::segment_globals`], in that order).
pub trait MultiSegmentProblem {
    /// Number of segments.
    fn n_segments(&self) -> usize;
    /// Number of states of segment `seg`.
    fn n_states(&self, seg: usize) -> usize;
    /// Number of boundary rows of segment `seg` at its left end (the other
    /// `n_states − n_left` are at its right end).
    fn n_left(&self, seg: usize) -> usize;
    /// Number of global unknowns (= number of coupling rows).
    fn n_globals(&self) -> usize;
    /// The globals segment `seg`'s equations depend on (indices into the global vector).
    fn segment_globals(&self, seg: usize) -> &[usize];

    /// `f` of segment `seg` at the points `s` (`n` entries of `y` and `f` per point).
    fn rhs_batch(&self, seg: usize, s: &[f64], y: &[f64], g: &[f64], f: &mut [f64]);
    /// `∂f/∂y` (n × n per point, arriving zeroed unless
    /// [`Self::jacobian_writes_every_entry`]).
    fn rhs_jacobian_batch(&self, seg: usize, s: &[f64], y: &[f64], g: &[f64], dfdy: &mut [f64]);
    /// Whether [`Self::rhs_jacobian_batch`] of segment `seg` writes every entry of `dfdy`
    /// ([`crate::BvpProblem::jacobian_writes_every_entry`]).
    fn jacobian_writes_every_entry(&self, _seg: usize) -> bool {
        false
    }
    /// Whether `f` of segment `seg` depends on its globals at all (if not, no
    /// [`Self::rhs_globals_batch`] is evaluated).
    fn rhs_depends_on_globals(&self, _seg: usize) -> bool {
        true
    }
    /// `∂f/∂g_local` (n × q per point, arriving zeroed).
    fn rhs_globals_batch(&self, seg: usize, s: &[f64], y: &[f64], g: &[f64], dfdg: &mut [f64]);
    /// `∂f/∂s` of segment `seg` at `(s, y)` (n entries), for the second derivatives of the
    /// 6th-order interpolant ([`MultiLinearization::second_derivatives`]). The default takes
    /// central differences (relative error ~1e-10); override it when `f` does not depend on
    /// `s` (return zeros) or the derivative is known.
    fn rhs_ds(&self, seg: usize, s: f64, y: &[f64], g: &[f64], out: &mut [f64]) {
        let h = 1e-5 * (1.0 + s.abs());
        let mut fm = vec![0.0; out.len()];
        self.rhs_batch(seg, &[s + h], y, g, out);
        self.rhs_batch(seg, &[s - h], y, g, &mut fm);
        for (o, m) in out.iter_mut().zip(&fm) {
            *o = (*o - m) / (2.0 * h);
        }
    }

    /// Left boundary rows of segment `seg`.
    fn bc_left(&self, seg: usize, ya: &[f64], g: &[f64], out: &mut [f64]);
    /// Their Jacobians `∂/∂y(a)` (n_left × n) and `∂/∂g_local` (n_left × q), arriving zeroed.
    fn bc_left_jacobian(
        &self,
        seg: usize,
        ya: &[f64],
        g: &[f64],
        dgdy: &mut [f64],
        dgdg: &mut [f64],
    );
    /// Right boundary rows of segment `seg`.
    fn bc_right(&self, seg: usize, yb: &[f64], g: &[f64], out: &mut [f64]);
    /// Their Jacobians, arriving zeroed.
    fn bc_right_jacobian(
        &self,
        seg: usize,
        yb: &[f64],
        g: &[f64],
        dgdy: &mut [f64],
        dgdg: &mut [f64],
    );

    /// The magnitudes the Newton norm measures corrections against: on entry `max |y_c|` per
    /// state of each segment and `|g_i|` per global (the weights are `1/(1 + scale)`); a
    /// problem whose components are coordinates of one vector (positions along a chain, whose
    /// height may be zero while its length is large) may replace them by a common scale.
    fn scales(&self, _sol: &MultiSolution, _segments: &mut [Vec<f64>], _globals: &mut [f64]) {}

    /// The weights of every segment's states and of the globals in the inner product of a
    /// continuation through folds ([`crate::multiseg_arc`]), arriving as ones (the default:
    /// the plain sum of squares). The inner product parametrizes the branch by arclength; a
    /// problem whose unknowns differ in what they say about the state (positions measured
    /// from a neighbour rather than from a fixed origin) may weigh them.
    fn arclength_weights(&self, _states: &mut [Vec<f64>], _globals: &mut [f64]) {}

    /// The coupling rows (`n_globals` of them) at the segments' end values and all globals.
    fn coupling(&self, ends: &Ends, g: &[f64], out: &mut [f64]);
    /// Their Jacobian, as sparse entries added to `jac`.
    fn coupling_jacobian(&self, ends: &Ends, g: &[f64], jac: &mut CouplingJacobian);
}

/// The derivative of a multi-segment problem with respect to one of its data (a load), for
/// continuation tangents and exact sensitivities.
pub trait MultiSegmentDerivative {
    /// `∂f/∂q` of segment `seg` at the points `s` (n per point, arriving zeroed).
    fn rhs_dq_batch(&self, seg: usize, s: &[f64], y: &[f64], g: &[f64], out: &mut [f64]);
    /// `∂/∂q` of the left boundary rows of segment `seg` (arriving zeroed).
    fn bc_left_dq(&self, seg: usize, ya: &[f64], g: &[f64], out: &mut [f64]);
    /// `∂/∂q` of the right boundary rows (arriving zeroed).
    fn bc_right_dq(&self, seg: usize, yb: &[f64], g: &[f64], out: &mut [f64]);
    /// `∂/∂q` of the coupling rows (arriving zeroed).
    fn coupling_dq(&self, ends: &Ends, g: &[f64], out: &mut [f64]);
}

/// The end values of every segment, for the coupling equations.
pub struct Ends<'a> {
    pub(crate) sols: &'a [Solution],
}

impl<'a> Ends<'a> {
    /// The states of segment `seg` at its left end.
    pub fn left(&self, seg: usize) -> &'a [f64] {
        self.sols[seg].node(0)
    }
    /// The states of segment `seg` at its right end.
    pub fn right(&self, seg: usize) -> &'a [f64] {
        let s = &self.sols[seg];
        s.node(s.nodes() - 1)
    }
}

/// Which end of a segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum End {
    /// `s = a`.
    Left,
    /// `s = b`.
    Right,
}

/// The sparse Jacobian of the coupling rows: entries with respect to segment end values and
/// with respect to globals (repeated entries add up).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CouplingJacobian {
    /// `(row, segment, end, state, value)`.
    pub ends: Vec<(usize, usize, End, usize, f64)>,
    /// `(row, global, value)`.
    pub globals: Vec<(usize, usize, f64)>,
}

impl CouplingJacobian {
    /// Add `∂G_row/∂y_seg,state(end) = v`.
    pub fn end(&mut self, row: usize, seg: usize, end: End, state: usize, v: f64) {
        if v != 0.0 {
            self.ends.push((row, seg, end, state, v));
        }
    }
    /// Add `∂G_row/∂g_col = v`.
    pub fn global(&mut self, row: usize, col: usize, v: f64) {
        if v != 0.0 {
            self.globals.push((row, col, v));
        }
    }
}

/// A discrete solution of a multi-segment problem: one [`Solution`] per segment (without
/// parameters) and the globals.
#[derive(Debug, Clone, PartialEq)]
pub struct MultiSolution {
    /// The segments' discrete solutions (`p` empty).
    pub segments: Vec<Solution>,
    /// The global unknowns.
    pub globals: Vec<f64>,
    /// Largest RMS relative residual over all intervals of all segments (NaN if not computed).
    pub max_residual: f64,
    /// Newton iterations of the last solve.
    pub newton_iterations: usize,
    /// Where the last solve's Newton iteration stopped at the round-off noise of the linear
    /// solve above its tolerance (a long chain's: 1e-8 – 1e-7 at 1000 cells), that noise (the
    /// corrections' weighted max-norm there): the uncertainty of the solution beyond its
    /// discretization error. 0 when it converged below the tolerance; NaN if not solved.
    pub noise: f64,
}

impl MultiSolution {
    /// A guess from segment guesses and globals.
    pub fn new(segments: Vec<Solution>, globals: Vec<f64>) -> Self {
        Self {
            segments,
            globals,
            max_residual: f64::NAN,
            newton_iterations: 0,
            noise: f64::NAN,
        }
    }

    /// Total number of mesh nodes.
    pub fn nodes(&self) -> usize {
        self.segments.iter().map(Solution::nodes).sum()
    }

    /// Every segment on a mesh with an even number of intervals ([`Solution::even_mesh`];
    /// values interpolated where a node was added).
    pub fn with_even_meshes(&self) -> Self {
        let segments = self
            .segments
            .iter()
            .map(|s| {
                let x = s.even_mesh();
                if x.len() == s.nodes() {
                    s.clone()
                } else {
                    s.resample(x)
                }
            })
            .collect();
        Self {
            segments,
            globals: self.globals.clone(),
            max_residual: self.max_residual,
            newton_iterations: self.newton_iterations,
            noise: self.noise,
        }
    }

    /// Every segment on every other node of its mesh ([`Solution::halved_mesh`]): the
    /// coarse member of a Richardson pair whose fine member is this solution. `None` if a
    /// segment's mesh has an odd number of intervals.
    pub fn halved(&self) -> Option<Self> {
        let segments = self
            .segments
            .iter()
            .map(|s| s.halved_mesh().map(|x| s.resample(x)))
            .collect::<Option<Vec<_>>>()?;
        Some(Self::new(segments, self.globals.clone()))
    }

    /// Every segment's mesh bisected (values interpolated): the guess of an error estimate.
    pub fn bisected(&self) -> Self {
        Self::new(
            self.segments
                .iter()
                .map(|s| s.resample(s.bisected_mesh()))
                .collect(),
            self.globals.clone(),
        )
    }
}

/// The derivative of a multi-segment discrete solution with respect to a datum.
#[derive(Debug, Clone, PartialEq)]
pub struct MultiSensitivity {
    /// Per segment `dy/dq` (node-major; `dp` empty).
    pub segments: Vec<Sensitivity>,
    /// `dg/dq`.
    pub globals: Vec<f64>,
}

/// Segment `seg` of a multi-segment problem at fixed globals: a [`BvpProblem`] without unknown
/// parameters, for the one-segment collocation machinery.
struct AtGlobals<'a, P: ?Sized> {
    problem: &'a P,
    seg: usize,
    g: Vec<f64>,
}

impl<'a, P: MultiSegmentProblem + ?Sized> AtGlobals<'a, P> {
    fn new(problem: &'a P, seg: usize, globals: &[f64]) -> Self {
        let g = problem
            .segment_globals(seg)
            .iter()
            .map(|&i| globals[i])
            .collect();
        Self { problem, seg, g }
    }
}

impl<P: MultiSegmentProblem + ?Sized> BvpProblem for AtGlobals<'_, P> {
    fn n_states(&self) -> usize {
        self.problem.n_states(self.seg)
    }
    fn n_params(&self) -> usize {
        0
    }
    fn n_left(&self) -> usize {
        self.problem.n_left(self.seg)
    }
    fn rhs(&self, s: f64, y: &[f64], _p: &[f64], f: &mut [f64]) {
        self.problem.rhs_batch(self.seg, &[s], y, &self.g, f);
    }
    fn rhs_batch(&self, s: &[f64], y: &[f64], _p: &[f64], f: &mut [f64]) {
        self.problem.rhs_batch(self.seg, s, y, &self.g, f);
    }
    fn rhs_jacobian(&self, s: f64, y: &[f64], _p: &[f64], dfdy: &mut [f64], _dfdp: &mut [f64]) {
        self.problem
            .rhs_jacobian_batch(self.seg, &[s], y, &self.g, dfdy);
    }
    fn rhs_jacobian_batch(
        &self,
        s: &[f64],
        y: &[f64],
        _p: &[f64],
        dfdy: &mut [f64],
        _dfdp: &mut [f64],
    ) {
        self.problem
            .rhs_jacobian_batch(self.seg, s, y, &self.g, dfdy);
    }
    fn jacobian_writes_every_entry(&self) -> bool {
        self.problem.jacobian_writes_every_entry(self.seg)
    }
    fn rhs_ds(&self, s: f64, y: &[f64], _p: &[f64], out: &mut [f64]) {
        self.problem.rhs_ds(self.seg, s, y, &self.g, out);
    }
    fn bc_left(&self, ya: &[f64], _p: &[f64], g: &mut [f64]) {
        self.problem.bc_left(self.seg, ya, &self.g, g);
    }
    fn bc_left_jacobian(&self, ya: &[f64], _p: &[f64], dgdy: &mut [f64], _dgdp: &mut [f64]) {
        let mut dgdg = vec![0.0; self.n_left() * self.g.len()];
        self.problem
            .bc_left_jacobian(self.seg, ya, &self.g, dgdy, &mut dgdg);
    }
    fn bc_right(&self, yb: &[f64], _p: &[f64], g: &mut [f64]) {
        self.problem.bc_right(self.seg, yb, &self.g, g);
    }
    fn bc_right_jacobian(&self, yb: &[f64], _p: &[f64], dgdy: &mut [f64], _dgdp: &mut [f64]) {
        let mut dgdg = vec![0.0; self.n_right() * self.g.len()];
        self.problem
            .bc_right_jacobian(self.seg, yb, &self.g, dgdy, &mut dgdg);
    }
}

/// A datum's derivative of one segment, as a [`DataDerivative`] of its [`AtGlobals`].
struct SegmentDatum<'a, D: ?Sized> {
    d: &'a D,
    seg: usize,
    g: &'a [f64],
}

impl<D: MultiSegmentDerivative + ?Sized> DataDerivative for SegmentDatum<'_, D> {
    fn rhs_dq(&self, s: f64, y: &[f64], _p: &[f64], out: &mut [f64]) {
        self.d.rhs_dq_batch(self.seg, &[s], y, self.g, out);
    }
    fn rhs_dq_batch(&self, s: &[f64], y: &[f64], _p: &[f64], out: &mut [f64]) {
        self.d.rhs_dq_batch(self.seg, s, y, self.g, out);
    }
    fn bc_left_dq(&self, ya: &[f64], _p: &[f64], out: &mut [f64]) {
        self.d.bc_left_dq(self.seg, ya, self.g, out);
    }
    fn bc_right_dq(&self, yb: &[f64], _p: &[f64], out: &mut [f64]) {
        self.d.bc_right_dq(self.seg, yb, self.g, out);
    }
}

/// The residuals of the whole system at one point: per segment its collocation residual (ABD
/// row order) with the workspace of that evaluation, and the coupling residual.
struct Evaluation<S: Scheme> {
    ws: Vec<S::Workspace>,
    res: Vec<Vec<f64>>,
    coupling: Vec<f64>,
}

/// Evaluate the residuals at `sol`; `None` if any value is not finite.
fn evaluate<S: Scheme, P: MultiSegmentProblem + ?Sized>(
    problem: &P,
    sol: &MultiSolution,
) -> Option<Evaluation<S>> {
    let k = problem.n_segments();
    let mut ev = Evaluation {
        ws: (0..k).map(|_| S::Workspace::default()).collect(),
        res: Vec::with_capacity(k),
        coupling: vec![0.0; problem.n_globals()],
    };
    for (seg, s) in sol.segments.iter().enumerate() {
        let at = AtGlobals::new(problem, seg, &sol.globals);
        let mut r = vec![0.0; collocation::system_size(&at, s.nodes())];
        if !S::residual(&at, &s.x, &s.y, &[], &mut ev.ws[seg], &mut r) {
            return None;
        }
        ev.res.push(r);
    }
    re_evaluate_coupling(problem, sol, &mut ev).then_some(ev)
}

fn re_evaluate_coupling<S: Scheme, P: MultiSegmentProblem + ?Sized>(
    problem: &P,
    sol: &MultiSolution,
    ev: &mut Evaluation<S>,
) -> bool {
    ev.coupling.fill(0.0);
    let ends = Ends {
        sols: &sol.segments,
    };
    problem.coupling(&ends, &sol.globals, &mut ev.coupling);
    ev.coupling.iter().all(|v| v.is_finite())
}

/// Re-evaluate `ev` at `sol` (same meshes), reusing its buffers; `false` if not finite.
fn re_evaluate<S: Scheme, P: MultiSegmentProblem + ?Sized>(
    problem: &P,
    sol: &MultiSolution,
    ev: &mut Evaluation<S>,
) -> bool {
    for (seg, s) in sol.segments.iter().enumerate() {
        let at = AtGlobals::new(problem, seg, &sol.globals);
        if !S::residual(&at, &s.x, &s.y, &[], &mut ev.ws[seg], &mut ev.res[seg]) {
            return false;
        }
    }
    re_evaluate_coupling(problem, sol, ev)
}

/// The factored Newton matrix of the whole system at one point (module documentation).
struct Factorization {
    /// Per segment: its factored collocation matrix.
    lus: Vec<AbdLu>,
    /// Per segment: `X_k = −A_k⁻¹ ∂F_k/∂g_k`, column after column (q_k columns of the
    /// segment's unknown vector).
    x: Vec<Vec<f64>>,
    /// The coupling Jacobian.
    coupling: CouplingJacobian,
    /// The reduced matrix `S`, factored.
    reduced: BandLu,
    /// The meshes it was built on.
    meshes: Vec<Vec<f64>>,
}

/// A step of the whole system: per segment node-major state changes, and the globals'.
#[derive(Debug, Clone)]
struct Step {
    segs: Vec<Vec<f64>>,
    globals: Vec<f64>,
}

/// `∂F_k/∂g_k` of segment `seg` (ABD row order, one column after another), at the point of
/// `ws` (the residual evaluated; the stages' Jacobians are evaluated if not at hand).
fn global_columns<S: Scheme, P: MultiSegmentProblem + ?Sized>(
    problem: &P,
    at: &AtGlobals<P>,
    sol: &Solution,
    ws: &mut S::Workspace,
) -> Vec<f64> {
    let seg = at.seg;
    let n = problem.n_states(seg);
    let q = at.g.len();
    let na = problem.n_left(seg);
    let nodes = sol.nodes();
    let dim = n * nodes;
    let mut cols = vec![0.0; q * dim];
    if q == 0 {
        return cols;
    }
    // Boundary rows.
    let (nl, nr) = (na, n - na);
    let mut dgdy = vec![0.0; nl.max(nr) * n];
    let mut dgdg = vec![0.0; nl * q];
    problem.bc_left_jacobian(seg, sol.node(0), &at.g, &mut dgdy[..nl * n], &mut dgdg);
    for r in 0..nl {
        for c in 0..q {
            cols[c * dim + r] = dgdg[r * q + c];
        }
    }
    dgdy.fill(0.0);
    let mut dgdg = vec![0.0; nr * q];
    problem.bc_right_jacobian(
        seg,
        sol.node(nodes - 1),
        &at.g,
        &mut dgdy[..nr * n],
        &mut dgdg,
    );
    for r in 0..nr {
        for c in 0..q {
            cols[c * dim + na + (nodes - 1) * n + r] = dgdg[r * q + c];
        }
    }
    // Collocation rows, from ∂f/∂g at the nodes and the stages.
    if problem.rhs_depends_on_globals(seg) {
        let mut fg = vec![0.0; nodes * n * q];
        problem.rhs_globals_batch(seg, &sol.x, &sol.y, &at.g, &mut fg);
        let fg_stages: Vec<Vec<f64>> = S::stage_points(ws)
            .into_iter()
            .map(|(xs, ys)| {
                let mut v = vec![0.0; xs.len() * n * q];
                problem.rhs_globals_batch(seg, xs, ys, &at.g, &mut v);
                v
            })
            .collect();
        let column =
            |v: &[f64], c: usize| -> Vec<f64> { v.chunks_exact(q).map(|row| row[c]).collect() };
        for c in 0..q {
            let fq = column(&fg, c);
            let fq_stages: Vec<Vec<f64>> = fg_stages.iter().map(|v| column(v, c)).collect();
            S::data_rows(
                at,
                &sol.x,
                &sol.y,
                &[],
                ws,
                &fq,
                &fq_stages,
                &mut cols[c * dim..(c + 1) * dim],
            );
        }
    }
    cols
}

/// Factor the Newton matrix at `sol` (where `ev` was evaluated).
fn factor<S: Scheme, P: MultiSegmentProblem + ?Sized>(
    problem: &P,
    sol: &MultiSolution,
    ev: &mut Evaluation<S>,
) -> Result<Factorization, BvpError> {
    let mut lus = Vec::with_capacity(sol.segments.len());
    let mut xs = Vec::with_capacity(sol.segments.len());
    for seg in 0..sol.segments.len() {
        let (lu, x) = factor_segment(problem, sol, ev, seg)?;
        lus.push(lu);
        xs.push(x);
    }
    assemble(problem, sol, lus, xs)
}

/// Segment `seg`'s factored collocation matrix and `X = −A⁻¹ ∂F/∂g_local`, at `sol` (where
/// `ev` was evaluated).
fn factor_segment<S: Scheme, P: MultiSegmentProblem + ?Sized>(
    problem: &P,
    sol: &MultiSolution,
    ev: &mut Evaluation<S>,
    seg: usize,
) -> Result<(AbdLu, Vec<f64>), BvpError> {
    let s = &sol.segments[seg];
    let at = AtGlobals::new(problem, seg, &sol.globals);
    let ws = &mut ev.ws[seg];
    let jac = S::jacobian(&at, &s.x, &s.y, &[], ws);
    let lu = jac.factor()?;
    S::recycle(ws, jac);
    let mut cols = global_columns::<S, P>(problem, &at, s, ws);
    cols.iter_mut().for_each(|v| *v = -*v);
    lu.solve_columns(&mut cols);
    Ok((lu, cols))
}

/// The factorization from the segments' factors `lus` and columns `xs`: the coupling
/// Jacobian at `sol` and the reduced matrix `S = J_g + J_e X_end`, factored.
fn assemble<P: MultiSegmentProblem + ?Sized>(
    problem: &P,
    sol: &MultiSolution,
    lus: Vec<AbdLu>,
    xs: Vec<Vec<f64>>,
) -> Result<Factorization, BvpError> {
    let ng = problem.n_globals();
    let ends = Ends {
        sols: &sol.segments,
    };
    let mut cj = CouplingJacobian::default();
    problem.coupling_jacobian(&ends, &sol.globals, &mut cj);
    // S = J_g + Σ J_e X_end: its entries, then its band.
    let mut entries: Vec<(usize, usize, f64)> = cj.globals.clone();
    for &(row, seg, end, state, v) in &cj.ends {
        let s = &sol.segments[seg];
        let n = s.n;
        let node = match end {
            End::Left => 0,
            End::Right => s.nodes() - 1,
        };
        let dim = n * s.nodes();
        for (c, &gcol) in problem.segment_globals(seg).iter().enumerate() {
            entries.push((row, gcol, v * xs[seg][c * dim + node * n + state]));
        }
    }
    let (kl, ku) = BandMatrix::bandwidths(entries.iter().map(|&(r, c, _)| (r, c)));
    let mut s = BandMatrix::zeros(ng, kl, ku);
    for (r, c, v) in entries {
        s.add(r, c, v);
    }
    Ok(Factorization {
        lus,
        x: xs,
        coupling: cj,
        reduced: s.factor()?,
        meshes: sol.segments.iter().map(|s| s.x.clone()).collect(),
    })
}

/// A factorization for `sol` after some segments' meshes were refined: the refined segments
/// factored afresh, the others' factors kept from `old` (made at a nearby point on their
/// meshes), the coupling and the reduced matrix rebuilt. Good for chord steps: refining a few
/// of a chain's hundreds of rods then costs their factorizations, not the whole system's.
fn refresh<S: Scheme, P: MultiSegmentProblem + ?Sized>(
    problem: &P,
    sol: &MultiSolution,
    ev: &mut Evaluation<S>,
    old: Factorization,
) -> Result<Factorization, BvpError> {
    let mut lus = Vec::with_capacity(sol.segments.len());
    let mut xs = Vec::with_capacity(sol.segments.len());
    let parts = old.lus.into_iter().zip(old.x).zip(old.meshes);
    for (seg, ((lu, x), mesh)) in parts.enumerate() {
        if mesh == sol.segments[seg].x {
            lus.push(lu);
            xs.push(x);
        } else {
            let (lu, x) = factor_segment(problem, sol, ev, seg)?;
            lus.push(lu);
            xs.push(x);
        }
    }
    assemble(problem, sol, lus, xs)
}

impl Factorization {
    /// `−J⁻¹ (F, G)` for residuals `res` of the segments (ABD row order) and `coupling` of
    /// the coupling rows, as one flat step in `out`: the segments' node-major state changes
    /// one after another, then the globals'.
    fn solve_into<P: MultiSegmentProblem + ?Sized>(
        &self,
        problem: &P,
        res: &[Vec<f64>],
        coupling: &[f64],
        out: &mut Vec<f64>,
    ) {
        out.clear();
        // δ⁰_k = −A_k⁻¹ F_k
        let mut offsets = Vec::with_capacity(res.len() + 1);
        for (r, lu) in res.iter().zip(&self.lus) {
            let start = out.len();
            offsets.push(start);
            out.extend(r.iter().map(|v| -v));
            lu.solve_in_place(&mut out[start..]);
        }
        let globals = out.len();
        offsets.push(globals);
        out.extend(coupling.iter().map(|v| -v));
        let (segs, rhs) = out.split_at_mut(globals);
        for &(row, seg, end, state, v) in &self.coupling.ends {
            let n = problem.n_states(seg);
            let nodes = self.meshes[seg].len();
            let node = match end {
                End::Left => 0,
                End::Right => nodes - 1,
            };
            rhs[row] -= v * segs[offsets[seg] + node * n + state];
        }
        self.reduced.solve_in_place(rhs);
        // δy_k = δ⁰_k + X_k δg_k
        for (seg, x) in self.x.iter().enumerate() {
            let d = &mut segs[offsets[seg]..offsets[seg + 1]];
            let dim = d.len();
            for (c, &gcol) in problem.segment_globals(seg).iter().enumerate() {
                let dg = rhs[gcol];
                if dg != 0.0 {
                    for (v, x) in d.iter_mut().zip(&x[c * dim..(c + 1) * dim]) {
                        *v += x * dg;
                    }
                }
            }
        }
    }

    /// [`Self::solve_into`], the step split into the segments' and the globals'.
    fn solve<P: MultiSegmentProblem + ?Sized>(
        &self,
        problem: &P,
        res: &[Vec<f64>],
        coupling: &[f64],
    ) -> Step {
        let mut flat = Vec::new();
        self.solve_into(problem, res, coupling, &mut flat);
        let mut rest = &flat[..];
        let segs = res
            .iter()
            .map(|r| {
                let (d, tail) = rest.split_at(r.len());
                rest = tail;
                d.to_vec()
            })
            .collect();
        Step {
            segs,
            globals: rest.to_vec(),
        }
    }

    fn same_meshes(&self, sol: &MultiSolution) -> bool {
        self.meshes.len() == sol.segments.len()
            && self
                .meshes
                .iter()
                .zip(&sol.segments)
                .all(|(x, s)| *x == s.x)
    }
}

/// A multi-segment problem at the iterate `sol`, as Newton sees it ([`crate::newton`]).
/// Steps are flat: the segments' node-major state changes one after another, then the
/// globals'.
struct System<'a, S: Scheme, P: ?Sized> {
    problem: &'a P,
    sol: &'a mut MultiSolution,
    ev: Evaluation<S>,
    /// Weights of the Newton norm per segment state and per global.
    w: (Vec<Vec<f64>>, Vec<f64>),
    saved: [Option<Iterate>; 2],
}

/// A saved iterate: per segment its node values, and the globals.
type Iterate = (Vec<Vec<f64>>, Vec<f64>);

/// Weights of the Newton norm: `1/(1 + scale)` per state of each segment and per global, the
/// scale `max |component|` unless the problem says otherwise
/// ([`MultiSegmentProblem::scales`]).
fn weights<P: MultiSegmentProblem + ?Sized>(
    problem: &P,
    sol: &MultiSolution,
) -> (Vec<Vec<f64>>, Vec<f64>) {
    let mut segs: Vec<Vec<f64>> = sol
        .segments
        .iter()
        .map(|s| {
            let mut m = vec![0.0f64; s.n];
            for node in s.y.chunks_exact(s.n) {
                for (a, v) in m.iter_mut().zip(node) {
                    *a = a.max(v.abs());
                }
            }
            m
        })
        .collect();
    let mut globals: Vec<f64> = sol.globals.iter().map(|g| g.abs()).collect();
    problem.scales(sol, &mut segs, &mut globals);
    let to_weight = |v: &mut f64| *v = 1.0 / (1.0 + *v);
    segs.iter_mut().flatten().for_each(to_weight);
    globals.iter_mut().for_each(to_weight);
    (segs, globals)
}

impl<S: Scheme, P: MultiSegmentProblem + ?Sized> NewtonSystem for System<'_, S, P> {
    type Factor = Factorization;
    fn residual(&mut self) -> bool {
        re_evaluate(self.problem, self.sol, &mut self.ev)
    }
    fn factor(&mut self) -> Result<Factorization, BvpError> {
        factor(self.problem, self.sol, &mut self.ev)
    }
    fn correction(&mut self, f: &Factorization, out: &mut Vec<f64>) {
        f.solve_into(self.problem, &self.ev.res, &self.ev.coupling, out);
    }
    fn norm(&self, step: &[f64]) -> f64 {
        let mut worst = 0.0f64;
        let mut take = |a: f64| {
            if a > worst || a.is_nan() {
                worst = a;
            }
        };
        let mut rest = step;
        for (s, ws) in self.sol.segments.iter().zip(&self.w.0) {
            let (d, tail) = rest.split_at(s.y.len());
            rest = tail;
            for block in d.chunks(ws.len().max(1)) {
                for (v, w) in block.iter().zip(ws) {
                    take((v * w).abs());
                }
            }
        }
        for (v, w) in rest.iter().zip(&self.w.1) {
            take((v * w).abs());
        }
        worst
    }
    fn rescale(&mut self) {
        let (segs, globals) = weights(self.problem, self.sol);
        for (w, new) in self.w.0.iter_mut().zip(&segs) {
            rescale_weights(w, new);
        }
        rescale_weights(&mut self.w.1, &globals);
    }
    fn apply(&mut self, step: &[f64], scale: f64) {
        let mut rest = step;
        for s in self.sol.segments.iter_mut() {
            let (d, tail) = rest.split_at(s.y.len());
            rest = tail;
            for (v, d) in s.y.iter_mut().zip(d) {
                *v += scale * d;
            }
        }
        for (v, d) in self.sol.globals.iter_mut().zip(rest) {
            *v += scale * d;
        }
    }
    fn save(&mut self, slot: usize) {
        let segs = self.sol.segments.iter().map(|s| s.y.clone()).collect();
        self.saved[slot] = Some((segs, self.sol.globals.clone()));
    }
    fn restore(&mut self, slot: usize) {
        if let Some((segs, globals)) = &self.saved[slot] {
            for (s, y) in self.sol.segments.iter_mut().zip(segs) {
                s.y.copy_from_slice(y);
            }
            self.sol.globals.copy_from_slice(globals);
        }
    }
}

/// Damped Newton on the current meshes ([`crate::newton`], persisting as `persistence`
/// says), first trying chord steps on `reuse` (a factorization of a nearby problem on the same
/// meshes). Returns the evaluation at the converged point (its node slopes stored in `sol`),
/// the iterations and the last factorization made.
fn newton<S: Scheme, P: MultiSegmentProblem + ?Sized>(
    problem: &P,
    sol: &mut MultiSolution,
    opts: &SolverOptions,
    reuse: Option<&Factorization>,
    persistence: Persistence,
) -> Result<(Evaluation<S>, usize, Option<Factorization>), BvpError> {
    let ev = evaluate(problem, sol).ok_or(BvpError::NonFinite)?;
    let reuse = reuse.filter(|f| f.same_meshes(sol));
    let mut sys = System {
        problem,
        w: weights(problem, sol),
        sol,
        ev,
        saved: [None, None],
    };
    let (iters, noise, last) = damped_newton(&mut sys, opts, reuse, persistence)?;
    let System { sol, ev, .. } = sys;
    sol.noise = noise;
    for (s, ws) in sol.segments.iter_mut().zip(&ev.ws) {
        s.f.copy_from_slice(S::slopes(ws));
    }
    Ok((ev, iters, last))
}

/// A converged multi-segment solution's factored Newton matrix under the scheme `S` (the
/// 4th-order Lobatto IIIA collocation by default, [`crate::solver::Mirk6`] for 6th-order
/// outputs): exact derivatives of the discrete solution with respect to the problem's data.
pub struct MultiLinearization<S: Scheme = Lobatto4> {
    sol: MultiSolution,
    ev: Evaluation<S>,
    /// The factored Newton matrix, made when a sensitivity first needs it (a re-solve for an
    /// error estimate only needs the stages).
    fac: Option<Factorization>,
}

impl<S: Scheme> MultiLinearization<S> {
    /// Factor the Newton matrix of `problem` at `sol` (a converged solution of the scheme).
    pub fn new<P: MultiSegmentProblem + ?Sized>(
        problem: &P,
        sol: &MultiSolution,
    ) -> Result<Self, BvpError> {
        let mut ev = evaluate::<S, P>(problem, sol).ok_or(BvpError::NonFinite)?;
        let fac = factor(problem, sol, &mut ev)?;
        Ok(Self {
            sol: sol.clone(),
            ev,
            fac: Some(fac),
        })
    }

    /// The factorization, made now if it is not yet (`Err` if the matrix is singular).
    fn factored<P: MultiSegmentProblem + ?Sized>(
        &mut self,
        problem: &P,
    ) -> Result<&Factorization, BvpError> {
        if self.fac.is_none() {
            self.fac = Some(factor(problem, &self.sol, &mut self.ev)?);
        }
        Ok(self.fac.as_ref().expect("factored just now"))
    }

    /// The sign (±1) of the determinant of the Newton matrix (factored now if it is not
    /// yet; `Err` if it is singular): the segments' collocation matrices' signs times that of
    /// the reduced matrix `S` (its Schur complement), in the fixed order of the unknowns
    /// (segments, then globals). Along a continuation path on fixed meshes it changes sign
    /// where the path passes a singular point: a fold, or a branch point.
    pub fn det_sign<P: MultiSegmentProblem + ?Sized>(
        &mut self,
        problem: &P,
    ) -> Result<f64, BvpError> {
        let fac = self.factored(problem)?;
        Ok(fac.lus.iter().map(AbdLu::det_sign).product::<f64>() * fac.reduced.det_sign())
    }

    /// `dZ/dq` for the datum `d` of the same problem (`Err` if its Newton matrix, factored
    /// on first use, is singular).
    pub fn sensitivity<P: MultiSegmentProblem + ?Sized, D: MultiSegmentDerivative + ?Sized>(
        &mut self,
        problem: &P,
        d: &D,
    ) -> Result<MultiSensitivity, BvpError> {
        Ok(self.sensitivity_with_stages(problem, d)?.0)
    }

    /// [`Self::sensitivity`] and, per segment, the derivatives of its node slopes and
    /// stages along it (for exact derivatives of functionals computed by the scheme's
    /// quadrature, e.g. areas).
    pub fn sensitivity_with_stages<
        P: MultiSegmentProblem + ?Sized,
        D: MultiSegmentDerivative + ?Sized,
    >(
        &mut self,
        problem: &P,
        d: &D,
    ) -> Result<(MultiSensitivity, Vec<Stages>), BvpError> {
        self.factored(problem)?;
        let sol = &self.sol;
        let mut rows = Vec::with_capacity(sol.segments.len());
        let mut forcing = Vec::with_capacity(sol.segments.len());
        for (seg, s) in sol.segments.iter().enumerate() {
            let at = AtGlobals::new(problem, seg, &sol.globals);
            let datum = SegmentDatum { d, seg, g: &at.g };
            let (r, fq, fq_stages) = crate::solver::data_terms::<S, _, _>(
                &at,
                &datum,
                &s.x,
                &s.y,
                &[],
                &mut self.ev.ws[seg],
            );
            rows.push(r);
            forcing.push((fq, fq_stages));
        }
        let ends = Ends {
            sols: &sol.segments,
        };
        let mut gq = vec![0.0; problem.n_globals()];
        d.coupling_dq(&ends, &sol.globals, &mut gq);
        let fac = self.fac.as_ref().expect("factored above");
        let step = fac.solve(problem, &rows, &gq);
        // The slopes' derivatives: ∂f/∂y dy + ∂f/∂g dg + ∂f/∂q, the middle term added to the
        // datum's own ∂f/∂q where the segment's f depends on its globals.
        let mut stages = Vec::with_capacity(sol.segments.len());
        let mut segments = Vec::with_capacity(sol.segments.len());
        for (seg, (s, (dy, (mut fq, mut fq_stages)))) in sol
            .segments
            .iter()
            .zip(step.segs.into_iter().zip(forcing))
            .enumerate()
        {
            let n = s.n;
            let globals = problem.segment_globals(seg);
            let ws = &self.ev.ws[seg];
            if problem.rhs_depends_on_globals(seg) && !globals.is_empty() {
                let at = AtGlobals::new(problem, seg, &sol.globals);
                let q = globals.len();
                let points = std::iter::once((&s.x[..], &s.y[..])).chain(S::stage_points(ws));
                let outs = std::iter::once(&mut fq).chain(fq_stages.iter_mut());
                for ((pts, y), out) in points.zip(outs) {
                    let mut fg = vec![0.0; pts.len() * n * q];
                    problem.rhs_globals_batch(seg, pts, y, &at.g, &mut fg);
                    for (o, row) in out.iter_mut().zip(fg.chunks_exact(q)) {
                        *o += row
                            .iter()
                            .zip(globals)
                            .map(|(a, &gi)| a * step.globals[gi])
                            .sum::<f64>();
                    }
                }
            }
            stages.push(S::stage_derivatives(
                &s.x,
                (n, 0),
                (&dy, &[]),
                fq,
                fq_stages,
                ws,
            ));
            segments.push(Sensitivity { dy, dp: vec![] });
        }
        Ok((
            MultiSensitivity {
                segments,
                globals: step.globals,
            },
            stages,
        ))
    }

    /// Per segment, the node slopes and stages of the solution.
    pub fn stages(&self) -> Vec<Stages> {
        self.ev.ws.iter().map(S::stages).collect()
    }

    /// Per segment, `y''` at the nodes for the scheme's interpolant if it needs them (the
    /// 6th-order scheme's quintic Hermite interpolant, [`crate::mirk6::quintic_hermite`]);
    /// `None` for the 4th-order scheme (cubic Hermite).
    pub fn second_derivatives<P: MultiSegmentProblem + ?Sized>(
        &mut self,
        problem: &P,
    ) -> Option<Vec<Vec<f64>>> {
        let sol = &self.sol;
        (sol.segments.iter().enumerate())
            .zip(self.ev.ws.iter_mut())
            .map(|((seg, s), ws)| {
                let at = AtGlobals::new(problem, seg, &sol.globals);
                S::second_derivatives(&at, &s.x, &s.y, &[], ws)
            })
            .collect()
    }
}

/// Solve a multi-segment problem from a guess: Newton on the current meshes, then refine each
/// segment's mesh where its residual exceeds `opts.tol`, until every residual is below.
pub fn solve_multi<P: MultiSegmentProblem + ?Sized>(
    problem: &P,
    guess: MultiSolution,
    opts: &SolverOptions,
) -> Result<MultiSolution, BvpError> {
    solve_multi_linearized(problem, guess, opts, None).map(|(s, _)| s)
}

/// [`solve_multi`] and the factored Newton matrix at the solution; `previous` (the
/// linearization of a nearby problem, e.g. the last continuation step) is tried first for
/// chord steps on the guess's meshes.
pub fn solve_multi_linearized<P: MultiSegmentProblem + ?Sized>(
    problem: &P,
    guess: MultiSolution,
    opts: &SolverOptions,
    previous: Option<&MultiLinearization>,
) -> Result<(MultiSolution, MultiLinearization), BvpError> {
    solve_multi_persisting(problem, guess, opts, previous, Persistence::Budget)
}

/// [`solve_multi_linearized`], its Newton iterations persisting as `persistence` says (a
/// continuation corrector gives up early, [`Persistence::Corrector`]).
fn solve_multi_persisting<P: MultiSegmentProblem + ?Sized>(
    problem: &P,
    guess: MultiSolution,
    opts: &SolverOptions,
    previous: Option<&MultiLinearization>,
    persistence: Persistence,
) -> Result<(MultiSolution, MultiLinearization), BvpError> {
    check_shapes(problem, &guess)?;
    let mut sol = guess;
    let mut total = 0;
    let mut worst = f64::NAN;
    // Each segment's largest residual in the previous round (the creep rule of
    // `crate::solver::refined_mesh`).
    let mut last_worst = vec![f64::INFINITY; sol.segments.len()];
    // After a round that refined some segments: the last factorization, those segments
    // refactored (`refresh`), to start the next round's Newton with chord steps.
    let mut carried: Option<Factorization> = None;
    for round in 0..=opts.max_refinements {
        let reuse = if round == 0 {
            previous.and_then(|l| l.fac.as_ref())
        } else {
            carried.as_ref()
        };
        let (ev, iters, last) = newton(problem, &mut sol, opts, reuse, persistence)?;
        total += iters;
        let mut refined = false;
        worst = 0.0;
        let mut new_meshes = Vec::with_capacity(sol.segments.len());
        for (seg, s) in sol.segments.iter().enumerate() {
            let at = AtGlobals::new(problem, seg, &sol.globals);
            let rms = collocation::rms_residuals(&at, &s.x, &s.y, &[], &ev.ws[seg], &ev.res[seg]);
            let w = rms.iter().copied().fold(0.0, f64::max);
            worst = worst.max(w);
            if w > opts.tol {
                refined = true;
                let x = crate::solver::refined_mesh(&s.x, &rms, w, last_worst[seg], opts.tol);
                new_meshes.push(Some(x));
            } else {
                new_meshes.push(None);
            }
            last_worst[seg] = w;
        }
        sol.max_residual = worst;
        sol.newton_iterations = total;
        if !refined {
            // The Newton matrix at the solution is made when a sensitivity needs it. (The
            // last Newton matrix, one correction away, is not used instead: the tangents of a
            // long chain from it were poor enough for the continuation to reject steps as
            // leaving the branch — 300 cells: 2.4× the time.)
            let lin = MultiLinearization {
                sol: sol.clone(),
                ev,
                fac: None,
            };
            return Ok((sol, lin));
        }
        let nodes: usize = new_meshes
            .iter()
            .zip(&sol.segments)
            .map(|(m, s)| m.as_ref().map_or(s.nodes(), Vec::len))
            .sum();
        if nodes > opts.max_nodes {
            return Err(BvpError::TooManyNodes {
                max_nodes: opts.max_nodes,
                residual: worst,
            });
        }
        for (s, m) in sol.segments.iter_mut().zip(new_meshes) {
            if let Some(x) = m {
                *s = s.resample(x);
            }
        }
        carried = match last {
            Some(f) => {
                let mut ev = evaluate::<Lobatto4, P>(problem, &sol).ok_or(BvpError::NonFinite)?;
                Some(refresh(problem, &sol, &mut ev, f)?)
            }
            None => None,
        };
    }
    Err(BvpError::RefinementsExhausted {
        rounds: opts.max_refinements,
        nodes: sol.nodes(),
        residual: worst,
    })
}

/// Solve the scheme `S`'s equations on the guess's meshes (no refinement; `max_residual`
/// NaN) and linearize there: the re-solve of an error estimate on bisected meshes, or the
/// 6th-order finish ([`crate::solver::Mirk6`]) of a solution adapted with the 4th-order
/// scheme.
pub fn solve_multi_fixed_mesh<S: Scheme, P: MultiSegmentProblem + ?Sized>(
    problem: &P,
    guess: MultiSolution,
    opts: &SolverOptions,
) -> Result<(MultiSolution, MultiLinearization<S>), BvpError> {
    check_shapes(problem, &guess)?;
    let mut sol = guess;
    let (ev, iters, _) = newton::<S, P>(problem, &mut sol, opts, None, Persistence::Budget)?;
    sol.newton_iterations = iters;
    sol.max_residual = f64::NAN;
    let lin = MultiLinearization {
        sol: sol.clone(),
        ev,
        fac: None,
    };
    Ok((sol, lin))
}

/// A one-parameter family of multi-segment problems (a load `λ`), for continuation.
pub trait MultiFamily {
    /// The problem at one `λ`.
    type Problem: MultiSegmentProblem;
    /// Its derivative with respect to `λ`.
    type Derivative: MultiSegmentDerivative;
    /// The problem at `λ`.
    fn problem(&self, lambda: f64) -> Self::Problem;
    /// `∂(problem)/∂λ` at `λ`.
    fn derivative(&self, lambda: f64) -> Self::Derivative;
    /// Whether a converged solution at `λ` belongs to the branch followed
    /// ([`crate::Family::admissible`]).
    fn admissible(&self, _lambda: f64, _sol: &MultiSolution) -> bool {
        true
    }
}

/// The [`Path`] of a [`MultiFamily`].
struct MultiPath<'a, F>(&'a F);

impl<F: MultiFamily> Path for MultiPath<'_, F> {
    type State = MultiSolution;
    type Lin = MultiLinearization;
    type Tangent = MultiSensitivity;
    fn linearize(
        &self,
        lambda: f64,
        state: &MultiSolution,
    ) -> Result<MultiLinearization, BvpError> {
        MultiLinearization::new(&self.0.problem(lambda), state)
    }
    fn tangent(
        &self,
        lambda: f64,
        lin: &mut MultiLinearization,
    ) -> Result<MultiSensitivity, BvpError> {
        lin.sensitivity(&self.0.problem(lambda), &self.0.derivative(lambda))
    }
    fn predict(&self, state: &MultiSolution, t: &MultiSensitivity, dl: f64) -> MultiSolution {
        let mut guess = state.clone();
        for (s, d) in guess.segments.iter_mut().zip(&t.segments) {
            for (v, d) in s.y.iter_mut().zip(&d.dy) {
                *v += dl * d;
            }
        }
        for (v, d) in guess.globals.iter_mut().zip(&t.globals) {
            *v += dl * d;
        }
        guess
    }
    fn correct(
        &self,
        lambda: f64,
        guess: MultiSolution,
        opts: &SolverOptions,
        previous: &MultiLinearization,
    ) -> Result<(MultiSolution, MultiLinearization), BvpError> {
        solve_multi_persisting(
            &self.0.problem(lambda),
            guess,
            opts,
            Some(previous),
            Persistence::Corrector,
        )
    }
    fn admissible(&self, lambda: f64, state: &MultiSolution) -> bool {
        self.0.admissible(lambda, state)
    }
    fn path_defect(
        &self,
        old: &MultiSolution,
        t0: &MultiSensitivity,
        new: &MultiSolution,
        t1: &MultiSensitivity,
        dl: f64,
    ) -> Option<f64> {
        let (mut defect, mut change) = (0.0f64, 0.0f64);
        for (i, (o, n)) in old.segments.iter().zip(&new.segments).enumerate() {
            let (d, c) = path_defect_terms(o, &t0.segments[i], n, &t1.segments[i], dl)?;
            defect = defect.max(d);
            change = change.max(c);
        }
        for (i, (&g0, &g1)) in old.globals.iter().zip(&new.globals).enumerate() {
            let w = 1.0 / (1.0 + g0.abs());
            let dz = g1 - g0;
            defect = defect.max(((dz - 0.5 * dl * (t0.globals[i] + t1.globals[i])) * w).abs());
            change = change.max((dz * w).abs());
        }
        Some(defect_ratio(defect, change))
    }
    fn newton_iterations(&self, state: &MultiSolution) -> usize {
        state.newton_iterations
    }
    fn report(&self, state: &MultiSolution) -> (f64, Vec<f64>) {
        (state.max_residual, state.globals.clone())
    }
}

/// Follow a [`MultiFamily`] from `(λ₀, start)` through `targets` (the natural-parameter
/// continuation of [`crate::continuation`], with its branch checks), calling
/// `on_target(index, λ, solution, linearization)` at each; `start_lin`, if at hand, is the
/// linearization at `start` (saves a factorization). Returns the state at the last target and
/// its linearization.
pub fn multi_continuation<F, E, C>(
    family: &F,
    start: MultiSolution,
    start_lin: Option<MultiLinearization>,
    lambda0: f64,
    targets: &[f64],
    opts: &ContinuationOptions,
    on_target: C,
) -> Result<(MultiSolution, MultiLinearization), ContinuationError<E>>
where
    F: MultiFamily,
    C: FnMut(usize, f64, &MultiSolution, &mut MultiLinearization) -> Result<(), E>,
{
    follow(
        &MultiPath(family),
        start,
        start_lin,
        lambda0,
        targets,
        opts,
        on_target,
    )
}

/// Largest relative discrepancy `|J − FD|/(1 + |FD|)` between a multi-segment problem's
/// analytic Jacobians and central differences at the point `sol` (every segment's right-hand
/// side at its nodes, its boundary rows, and the coupling rows), for the problem's own tests.
/// The discrepancy and where it is.
pub fn check_multi_jacobians<P: MultiSegmentProblem + ?Sized>(
    problem: &P,
    sol: &MultiSolution,
) -> (f64, String) {
    let step = |v: f64| 1e-6 * (1.0 + v.abs());
    let mut worst = (0.0f64, String::new());
    let mut compare = |an: f64, fd: f64, what: &dyn Fn() -> String| {
        let d = (an - fd).abs() / (1.0 + fd.abs());
        if d > worst.0 {
            worst = (d, what());
        }
    };
    let g = &sol.globals;
    for (seg, s) in sol.segments.iter().enumerate() {
        let n = s.n;
        let local: Vec<f64> = problem.segment_globals(seg).iter().map(|&i| g[i]).collect();
        let q = local.len();
        let na = problem.n_left(seg);
        for node in [0, s.nodes() / 2, s.nodes() - 1] {
            let (x, y) = (s.x[node], s.node(node).to_vec());
            let (mut j, mut jg) = (vec![0.0; n * n], vec![0.0; n * q]);
            problem.rhs_jacobian_batch(seg, &[x], &y, &local, &mut j);
            problem.rhs_globals_batch(seg, &[x], &y, &local, &mut jg);
            let f = |y: &[f64], g: &[f64]| {
                let mut out = vec![0.0; n];
                problem.rhs_batch(seg, &[x], y, g, &mut out);
                out
            };
            for c in 0..n {
                let (mut yp, mut ym) = (y.clone(), y.clone());
                yp[c] += step(y[c]);
                ym[c] -= step(y[c]);
                let (fp, fm) = (f(&yp, &local), f(&ym, &local));
                for r in 0..n {
                    let fd = (fp[r] - fm[r]) / (2.0 * step(y[c]));
                    compare(j[r * n + c], fd, &|| format!("segment {seg} f{r}/y{c}"));
                }
            }
            for c in 0..q {
                let (mut gp, mut gm) = (local.clone(), local.clone());
                gp[c] += step(local[c]);
                gm[c] -= step(local[c]);
                let (fp, fm) = (f(&y, &gp), f(&y, &gm));
                for r in 0..n {
                    let fd = (fp[r] - fm[r]) / (2.0 * step(local[c]));
                    compare(jg[r * q + c], fd, &|| format!("segment {seg} f{r}/g{c}"));
                }
            }
        }
        for (left, rows) in [(true, na), (false, n - na)] {
            let y = if left {
                s.node(0)
            } else {
                s.node(s.nodes() - 1)
            }
            .to_vec();
            let (mut dy, mut dg) = (vec![0.0; rows * n], vec![0.0; rows * q]);
            let eval = |y: &[f64], g: &[f64]| {
                let mut out = vec![0.0; rows];
                if left {
                    problem.bc_left(seg, y, g, &mut out);
                } else {
                    problem.bc_right(seg, y, g, &mut out);
                }
                out
            };
            if left {
                problem.bc_left_jacobian(seg, &y, &local, &mut dy, &mut dg);
            } else {
                problem.bc_right_jacobian(seg, &y, &local, &mut dy, &mut dg);
            }
            for c in 0..n {
                let (mut yp, mut ym) = (y.clone(), y.clone());
                yp[c] += step(y[c]);
                ym[c] -= step(y[c]);
                let (gp, gm) = (eval(&yp, &local), eval(&ym, &local));
                for r in 0..rows {
                    let fd = (gp[r] - gm[r]) / (2.0 * step(y[c]));
                    compare(dy[r * n + c], fd, &|| {
                        format!("segment {seg} bc(left {left}) {r}/y{c}")
                    });
                }
            }
            for c in 0..q {
                let (mut lp, mut lm) = (local.clone(), local.clone());
                lp[c] += step(local[c]);
                lm[c] -= step(local[c]);
                let (gp, gm) = (eval(&y, &lp), eval(&y, &lm));
                for r in 0..rows {
                    let fd = (gp[r] - gm[r]) / (2.0 * step(local[c]));
                    compare(dg[r * q + c], fd, &|| {
                        format!("segment {seg} bc(left {left}) {r}/g{c}")
                    });
                }
            }
        }
    }
    // Coupling rows: dense copy of the sparse Jacobian, against differences.
    let ng = problem.n_globals();
    let coupling = |sol: &MultiSolution| {
        let mut out = vec![0.0; ng];
        problem.coupling(
            &Ends {
                sols: &sol.segments,
            },
            &sol.globals,
            &mut out,
        );
        out
    };
    let mut jac = CouplingJacobian::default();
    problem.coupling_jacobian(
        &Ends {
            sols: &sol.segments,
        },
        g,
        &mut jac,
    );
    let mut dense_g = vec![0.0; ng * ng];
    for &(r, c, v) in &jac.globals {
        dense_g[r * ng + c] += v;
    }
    for c in 0..ng {
        let (mut sp, mut sm) = (sol.clone(), sol.clone());
        sp.globals[c] += step(g[c]);
        sm.globals[c] -= step(g[c]);
        let (gp, gm) = (coupling(&sp), coupling(&sm));
        for r in 0..ng {
            let fd = (gp[r] - gm[r]) / (2.0 * step(g[c]));
            compare(dense_g[r * ng + c], fd, &|| {
                format!("coupling {r}/global {c}")
            });
        }
    }
    for (seg, s) in sol.segments.iter().enumerate() {
        let n = s.n;
        for (end, node) in [(End::Left, 0), (End::Right, s.nodes() - 1)] {
            for c in 0..n {
                let mut an = vec![0.0; ng];
                for &(r, sg, e, st, v) in &jac.ends {
                    if sg == seg && e == end && st == c {
                        an[r] += v;
                    }
                }
                let h = step(s.y[node * n + c]);
                let (mut sp, mut sm) = (sol.clone(), sol.clone());
                sp.segments[seg].y[node * n + c] += h;
                sm.segments[seg].y[node * n + c] -= h;
                let (gp, gm) = (coupling(&sp), coupling(&sm));
                for r in 0..ng {
                    let fd = (gp[r] - gm[r]) / (2.0 * h);
                    compare(an[r], fd, &|| {
                        format!("coupling {r}/segment {seg} {end:?} y{c}")
                    });
                }
            }
        }
    }
    worst
}

fn check_shapes<P: MultiSegmentProblem + ?Sized>(
    problem: &P,
    sol: &MultiSolution,
) -> Result<(), BvpError> {
    if sol.segments.len() != problem.n_segments() || sol.globals.len() != problem.n_globals() {
        return Err(BvpError::Invalid(format!(
            "guess has {} segments and {} globals, the problem {} and {}",
            sol.segments.len(),
            sol.globals.len(),
            problem.n_segments(),
            problem.n_globals()
        )));
    }
    for (seg, s) in sol.segments.iter().enumerate() {
        if s.n != problem.n_states(seg) || !s.p.is_empty() {
            return Err(BvpError::Invalid(format!(
                "segment {seg}: guess has {} states and {} parameters, the problem {} and 0",
                s.n,
                s.p.len(),
                problem.n_states(seg)
            )));
        }
        if problem.n_left(seg) > s.n {
            return Err(BvpError::Invalid(format!(
                "segment {seg}: {} left boundary rows for {} states",
                problem.n_left(seg),
                s.n
            )));
        }
    }
    Ok(())
}

/// For tests of problems of `k` segments in a row joined at `k − 1` junctions: the globals
/// each segment touches (segment `s` touches junction `s − 1` on its left and `s` on its
/// right; junction `j` is global `j`).
#[cfg(test)]
pub(crate) fn junction_globals(k: usize) -> Vec<Vec<usize>> {
    (0..k)
        .map(|s| {
            let mut v = vec![];
            if s >= 1 {
                v.push(s - 1);
            }
            if s + 1 < k {
                v.push(s);
            }
            v
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::Mirk6;

    /// `u'' = c u` (c > 0) on K unit segments [k, k+1], `u(0) = 1`, `u(K) = e^{−K√c}`: exact
    /// `u = e^{−√c s}`. Globals: the junction values `U_1 … U_{K−1}`; coupling: continuity of
    /// `u'` at each junction. Segment `k` has its own mesh and, if `eps` is small, a steep
    /// exponential (a boundary layer at `s = 0`).
    struct Piecewise {
        k: usize,
        c: f64,
        globals: Vec<Vec<usize>>,
    }

    impl Piecewise {
        fn new(k: usize, c: f64) -> Self {
            // Segment k touches U_k (if k ≥ 1) and U_{k+1} (if k + 1 ≤ K − 1); global j − 1
            // is U_j.
            Self {
                k,
                c,
                globals: junction_globals(k),
            }
        }
        fn exact(&self, s: f64) -> f64 {
            (-self.c.sqrt() * s).exp()
        }
        /// The segment's end values `(U_left, U_right)` from its local globals.
        fn end_values(&self, seg: usize, g: &[f64]) -> (f64, f64) {
            let left = if seg == 0 { 1.0 } else { g[0] };
            let right = if seg + 1 == self.k {
                self.exact(self.k as f64)
            } else {
                g[g.len() - 1]
            };
            (left, right)
        }
    }

    impl MultiSegmentProblem for Piecewise {
        fn n_segments(&self) -> usize {
            self.k
        }
        fn n_states(&self, _seg: usize) -> usize {
            2
        }
        fn n_left(&self, _seg: usize) -> usize {
            1
        }
        fn n_globals(&self) -> usize {
            self.k - 1
        }
        fn segment_globals(&self, seg: usize) -> &[usize] {
            &self.globals[seg]
        }
        fn rhs_batch(&self, _seg: usize, _s: &[f64], y: &[f64], _g: &[f64], f: &mut [f64]) {
            for (y, f) in y.chunks_exact(2).zip(f.chunks_exact_mut(2)) {
                f[0] = y[1];
                f[1] = self.c * y[0];
            }
        }
        fn rhs_jacobian_batch(
            &self,
            _seg: usize,
            _s: &[f64],
            _y: &[f64],
            _g: &[f64],
            j: &mut [f64],
        ) {
            for j in j.chunks_exact_mut(4) {
                j[1] = 1.0;
                j[2] = self.c;
            }
        }
        fn rhs_depends_on_globals(&self, _seg: usize) -> bool {
            false
        }
        fn rhs_globals_batch(&self, _: usize, _: &[f64], _: &[f64], _: &[f64], _: &mut [f64]) {}
        fn bc_left(&self, seg: usize, ya: &[f64], g: &[f64], out: &mut [f64]) {
            out[0] = ya[0] - self.end_values(seg, g).0;
        }
        fn bc_left_jacobian(
            &self,
            seg: usize,
            _ya: &[f64],
            _g: &[f64],
            dy: &mut [f64],
            dg: &mut [f64],
        ) {
            dy[0] = 1.0;
            if seg >= 1 {
                dg[0] = -1.0;
            }
        }
        fn bc_right(&self, seg: usize, yb: &[f64], g: &[f64], out: &mut [f64]) {
            out[0] = yb[0] - self.end_values(seg, g).1;
        }
        fn bc_right_jacobian(
            &self,
            seg: usize,
            _yb: &[f64],
            g: &[f64],
            dy: &mut [f64],
            dg: &mut [f64],
        ) {
            dy[0] = 1.0;
            if seg + 1 < self.k {
                dg[g.len() - 1] = -1.0;
            }
        }
        fn coupling(&self, ends: &Ends, _g: &[f64], out: &mut [f64]) {
            for j in 1..self.k {
                out[j - 1] = ends.right(j - 1)[1] - ends.left(j)[1];
            }
        }
        fn coupling_jacobian(&self, _ends: &Ends, _g: &[f64], jac: &mut CouplingJacobian) {
            for j in 1..self.k {
                jac.end(j - 1, j - 1, End::Right, 1, 1.0);
                jac.end(j - 1, j, End::Left, 1, -1.0);
            }
        }
    }

    fn uniform(a: f64, b: f64, nodes: usize) -> Vec<f64> {
        (0..nodes)
            .map(|i| a + (b - a) * i as f64 / (nodes - 1) as f64)
            .collect()
    }

    fn guess(k: usize, nodes: impl Fn(usize) -> usize, globals: usize) -> MultiSolution {
        let segments = (0..k)
            .map(|s| {
                let x = uniform(s as f64, s as f64 + 1.0, nodes(s));
                let y = vec![0.0; 2 * x.len()];
                Solution::guess(x, y, vec![], 2).unwrap()
            })
            .collect();
        MultiSolution::new(segments, vec![0.0; globals])
    }

    fn max_error(sol: &MultiSolution, exact: impl Fn(f64) -> f64) -> f64 {
        let mut worst = 0.0f64;
        for s in &sol.segments {
            for i in 0..=50 {
                let t = s.x[0] + (s.x[s.nodes() - 1] - s.x[0]) * i as f64 / 50.0;
                worst = worst.max((s.eval(t)[0] - exact(t)).abs());
            }
        }
        worst
    }

    #[test]
    fn a_piecewise_linear_problem_is_solved_to_its_tolerance() {
        let p = Piecewise::new(5, 16.0);
        let g = guess(5, |s| 3 + 2 * s, 4);
        let opts = SolverOptions {
            tol: 1e-8,
            ..SolverOptions::default()
        };
        let sol = solve_multi(&p, g, &opts).unwrap();
        let err = max_error(&sol, |s| p.exact(s));
        assert!(err < 1e-8, "error {err:e}");
        for (j, u) in sol.globals.iter().enumerate() {
            assert!((u - p.exact(j as f64 + 1.0)).abs() < 1e-9);
        }
        // Refined where the solution is steep: the first segment has the most nodes.
        let nodes: Vec<usize> = sol.segments.iter().map(Solution::nodes).collect();
        assert!(nodes[0] >= *nodes.iter().max().unwrap(), "{nodes:?}");
        // 4th order: the bisected meshes' solution is ~16× more accurate.
        let (fine, _) = solve_multi_fixed_mesh::<Lobatto4, _>(&p, sol.bisected(), &opts).unwrap();
        let e2 = max_error(&fine, |s| p.exact(s));
        assert!(e2 < err / 8.0, "{err:e} → {e2:e}");
    }

    /// `u'' = −λ u` on [0, 1] in two segments, `u(0) = u(1) = 0`, `u'(0) = π`: the eigenvalue
    /// `λ = π²` is a global that the segments' right-hand sides depend on; `u = sin πs`.
    struct Eigen {
        globals: [Vec<usize>; 2],
    }

    impl MultiSegmentProblem for Eigen {
        fn n_segments(&self) -> usize {
            2
        }
        fn n_states(&self, _: usize) -> usize {
            2
        }
        fn n_left(&self, _: usize) -> usize {
            1
        }
        fn n_globals(&self) -> usize {
            2
        }
        // Globals: [U(½), λ].
        fn segment_globals(&self, seg: usize) -> &[usize] {
            &self.globals[seg]
        }
        fn rhs_batch(&self, _: usize, _: &[f64], y: &[f64], g: &[f64], f: &mut [f64]) {
            for (y, f) in y.chunks_exact(2).zip(f.chunks_exact_mut(2)) {
                f[0] = y[1];
                f[1] = -g[1] * y[0];
            }
        }
        fn rhs_jacobian_batch(&self, _: usize, _: &[f64], _: &[f64], g: &[f64], j: &mut [f64]) {
            for j in j.chunks_exact_mut(4) {
                j[1] = 1.0;
                j[2] = -g[1];
            }
        }
        fn rhs_globals_batch(&self, _: usize, _: &[f64], y: &[f64], _: &[f64], d: &mut [f64]) {
            for (y, d) in y.chunks_exact(2).zip(d.chunks_exact_mut(4)) {
                d[3] = -y[0]; // row 1, global λ (local index 1)
            }
        }
        fn bc_left(&self, seg: usize, ya: &[f64], g: &[f64], out: &mut [f64]) {
            out[0] = ya[0] - if seg == 0 { 0.0 } else { g[0] };
        }
        fn bc_left_jacobian(
            &self,
            seg: usize,
            _: &[f64],
            _: &[f64],
            dy: &mut [f64],
            dg: &mut [f64],
        ) {
            dy[0] = 1.0;
            if seg == 1 {
                dg[0] = -1.0;
            }
        }
        fn bc_right(&self, seg: usize, yb: &[f64], g: &[f64], out: &mut [f64]) {
            out[0] = yb[0] - if seg == 0 { g[0] } else { 0.0 };
        }
        fn bc_right_jacobian(
            &self,
            seg: usize,
            _: &[f64],
            _: &[f64],
            dy: &mut [f64],
            dg: &mut [f64],
        ) {
            dy[0] = 1.0;
            if seg == 0 {
                dg[0] = -1.0;
            }
        }
        fn coupling(&self, ends: &Ends, _g: &[f64], out: &mut [f64]) {
            out[0] = ends.right(0)[1] - ends.left(1)[1];
            out[1] = ends.left(0)[1] - std::f64::consts::PI;
        }
        fn coupling_jacobian(&self, _: &Ends, _: &[f64], jac: &mut CouplingJacobian) {
            jac.end(0, 0, End::Right, 1, 1.0);
            jac.end(0, 1, End::Left, 1, -1.0);
            jac.end(1, 0, End::Left, 1, 1.0);
        }
    }

    /// A guess for [`Eigen`]: a parabola on two segments of 6 nodes.
    fn eigen_guess() -> MultiSolution {
        let segments = [(0.0, 0.5), (0.5, 1.0)]
            .into_iter()
            .map(|(a, b)| {
                let x = uniform(a, b, 6);
                let y = x
                    .iter()
                    .flat_map(|&s| [s * (1.0 - s) * 4.0, 4.0 - 8.0 * s])
                    .collect();
                Solution::guess(x, y, vec![], 2).unwrap()
            })
            .collect();
        MultiSolution::new(segments, vec![0.8, 8.0])
    }

    /// `∂/∂q` of [`Eigen`] with the normalization `u'(0) = π + q` (a datum in a coupling row).
    struct Normalization;
    impl MultiSegmentDerivative for Normalization {
        fn rhs_dq_batch(&self, _: usize, _: &[f64], _: &[f64], _: &[f64], _: &mut [f64]) {}
        fn bc_left_dq(&self, _: usize, _: &[f64], _: &[f64], _: &mut [f64]) {}
        fn bc_right_dq(&self, _: usize, _: &[f64], _: &[f64], _: &mut [f64]) {}
        fn coupling_dq(&self, _: &Ends, _: &[f64], out: &mut [f64]) {
            out[1] = -1.0;
        }
    }

    #[test]
    fn a_global_in_the_right_hand_side_is_found() {
        let p = Eigen {
            globals: [vec![0, 1], vec![0, 1]],
        };
        let opts = SolverOptions {
            tol: 1e-9,
            ..SolverOptions::default()
        };
        let (sol, mut lin) = solve_multi_linearized(&p, eigen_guess(), &opts, None).unwrap();
        let pi = std::f64::consts::PI;
        assert!(
            (sol.globals[1] - pi * pi).abs() < 1e-8,
            "λ = {}",
            sol.globals[1]
        );
        assert!(
            (sol.globals[0] - 1.0).abs() < 1e-9,
            "U = {}",
            sol.globals[0]
        );
        assert!(max_error(&sol, |s| (pi * s).sin()) < 1e-9);

        // Sensitivity to the normalization u'(0) = π + q: u scales by (π + q)/π, λ does not
        // move (a datum in a coupling row).
        let d = lin.sensitivity(&p, &Normalization).unwrap();
        assert!(d.globals[1].abs() < 1e-9, "dλ/dq = {}", d.globals[1]);
        assert!(
            (d.globals[0] - 1.0 / pi).abs() < 1e-9,
            "dU/dq = {}",
            d.globals[0]
        );
        for (s, ds) in sol.segments.iter().zip(&d.segments) {
            for (y, dy) in s.y.iter().zip(&ds.dy) {
                assert!((dy - y / pi).abs() < 1e-9);
            }
        }
    }

    /// `∂/∂c` of [`Piecewise`].
    struct PiecewiseDc {
        k: usize,
        c: f64,
    }

    impl MultiSegmentDerivative for PiecewiseDc {
        fn rhs_dq_batch(&self, _: usize, _: &[f64], y: &[f64], _: &[f64], out: &mut [f64]) {
            for (y, o) in y.chunks_exact(2).zip(out.chunks_exact_mut(2)) {
                o[1] = y[0];
            }
        }
        fn bc_left_dq(&self, _: usize, _: &[f64], _: &[f64], _: &mut [f64]) {}
        fn bc_right_dq(&self, seg: usize, _: &[f64], _: &[f64], out: &mut [f64]) {
            if seg + 1 == self.k {
                // −d/dc e^{−K√c}
                let kk = self.k as f64;
                out[0] = kk / (2.0 * self.c.sqrt()) * (-kk * self.c.sqrt()).exp();
            }
        }
        fn coupling_dq(&self, _: &Ends, _: &[f64], _: &mut [f64]) {}
    }

    struct Sharpening;
    impl MultiFamily for Sharpening {
        type Problem = Piecewise;
        type Derivative = PiecewiseDc;
        fn problem(&self, c: f64) -> Piecewise {
            Piecewise::new(3, c)
        }
        fn derivative(&self, c: f64) -> PiecewiseDc {
            PiecewiseDc { k: 3, c }
        }
    }

    #[test]
    fn continuation_follows_a_sharpening_layer() {
        // From c = 1 to c = 400 (a layer of width 1/20 at s = 0) in log steps; each target
        // is the discrete solution at that c, within the tolerance of the exact one.
        let opts = ContinuationOptions {
            scale: crate::StepScale::Log { floor: 1e-6 },
            initial_step: 0.5,
            max_step: 1.0,
            min_step: 1e-4,
            solver: SolverOptions {
                tol: 1e-7,
                ..SolverOptions::default()
            },
            ..ContinuationOptions::default()
        };
        let start =
            solve_multi(&Sharpening.problem(1.0), guess(3, |_| 5, 2), &opts.solver).unwrap();
        let mut seen = vec![];
        let end = multi_continuation(
            &Sharpening,
            start,
            None,
            1.0,
            &[20.0, 400.0],
            &opts,
            |_, c, sol, _| {
                let p = Piecewise::new(3, c);
                seen.push((c, max_error(sol, |s| p.exact(s))));
                Ok::<(), ()>(())
            },
        )
        .unwrap()
        .0;
        assert_eq!(seen.len(), 2);
        for (c, e) in seen {
            assert!(e < 1e-6, "c = {c}: error {e:e}");
        }
        assert!(end.segments[0].nodes() > end.segments[2].nodes());
    }

    #[test]
    fn tangents_match_finite_differences() {
        let opts = SolverOptions {
            tol: 1e-9,
            ..SolverOptions::default()
        };
        let at = |c: f64| solve_multi(&Piecewise::new(3, c), guess(3, |_| 30, 2), &opts).unwrap();
        let c = 4.0;
        let sol = at(c);
        let mut lin = MultiLinearization::<Lobatto4>::new(&Piecewise::new(3, c), &sol).unwrap();
        let t = lin
            .sensitivity(&Piecewise::new(3, c), &PiecewiseDc { k: 3, c })
            .unwrap();
        let h = 1e-5;
        for j in 0..2 {
            let fd = (at(c + h).globals[j] - at(c - h).globals[j]) / (2.0 * h);
            // The exact discrete derivative against the exact solution's (the discretization
            // error of the derivative is ~1e-9 here).
            let exact = -(j as f64 + 1.0) / (2.0 * c.sqrt()) * (-(j as f64 + 1.0) * c.sqrt()).exp();
            assert!((t.globals[j] - fd).abs() < 1e-7, "{} vs {fd}", t.globals[j]);
            assert!(
                (t.globals[j] - exact).abs() < 1e-7,
                "{} vs {exact}",
                t.globals[j]
            );
        }
    }

    #[test]
    fn the_cost_of_a_newton_step_is_linear_in_the_number_of_segments() {
        // The reduced system of a chain of segments is banded: K = 20 and K = 200 segments
        // give the same bandwidth, and the solution is right for both.
        for k in [20, 200] {
            let p = Piecewise::new(k, 0.01);
            let sol = solve_multi(&p, guess(k, |_| 4, k - 1), &SolverOptions::default()).unwrap();
            assert!(max_error(&sol, |s| p.exact(s)) < 1e-6);
            let mut ev = evaluate::<Lobatto4, _>(&p, &sol).unwrap();
            let fac = factor(&p, &sol, &mut ev).unwrap();
            assert_eq!(fac.reduced.dim(), k - 1);
        }
    }

    /// Largest error of the node values and globals against the exact solution.
    fn node_error(sol: &MultiSolution, exact: impl Fn(f64) -> f64) -> f64 {
        sol.segments
            .iter()
            .flat_map(|s| (0..s.nodes()).map(move |i| (s.x[i], s.node(i)[0])))
            .map(|(x, u)| (u - exact(x)).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn the_sixth_order_finish_converges_at_sixth_order() {
        // MIRK6 on the meshes of a 4th-order solution and on their bisection: the node error
        // falls ~64-fold (the 4th-order scheme's ~16-fold), with the globals' with it.
        let p = Piecewise::new(3, 9.0);
        let opts = SolverOptions {
            tol: 1e-5,
            ..SolverOptions::default()
        };
        let sol = solve_multi(&p, guess(3, |_| 8, 2), &opts).unwrap();
        let exact = |s: f64| p.exact(s);
        let e4 = node_error(&sol, exact);
        let (s6, _) = solve_multi_fixed_mesh::<Mirk6, _>(&p, sol.clone(), &opts).unwrap();
        let (f6, _) = solve_multi_fixed_mesh::<Mirk6, _>(&p, s6.bisected(), &opts).unwrap();
        let (e6, f6e) = (node_error(&s6, exact), node_error(&f6, exact));
        assert!(e6 < e4 / 10.0, "4th order {e4:e}, 6th {e6:e}");
        let ratio = e6 / f6e;
        assert!((40.0..100.0).contains(&ratio), "{e6:e} → {f6e:e}: {ratio}");
        for (j, u) in f6.globals.iter().enumerate() {
            assert!((u - exact(j as f64 + 1.0)).abs() <= 2.0 * f6e);
        }
    }

    #[test]
    fn sixth_order_sensitivities_are_the_exact_discrete_derivatives() {
        // dZ/dc of the MIRK6 solution on fixed meshes against central differences of MIRK6
        // solves on the same meshes (the discrete solution is smooth in c: differences of
        // step 1e-5 agree with its exact derivative to ~1e-10).
        let opts = SolverOptions {
            tol: 1e-6,
            ..SolverOptions::default()
        };
        let c = 4.0;
        let base = solve_multi(&Piecewise::new(3, c), guess(3, |_| 10, 2), &opts).unwrap();
        let at = |c: f64| {
            solve_multi_fixed_mesh::<Mirk6, _>(&Piecewise::new(3, c), base.clone(), &opts).unwrap()
        };
        let (sol, mut lin) = at(c);
        let t = lin
            .sensitivity(&Piecewise::new(3, c), &PiecewiseDc { k: 3, c })
            .unwrap();
        let h = 1e-5;
        let (up, down) = (at(c + h).0, at(c - h).0);
        for j in 0..2 {
            let fd = (up.globals[j] - down.globals[j]) / (2.0 * h);
            assert!((t.globals[j] - fd).abs() < 1e-9, "{} vs {fd}", t.globals[j]);
        }
        for (seg, ds) in t.segments.iter().enumerate() {
            for (i, d) in ds.dy.iter().enumerate() {
                let fd = (up.segments[seg].y[i] - down.segments[seg].y[i]) / (2.0 * h);
                assert!((d - fd).abs() < 1e-9, "segment {seg}, {i}: {d} vs {fd}");
            }
        }
        // The stage derivatives: the quadrature of u over each segment (Boole's rule on the
        // stages) differentiated two ways.
        let (_, stages) = lin
            .sensitivity_with_stages(&Piecewise::new(3, c), &PiecewiseDc { k: 3, c })
            .unwrap();
        let integral = |sol: &MultiSolution, st: &[Stages]| -> f64 {
            let w = Mirk6::STAGES;
            sol.segments
                .iter()
                .zip(st)
                .map(|(s, st)| {
                    (0..s.nodes() - 1)
                        .map(|i| {
                            let h = s.x[i + 1] - s.x[i];
                            // ∫ u' by Boole's rule, the first state's slope.
                            let (left, right) = (st.f_nodes[2 * i], st.f_nodes[2 * i + 2]);
                            w.interval(h, left, right, |r| st.f[r][2 * i])
                        })
                        .sum::<f64>()
                })
                .sum()
        };
        let value = |c: f64| {
            let (s, l) = at(c);
            integral(&s, &l.stages())
        };
        let fd = (value(c + h) - value(c - h)) / (2.0 * h);
        let exact = integral(&sol, &stages);
        assert!((exact - fd).abs() < 1e-9, "{exact} vs {fd}");
    }

    #[test]
    fn a_global_in_the_right_hand_side_is_found_at_sixth_order() {
        // The eigenvalue problem (λ a global of both segments' right-hand sides): MIRK6 on
        // the 4th-order meshes moves λ to π² within the 6th-order error, and the sensitivity
        // to the normalization is exact (its solve goes through the globals' columns, where
        // ∂F/∂λ enters by the right-hand side).
        let p = Eigen {
            globals: [vec![0, 1], vec![0, 1]],
        };
        let opts = SolverOptions {
            tol: 1e-5,
            ..SolverOptions::default()
        };
        let sol = solve_multi(&p, eigen_guess(), &opts).unwrap();
        let pi = std::f64::consts::PI;
        let (s6, lin6) = solve_multi_fixed_mesh::<Mirk6, _>(&p, sol.clone(), &opts).unwrap();
        let (e4, e6) = (
            (sol.globals[1] - pi * pi).abs(),
            (s6.globals[1] - pi * pi).abs(),
        );
        assert!(e6 < e4 / 10.0, "λ error: 4th order {e4:e}, 6th {e6:e}");
        // The globals' columns of the Newton matrix (∂F/∂λ through the right-hand side) are
        // exercised by the factorization: the sensitivity to the normalization is exact.
        let mut lin6 = lin6;
        let d = lin6.sensitivity(&p, &Normalization).unwrap();
        assert!(d.globals[1].abs() < 1e-9, "dλ/dq = {}", d.globals[1]);
        for (s, ds) in s6.segments.iter().zip(&d.segments) {
            for (y, dy) in s.y.iter().zip(&ds.dy) {
                assert!((dy - y / pi).abs() < 1e-9);
            }
        }
    }
}
