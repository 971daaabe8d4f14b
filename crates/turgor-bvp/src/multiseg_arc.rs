//! Pseudo-arclength continuation of a [`MultiFamily`]: the multi-segment [`ArcPath`]
//! ([`MultiFamilyArc`], [`multi_arclength`]); the stepping, fold location, bounds and
//! stability count are [`arclength`](mod@crate::arclength)'s, written once for any path.
//!
//! # The augmented multi-segment problem
//!
//! From a converged point `(y₀, g₀, λ₀)` with unit tangent `(ẏ₀, ġ₀, λ̇₀)`, a step of length
//! `Δσ` solves one multi-segment problem of the same kind as the family's (so that
//! [`crate::multiseg`]'s Newton — per-segment ABD factorizations condensed onto the globals —
//! and its per-segment mesh refinement solve it unchanged):
//!
//! ```text
//!   segment k:  y_k' = f_k(s, y_k, g_k; λ)                       (its n_k states)
//!               ξ_k' = Σ_c (y_k,c(s) − y₀_k,c(s)) ẏ₀_k,c(s)      (one extra state)
//!               g_a,k(y_k(a_k), g_k; λ) = 0,  ξ_k(a_k) = 0        (n_left,k + 1 rows at a_k)
//!               g_b,k(y_k(b_k), g_k; λ) = 0
//!   globals:    (g, λ)                                            (λ is the extra one)
//!   coupling:   G(ends, g; λ) = 0,
//!               Σ_k ξ_k(b_k)/(b_k − a_k) + Σ_j (g_j − g₀_j) ġ₀_j + w_λ (λ − λ₀) λ̇₀ − Δσ = 0
//! ```
//!
//! Every segment depends on `λ` as one more of its globals (the columns `∂f_k/∂λ`,
//! `∂g_a,k/∂λ`, `∂g_b,k/∂λ` and `∂G/∂λ` come from [`MultiFamily::derivative`]). `y₀_k(s)`,
//! `ẏ₀_k(s)` are the cubic Hermite interpolants of the previous point and of its tangent on
//! segment `k`'s previous mesh, as in the two-point path. The inner product of the
//! continuation is the **sum over the segments of the mean over each segment**, plus the
//! globals with weight 1 and `λ` with `w_λ` = [`ArclengthOptions::lambda_weight`]:
//!
//! ```text
//!   ⟨u, v⟩ = Σ_k 1/(b_k − a_k) ∫_k Σ_c u_c v_c ds + Σ_j u_g,j v_g,j + w_λ u_λ v_λ ,
//! ```
//!
//! each integral by the collocation's quadrature (Simpson on the Lobatto midpoint stage), so
//! that the discrete arclength row is exactly `⟨Z − Z₀, Ż₀⟩ = Δσ`. With one segment and no
//! globals this is the two-point path's inner product; a problem split into `K` equal
//! segments weighs its states `K` times more than the same problem as one segment (the
//! branch is the same; its arclength parametrization differs).
//!
//! The tangent at a new point is the exact `Δσ`-sensitivity of the augmented problem (only
//! its arclength row depends on `Δσ`: [`MultiLinearization::sensitivity`] with that datum),
//! normalized; at the start, the fixed-`λ` sensitivity `(dZ/dλ, 1)`, normalized. The path
//! defect of a step is that of [`crate::multiseg`]'s natural-parameter continuation (the
//! trapezoid rule on the unit tangents, every segment on the nodes of the old mesh, every
//! global relative to `1 + |g|`) plus the same term for `λ`.
//!
//! **Cost.** The arclength row touches every segment's `ξ` and every global, and `λ` enters
//! every segment: the reduced matrix on the globals, banded for a chain, becomes full (its
//! band solver then costs `O(G³)` for `G` globals). For chains of a few dozen cells this is
//! negligible against the segments' factorizations; a bordered banded solve would restore
//! `O(G)` for long chains.
//!
//! [`multi_resolve_on_mesh`] is [`crate::arclength::resolve_on_mesh`] for multi-segment
//! branches (the same point of the branch on refined meshes, and at a fold the refined
//! meshes' fold): a branch point's error estimate.

use std::cell::RefCell;
use std::ops::ControlFlow;

use crate::arclength::{
    locate, mean_product, refine_fold, scatter_rows, trace, ArcPath, ArcState, ArclengthError,
    ArclengthOptions, Branch, BranchPoint,
};
use crate::collocation::{hermite, stage_value};
use crate::continuation::{defect_ratio, path_defect_terms};
use crate::error::BvpError;
use crate::multiseg::{
    solve_multi_fixed_mesh, solve_multi_linearized, CouplingJacobian, End, Ends, MultiFamily,
    MultiLinearization, MultiSegmentDerivative, MultiSegmentProblem, MultiSensitivity,
    MultiSolution,
};
use crate::solver::{Sensitivity, Solution, SolverOptions};
use crate::stages::Stages;

/// What the multi-segment path keeps with a point: the tangent's node slopes per segment (for
/// its Hermite interpolants) and the augmented linearization (for chord steps of the next
/// step; none at the start and at landed points).
pub struct MultiWork {
    /// Per segment, `dF/dσ` at the nodes, node-major.
    df: Vec<Vec<f64>>,
    lin: Option<MultiLinearization>,
}

/// The [`ArcPath`] of a [`MultiFamily`] (module documentation).
pub struct MultiFamilyArc<'a, F> {
    family: &'a F,
    lambda_weight: f64,
}

impl<'a, F: MultiFamily> MultiFamilyArc<'a, F> {
    /// The path of `family`, with `w_λ = lambda_weight` in the inner product.
    pub fn new(family: &'a F, lambda_weight: f64) -> Self {
        Self {
            family,
            lambda_weight,
        }
    }
    /// The inner product of the path at the family's `problem`.
    fn metric(&self, problem: &F::Problem) -> Metric {
        Metric::of(problem, self.lambda_weight)
    }
}

type MultiState = ArcState<MultiSolution, MultiSensitivity, MultiWork>;

/// A multi-segment branch point.
pub type MultiBranchPoint = BranchPoint<MultiSolution, MultiSensitivity>;
/// A multi-segment branch.
pub type MultiBranch = Branch<MultiSolution, MultiSensitivity>;
/// The error of a multi-segment trace.
pub type MultiArclengthError = ArclengthError<MultiSolution, MultiSensitivity>;

/// The inner product of the continuation (module documentation): the weights of every
/// segment's states, of the globals and of `λ` — ones and `w_λ` unless the problem weighs
/// its unknowns ([`MultiSegmentProblem::arclength_weights`]).
#[derive(Debug, Clone)]
struct Metric {
    states: Vec<Vec<f64>>,
    globals: Vec<f64>,
    lambda: f64,
}

impl Metric {
    fn of<P: MultiSegmentProblem + ?Sized>(problem: &P, lambda_weight: f64) -> Self {
        let mut states: Vec<Vec<f64>> = (0..problem.n_segments())
            .map(|seg| vec![1.0; problem.n_states(seg)])
            .collect();
        let mut globals = vec![1.0; problem.n_globals()];
        problem.arclength_weights(&mut states, &mut globals);
        Self {
            states,
            globals,
            lambda: lambda_weight,
        }
    }
    /// `Σ_c w_c u_c v_c` over segment `seg`'s states.
    fn states_product(&self, seg: usize, u: &[f64], v: &[f64]) -> f64 {
        (self.states[seg].iter().zip(u).zip(v))
            .map(|((w, a), b)| w * a * b)
            .sum()
    }
}

/// The previous point of a step and its unit tangent: what the augmented problem refers to.
struct Base<'a> {
    sol: &'a MultiSolution,
    t: &'a MultiSensitivity,
    df: &'a [Vec<f64>],
    lambda: f64,
    dl: f64,
    metric: Metric,
}

impl<'a> Base<'a> {
    fn new(pt: &'a MultiState, metric: Metric) -> Self {
        Self {
            sol: &pt.state,
            t: &pt.tangent,
            df: &pt.work.df,
            lambda: pt.lambda,
            dl: pt.dlambda,
            metric,
        }
    }
    fn length(&self, seg: usize) -> f64 {
        let x = &self.sol.segments[seg].x;
        x[x.len() - 1] - x[0]
    }
    /// `y₀_k(s)` into `y0` and `ẏ₀_k(s)` into `t0` (`scratch`: `n_k` entries).
    fn at(&self, seg: usize, s: f64, y0: &mut [f64], t0: &mut [f64], scratch: &mut [f64]) {
        let sol = &self.sol.segments[seg];
        let (i, t) = locate(&sol.x, s);
        hermite(&sol.x, &sol.y, &sol.f, sol.n, i, t, y0, scratch);
        let dy = &self.t.segments[seg].dy;
        hermite(&sol.x, dy, &self.df[seg], sol.n, i, t, t0, scratch);
    }
    /// `Σ_j (g_j − g₀_j) ġ₀_j + w_λ (λ − λ₀) λ̇₀`.
    fn globals_term(&self, g: &[f64], lambda: f64) -> f64 {
        let globals: f64 = (g.iter().zip(&self.sol.globals).zip(&self.t.globals))
            .zip(&self.metric.globals)
            .map(|(((g, g0), d), w)| w * (g - g0) * d)
            .sum();
        globals + self.metric.lambda * (lambda - self.lambda) * self.dl
    }
    /// The pseudo-arclength `⟨Z − Z₀, Ż₀⟩` of a solution `(sol, λ)` of the family's problem.
    fn projection(&self, sol: &MultiSolution, lambda: f64) -> f64 {
        let mut total = self.globals_term(&sol.globals, lambda);
        for (seg, s) in sol.segments.iter().enumerate() {
            let n = s.n;
            let (mut y0, mut t0) = (vec![0.0; n], vec![0.0; n]);
            let mut d = vec![0.0; n];
            total += mean_product(&s.x, n, &s.y, &s.f, |x, y, scratch| {
                self.at(seg, x, &mut y0, &mut t0, scratch);
                for c in 0..n {
                    d[c] = y[c] - y0[c];
                }
                self.metric.states_product(seg, &d, &t0)
            });
        }
        total
    }
}

/// A tangent on the segments' meshes: node values and slopes per segment, globals, `λ̇`.
struct RawTangent {
    dy: Vec<Vec<f64>>,
    df: Vec<Vec<f64>>,
    dg: Vec<f64>,
    dl: f64,
}

impl RawTangent {
    /// The point `(lambda, state)` with this tangent normalized in the continuation's inner
    /// product and multiplied by `sign(sign)`.
    fn into_point(
        mut self,
        lambda: f64,
        state: MultiSolution,
        lin: Option<MultiLinearization>,
        metric: &Metric,
        sign: f64,
    ) -> Result<MultiState, BvpError> {
        let mut sq: f64 = (self.dg.iter().zip(&metric.globals))
            .map(|(a, w)| w * a * a)
            .sum();
        sq += metric.lambda * self.dl * self.dl;
        let segments = state.segments.iter().zip(self.dy.iter().zip(&self.df));
        for (seg, (s, (dy, df))) in segments.enumerate() {
            sq += mean_product(&s.x, s.n, dy, df, |_, v, _| {
                metric.states_product(seg, v, v)
            });
        }
        let norm = sq.sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return Err(BvpError::NonFinite);
        }
        let scale = sign.signum() / norm;
        (self.dy.iter_mut().flatten())
            .chain(self.df.iter_mut().flatten())
            .chain(self.dg.iter_mut())
            .for_each(|v| *v *= scale);
        Ok(ArcState {
            lambda,
            state,
            tangent: MultiSensitivity {
                segments: self
                    .dy
                    .into_iter()
                    .map(|dy| Sensitivity { dy, dp: vec![] })
                    .collect(),
                globals: self.dg,
            },
            dlambda: self.dl * scale,
            work: MultiWork { df: self.df, lin },
        })
    }
}

/// Drop every `(n + 1)`-th entry (the `ξ` of each node).
fn drop_xi(v: &[f64], n: usize) -> Vec<f64> {
    v.chunks(n + 1).flat_map(|c| &c[..n]).copied().collect()
}

/// The family's problem and derivative at one `λ`.
struct Cached<F: MultiFamily> {
    lambda: f64,
    problem: F::Problem,
    derivative: F::Derivative,
}

/// The augmented multi-segment problem of one step (module documentation).
struct Augmented<'a, F: MultiFamily> {
    family: &'a F,
    base: Base<'a>,
    ds: f64,
    /// Per segment, the family's states and left rows.
    states: Vec<usize>,
    lefts: Vec<usize>,
    /// The family's globals (`λ` is global `ng`).
    ng: usize,
    /// Per segment, its globals and `λ`.
    seg_globals: Vec<Vec<usize>>,
    cache: RefCell<Cached<F>>,
}

impl<'a, F: MultiFamily> Augmented<'a, F> {
    fn new(family: &'a F, base: Base<'a>, ds: f64) -> Self {
        let problem = family.problem(base.lambda);
        let k = problem.n_segments();
        let ng = problem.n_globals();
        let states = (0..k).map(|s| problem.n_states(s)).collect();
        let lefts = (0..k).map(|s| problem.n_left(s)).collect();
        let seg_globals = (0..k)
            .map(|s| {
                let mut g = problem.segment_globals(s).to_vec();
                g.push(ng);
                g
            })
            .collect();
        let derivative = family.derivative(base.lambda);
        let cache = RefCell::new(Cached {
            lambda: base.lambda,
            problem,
            derivative,
        });
        Self {
            family,
            base,
            ds,
            states,
            lefts,
            ng,
            seg_globals,
            cache,
        }
    }
    /// Run `g` with the family's problem and derivative at `λ`.
    fn with<R>(&self, lambda: f64, g: impl FnOnce(&F::Problem, &F::Derivative) -> R) -> R {
        let mut c = self.cache.borrow_mut();
        if c.lambda.to_bits() != lambda.to_bits() {
            *c = Cached {
                lambda,
                problem: self.family.problem(lambda),
                derivative: self.family.derivative(lambda),
            };
        }
        g(&c.problem, &c.derivative)
    }
    /// The family's end values (`ξ` dropped), as two-node solutions for its coupling.
    fn family_ends(&self, ends: &Ends) -> Vec<Solution> {
        (0..self.states.len())
            .map(|seg| {
                let n = self.states[seg];
                let mut y = ends.left(seg)[..n].to_vec();
                y.extend_from_slice(&ends.right(seg)[..n]);
                Solution {
                    x: vec![0.0, 1.0],
                    y,
                    p: vec![],
                    f: vec![],
                    n,
                    max_residual: f64::NAN,
                    newton_iterations: 0,
                }
            })
            .collect()
    }
    /// The predictor `from + ds · tangent` as an augmented guess (`ξ` its integral).
    fn predictor(&self) -> Result<MultiSolution, BvpError> {
        let (b, ds) = (&self.base, self.ds);
        let mut segments = Vec::with_capacity(self.states.len());
        for (seg, sol) in b.sol.segments.iter().enumerate() {
            let n = sol.n;
            let n1 = n + 1;
            let (dy, df) = (&b.t.segments[seg].dy, &b.df[seg]);
            let nodes = sol.nodes();
            let mut y = vec![0.0; nodes * n1];
            let mut mid = vec![0.0; n];
            let sq = |v: &[f64]| b.metric.states_product(seg, v, v);
            let mut xi = 0.0;
            for i in 0..nodes {
                for c in 0..n {
                    y[i * n1 + c] = sol.y[i * n + c] + ds * dy[i * n + c];
                }
                if i > 0 {
                    let h = sol.x[i] - sol.x[i - 1];
                    let (a, m, e) = ((i - 1) * n, i * n, (i + 1) * n);
                    stage_value(h, &dy[a..m], &dy[m..e], &df[a..m], &df[m..e], &mut mid);
                    xi += ds * h / 6.0 * (sq(&dy[a..m]) + 4.0 * sq(&mid) + sq(&dy[m..e]));
                }
                y[i * n1 + n] = xi;
            }
            segments.push(Solution::guess(sol.x.clone(), y, vec![], n1)?);
        }
        let mut globals: Vec<f64> = (b.sol.globals.iter().zip(&b.t.globals))
            .map(|(g, d)| g + ds * d)
            .collect();
        globals.push(b.lambda + ds * b.dl);
        Ok(MultiSolution::new(segments, globals))
    }
    /// The guess on `meshes` at `Δσ = ds`: the base point plus `ds` times its tangent, each
    /// interpolated with its slopes (`ξ` zero: the corrector makes it, linearly).
    fn guess_on(&self, meshes: &[Vec<f64>]) -> MultiSolution {
        let (b, ds) = (&self.base, self.ds);
        let segments = (b.sol.segments.iter().enumerate())
            .map(|(seg, sol)| {
                let n = sol.n;
                let mesh = &meshes[seg];
                let t = &b.t.segments[seg].dy;
                let mut y = vec![0.0; mesh.len() * (n + 1)];
                let (mut v, mut d, mut dv) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
                for (j, &s) in mesh.iter().enumerate() {
                    let (i, u) = locate(&sol.x, s);
                    hermite(&sol.x, &sol.y, &sol.f, n, i, u, &mut v, &mut d);
                    hermite(&sol.x, t, &b.df[seg], n, i, u, &mut dv, &mut d);
                    for c in 0..n {
                        y[j * (n + 1) + c] = v[c] + ds * dv[c];
                    }
                }
                Solution {
                    x: mesh.clone(),
                    f: vec![0.0; y.len()],
                    y,
                    p: vec![],
                    n: n + 1,
                    max_residual: f64::NAN,
                    newton_iterations: 0,
                }
            })
            .collect();
        let mut globals: Vec<f64> = (b.sol.globals.iter().zip(&b.t.globals))
            .map(|(g, d)| g + ds * d)
            .collect();
        globals.push(b.lambda + ds * b.dl);
        MultiSolution::new(segments, globals)
    }
    /// An augmented solution as the family's solution, and `λ`.
    fn family_solution(&self, aug: MultiSolution) -> (f64, MultiSolution) {
        let segments = (aug.segments.into_iter().zip(&self.states))
            .map(|(s, &n)| Solution {
                y: drop_xi(&s.y, n),
                f: drop_xi(&s.f, n),
                p: vec![],
                n,
                x: s.x,
                max_residual: s.max_residual,
                newton_iterations: s.newton_iterations,
            })
            .collect();
        let lambda = aug.globals[self.ng];
        let sol = MultiSolution {
            segments,
            globals: aug.globals[..self.ng].to_vec(),
            max_residual: aug.max_residual,
            newton_iterations: aug.newton_iterations,
            noise: aug.noise,
        };
        (lambda, sol)
    }
    /// The unit tangent at a converged augmented solution (its linearization `lin`), and the
    /// family's solution there.
    fn point(
        &self,
        aug: MultiSolution,
        mut lin: MultiLinearization,
        keep_lin: bool,
    ) -> Result<MultiState, BvpError> {
        let (sens, stages) = lin.sensitivity_with_stages(self, &StepDerivative { row: self.ng })?;
        let raw = RawTangent {
            dy: (sens.segments.iter().zip(&self.states))
                .map(|(s, &n)| drop_xi(&s.dy, n))
                .collect(),
            df: (stages.iter().zip(&self.states))
                .map(|(s, &n)| drop_xi(&s.f_nodes, n))
                .collect(),
            dg: sens.globals[..self.ng].to_vec(),
            dl: sens.globals[self.ng],
        };
        let (lambda, state) = self.family_solution(aug);
        let lin = keep_lin.then_some(lin);
        raw.into_point(lambda, state, lin, &self.base.metric, 1.0)
    }
}

impl<F: MultiFamily> MultiSegmentProblem for Augmented<'_, F> {
    fn n_segments(&self) -> usize {
        self.states.len()
    }
    fn n_states(&self, seg: usize) -> usize {
        self.states[seg] + 1
    }
    fn n_left(&self, seg: usize) -> usize {
        self.lefts[seg] + 1
    }
    fn n_globals(&self) -> usize {
        self.ng + 1
    }
    fn segment_globals(&self, seg: usize) -> &[usize] {
        &self.seg_globals[seg]
    }
    fn rhs_batch(&self, seg: usize, s: &[f64], y: &[f64], g: &[f64], f: &mut [f64]) {
        let n = self.states[seg];
        let (n1, q) = (n + 1, g.len() - 1);
        let yo = drop_xi(y, n);
        let mut fo = vec![0.0; s.len() * n];
        self.with(g[q], |p, _| p.rhs_batch(seg, s, &yo, &g[..q], &mut fo));
        let (mut y0, mut t0, mut scratch) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for (j, &sj) in s.iter().enumerate() {
            f[j * n1..j * n1 + n].copy_from_slice(&fo[j * n..(j + 1) * n]);
            self.base.at(seg, sj, &mut y0, &mut t0, &mut scratch);
            let w = &self.base.metric.states[seg];
            f[j * n1 + n] = (0..n).map(|c| w[c] * (yo[j * n + c] - y0[c]) * t0[c]).sum();
        }
    }
    fn rhs_jacobian_batch(&self, seg: usize, s: &[f64], y: &[f64], g: &[f64], dfdy: &mut [f64]) {
        let n = self.states[seg];
        let (n1, q) = (n + 1, g.len() - 1);
        let yo = drop_xi(y, n);
        let mut jy = vec![0.0; s.len() * n * n];
        self.with(g[q], |p, _| {
            p.rhs_jacobian_batch(seg, s, &yo, &g[..q], &mut jy)
        });
        let (mut y0, mut t0, mut scratch) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for (j, &sj) in s.iter().enumerate() {
            let a = &mut dfdy[j * n1 * n1..(j + 1) * n1 * n1];
            for r in 0..n {
                let src = &jy[j * n * n + r * n..j * n * n + (r + 1) * n];
                a[r * n1..r * n1 + n].copy_from_slice(src);
            }
            self.base.at(seg, sj, &mut y0, &mut t0, &mut scratch);
            let w = &self.base.metric.states[seg];
            for c in 0..n {
                a[n * n1 + c] = w[c] * t0[c];
            }
        }
    }
    fn rhs_globals_batch(&self, seg: usize, s: &[f64], y: &[f64], g: &[f64], dfdg: &mut [f64]) {
        let n = self.states[seg];
        let (n1, q) = (n + 1, g.len() - 1);
        let (q1, pts) = (q + 1, s.len());
        let yo = drop_xi(y, n);
        let mut fg = vec![0.0; pts * n * q];
        let mut fl = vec![0.0; pts * n];
        self.with(g[q], |p, d| {
            if q > 0 && p.rhs_depends_on_globals(seg) {
                p.rhs_globals_batch(seg, s, &yo, &g[..q], &mut fg);
            }
            d.rhs_dq_batch(seg, s, &yo, &g[..q], &mut fl);
        });
        for j in 0..pts {
            let a = &mut dfdg[j * n1 * q1..(j + 1) * n1 * q1];
            for r in 0..n {
                let src = &fg[(j * n + r) * q..(j * n + r + 1) * q];
                a[r * q1..r * q1 + q].copy_from_slice(src);
                a[r * q1 + q] = fl[j * n + r];
            }
        }
    }
    fn bc_left(&self, seg: usize, ya: &[f64], g: &[f64], out: &mut [f64]) {
        let (n, na, q) = (self.states[seg], self.lefts[seg], g.len() - 1);
        self.with(g[q], |p, _| {
            p.bc_left(seg, &ya[..n], &g[..q], &mut out[..na])
        });
        out[na] = ya[n];
    }
    fn bc_left_jacobian(
        &self,
        seg: usize,
        ya: &[f64],
        g: &[f64],
        dgdy: &mut [f64],
        dgdg: &mut [f64],
    ) {
        let (n, na, q) = (self.states[seg], self.lefts[seg], g.len() - 1);
        let (mut gy, mut gg, mut gl) = (vec![0.0; na * n], vec![0.0; na * q], vec![0.0; na]);
        self.with(g[q], |p, d| {
            p.bc_left_jacobian(seg, &ya[..n], &g[..q], &mut gy, &mut gg);
            d.bc_left_dq(seg, &ya[..n], &g[..q], &mut gl);
        });
        scatter_rows(n, q, &gy, &gg, &gl, dgdy, dgdg);
        dgdy[na * (n + 1) + n] = 1.0;
    }
    fn bc_right(&self, seg: usize, yb: &[f64], g: &[f64], out: &mut [f64]) {
        let (n, q) = (self.states[seg], g.len() - 1);
        let nr = n - self.lefts[seg];
        self.with(g[q], |p, _| {
            p.bc_right(seg, &yb[..n], &g[..q], &mut out[..nr])
        });
    }
    fn bc_right_jacobian(
        &self,
        seg: usize,
        yb: &[f64],
        g: &[f64],
        dgdy: &mut [f64],
        dgdg: &mut [f64],
    ) {
        let (n, q) = (self.states[seg], g.len() - 1);
        let nr = n - self.lefts[seg];
        let (mut gy, mut gg, mut gl) = (vec![0.0; nr * n], vec![0.0; nr * q], vec![0.0; nr]);
        self.with(g[q], |p, d| {
            p.bc_right_jacobian(seg, &yb[..n], &g[..q], &mut gy, &mut gg);
            d.bc_right_dq(seg, &yb[..n], &g[..q], &mut gl);
        });
        scatter_rows(n, q, &gy, &gg, &gl, dgdy, dgdg);
    }
    fn scales(&self, sol: &MultiSolution, segments: &mut [Vec<f64>], globals: &mut [f64]) {
        let ng = self.ng;
        let (_, family_sol) = self.family_solution(sol.clone());
        let mut segs: Vec<Vec<f64>> = (segments.iter().zip(&self.states))
            .map(|(s, &n)| s[..n].to_vec())
            .collect();
        self.with(sol.globals[ng], |p, _| {
            p.scales(&family_sol, &mut segs, &mut globals[..ng])
        });
        for (s, new) in segments.iter_mut().zip(segs) {
            s[..new.len()].copy_from_slice(&new);
        }
    }
    fn coupling(&self, ends: &Ends, g: &[f64], out: &mut [f64]) {
        let ng = self.ng;
        let sols = self.family_ends(ends);
        let family_ends = Ends { sols: &sols };
        self.with(g[ng], |p, _| {
            p.coupling(&family_ends, &g[..ng], &mut out[..ng])
        });
        let xi: f64 = (0..self.states.len())
            .map(|seg| ends.right(seg)[self.states[seg]] / self.base.length(seg))
            .sum();
        out[ng] = xi + self.base.globals_term(&g[..ng], g[ng]) - self.ds;
    }
    fn coupling_jacobian(&self, ends: &Ends, g: &[f64], jac: &mut CouplingJacobian) {
        let ng = self.ng;
        let sols = self.family_ends(ends);
        let family_ends = Ends { sols: &sols };
        let mut gl = vec![0.0; ng];
        self.with(g[ng], |p, d| {
            p.coupling_jacobian(&family_ends, &g[..ng], jac);
            d.coupling_dq(&family_ends, &g[..ng], &mut gl);
        });
        for (r, &v) in gl.iter().enumerate() {
            jac.global(r, ng, v);
        }
        for (seg, &n) in self.states.iter().enumerate() {
            jac.end(ng, seg, End::Right, n, 1.0 / self.base.length(seg));
        }
        let w = &self.base.metric.globals;
        for (j, (&d, w)) in self.base.t.globals.iter().zip(w).enumerate() {
            jac.global(ng, j, w * d);
        }
        jac.global(ng, ng, self.base.metric.lambda * self.base.dl);
    }
}

/// The derivative of the augmented problem with respect to `Δσ`: only its arclength row
/// (coupling row `row`), `−1`.
struct StepDerivative {
    row: usize,
}

impl MultiSegmentDerivative for StepDerivative {
    fn rhs_dq_batch(&self, _: usize, _: &[f64], _: &[f64], _: &[f64], _: &mut [f64]) {}
    fn bc_left_dq(&self, _: usize, _: &[f64], _: &[f64], _: &mut [f64]) {}
    fn bc_right_dq(&self, _: usize, _: &[f64], _: &[f64], _: &mut [f64]) {}
    fn coupling_dq(&self, _: &Ends, _: &[f64], out: &mut [f64]) {
        out[self.row] = -1.0;
    }
}

impl<F: MultiFamily> MultiFamilyArc<'_, F> {
    /// The unit tangent at a solution of the family's problem at fixed `λ` (its Newton matrix
    /// `lin`), oriented with `λ̇` of the sign of `sign`.
    fn fixed_lambda_point(
        &self,
        lambda: f64,
        sol: MultiSolution,
        mut lin: MultiLinearization,
        sign: f64,
    ) -> Result<MultiState, BvpError> {
        let problem = self.family.problem(lambda);
        let (sens, stages) =
            lin.sensitivity_with_stages(&problem, &self.family.derivative(lambda))?;
        let raw = RawTangent {
            dy: sens.segments.into_iter().map(|s| s.dy).collect(),
            df: stages.into_iter().map(|s| s.f_nodes).collect(),
            dg: sens.globals,
            dl: 1.0,
        };
        raw.into_point(lambda, sol, None, &self.metric(&problem), sign)
    }
}

impl<F: MultiFamily> ArcPath for MultiFamilyArc<'_, F> {
    type State = MultiSolution;
    type Tangent = MultiSensitivity;
    type Work = MultiWork;

    fn start(
        &self,
        lambda: f64,
        start: MultiSolution,
        direction: f64,
        opts: &SolverOptions,
    ) -> Result<MultiState, BvpError> {
        let problem = self.family.problem(lambda);
        let (sol, lin) = solve_multi_linearized(&problem, start, opts, None)?;
        self.fixed_lambda_point(lambda, sol, lin, direction)
    }

    fn step(
        &self,
        from: &MultiState,
        ds: f64,
        opts: &SolverOptions,
    ) -> Result<MultiState, BvpError> {
        let metric = self.metric(&self.family.problem(from.lambda));
        let aug = Augmented::new(self.family, Base::new(from, metric), ds);
        let guess = aug.predictor()?;
        let (sol, lin) = solve_multi_linearized(&aug, guess, opts, from.work.lin.as_ref())?;
        aug.point(sol, lin, true)
    }

    fn land(
        &self,
        from: &MultiState,
        lambda: f64,
        opts: &SolverOptions,
    ) -> Result<(MultiState, f64), BvpError> {
        let dl = (lambda - from.lambda) / from.dlambda;
        if !dl.is_finite() {
            return Err(BvpError::NonFinite);
        }
        let mut guess = from.state.clone();
        for (s, t) in guess.segments.iter_mut().zip(&from.tangent.segments) {
            for (v, d) in s.y.iter_mut().zip(&t.dy) {
                *v += dl * d;
            }
        }
        for (v, d) in guess.globals.iter_mut().zip(&from.tangent.globals) {
            *v += dl * d;
        }
        let problem = self.family.problem(lambda);
        let (sol, lin) = solve_multi_linearized(&problem, guess, opts, None)?;
        let ds = Base::new(from, self.metric(&problem)).projection(&sol, lambda);
        let pt = self.fixed_lambda_point(lambda, sol, lin, from.dlambda)?;
        Ok((pt, ds))
    }

    fn admissible(&self, lambda: f64, state: &MultiSolution) -> bool {
        self.family.admissible(lambda, state)
    }

    fn path_defect(&self, old: &MultiState, new: &MultiState, ds: f64) -> Option<f64> {
        let (mut defect, mut change) = (0.0f64, 0.0f64);
        let (t0, t1) = (&old.tangent, &new.tangent);
        for (i, (o, n)) in old
            .state
            .segments
            .iter()
            .zip(&new.state.segments)
            .enumerate()
        {
            let (d, c) = path_defect_terms(o, &t0.segments[i], n, &t1.segments[i], ds)?;
            defect = defect.max(d);
            change = change.max(c);
        }
        let globals = (old.state.globals.iter().zip(&new.state.globals))
            .zip(t0.globals.iter().zip(&t1.globals))
            .map(|((&g0, &g1), (&d0, &d1))| (g0, g1, d0, d1));
        let lambda = (old.lambda, new.lambda, old.dlambda, new.dlambda);
        for (g0, g1, d0, d1) in globals.chain(std::iter::once(lambda)) {
            let w = 1.0 / (1.0 + g0.abs());
            let dz = g1 - g0;
            defect = defect.max(((dz - 0.5 * ds * (d0 + d1)) * w).abs());
            change = change.max((dz * w).abs());
        }
        Some(defect_ratio(defect, change))
    }

    fn newton_iterations(&self, state: &MultiSolution) -> usize {
        state.newton_iterations
    }
}

/// Trace the branch of `family` through `(λ₀, start)` by pseudo-arclength continuation, first
/// in the direction `sign(direction)` of `λ` ([`crate::arclength::trace`] on
/// [`MultiFamilyArc`]; module documentation), calling `on_point` with each point added (the
/// start first). `start` is a solution (or a good guess) at `λ₀`, solved again with
/// `opts.solver` first.
///
/// Every [`BranchPoint::solution`] is a converged solution of `family.problem(lambda)` (at a
/// fold point its fixed-`λ` Newton matrix is singular).
pub fn multi_arclength<F: MultiFamily>(
    family: &F,
    start: MultiSolution,
    lambda0: f64,
    direction: f64,
    opts: &ArclengthOptions,
    on_point: impl FnMut(&MultiBranchPoint) -> ControlFlow<()>,
) -> Result<MultiBranch, MultiArclengthError> {
    trace(
        &MultiFamilyArc::new(family, opts.lambda_weight),
        start,
        lambda0,
        direction,
        opts,
        on_point,
    )
}

/// The node slopes and midpoint stages of every segment of a solution of `problem` whose
/// node slopes `f` are stored (a converged solution): what its outputs' quadratures need,
/// without factoring its Newton matrix (singular at a fold).
pub fn multi_stages<P: MultiSegmentProblem + ?Sized>(
    problem: &P,
    sol: &MultiSolution,
) -> Vec<Stages> {
    (sol.segments.iter().enumerate())
        .map(|(seg, s)| {
            let n = s.n;
            let g: Vec<f64> = (problem.segment_globals(seg).iter())
                .map(|&i| sol.globals[i])
                .collect();
            let intervals = s.nodes() - 1;
            let mut xmid = Vec::with_capacity(intervals);
            let mut ymid = vec![0.0; intervals * n];
            for i in 0..intervals {
                let h = s.x[i + 1] - s.x[i];
                xmid.push(s.x[i] + 0.5 * h);
                let (a, b, e) = (i * n, (i + 1) * n, (i + 2) * n);
                let out = &mut ymid[a..b];
                stage_value(h, &s.y[a..b], &s.y[b..e], &s.f[a..b], &s.f[b..e], out);
            }
            let mut fmid = vec![0.0; intervals * n];
            problem.rhs_batch(seg, &xmid, &ymid, &g, &mut fmid);
            Stages {
                f_nodes: s.f.clone(),
                y: vec![ymid],
                f: vec![fmid],
            }
        })
        .collect()
}

/// The same point of a multi-segment branch on other meshes: [`resolve_on_mesh`] for
/// [`multi_arclength`]'s branches. `meshes` are refinements of the point's segment meshes
/// (e.g. their bisections); the augmented problem with `Δσ = 0` about `point` is solved on
/// them (the point of the discrete branch there in the hyperplane through `point` normal to
/// its tangent, inner product with `w_λ = lambda_weight`): well posed at and near a fold.
/// With `fold` set (`point` a located fold), the refined meshes' fold is located instead,
/// until `|λ̇| ≤ fold_tol`. Returns its `λ`, its solution of `family.problem(λ)` and that
/// solution's stages ([`multi_stages`]).
///
/// [`resolve_on_mesh`]: crate::arclength::resolve_on_mesh
pub fn multi_resolve_on_mesh<F: MultiFamily>(
    family: &F,
    point: &MultiBranchPoint,
    lambda_weight: f64,
    meshes: Vec<Vec<f64>>,
    fold: Option<f64>,
    opts: &SolverOptions,
) -> Result<(f64, MultiSolution, Vec<Stages>), BvpError> {
    let sol = &point.solution;
    let problem = family.problem(point.lambda);
    let derivative = family.derivative(point.lambda);
    if meshes.len() != sol.segments.len() {
        return Err(BvpError::Invalid(format!(
            "{} meshes for {} segments",
            meshes.len(),
            sol.segments.len()
        )));
    }
    // The tangent's node slopes `f_y ẏ + f_g ġ + f_λ λ̇` per segment.
    let (t, dl) = (&point.tangent, point.dlambda_dsigma);
    let df: Vec<Vec<f64>> = (sol.segments.iter().enumerate())
        .map(|(seg, s)| {
            let (n, nodes) = (s.n, s.nodes());
            let globals = problem.segment_globals(seg);
            let q = globals.len();
            let g: Vec<f64> = globals.iter().map(|&i| sol.globals[i]).collect();
            let mut jy = vec![0.0; nodes * n * n];
            problem.rhs_jacobian_batch(seg, &s.x, &s.y, &g, &mut jy);
            let mut fg = vec![0.0; nodes * n * q];
            if q > 0 && problem.rhs_depends_on_globals(seg) {
                problem.rhs_globals_batch(seg, &s.x, &s.y, &g, &mut fg);
            }
            let mut fl = vec![0.0; nodes * n];
            derivative.rhs_dq_batch(seg, &s.x, &s.y, &g, &mut fl);
            let dy = &t.segments[seg].dy;
            let mut out = vec![0.0; nodes * n];
            for i in 0..nodes {
                for r in 0..n {
                    let row = (i * n + r) * n;
                    let mut v = dl * fl[i * n + r];
                    v += (0..n).map(|c| jy[row + c] * dy[i * n + c]).sum::<f64>();
                    v += (globals.iter().enumerate())
                        .map(|(c, &gi)| fg[(i * n + r) * q + c] * t.globals[gi])
                        .sum::<f64>();
                    out[i * n + r] = v;
                }
            }
            out
        })
        .collect();
    let metric = Metric::of(&problem, lambda_weight);
    let base = || Base {
        sol,
        t,
        df: &df,
        lambda: point.lambda,
        dl,
        metric: metric.clone(),
    };
    // The augmented solution at `Δσ = ds` on `meshes` and its unit tangent's `λ̇`.
    let solve_at =
        |ds: f64, guess: Option<MultiSolution>| -> Result<(MultiSolution, f64), BvpError> {
            let aug = Augmented::new(family, base(), ds);
            let guess = guess.unwrap_or_else(|| aug.guess_on(&meshes));
            let (fine, lin) = solve_multi_fixed_mesh(&aug, guess, opts)?;
            let unit = aug.point(fine.clone(), lin, false)?;
            Ok((fine, unit.dlambda))
        };
    let (at0, f0) = solve_at(0.0, None)?;
    let fine = match fold {
        None => at0,
        Some(fold_tol) => refine_fold(solve_at, at0, f0, fold_tol)?,
    };
    let aug = Augmented::new(family, base(), 0.0);
    let (lambda, fine) = aug.family_solution(fine);
    let stages = multi_stages(&family.problem(lambda), &fine);
    Ok((lambda, fine, stages))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arclength::{arclength, unstable_directions, FoldKind, StopReason};
    use crate::continuation::Family;
    use crate::multiseg::check_multi_jacobians;
    use crate::solver::test_problems::{Bratu, BratuDlambda};

    const BRATU_FOLD: f64 = 3.513830719125162;

    /// Bratu's problem y'' + λ eʸ = 0, y(0) = y(1) = 0, on the segments `[x_k, x_{k+1}]` of
    /// `breaks`: each a Dirichlet problem between the junction values `u_k` (globals
    /// `u_1 … u_{K−1}`, `u_0 = u_K = 0`), coupled by the continuity of `y'`.
    struct SplitBratu {
        lambda: f64,
        breaks: Vec<f64>,
        globals: Vec<Vec<usize>>,
        /// Arclength weights of `(y', the globals)` (`y` weight 1), if not all ones.
        arc: Option<(f64, f64)>,
    }

    impl SplitBratu {
        fn new(lambda: f64, breaks: &[f64]) -> Self {
            let k = breaks.len() - 1;
            let globals = crate::multiseg::junction_globals(k);
            Self {
                lambda,
                breaks: breaks.to_vec(),
                globals,
                arc: None,
            }
        }
        fn segments(&self) -> usize {
            self.breaks.len() - 1
        }
    }

    impl MultiSegmentProblem for SplitBratu {
        fn arclength_weights(&self, states: &mut [Vec<f64>], globals: &mut [f64]) {
            if let Some((slope, junction)) = self.arc {
                states.iter_mut().for_each(|w| w[1] = slope);
                globals.fill(junction);
            }
        }
        fn n_segments(&self) -> usize {
            self.segments()
        }
        fn n_states(&self, _: usize) -> usize {
            2
        }
        fn n_left(&self, _: usize) -> usize {
            1
        }
        fn n_globals(&self) -> usize {
            self.segments() - 1
        }
        fn segment_globals(&self, seg: usize) -> &[usize] {
            &self.globals[seg]
        }
        fn rhs_batch(&self, _: usize, s: &[f64], y: &[f64], _: &[f64], f: &mut [f64]) {
            for j in 0..s.len() {
                f[2 * j] = y[2 * j + 1];
                f[2 * j + 1] = -self.lambda * y[2 * j].exp();
            }
        }
        fn rhs_jacobian_batch(&self, _: usize, s: &[f64], y: &[f64], _: &[f64], j: &mut [f64]) {
            for i in 0..s.len() {
                j[4 * i + 1] = 1.0;
                j[4 * i + 2] = -self.lambda * y[2 * i].exp();
            }
        }
        fn rhs_depends_on_globals(&self, _: usize) -> bool {
            false
        }
        fn rhs_globals_batch(&self, _: usize, _: &[f64], _: &[f64], _: &[f64], _: &mut [f64]) {}
        fn bc_left(&self, seg: usize, ya: &[f64], g: &[f64], out: &mut [f64]) {
            out[0] = ya[0] - if seg >= 1 { g[0] } else { 0.0 };
        }
        fn bc_left_jacobian(
            &self,
            seg: usize,
            _: &[f64],
            _: &[f64],
            gy: &mut [f64],
            gg: &mut [f64],
        ) {
            gy[0] = 1.0;
            if seg >= 1 {
                gg[0] = -1.0;
            }
        }
        fn bc_right(&self, seg: usize, yb: &[f64], g: &[f64], out: &mut [f64]) {
            out[0] = yb[0]
                - if seg + 1 < self.segments() {
                    g[g.len() - 1]
                } else {
                    0.0
                };
        }
        fn bc_right_jacobian(
            &self,
            seg: usize,
            _: &[f64],
            g: &[f64],
            gy: &mut [f64],
            gg: &mut [f64],
        ) {
            gy[0] = 1.0;
            if seg + 1 < self.segments() {
                gg[g.len() - 1] = -1.0;
            }
        }
        fn coupling(&self, ends: &Ends, _: &[f64], out: &mut [f64]) {
            for (j, o) in out.iter_mut().enumerate() {
                *o = ends.right(j)[1] - ends.left(j + 1)[1];
            }
        }
        fn coupling_jacobian(&self, _: &Ends, _: &[f64], jac: &mut CouplingJacobian) {
            for j in 0..self.n_globals() {
                jac.end(j, j, End::Right, 1, 1.0);
                jac.end(j, j + 1, End::Left, 1, -1.0);
            }
        }
    }

    struct SplitDlambda;
    impl MultiSegmentDerivative for SplitDlambda {
        fn rhs_dq_batch(&self, _: usize, s: &[f64], y: &[f64], _: &[f64], out: &mut [f64]) {
            for j in 0..s.len() {
                out[2 * j + 1] = -y[2 * j].exp();
            }
        }
        fn bc_left_dq(&self, _: usize, _: &[f64], _: &[f64], _: &mut [f64]) {}
        fn bc_right_dq(&self, _: usize, _: &[f64], _: &[f64], _: &mut [f64]) {}
        fn coupling_dq(&self, _: &Ends, _: &[f64], _: &mut [f64]) {}
    }

    struct SplitFamily(Vec<f64>);
    impl MultiFamily for SplitFamily {
        type Problem = SplitBratu;
        type Derivative = SplitDlambda;
        fn problem(&self, lambda: f64) -> SplitBratu {
            SplitBratu::new(lambda, &self.0)
        }
        fn derivative(&self, _: f64) -> SplitDlambda {
            SplitDlambda
        }
    }

    struct BratuFamily;
    impl Family for BratuFamily {
        type Problem = Bratu;
        type Derivative = BratuDlambda;
        fn problem(&self, lambda: f64) -> Bratu {
            Bratu { lambda }
        }
        fn derivative(&self, _: f64) -> BratuDlambda {
            BratuDlambda
        }
    }

    fn uniform(a: f64, b: f64, nodes: usize) -> Vec<f64> {
        (0..nodes)
            .map(|i| a + (b - a) * i as f64 / (nodes - 1) as f64)
            .collect()
    }

    fn split_start(breaks: &[f64]) -> MultiSolution {
        let segments = breaks
            .windows(2)
            .map(|w| Solution::guess(uniform(w[0], w[1], 11), vec![0.0; 22], vec![], 2).unwrap())
            .collect();
        MultiSolution::new(segments, vec![0.0; breaks.len() - 2])
    }

    /// `y(s)` of a split solution.
    fn eval(sol: &MultiSolution, s: f64) -> f64 {
        let seg = sol
            .segments
            .iter()
            .position(|x| s <= x.x[x.nodes() - 1])
            .unwrap();
        sol.segments[seg].eval(s)[0]
    }

    /// `∫ g(y) ds` over all segments (Simpson on the interpolants).
    fn integrate(sol: &MultiSolution, g: impl Fn(f64) -> f64) -> f64 {
        let mut total = 0.0;
        for s in &sol.segments {
            for w in s.x.windows(2) {
                let m = s.eval(0.5 * (w[0] + w[1]))[0];
                let (a, b) = (s.eval(w[0])[0], s.eval(w[1])[0]);
                total += (w[1] - w[0]) / 6.0 * (g(a) + 4.0 * g(m) + g(b));
            }
        }
        total
    }

    fn tight() -> ArclengthOptions {
        ArclengthOptions {
            initial_step: 0.2,
            max_step: 0.5,
            solver: SolverOptions {
                tol: 1e-10,
                ..Default::default()
            },
            ..Default::default()
        }
    }

    #[test]
    fn the_augmented_problem_has_exact_jacobians() {
        let breaks = [0.0, 0.4, 1.0];
        let family = SplitFamily(breaks.to_vec());
        let opts = tight();
        let path = MultiFamilyArc::new(&family, 1.0);
        let start = path
            .start(1.0, split_start(&breaks), 1.0, &opts.solver)
            .unwrap();
        let aug = Augmented::new(
            &family,
            Base::new(&start, Metric::of(&family.problem(start.lambda), 1.0)),
            0.1,
        );
        let guess = aug.predictor().unwrap();
        let (sol, _) = solve_multi_linearized(&aug, guess, &opts.solver, None).unwrap();
        let (worst, at) = check_multi_jacobians(&aug, &sol);
        assert!(worst < 1e-7, "{worst:e} at {at}");
    }

    #[test]
    fn split_bratu_folds_where_bratu_does() {
        for breaks in [vec![0.0, 0.4, 1.0], vec![0.0, 0.3, 0.55, 1.0]] {
            let family = SplitFamily(breaks.clone());
            let opts = ArclengthOptions {
                lambda_bounds: (-1.0, 10.0),
                stop_after_arclength: 8.0,
                ..tight()
            };
            let t = std::time::Instant::now();
            let branch = multi_arclength(&family, split_start(&breaks), 0.0, 1.0, &opts, |p| {
                eprintln!(
                    "σ {:.4} λ {:.12} λ̇ {:+.3e} y(½) {:.6}{}",
                    p.arclength,
                    p.lambda,
                    p.dlambda_dsigma,
                    eval(&p.solution, 0.5),
                    if p.is_fold { " FOLD" } else { "" }
                );
                ControlFlow::Continue(())
            })
            .unwrap();
            eprintln!(
                "{breaks:?}: {:?} {:?} in {:?}",
                branch.stop,
                branch.folds,
                t.elapsed()
            );
            assert_eq!(branch.stop, StopReason::Arclength);
            assert_eq!(branch.folds.len(), 1);
            let fold = branch.folds[0];
            assert_eq!(fold.kind, FoldKind::Maximum);
            let err = (fold.lambda - BRATU_FOLD).abs();
            eprintln!("split Bratu fold λ error {err:e}");
            assert!(err <= 1e-8, "fold at {} (error {err:e})", fold.lambda);
            // Each point solves the family's problem at its λ: the segments join with
            // continuous y and y'.
            for p in &branch.points {
                for j in 1..breaks.len() - 1 {
                    let (a, b) = (&p.solution.segments[j - 1], &p.solution.segments[j]);
                    let (l, r) = (a.node(a.nodes() - 1), b.node(0));
                    assert!((l[0] - r[0]).abs() < 1e-12 && (l[1] - r[1]).abs() < 1e-9);
                }
            }
            // Stability 0 → 1 with D = ∫ eʸ.
            let d = |p: &MultiBranchPoint| integrate(&p.solution, f64::exp);
            let index = unstable_directions(&branch, d, 0).unwrap();
            for (i, &u) in index.iter().enumerate() {
                assert_eq!(u, usize::from(i > fold.point_index), "point {i}");
            }
        }
    }

    /// [`SplitBratu`] with arclength weights.
    struct WeightedSplit(Vec<f64>, (f64, f64));
    impl MultiFamily for WeightedSplit {
        type Problem = SplitBratu;
        type Derivative = SplitDlambda;
        fn problem(&self, lambda: f64) -> SplitBratu {
            SplitBratu {
                arc: Some(self.1),
                ..SplitBratu::new(lambda, &self.0)
            }
        }
        fn derivative(&self, _: f64) -> SplitDlambda {
            SplitDlambda
        }
    }

    #[test]
    fn the_problems_arclength_weights_change_the_parametrization_not_the_fold() {
        // Weighing y' 1/25 and the junction values 4×: the same fold, at another arclength.
        let breaks = vec![0.0, 0.3, 0.55, 1.0];
        let opts = ArclengthOptions {
            lambda_bounds: (-1.0, 10.0),
            stop_after_arclength: 8.0,
            ..tight()
        };
        let fold_of = |family: &dyn Fn() -> MultiBranch| {
            let branch = family();
            assert_eq!(branch.folds.len(), 1);
            let f = branch.folds[0];
            (f.lambda, branch.points[f.point_index].arclength)
        };
        let plain = fold_of(&|| {
            multi_arclength(
                &SplitFamily(breaks.clone()),
                split_start(&breaks),
                0.0,
                1.0,
                &opts,
                |_| ControlFlow::Continue(()),
            )
            .unwrap()
        });
        let weighted = fold_of(&|| {
            let family = WeightedSplit(breaks.clone(), (0.04, 4.0));
            multi_arclength(&family, split_start(&breaks), 0.0, 1.0, &opts, |_| {
                ControlFlow::Continue(())
            })
            .unwrap()
        });
        for (lambda, _) in [plain, weighted] {
            assert!((lambda - BRATU_FOLD).abs() <= 1e-8, "fold at {lambda}");
        }
        assert!(
            (plain.1 - weighted.1).abs() > 0.1 * plain.1,
            "arclengths at the fold: {} and {}",
            plain.1,
            weighted.1
        );
    }

    /// The two-point and the multi-segment traces of Bratu's problem are the same branch:
    /// from λ = 2 on the lower branch over the fold back to λ = 2 on the upper branch, where
    /// both land exactly; their folds and landed solutions agree.
    #[test]
    fn two_point_and_multi_segment_traces_agree() {
        let opts = ArclengthOptions {
            lambda_bounds: (2.0, 10.0),
            ..tight()
        };
        let two = arclength(
            &BratuFamily,
            Solution::guess(uniform(0.0, 1.0, 21), vec![0.0; 42], vec![], 2).unwrap(),
            2.0,
            1.0,
            &opts,
            |_| ControlFlow::Continue(()),
        )
        .unwrap();
        let breaks = [0.0, 0.4, 1.0];
        let multi = multi_arclength(
            &SplitFamily(breaks.to_vec()),
            split_start(&breaks),
            2.0,
            1.0,
            &opts,
            |_| ControlFlow::Continue(()),
        )
        .unwrap();
        let landed = StopReason::LambdaBound {
            bound: 2.0,
            landed: true,
        };
        assert_eq!(two.stop, landed);
        assert_eq!(multi.stop, landed);
        assert_eq!((two.folds.len(), multi.folds.len()), (1, 1));
        let df = two.folds[0].lambda - multi.folds[0].lambda;
        eprintln!(
            "fold λ: two-point {} multi {} ({df:e})",
            two.folds[0].lambda, multi.folds[0].lambda
        );
        assert!(df.abs() < 1e-9);
        // At the folds and at the landed points the solutions agree to the solvers' accuracy.
        let pairs = [
            (
                &two.points[two.folds[0].point_index],
                &multi.points[multi.folds[0].point_index],
            ),
            (two.points.last().unwrap(), multi.points.last().unwrap()),
        ];
        for (a, b) in pairs {
            let diff = (0..=50)
                .map(|i| i as f64 / 50.0)
                .map(|s| (a.solution.eval(s)[0] - eval(&b.solution, s)).abs())
                .fold(0.0, f64::max);
            eprintln!(
                "λ {} / {}: max |Δy| {diff:e}, y(½) {}",
                a.lambda,
                b.lambda,
                eval(&b.solution, 0.5)
            );
            assert!(diff < 1e-7, "{diff:e}");
        }
        let last = multi.points.last().unwrap();
        assert_eq!(last.lambda, 2.0);
        assert!(eval(&last.solution, 0.5) > 2.0, "the upper branch");
    }

    /// The same branch point on the bisected meshes: λ moves by the discretization error, and
    /// at a fold the bisected meshes' fold is found (|λ̇| small, λ at the fold).
    #[test]
    fn branch_points_are_resolved_on_refined_meshes() {
        let breaks = [0.0, 0.4, 1.0];
        let family = SplitFamily(breaks.to_vec());
        let opts = ArclengthOptions {
            lambda_bounds: (-1.0, 10.0),
            max_folds: Some(1),
            solver: SolverOptions {
                tol: 1e-6,
                ..Default::default()
            },
            ..tight()
        };
        let branch = multi_arclength(&family, split_start(&breaks), 0.0, 1.0, &opts, |_| {
            ControlFlow::Continue(())
        })
        .unwrap();
        let fold = branch.folds[0];
        for (i, p) in branch.points.iter().enumerate() {
            let meshes = p
                .solution
                .segments
                .iter()
                .map(|s| s.bisected_mesh())
                .collect();
            let f = p.is_fold.then_some(1e-9);
            let (lambda, fine, stages) =
                multi_resolve_on_mesh(&family, p, 1.0, meshes, f, &opts.solver).unwrap();
            assert_eq!(stages.len(), 2);
            assert_eq!(
                fine.segments[0].nodes(),
                2 * p.solution.segments[0].nodes() - 1
            );
            eprintln!(
                "point {i}: λ {} → {lambda} ({:e})",
                p.lambda,
                lambda - p.lambda
            );
            assert!((lambda - p.lambda).abs() < 1e-4);
            if i == fold.point_index {
                assert!((lambda - BRATU_FOLD).abs() < (p.lambda - BRATU_FOLD).abs() + 1e-12);
            }
        }
    }
}
