//! The solver: damped Newton on the collocation equations, residual-controlled mesh
//! refinement, uniform bisection for global error estimates, and exact sensitivities.

use crate::abd::{AbdLu, AbdMatrix};
use crate::collocation::{self, Workspace};
use crate::error::BvpError;
use crate::newton::{damped_newton, rescale_weights, NewtonSystem, Persistence};
use crate::problem::{BvpProblem, DataDerivative};
use crate::stages::{Linearized, StageScheme, Stages};

/// A discretization of a two-point problem as Newton and the problems built on it (the
/// multi-segment solver, [`crate::multiseg`]) see it: its residual and Newton matrix on a
/// mesh, with the scratch they share, its stages and its derivatives with respect to data.
/// Implemented by the two schemes, [`Lobatto4`] and [`Mirk6`].
pub trait Scheme {
    /// Scratch and evaluations at one point on one mesh.
    type Workspace: Default;
    /// The scheme's stages and quadrature.
    const STAGES: StageScheme;
    /// The residual in ABD row order; `false` if not finite.
    fn residual<P: BvpProblem + ?Sized>(
        problem: &P,
        x: &[f64],
        y: &[f64],
        p: &[f64],
        ws: &mut Self::Workspace,
        out: &mut [f64],
    ) -> bool;
    /// The Newton matrix at the point of the last residual.
    fn jacobian<P: BvpProblem + ?Sized>(
        problem: &P,
        x: &[f64],
        y: &[f64],
        p: &[f64],
        ws: &mut Self::Workspace,
    ) -> AbdMatrix;
    /// Hand a Newton matrix back for reuse.
    fn recycle(_ws: &mut Self::Workspace, _a: AbdMatrix) {}
    /// `f` at the nodes, from the last residual.
    fn slopes(ws: &Self::Workspace) -> &[f64];
    /// The abscissae and values of the interior stages of the last residual, one pair per
    /// stage in the order of [`Stages`].
    fn stage_points(ws: &Self::Workspace) -> Vec<(&[f64], &[f64])>;
    /// The interval rows of `∂F/∂q` (ABD row order; the boundary rows and the parameter rows
    /// of each block untouched) for a datum whose `∂f/∂q` is `fq` at the nodes and
    /// `fq_stages[r]` at stage `r`; `ws` holds the residual at `(x, y, p)` (the stages'
    /// Jacobians are evaluated if the Newton matrix was not assembled there).
    #[allow(clippy::too_many_arguments)]
    fn data_rows<P: BvpProblem + ?Sized>(
        problem: &P,
        x: &[f64],
        y: &[f64],
        p: &[f64],
        ws: &mut Self::Workspace,
        fq: &[f64],
        fq_stages: &[Vec<f64>],
        out: &mut [f64],
    );
    /// The node slopes and stages of the last residual.
    fn stages(ws: &Self::Workspace) -> Stages;
    /// The derivatives of the slopes and stages along a derivative `(dy, dp)` of the solution
    /// for a datum whose direct forcing is `fq` (nodes) and `fq_stages` (stages), consumed;
    /// `ws` from the Newton matrix at the point.
    fn stage_derivatives(
        x: &[f64],
        shape: (usize, usize),
        d: (&[f64], &[f64]),
        fq: Vec<f64>,
        fq_stages: Vec<Vec<f64>>,
        ws: &Self::Workspace,
    ) -> Stages;
    /// For a scheme whose interpolant needs them (MIRK6's quintic one), `y''` at the nodes
    /// of the solution `(x, y, p)` of the last residual; `None` for the cubic Hermite
    /// interpolant of the 4th-order scheme.
    fn second_derivatives<P: BvpProblem + ?Sized>(
        problem: &P,
        x: &[f64],
        y: &[f64],
        p: &[f64],
        ws: &mut Self::Workspace,
    ) -> Option<Vec<f64>>;
}

/// `∂F/∂q` of the scheme `S`'s equations with respect to one datum `q` (ABD row order), and
/// the `∂f/∂q` it was built from at the nodes (node-major) and at the stages (one vector per
/// stage, interval-major). `ws` holds the residual at `(x, y, p)`.
pub(crate) fn data_terms<S: Scheme, P: BvpProblem + ?Sized, D: DataDerivative + ?Sized>(
    problem: &P,
    d: &D,
    x: &[f64],
    y: &[f64],
    p: &[f64],
    ws: &mut S::Workspace,
) -> (Vec<f64>, Vec<f64>, Vec<Vec<f64>>) {
    let (n, m) = (problem.n_states(), problem.n_states() + problem.n_params());
    let na = problem.n_left();
    let nodes = x.len();
    let mut rows = vec![0.0; nodes * m];
    d.bc_left_dq(&y[..n], p, &mut rows[..na]);
    let mut fq = vec![0.0; nodes * n];
    d.rhs_dq_batch(x, y, p, &mut fq);
    let fq_stages: Vec<Vec<f64>> = S::stage_points(ws)
        .into_iter()
        .map(|(xs, ys)| {
            let mut v = vec![0.0; xs.len() * n];
            d.rhs_dq_batch(xs, ys, p, &mut v);
            v
        })
        .collect();
    S::data_rows(problem, x, y, p, ws, &fq, &fq_stages, &mut rows);
    let off = na + (nodes - 1) * m;
    d.bc_right_dq(&y[(nodes - 1) * n..], p, &mut rows[off..]);
    (rows, fq, fq_stages)
}

/// The 3-stage Lobatto IIIA scheme ([`collocation`]).
pub struct Lobatto4;

impl Scheme for Lobatto4 {
    type Workspace = Workspace;
    const STAGES: StageScheme = crate::stages::LOBATTO4;
    fn residual<P: BvpProblem + ?Sized>(
        problem: &P,
        x: &[f64],
        y: &[f64],
        p: &[f64],
        ws: &mut Workspace,
        out: &mut [f64],
    ) -> bool {
        collocation::residual(problem, x, y, p, ws, out)
    }
    fn jacobian<P: BvpProblem + ?Sized>(
        problem: &P,
        x: &[f64],
        y: &[f64],
        p: &[f64],
        ws: &mut Workspace,
    ) -> AbdMatrix {
        collocation::jacobian(problem, x, y, p, ws)
    }
    fn recycle(ws: &mut Workspace, a: AbdMatrix) {
        ws.recycle(a);
    }
    fn slopes(ws: &Workspace) -> &[f64] {
        &ws.f
    }
    fn stage_points(ws: &Workspace) -> Vec<(&[f64], &[f64])> {
        vec![(&ws.xmid, &ws.ymid)]
    }
    fn data_rows<P: BvpProblem + ?Sized>(
        problem: &P,
        x: &[f64],
        _y: &[f64],
        p: &[f64],
        ws: &mut Workspace,
        fq: &[f64],
        fq_stages: &[Vec<f64>],
        out: &mut [f64],
    ) {
        let n = problem.n_states();
        collocation::ensure_mid_jacobians(problem, p, ws);
        collocation::interval_data_rows(
            n,
            n + problem.n_params(),
            problem.n_left(),
            x,
            ws,
            fq,
            &fq_stages[0],
            out,
        );
    }
    fn stages(ws: &Workspace) -> Stages {
        Stages {
            f_nodes: ws.f.clone(),
            y: vec![ws.ymid.clone()],
            f: vec![ws.fmid.clone()],
        }
    }
    fn stage_derivatives(
        x: &[f64],
        (n, k): (usize, usize),
        (dy, dp): (&[f64], &[f64]),
        fq: Vec<f64>,
        mut fq_stages: Vec<Vec<f64>>,
        ws: &Workspace,
    ) -> Stages {
        let terms = collocation::DataTerms {
            rows: vec![],
            at_nodes: fq,
            at_midpoints: fq_stages.swap_remove(0),
        };
        collocation::stage_derivatives(x, n, k, dy, dp, &terms, ws)
    }
    fn second_derivatives<P: BvpProblem + ?Sized>(
        _problem: &P,
        _x: &[f64],
        _y: &[f64],
        _p: &[f64],
        _ws: &mut Workspace,
    ) -> Option<Vec<f64>> {
        None
    }
}

/// The 5-stage MIRK6 scheme ([`crate::mirk6`]).
pub struct Mirk6;

impl Scheme for Mirk6 {
    type Workspace = crate::mirk6::Workspace;
    const STAGES: StageScheme = crate::stages::MIRK6;
    fn residual<P: BvpProblem + ?Sized>(
        problem: &P,
        x: &[f64],
        y: &[f64],
        p: &[f64],
        ws: &mut Self::Workspace,
        out: &mut [f64],
    ) -> bool {
        crate::mirk6::residual(problem, x, y, p, ws, out)
    }
    fn jacobian<P: BvpProblem + ?Sized>(
        problem: &P,
        x: &[f64],
        y: &[f64],
        p: &[f64],
        ws: &mut Self::Workspace,
    ) -> AbdMatrix {
        crate::mirk6::jacobian(problem, x, y, p, ws)
    }
    fn slopes(ws: &Self::Workspace) -> &[f64] {
        ws.slopes()
    }
    fn stage_points(ws: &Self::Workspace) -> Vec<(&[f64], &[f64])> {
        ws.stage_points()
    }
    fn data_rows<P: BvpProblem + ?Sized>(
        problem: &P,
        x: &[f64],
        y: &[f64],
        p: &[f64],
        ws: &mut Self::Workspace,
        fq: &[f64],
        fq_stages: &[Vec<f64>],
        out: &mut [f64],
    ) {
        crate::mirk6::ensure_jacobians(problem, x, y, p, ws);
        crate::mirk6::interval_data_rows(problem, x, ws, fq, fq_stages, out);
    }
    fn stages(ws: &Self::Workspace) -> Stages {
        ws.stages().clone()
    }
    fn stage_derivatives(
        x: &[f64],
        shape: (usize, usize),
        d: (&[f64], &[f64]),
        fq: Vec<f64>,
        fq_stages: Vec<Vec<f64>>,
        ws: &Self::Workspace,
    ) -> Stages {
        crate::mirk6::tangent_stages(x, shape, d, fq, fq_stages, ws)
    }
    fn second_derivatives<P: BvpProblem + ?Sized>(
        problem: &P,
        x: &[f64],
        y: &[f64],
        p: &[f64],
        ws: &mut Self::Workspace,
    ) -> Option<Vec<f64>> {
        crate::mirk6::ensure_jacobians(problem, x, y, p, ws);
        Some(crate::mirk6::second_derivatives_of(problem, x, y, p, ws))
    }
}

/// Options of [`solve`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverOptions {
    /// Target for the RMS relative ODE residual of the interpolant on every interval.
    pub tol: f64,
    /// Node budget.
    pub max_nodes: usize,
    /// Newton stops when the weighted max-norm of the correction falls below this.
    pub newton_tol: f64,
    /// Newton iterations per mesh before giving up.
    pub max_newton_iterations: usize,
    /// Rounds of mesh refinement before giving up.
    pub max_refinements: usize,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            tol: 1e-6,
            max_nodes: 50_000,
            newton_tol: 1e-10,
            max_newton_iterations: 40,
            max_refinements: 30,
        }
    }
}

/// A discrete solution: node values, parameters and the RHS at the nodes (which, with the
/// node values, defines the C¹ cubic Hermite interpolant of the collocation solution).
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// Mesh nodes, strictly increasing.
    pub x: Vec<f64>,
    /// States, node-major: `y[i * n + j]`.
    pub y: Vec<f64>,
    /// Unknown parameters.
    pub p: Vec<f64>,
    /// `f(x_i, y_i, p)`, node-major.
    pub f: Vec<f64>,
    /// Number of states.
    pub n: usize,
    /// Largest RMS relative residual over the intervals (NaN if not computed).
    pub max_residual: f64,
    /// Newton iterations spent in the last solve (all meshes).
    pub newton_iterations: usize,
}

impl Solution {
    /// A guess (no `f` yet) from node values.
    pub fn guess(x: Vec<f64>, y: Vec<f64>, p: Vec<f64>, n: usize) -> Result<Self, BvpError> {
        if x.len() < 2 {
            return Err(BvpError::Invalid(
                "the mesh needs at least two nodes".into(),
            ));
        }
        if x.iter().any(|v| !v.is_finite()) || x.windows(2).any(|w| w[1] <= w[0]) {
            return Err(BvpError::Invalid(
                "mesh nodes must be finite and strictly increasing".into(),
            ));
        }
        if y.len() != x.len() * n {
            return Err(BvpError::Invalid(format!(
                "guess has {} state values, expected {} nodes × {} states",
                y.len(),
                x.len(),
                n
            )));
        }
        let f = vec![0.0; y.len()];
        Ok(Self {
            x,
            y,
            p,
            f,
            n,
            max_residual: f64::NAN,
            newton_iterations: 0,
        })
    }

    /// Number of mesh nodes.
    pub fn nodes(&self) -> usize {
        self.x.len()
    }

    /// States at node `i`.
    pub fn node(&self, i: usize) -> &[f64] {
        &self.y[i * self.n..(i + 1) * self.n]
    }

    /// Interval index containing `s` (clamped to the mesh).
    fn interval(&self, s: f64) -> (usize, f64) {
        let nodes = self.x.len();
        let i = match self
            .x
            .binary_search_by(|v| v.partial_cmp(&s).unwrap_or(std::cmp::Ordering::Less))
        {
            Ok(i) => i.min(nodes - 2),
            Err(i) => i.saturating_sub(1).min(nodes - 2),
        };
        let t = ((s - self.x[i]) / (self.x[i + 1] - self.x[i])).clamp(0.0, 1.0);
        (i, t)
    }

    /// Value of the interpolant at `s` (clamped to the mesh).
    pub fn eval(&self, s: f64) -> Vec<f64> {
        let (i, t) = self.interval(s);
        let mut v = vec![0.0; self.n];
        let mut d = vec![0.0; self.n];
        collocation::hermite(&self.x, &self.y, &self.f, self.n, i, t, &mut v, &mut d);
        v
    }

    /// Interpolate this solution onto a new mesh (a guess for a solve there).
    pub fn resample(&self, x: Vec<f64>) -> Solution {
        let n = self.n;
        let mut y = vec![0.0; x.len() * n];
        let mut d = vec![0.0; n];
        for (j, &s) in x.iter().enumerate() {
            let (i, t) = self.interval(s);
            collocation::hermite(
                &self.x,
                &self.y,
                &self.f,
                n,
                i,
                t,
                &mut y[j * n..(j + 1) * n],
                &mut d,
            );
        }
        let f = vec![0.0; y.len()];
        Solution {
            x,
            y,
            p: self.p.clone(),
            f,
            n,
            max_residual: f64::NAN,
            newton_iterations: 0,
        }
    }

    /// The mesh with an even number of intervals: itself, or with its largest interval
    /// bisected (so that [`Solution::halved_mesh`] exists).
    pub fn even_mesh(&self) -> Vec<f64> {
        let mut x = self.x.clone();
        if !(x.len() - 1).is_multiple_of(2) {
            let widest = (0..x.len() - 1)
                .max_by(|&a, &b| (x[a + 1] - x[a]).total_cmp(&(x[b + 1] - x[b])))
                .expect("a mesh has an interval");
            x.insert(widest + 1, 0.5 * (x[widest] + x[widest + 1]));
        }
        x
    }

    /// Every other node of the mesh (the mesh of which this one is the bisection), if it has
    /// an even number of intervals (at least two).
    pub fn halved_mesh(&self) -> Option<Vec<f64>> {
        let intervals = self.x.len() - 1;
        (intervals >= 2 && intervals.is_multiple_of(2))
            .then(|| self.x.iter().step_by(2).copied().collect())
    }

    /// The mesh with every interval bisected.
    pub fn bisected_mesh(&self) -> Vec<f64> {
        let mut x = Vec::with_capacity(2 * self.x.len() - 1);
        for w in self.x.windows(2) {
            x.push(w[0]);
            x.push(0.5 * (w[0] + w[1]));
        }
        x.push(*self.x.last().expect("mesh is non-empty"));
        x
    }
}

/// Weights of the Newton norm: `1 / (1 + max |component|)` per state and parameter.
#[allow(clippy::needless_range_loop)] // index loops, as in the formulas
pub(crate) fn weights(sol: &Solution, k: usize) -> Vec<f64> {
    let n = sol.n;
    let m = n + k;
    let mut w = vec![0.0f64; m];
    for i in 0..sol.nodes() {
        for j in 0..n {
            w[j] = w[j].max(sol.y[i * n + j].abs());
        }
    }
    for j in 0..k {
        w[n + j] = sol.p[j].abs();
    }
    w.iter().map(|v| 1.0 / (1.0 + v)).collect()
}

/// `max_i |δ_i w_i|` (weights repeating per node); NaN if any entry is NaN.
fn weighted_norm(delta: &[f64], w: &[f64]) -> f64 {
    let mut worst: f64 = 0.0;
    for block in delta.chunks(w.len()) {
        for (d, w) in block.iter().zip(w) {
            let a = (d * w).abs();
            if a > worst || a.is_nan() {
                worst = a;
            }
        }
        if worst.is_nan() {
            break;
        }
    }
    worst
}

/// `out = −res` (reusing `out`'s buffer): the right-hand side of a Newton correction.
fn negate_into(res: &[f64], out: &mut Vec<f64>) {
    out.clear();
    out.extend(res.iter().map(|v| -v));
}

fn apply_step(sol: &mut Solution, delta: &[f64], k: usize, scale: f64) {
    let n = sol.n;
    let m = n + k;
    for i in 0..sol.nodes() {
        for j in 0..n {
            sol.y[i * n + j] += scale * delta[i * m + j];
        }
    }
    for j in 0..k {
        sol.p[j] += scale * delta[n + j];
    }
}

/// Damped Newton on a fixed mesh. On success `sol` holds the converged solution (with `f`
/// filled) and the collocation residual is returned along with the workspace.
pub fn newton<P: BvpProblem + ?Sized>(
    problem: &P,
    sol: &mut Solution,
    opts: &SolverOptions,
) -> Result<(Workspace, Vec<f64>, usize), BvpError> {
    newton_from(problem, sol, opts, None)
}

/// [`newton`], first trying chord steps with `reuse`, the factored Newton matrix of a nearby
/// problem (the previous continuation step's), if it is on the same mesh: while its corrections
/// contract by 10× per step they converge at the cost of a residual and a solve each; when
/// they stop contracting, Newton proper takes over from the best point reached.
fn newton_from<P: BvpProblem + ?Sized>(
    problem: &P,
    sol: &mut Solution,
    opts: &SolverOptions,
    reuse: Option<&Linearization>,
) -> Result<(Workspace, Vec<f64>, usize), BvpError> {
    newton_generic::<Lobatto4, P>(problem, sol, opts, reuse.map(|l| (&l.x[..], &l.lu)))
}

/// [`newton`] for the scheme `S` (used for the MIRK6 finish, [`crate::mirk6`]): the converged
/// solution's workspace and the iterations.
pub(crate) fn newton_with<S: Scheme, P: BvpProblem + ?Sized>(
    problem: &P,
    sol: &mut Solution,
    opts: &SolverOptions,
) -> Result<(S::Workspace, usize), BvpError> {
    newton_generic::<S, P>(problem, sol, opts, None).map(|(ws, _, iters)| (ws, iters))
}

/// The damped Newton iteration of [`newton_from`] ([`crate::newton`]), for the scheme `S`;
/// `reuse`: a mesh and a factored Newton matrix on it to try chord steps with first.
fn newton_generic<S: Scheme, P: BvpProblem + ?Sized>(
    problem: &P,
    sol: &mut Solution,
    opts: &SolverOptions,
    reuse: Option<(&[f64], &AbdLu)>,
) -> Result<(S::Workspace, Vec<f64>, usize), BvpError> {
    let n = problem.n_states();
    let k = problem.n_params();
    if sol.n != n || sol.p.len() != k {
        return Err(BvpError::Invalid(format!(
            "guess has {} states and {} parameters, the problem {} and {}",
            sol.n,
            sol.p.len(),
            n,
            k
        )));
    }
    let size = collocation::system_size(problem, sol.nodes());
    let same_mesh = |(x, lu): &(&[f64], &AbdLu)| *x == sol.x.as_slice() && lu.dim() == size;
    let reuse = reuse.filter(same_mesh).map(|(_, lu)| lu);
    let mut sys = OneSegment::<S, P> {
        problem,
        w: weights(sol, k),
        sol,
        k,
        ws: S::Workspace::default(),
        res: vec![0.0; size],
        saved: Default::default(),
    };
    let (iters, _, _) = damped_newton(&mut sys, opts, reuse, Persistence::Budget)?;
    let OneSegment { sol, ws, res, .. } = sys;
    sol.f.copy_from_slice(S::slopes(&ws));
    Ok((ws, res, iters))
}

/// One two-point problem under the scheme `S`, at the iterate `sol`, as Newton sees it.
struct OneSegment<'a, S: Scheme, P: ?Sized> {
    problem: &'a P,
    sol: &'a mut Solution,
    k: usize,
    ws: S::Workspace,
    /// The residual at the iterate (ABD row order).
    res: Vec<f64>,
    /// The Newton norm's weights.
    w: Vec<f64>,
    /// Two saved iterates `(y, p)`.
    saved: [(Vec<f64>, Vec<f64>); 2],
}

impl<S: Scheme, P: BvpProblem + ?Sized> NewtonSystem for OneSegment<'_, S, P> {
    type Factor = AbdLu;
    fn residual(&mut self) -> bool {
        let sol = &self.sol;
        S::residual(
            self.problem,
            &sol.x,
            &sol.y,
            &sol.p,
            &mut self.ws,
            &mut self.res,
        )
    }
    fn factor(&mut self) -> Result<AbdLu, BvpError> {
        let sol = &self.sol;
        let jac = S::jacobian(self.problem, &sol.x, &sol.y, &sol.p, &mut self.ws);
        let lu = jac.factor()?;
        S::recycle(&mut self.ws, jac);
        Ok(lu)
    }
    fn correction(&mut self, f: &AbdLu, out: &mut Vec<f64>) {
        negate_into(&self.res, out);
        f.solve_in_place(out);
    }
    fn norm(&self, step: &[f64]) -> f64 {
        weighted_norm(step, &self.w)
    }
    fn rescale(&mut self) {
        rescale_weights(&mut self.w, &weights(self.sol, self.k));
    }
    fn apply(&mut self, step: &[f64], scale: f64) {
        apply_step(self.sol, step, self.k, scale);
    }
    fn save(&mut self, slot: usize) {
        let (y, p) = &mut self.saved[slot];
        y.clone_from(&self.sol.y);
        p.clone_from(&self.sol.p);
    }
    fn restore(&mut self, slot: usize) {
        let (y, p) = &self.saved[slot];
        self.sol.y.copy_from_slice(y);
        self.sol.p.copy_from_slice(p);
    }
}

/// Insert nodes where the residual exceeds `threshold`: one where it is below `100 tol`, two
/// otherwise (scipy's rule, with `threshold = tol`).
fn refine_mesh(x: &[f64], rms: &[f64], threshold: f64, tol: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(x.len() * 2);
    for i in 0..x.len() - 1 {
        out.push(x[i]);
        let h = x[i + 1] - x[i];
        if rms[i] > 100.0 * tol {
            out.push(x[i] + h / 3.0);
            out.push(x[i] + 2.0 * h / 3.0);
        } else if rms[i] > threshold {
            out.push(x[i] + 0.5 * h);
        }
    }
    out.push(*x.last().expect("mesh is non-empty"));
    out
}

/// The refined mesh of a round whose interval residuals are `rms` (largest `worst`; the
/// previous round's largest `previous`). A round that did not halve the largest residual is
/// creeping: refining only the intervals above the tolerance raises their neighbours just
/// below it over it (a stiff problem's residual amplifies the interpolant's error by
/// `|∂f/∂y|`), a few intervals per round. Such a round also refines the intervals within a
/// factor [`CREEP_MARGIN`] of the tolerance.
pub(crate) fn refined_mesh(
    x: &[f64],
    rms: &[f64],
    worst: f64,
    previous: f64,
    tol: f64,
) -> Vec<f64> {
    let threshold = if worst > 0.5 * previous {
        CREEP_MARGIN * tol
    } else {
        tol
    };
    refine_mesh(x, rms, threshold, tol)
}

/// The fraction of the tolerance above which a creeping refinement round inserts nodes
/// ([`solve`]). On Cash's problems 12–14 at ε = 1e-8 (`crates/bvp-testset`) plain rounds
/// refined 2–4 intervals each and needed 200–250 of them.
const CREEP_MARGIN: f64 = 0.5;

/// Solve the BVP from a guess: Newton on the current mesh, then refine where the residual is
/// above `opts.tol`, until it is below everywhere.
pub fn solve<P: BvpProblem + ?Sized>(
    problem: &P,
    guess: Solution,
    opts: &SolverOptions,
) -> Result<Solution, BvpError> {
    solve_with_workspace(problem, guess, opts, None).map(|(sol, _)| sol)
}

/// [`solve`], and the factored Newton matrix at the solution (for sensitivities or the next
/// continuation predictor). The collocation residual of the last Newton iteration is reused,
/// so this costs one Jacobian and one factorization more than [`solve`].
///
/// `previous`: the linearization of a nearby problem (the previous continuation step), whose
/// factorization Newton tries first on the guess's mesh (chord steps; see [`newton`]).
pub fn solve_linearized<P: BvpProblem + ?Sized>(
    problem: &P,
    guess: Solution,
    opts: &SolverOptions,
    previous: Option<&Linearization>,
) -> Result<(Solution, Linearization), BvpError> {
    let (sol, ws) = solve_with_workspace(problem, guess, opts, previous)?;
    let lin = Linearization::with_workspace(problem, &sol, ws)?;
    Ok((sol, lin))
}

/// [`solve`], with the Newton workspace holding the residual evaluation at the solution.
fn solve_with_workspace<P: BvpProblem + ?Sized>(
    problem: &P,
    guess: Solution,
    opts: &SolverOptions,
    reuse: Option<&Linearization>,
) -> Result<(Solution, Workspace), BvpError> {
    let mut sol = guess;
    let mut total_iters = 0;
    let mut worst = f64::NAN;
    let mut previous = f64::INFINITY;
    for round in 0..=opts.max_refinements {
        let chord = if round == 0 { reuse } else { None };
        let (ws, res, iters) = newton_from(problem, &mut sol, opts, chord)?;
        total_iters += iters;
        let rms = collocation::rms_residuals(problem, &sol.x, &sol.y, &sol.p, &ws, &res);
        worst = rms.iter().copied().fold(0.0, f64::max);
        sol.max_residual = worst;
        sol.newton_iterations = total_iters;
        if worst <= opts.tol {
            return Ok((sol, ws));
        }
        let x = refined_mesh(&sol.x, &rms, worst, previous, opts.tol);
        previous = worst;
        if x.len() > opts.max_nodes {
            return Err(BvpError::TooManyNodes {
                max_nodes: opts.max_nodes,
                residual: worst,
            });
        }
        sol = sol.resample(x);
    }
    Err(BvpError::RefinementsExhausted {
        rounds: opts.max_refinements,
        nodes: sol.nodes(),
        residual: worst,
    })
}

/// Solve on a fixed mesh (no refinement): used for the bisected-mesh error estimate.
pub fn solve_fixed_mesh<P: BvpProblem + ?Sized>(
    problem: &P,
    guess: Solution,
    opts: &SolverOptions,
) -> Result<Solution, BvpError> {
    let mut sol = guess;
    let (ws, res, iters) = newton(problem, &mut sol, opts)?;
    let rms = collocation::rms_residuals(problem, &sol.x, &sol.y, &sol.p, &ws, &res);
    sol.max_residual = rms.iter().copied().fold(0.0, f64::max);
    sol.newton_iterations = iters;
    Ok(sol)
}

/// [`solve_fixed_mesh`] and the factored Newton matrix at the solution (as
/// [`solve_linearized`]). The residual of the interpolant is not evaluated (`max_residual`
/// is NaN): on a fixed mesh nothing is decided by it.
pub fn solve_fixed_mesh_linearized<P: BvpProblem + ?Sized>(
    problem: &P,
    guess: Solution,
    opts: &SolverOptions,
) -> Result<(Solution, Linearization), BvpError> {
    let mut sol = guess;
    let (ws, _, iters) = newton(problem, &mut sol, opts)?;
    sol.max_residual = f64::NAN;
    sol.newton_iterations = iters;
    let lin = Linearization::with_workspace(problem, &sol, ws)?;
    Ok((sol, lin))
}

/// The derivative of a discrete solution with respect to a datum: node values (node-major)
/// and parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensitivity {
    /// `dy_i/dq`, node-major.
    pub dy: Vec<f64>,
    /// `dp/dq`.
    pub dp: Vec<f64>,
}

/// A converged solution's factored Newton matrix, for exact derivatives of the discrete
/// solution with respect to the problem's data (implicit-function theorem: `J dZ/dq = −∂F/∂q`).
/// One factorization serves any number of data.
pub struct Linearization {
    x: Vec<f64>,
    y: Vec<f64>,
    p: Vec<f64>,
    ws: Workspace,
    lu: AbdLu,
    /// The solution's node slopes and midpoint stages (copied from `ws` when first asked for:
    /// the continuation's linearizations never are).
    stages: std::cell::OnceCell<Stages>,
}

impl Linearization {
    /// The sign (±1) of the determinant of the Newton matrix ([`AbdLu::det_sign`]): along a
    /// continuation path it changes where the path passes a fold or a branch point.
    pub fn det_sign(&self) -> f64 {
        self.lu.det_sign()
    }

    /// Factor the Newton matrix of `problem` at `sol` (a converged solution).
    pub fn new<P: BvpProblem + ?Sized>(problem: &P, sol: &Solution) -> Result<Self, BvpError> {
        let mut ws = Workspace::default();
        let mut res = vec![0.0; collocation::system_size(problem, sol.nodes())];
        if !collocation::residual(problem, &sol.x, &sol.y, &sol.p, &mut ws, &mut res) {
            return Err(BvpError::NonFinite);
        }
        Self::with_workspace(problem, sol, ws)
    }

    /// The factored Newton matrix at `Z = 0` of a linear problem (`f` linear in `(y, p)`, so
    /// that `f(s, 0, 0) = 0`; the boundary conditions affine), on the mesh of `zero` (a
    /// solution that is zero everywhere). The slopes and stages there are zero and `f` is not
    /// evaluated; sensitivities are the solutions of the linear problem forced by the data.
    pub fn of_linear_problem<P: BvpProblem + ?Sized>(
        problem: &P,
        zero: &Solution,
    ) -> Result<Self, BvpError> {
        debug_assert!(zero.y.iter().chain(&zero.p).all(|v| *v == 0.0));
        let mut ws = Workspace::default();
        collocation::zero_state(problem, &zero.x, &mut ws);
        Self::with_workspace(problem, zero, ws)
    }

    /// As [`Linearization::new`], with `ws` holding [`collocation::residual`] at `sol`.
    fn with_workspace<P: BvpProblem + ?Sized>(
        problem: &P,
        sol: &Solution,
        mut ws: Workspace,
    ) -> Result<Self, BvpError> {
        let lu = collocation::jacobian(problem, &sol.x, &sol.y, &sol.p, &mut ws).factor()?;
        Ok(Self {
            x: sol.x.clone(),
            y: sol.y.clone(),
            p: sol.p.clone(),
            ws,
            lu,
            stages: std::cell::OnceCell::new(),
        })
    }

    /// `dZ/dq` for one datum of the same `problem` the linearization was built with.
    pub fn sensitivity<P: BvpProblem + ?Sized, D: DataDerivative + ?Sized>(
        &mut self,
        problem: &P,
        d: &D,
    ) -> Sensitivity {
        self.sensitivity_terms(problem, d).0
    }

    /// [`Self::sensitivity`] and the derivatives of the solution's slopes and midpoint stages
    /// along it (for exact derivatives of functionals computed by the collocation quadrature).
    pub fn sensitivity_with_stages<P: BvpProblem + ?Sized, D: DataDerivative + ?Sized>(
        &mut self,
        problem: &P,
        d: &D,
    ) -> (Sensitivity, Stages) {
        let (sens, terms) = self.sensitivity_terms(problem, d);
        let (n, k) = (problem.n_states(), problem.n_params());
        let stages =
            collocation::stage_derivatives(&self.x, n, k, &sens.dy, &sens.dp, &terms, &self.ws);
        (sens, stages)
    }

    fn sensitivity_terms<P: BvpProblem + ?Sized, D: DataDerivative + ?Sized>(
        &mut self,
        problem: &P,
        d: &D,
    ) -> (Sensitivity, collocation::DataTerms) {
        let n = problem.n_states();
        let k = problem.n_params();
        let m = n + k;
        let mut terms =
            collocation::data_derivative(problem, d, &self.x, &self.y, &self.p, &mut self.ws);
        // J dZ/dq = −∂F/∂q, solved in the buffer of ∂F/∂q (the rows are not needed after).
        let mut rhs = std::mem::take(&mut terms.rows);
        rhs.iter_mut().for_each(|v| *v = -*v);
        self.lu.solve_in_place(&mut rhs);
        let nodes = self.x.len();
        let mut dy = vec![0.0; nodes * n];
        for i in 0..nodes {
            dy[i * n..(i + 1) * n].copy_from_slice(&rhs[i * m..i * m + n]);
        }
        let dp = rhs[n..m].to_vec();
        (Sensitivity { dy, dp }, terms)
    }

    /// The node slopes, the midpoint stage values `y_m` and `f` there, of the solution this
    /// linearization was built at.
    pub fn stages(&self) -> &Stages {
        self.stages.get_or_init(|| Stages {
            f_nodes: self.ws.f.clone(),
            y: vec![self.ws.ymid.clone()],
            f: vec![self.ws.fmid.clone()],
        })
    }
}

impl Linearized for Linearization {
    const SCHEME: crate::stages::StageScheme = crate::stages::LOBATTO4;
    fn solve_fixed_mesh<P: BvpProblem + ?Sized>(
        problem: &P,
        guess: Solution,
        opts: &SolverOptions,
    ) -> Result<(Solution, Self), BvpError> {
        solve_fixed_mesh_linearized(problem, guess, opts)
    }
    fn new<P: BvpProblem + ?Sized>(problem: &P, sol: &Solution) -> Result<Self, BvpError> {
        Linearization::new(problem, sol)
    }
    fn of_linear_problem<P: BvpProblem + ?Sized>(
        problem: &P,
        zero: &Solution,
    ) -> Result<Self, BvpError> {
        Linearization::of_linear_problem(problem, zero)
    }
    fn stages(&self) -> &Stages {
        Linearization::stages(self)
    }
    fn sensitivity<P: BvpProblem + ?Sized, D: DataDerivative + ?Sized>(
        &mut self,
        problem: &P,
        d: &D,
    ) -> Sensitivity {
        Linearization::sensitivity(self, problem, d)
    }
    fn sensitivity_with_stages<P: BvpProblem + ?Sized, D: DataDerivative + ?Sized>(
        &mut self,
        problem: &P,
        d: &D,
    ) -> (Sensitivity, Stages) {
        Linearization::sensitivity_with_stages(self, problem, d)
    }
    fn second_derivatives<P: BvpProblem + ?Sized>(&self, _problem: &P) -> Option<Vec<f64>> {
        None
    }
}

/// Test problems shared by the solvers' tests.
#[cfg(test)]
pub(crate) mod test_problems {
    use crate::problem::{BvpProblem, DataDerivative};

    /// Bratu: y'' + λ eʸ = 0, y(0) = y(1) = 0.
    pub(crate) struct Bratu {
        pub(crate) lambda: f64,
    }
    impl BvpProblem for Bratu {
        fn n_states(&self) -> usize {
            2
        }
        fn n_params(&self) -> usize {
            0
        }
        fn n_left(&self) -> usize {
            1
        }
        fn rhs(&self, _s: f64, y: &[f64], _p: &[f64], f: &mut [f64]) {
            f[0] = y[1];
            f[1] = -self.lambda * y[0].exp();
        }
        fn rhs_jacobian(&self, _s: f64, y: &[f64], _p: &[f64], j: &mut [f64], _jp: &mut [f64]) {
            j[1] = 1.0;
            j[2] = -self.lambda * y[0].exp();
        }
        fn bc_left(&self, ya: &[f64], _p: &[f64], g: &mut [f64]) {
            g[0] = ya[0];
        }
        fn bc_left_jacobian(&self, _ya: &[f64], _p: &[f64], gy: &mut [f64], _gp: &mut [f64]) {
            gy[0] = 1.0;
        }
        fn bc_right(&self, yb: &[f64], _p: &[f64], g: &mut [f64]) {
            g[0] = yb[0];
        }
        fn bc_right_jacobian(&self, _yb: &[f64], _p: &[f64], gy: &mut [f64], _gp: &mut [f64]) {
            gy[0] = 1.0;
        }
    }
    pub(crate) struct BratuDlambda;
    impl DataDerivative for BratuDlambda {
        fn rhs_dq(&self, _s: f64, y: &[f64], _p: &[f64], out: &mut [f64]) {
            out[1] = -y[0].exp();
        }
        fn bc_left_dq(&self, _ya: &[f64], _p: &[f64], _out: &mut [f64]) {}
        fn bc_right_dq(&self, _yb: &[f64], _p: &[f64], _out: &mut [f64]) {}
    }

    /// Lower-branch Bratu solution for λ = 1: y = −2 ln[cosh((x − ½)ϑ/2) / cosh(ϑ/4)],
    /// ϑ = √(2λ) cosh(ϑ/4).
    pub(crate) fn bratu_exact(x: f64) -> f64 {
        let mut th: f64 = 1.0;
        for _ in 0..200 {
            th = (2.0f64).sqrt() * (th / 4.0).cosh();
        }
        -2.0 * (((x - 0.5) * th / 2.0).cosh() / (th / 4.0).cosh()).ln()
    }

    /// Eigenvalue problem with an unknown parameter: y'' = −p y, y(0) = 0, y'(0) = 1,
    /// y(1) = 0. First mode: p = π², y = sin(πx)/π.
    pub(crate) struct Eigen;
    impl BvpProblem for Eigen {
        fn n_states(&self) -> usize {
            2
        }
        fn n_params(&self) -> usize {
            1
        }
        fn n_left(&self) -> usize {
            2
        }
        fn rhs(&self, _s: f64, y: &[f64], p: &[f64], f: &mut [f64]) {
            f[0] = y[1];
            f[1] = -p[0] * y[0];
        }
        fn rhs_jacobian(&self, _s: f64, y: &[f64], p: &[f64], j: &mut [f64], jp: &mut [f64]) {
            j[1] = 1.0;
            j[2] = -p[0];
            jp[1] = -y[0];
        }
        fn bc_left(&self, ya: &[f64], _p: &[f64], g: &mut [f64]) {
            g[0] = ya[0];
            g[1] = ya[1] - 1.0;
        }
        fn bc_left_jacobian(&self, _ya: &[f64], _p: &[f64], gy: &mut [f64], _gp: &mut [f64]) {
            gy[0] = 1.0;
            gy[3] = 1.0;
        }
        fn bc_right(&self, yb: &[f64], _p: &[f64], g: &mut [f64]) {
            g[0] = yb[0];
        }
        fn bc_right_jacobian(&self, _yb: &[f64], _p: &[f64], gy: &mut [f64], _gp: &mut [f64]) {
            gy[0] = 1.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::test_problems::*;
    use super::*;
    use crate::problem::check_jacobians;

    #[test]
    fn an_even_mesh_halves_to_the_mesh_it_bisects() {
        let guess =
            |x: Vec<f64>| Solution::guess(x.clone(), vec![0.0; x.len()], vec![], 1).unwrap();
        let odd = guess(vec![0.0, 0.1, 0.5, 0.6]);
        assert_eq!(odd.halved_mesh(), None);
        // The widest interval, [0.1, 0.5], is bisected.
        let even = guess(odd.even_mesh());
        assert_eq!(even.x, vec![0.0, 0.1, 0.3, 0.5, 0.6]);
        assert_eq!(even.even_mesh(), even.x);
        assert_eq!(even.halved_mesh(), Some(vec![0.0, 0.3, 0.6]));
        let coarse = guess(vec![0.0, 0.25, 1.0]);
        assert_eq!(guess(coarse.bisected_mesh()).halved_mesh(), Some(coarse.x));
        assert_eq!(guess(vec![0.0, 1.0]).halved_mesh(), None);
    }

    fn uniform(a: f64, b: f64, nodes: usize) -> Vec<f64> {
        (0..nodes)
            .map(|i| a + (b - a) * i as f64 / (nodes - 1) as f64)
            .collect()
    }

    /// Boundary layer: ε y'' = y, y(0) = 1, y(1) = 0; y = sinh((1 − x)/√ε) / sinh(1/√ε).
    struct Layer {
        eps: f64,
    }
    impl BvpProblem for Layer {
        fn n_states(&self) -> usize {
            2
        }
        fn n_params(&self) -> usize {
            0
        }
        fn n_left(&self) -> usize {
            1
        }
        fn rhs(&self, _s: f64, y: &[f64], _p: &[f64], f: &mut [f64]) {
            f[0] = y[1];
            f[1] = y[0] / self.eps;
        }
        fn rhs_jacobian(&self, _s: f64, _y: &[f64], _p: &[f64], j: &mut [f64], _jp: &mut [f64]) {
            j[1] = 1.0;
            j[2] = 1.0 / self.eps;
        }
        fn bc_left(&self, ya: &[f64], _p: &[f64], g: &mut [f64]) {
            g[0] = ya[0] - 1.0;
        }
        fn bc_left_jacobian(&self, _ya: &[f64], _p: &[f64], gy: &mut [f64], _gp: &mut [f64]) {
            gy[0] = 1.0;
        }
        fn bc_right(&self, yb: &[f64], _p: &[f64], g: &mut [f64]) {
            g[0] = yb[0];
        }
        fn bc_right_jacobian(&self, _yb: &[f64], _p: &[f64], gy: &mut [f64], _gp: &mut [f64]) {
            gy[0] = 1.0;
        }
    }
    struct LayerDeps {
        eps: f64,
    }
    impl DataDerivative for LayerDeps {
        fn rhs_dq(&self, _s: f64, y: &[f64], _p: &[f64], out: &mut [f64]) {
            out[1] = -y[0] / (self.eps * self.eps);
        }
        fn bc_left_dq(&self, _ya: &[f64], _p: &[f64], _out: &mut [f64]) {}
        fn bc_right_dq(&self, _yb: &[f64], _p: &[f64], _out: &mut [f64]) {}
    }
    fn layer_exact(eps: f64, x: f64) -> f64 {
        // Written with exponentials to avoid overflow for small ε.
        let r = 1.0 / eps.sqrt();
        ((-r * x).exp() - (-r * (2.0 - x)).exp()) / (1.0 - (-2.0 * r).exp())
    }

    fn max_error(sol: &Solution, exact: impl Fn(f64) -> f64) -> f64 {
        (0..=400)
            .map(|i| {
                let s = sol.x[0] + (sol.x[sol.nodes() - 1] - sol.x[0]) * i as f64 / 400.0;
                (sol.eval(s)[0] - exact(s)).abs()
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn linear_problem_linearization_skips_only_the_zero_residual() {
        // A forcing of the linear Layer problem: the same sensitivity with and without
        // evaluating the (zero) residual at Z = 0.
        struct Push;
        impl DataDerivative for Push {
            fn rhs_dq(&self, s: f64, _y: &[f64], _p: &[f64], out: &mut [f64]) {
                out[1] = 1.0 + s;
            }
            fn bc_left_dq(&self, _ya: &[f64], _p: &[f64], _out: &mut [f64]) {}
            fn bc_right_dq(&self, _yb: &[f64], _p: &[f64], _out: &mut [f64]) {}
        }
        let layer = Layer { eps: 0.01 };
        let zero = Solution::guess(uniform(0.0, 1.0, 31), vec![0.0; 62], vec![], 2).unwrap();
        let a = Linearization::new(&layer, &zero)
            .unwrap()
            .sensitivity(&layer, &Push);
        let b = Linearization::of_linear_problem(&layer, &zero)
            .unwrap()
            .sensitivity(&layer, &Push);
        assert_eq!(a, b);
        assert!(a.dy.iter().any(|v| *v != 0.0));
    }

    #[test]
    fn jacobians_of_test_problems_are_right() {
        assert!(check_jacobians(&Bratu { lambda: 1.3 }, 0.2, &[0.3, -0.4], &[]) < 1e-7);
        assert!(check_jacobians(&Eigen, 0.2, &[0.3, -0.4], &[9.0]) < 1e-7);
    }

    #[test]
    fn nonlinear_bratu_matches_exact_solution() {
        let x = uniform(0.0, 1.0, 5);
        let guess = Solution::guess(x, vec![0.0; 10], vec![], 2).unwrap();
        let opts = SolverOptions {
            tol: 1e-9,
            ..Default::default()
        };
        let sol = solve(&Bratu { lambda: 1.0 }, guess, &opts).unwrap();
        let err = max_error(&sol, bratu_exact);
        assert!(err < 1e-9, "error {err:e} with {} nodes", sol.nodes());
    }

    #[test]
    fn unknown_parameter_eigenvalue() {
        let x = uniform(0.0, 1.0, 6);
        let y: Vec<f64> = x
            .iter()
            .flat_map(|&s| [s * (1.0 - s), 1.0 - 2.0 * s])
            .collect();
        let guess = Solution::guess(x, y, vec![8.0], 2).unwrap();
        let opts = SolverOptions {
            tol: 1e-10,
            ..Default::default()
        };
        let sol = solve(&Eigen, guess, &opts).unwrap();
        let pi2 = std::f64::consts::PI.powi(2);
        assert!((sol.p[0] - pi2).abs() < 1e-8 * pi2, "p = {}", sol.p[0]);
        let err = max_error(&sol, |s| {
            (std::f64::consts::PI * s).sin() / std::f64::consts::PI
        });
        assert!(err < 1e-9, "error {err:e}");
    }

    #[test]
    fn boundary_layer_is_resolved_by_refinement() {
        let eps = 1e-6;
        let x = uniform(0.0, 1.0, 11);
        let guess = Solution::guess(x, vec![0.0; 22], vec![], 2).unwrap();
        let opts = SolverOptions {
            tol: 1e-7,
            ..Default::default()
        };
        let sol = solve(&Layer { eps }, guess, &opts).unwrap();
        let err = max_error(&sol, |s| layer_exact(eps, s));
        assert!(err < 1e-6, "error {err:e} with {} nodes", sol.nodes());
        // The refinement concentrates nodes in the layer (width √ε = 1e-3; beyond 30 widths
        // the solution is below 1e-13).
        let in_layer = sol.x.iter().filter(|&&s| s < 0.03).count();
        assert!(
            in_layer * 4 > 3 * sol.nodes(),
            "{in_layer} of {} nodes in the layer",
            sol.nodes()
        );
    }

    #[test]
    fn fourth_order_convergence_on_uniform_meshes() {
        let errs: Vec<f64> = [11usize, 21, 41]
            .iter()
            .map(|&nodes| {
                let x = uniform(0.0, 1.0, nodes);
                let guess = Solution::guess(x, vec![0.0; 2 * nodes], vec![], 2).unwrap();
                let sol =
                    solve_fixed_mesh(&Bratu { lambda: 1.0 }, guess, &SolverOptions::default())
                        .unwrap();
                (0..nodes)
                    .map(|i| (sol.y[2 * i] - bratu_exact(sol.x[i])).abs())
                    .fold(0.0, f64::max)
            })
            .collect();
        for w in errs.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!(
                (3.7..4.5).contains(&order),
                "observed order {order} from {errs:?}"
            );
        }
    }

    #[test]
    fn sensitivity_matches_exact_derivative() {
        let eps = 1e-2;
        let x = uniform(0.0, 1.0, 41);
        let guess = Solution::guess(x, vec![0.0; 82], vec![], 2).unwrap();
        let opts = SolverOptions {
            tol: 1e-10,
            ..Default::default()
        };
        let sol = solve(&Layer { eps }, guess, &opts).unwrap();
        let problem = Layer { eps };
        let mut lin = Linearization::new(&problem, &sol).unwrap();
        let sens = lin.sensitivity(&problem, &LayerDeps { eps });
        // d/dε of the exact solution by a central difference of the closed form.
        let h = 1e-6 * eps;
        for i in (0..sol.nodes()).step_by(5) {
            let s = sol.x[i];
            let exact = (layer_exact(eps + h, s) - layer_exact(eps - h, s)) / (2.0 * h);
            assert!(
                (sens.dy[2 * i] - exact).abs() < 1e-5 * (1.0 + exact.abs()),
                "at s={s}"
            );
        }
    }

    #[test]
    fn exhausted_refinements_report_the_last_residual() {
        let guess = Solution::guess(uniform(0.0, 1.0, 11), vec![0.0; 22], vec![], 2).unwrap();
        let opts = SolverOptions {
            tol: 1e-10,
            max_refinements: 0,
            ..Default::default()
        };
        match solve(&Layer { eps: 1e-2 }, guess, &opts) {
            Err(BvpError::RefinementsExhausted {
                rounds: 0,
                nodes,
                residual,
            }) => {
                assert!(nodes > 11, "the refined mesh: {nodes}");
                assert!(residual.is_finite() && residual > 1e-10, "{residual}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn bad_guesses_are_rejected() {
        assert!(Solution::guess(vec![0.0], vec![0.0, 0.0], vec![], 2).is_err());
        assert!(Solution::guess(vec![0.0, 0.0, 1.0], vec![0.0; 6], vec![], 2).is_err());
        assert!(Solution::guess(vec![0.0, 1.0], vec![0.0; 3], vec![], 2).is_err());
        let g = Solution::guess(vec![0.0, 1.0], vec![0.0; 4], vec![1.0], 2).unwrap();
        assert!(matches!(
            solve(&Bratu { lambda: 1.0 }, g, &SolverOptions::default()),
            Err(BvpError::Invalid(_))
        ));
    }

    #[test]
    fn continuation_follows_bratu_branch() {
        use crate::continuation::{continuation, ContinuationOptions, Family};
        struct F;
        impl Family for F {
            type Problem = Bratu;
            type Derivative = BratuDlambda;
            fn problem(&self, lambda: f64) -> Bratu {
                Bratu { lambda }
            }
            fn derivative(&self, _lambda: f64) -> BratuDlambda {
                BratuDlambda
            }
        }
        let start = bratu_start();
        let opts = ContinuationOptions {
            initial_step: 0.5,
            ..Default::default()
        };
        let mut seen = vec![];
        let end = continuation(&F, start, 0.0, &[1.0, 3.0], &opts, |i, l, s, _p, _lin| {
            seen.push((i, l, s.eval(0.5)[0]));
            Ok::<(), ()>(())
        })
        .unwrap();
        assert_eq!(seen.len(), 2);
        assert!((seen[0].2 - bratu_exact(0.5)).abs() < 1e-6);
        assert!(end.eval(0.5)[0] > seen[0].2);
        // The steps converge (chord steps on the previous factorization included) to the
        // discrete solution itself: Newton to 1e-15 from there moves it by round-off only.
        let tight = SolverOptions {
            newton_tol: 1e-15,
            ..SolverOptions::default()
        };
        let exact = solve_fixed_mesh(&Bratu { lambda: 3.0 }, end.clone(), &tight).unwrap();
        let moved = end
            .y
            .iter()
            .zip(&exact.y)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(moved < 1e-13, "{moved:e}");
    }

    /// A family whose correctors are inadmissible after steps longer than `max_step` (standing
    /// in for a long step that lands on another branch), or always.
    struct Picky {
        max_step: f64,
        last: std::cell::Cell<f64>,
        rejected: std::cell::Cell<usize>,
    }
    impl crate::continuation::Family for Picky {
        type Problem = Bratu;
        type Derivative = BratuDlambda;
        fn problem(&self, lambda: f64) -> Bratu {
            Bratu { lambda }
        }
        fn derivative(&self, _lambda: f64) -> BratuDlambda {
            BratuDlambda
        }
        fn admissible(&self, lambda: f64, _sol: &Solution) -> bool {
            let ok = lambda - self.last.get() <= self.max_step;
            if ok {
                self.last.set(lambda);
            } else {
                self.rejected.set(self.rejected.get() + 1);
            }
            ok
        }
    }

    fn bratu_start() -> Solution {
        let x = uniform(0.0, 1.0, 11);
        let guess = Solution::guess(x, vec![0.0; 22], vec![], 2).unwrap();
        solve(&Bratu { lambda: 0.0 }, guess, &SolverOptions::default()).unwrap()
    }

    /// A fold in its simplest form: a constant state `y = p` with `p³ − 3p = λ`. From
    /// `p = −√3` at `λ = 0` the branch rises to a fold at `(p, λ) = (−1, 2)`; beyond, the only
    /// root is on the far branch `p > 2`.
    struct Cubic {
        lambda: f64,
    }
    impl BvpProblem for Cubic {
        fn n_states(&self) -> usize {
            1
        }
        fn n_params(&self) -> usize {
            1
        }
        fn n_left(&self) -> usize {
            1
        }
        fn rhs(&self, _s: f64, _y: &[f64], _p: &[f64], _f: &mut [f64]) {}
        fn rhs_jacobian(&self, _s: f64, _y: &[f64], _p: &[f64], _j: &mut [f64], _jp: &mut [f64]) {}
        fn bc_left(&self, ya: &[f64], p: &[f64], g: &mut [f64]) {
            g[0] = ya[0] - p[0];
        }
        fn bc_left_jacobian(&self, _ya: &[f64], _p: &[f64], gy: &mut [f64], gp: &mut [f64]) {
            gy[0] = 1.0;
            gp[0] = -1.0;
        }
        fn bc_right(&self, _yb: &[f64], p: &[f64], g: &mut [f64]) {
            g[0] = p[0].powi(3) - 3.0 * p[0] - self.lambda;
        }
        fn bc_right_jacobian(&self, _yb: &[f64], p: &[f64], _gy: &mut [f64], gp: &mut [f64]) {
            gp[0] = 3.0 * p[0] * p[0] - 3.0;
        }
    }
    struct CubicDlambda;
    impl DataDerivative for CubicDlambda {
        fn rhs_dq(&self, _s: f64, _y: &[f64], _p: &[f64], _out: &mut [f64]) {}
        fn bc_left_dq(&self, _ya: &[f64], _p: &[f64], _out: &mut [f64]) {}
        fn bc_right_dq(&self, _yb: &[f64], _p: &[f64], out: &mut [f64]) {
            out[0] = -1.0;
        }
    }
    struct CubicFamily;
    impl crate::continuation::Family for CubicFamily {
        type Problem = Cubic;
        type Derivative = CubicDlambda;
        fn problem(&self, lambda: f64) -> Cubic {
            Cubic { lambda }
        }
        fn derivative(&self, _lambda: f64) -> CubicDlambda {
            CubicDlambda
        }
    }

    #[test]
    fn continuation_stops_at_a_fold_instead_of_jumping_branches() {
        use crate::continuation::{continuation, ContinuationError, ContinuationOptions};
        let p0 = -(3.0f64).sqrt();
        let start = Solution::guess(uniform(0.0, 1.0, 3), vec![p0; 3], vec![p0], 1).unwrap();
        let start = solve(&Cubic { lambda: 0.0 }, start, &SolverOptions::default()).unwrap();
        // Below the fold: one step, on the branch (p³ − 3p = 1.5 has the root −1.3473 there).
        let opts = ContinuationOptions {
            initial_step: 1.5,
            max_step: 1.5,
            ..Default::default()
        };
        let end = continuation(
            &CubicFamily,
            start.clone(),
            0.0,
            &[1.5],
            &opts,
            |_, _, _, _, _| Ok::<(), ()>(()),
        )
        .unwrap();
        assert!((end.p[0].powi(3) - 3.0 * end.p[0] - 1.5).abs() < 1e-9);
        assert!((-1.5..-1.0).contains(&end.p[0]), "{}", end.p[0]);
        // Past the fold (λ = 3): the continuation stops at the fold λ = 2, not on the far
        // branch (p = 2.1038), and says so.
        let opts = ContinuationOptions {
            initial_step: 3.0,
            max_step: 3.0,
            ..Default::default()
        };
        let err = continuation(&CubicFamily, start, 0.0, &[3.0], &opts, |_, _, _, _, _| {
            Ok::<(), ()>(())
        })
        .unwrap_err();
        match err {
            ContinuationError::Failed(f) => {
                // Near a fold p − p_f ∝ √(λ_f − λ): the steps that still converge end ~2e-3
                // short of it.
                assert!((f.reached - 2.0).abs() < 5e-3, "stopped at {}", f.reached);
                assert_eq!(f.target, 3.0);
                assert!((f.params[0] + 1.0).abs() < 0.05, "p = {}", f.params[0]);
            }
            other => panic!("{other}"),
        }
    }

    #[test]
    fn inadmissible_correctors_are_retried_with_shorter_steps() {
        use crate::continuation::{continuation, ContinuationError, ContinuationOptions};
        let opts = ContinuationOptions {
            initial_step: 1.0,
            ..Default::default()
        };
        let picky = Picky {
            max_step: 0.3,
            last: 0.0.into(),
            rejected: 0.into(),
        };
        let end = continuation(
            &picky,
            bratu_start(),
            0.0,
            &[1.0],
            &opts,
            |_, _, _, _, _| Ok::<(), ()>(()),
        )
        .unwrap();
        // The first step (to λ = 1) was rejected; the accepted path took steps ≤ 0.3 and
        // reached λ = 1 on the lower branch.
        assert!(picky.rejected.get() >= 1);
        assert_eq!(picky.last.get(), 1.0);
        assert!((end.eval(0.5)[0] - bratu_exact(0.5)).abs() < 1e-6);
        // Never admissible: the continuation gives up where it started, saying why.
        let never = Picky {
            max_step: -1.0,
            last: 0.0.into(),
            rejected: 0.into(),
        };
        let err = continuation(
            &never,
            bratu_start(),
            0.0,
            &[1.0],
            &opts,
            |_, _, _, _, _| Ok::<(), ()>(()),
        )
        .unwrap_err();
        match err {
            ContinuationError::Failed(f) => {
                assert_eq!(f.cause, BvpError::Inadmissible);
                assert_eq!(f.reached, 0.0);
                assert!(f.step <= opts.min_step);
            }
            other => panic!("{other}"),
        }
    }
}
