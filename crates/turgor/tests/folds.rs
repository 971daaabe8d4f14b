//! Folds of the cell (docs/model.md §9): fold moments against the natural-parameter
//! continuation's stop, mesh convergence, the moment folds against the pressure folds (the
//! same curve of the (𝒫, μ) plane), mirror symmetry, and the stability count.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
use turgor::folds::{fold_moment, trace, FoldKind, TraceOptions, Vary};
use turgor::{solve, Cell, Error, Load, Natural, SolveOptions, Variant};

fn cell(theta: f64) -> Cell {
    Cell::symmetric(0.5, 1e-4, theta).unwrap()
}

fn consistent() -> SolveOptions {
    SolveOptions {
        variant: Variant::consistent(Natural::Flaccid),
        ..SolveOptions::default()
    }
}

fn moment_trace(c: &Cell, pressure: f64, opts: SolveOptions, folds: usize) -> turgor::folds::Trace {
    trace(
        c,
        &Load {
            pressure,
            moment: 0.0,
        },
        &TraceOptions {
            vary: Vary::Moment,
            direction: 1.0,
            range: (-1.0, 1.0),
            max_points: 400,
            max_folds: Some(folds),
            solve: opts,
        },
        |_, _| Ok(()),
    )
    .unwrap()
}

/// The fold moment of the default cell at Θ = π/2, 𝒫 = 10⁻⁶ (the example: the moment
/// continuation stops near μ̂ ≈ 0.0038) lies just above where the natural-parameter moment
/// continuation stops, and the continuation's error names it.
#[test]
fn fold_moment_agrees_with_the_moment_continuation_stop() {
    let c = cell(FRAC_PI_2);
    let opts = SolveOptions::default();
    let fm = fold_moment(&c, 1e-6, &opts).unwrap();
    let m = fm.moment_hat.expect("a fold below μ̂ = 1");
    // `--tol 1e-8` (meshes 100× finer) gives 3.762114451338676e-3.
    assert!((m - 3.762114451338676e-3).abs() < 1e-12, "{m}");
    assert!(fm.equilibrium.unwrap().error_estimate < 1e-9);
    assert!(fm.warnings.is_empty(), "{:?}", fm.warnings);
    // μ̂ = μ/(Ȳ L_L) = μ/(Ȳ L̄) / 𝒜 for the symmetric cell (Ȳ = L̄ = 1).
    let err = solve(
        &c,
        &Load {
            pressure: 1e-6,
            moment: 0.004 * 0.5,
        },
        &opts,
    )
    .unwrap_err();
    let Error::Convergence(ce) = err else {
        panic!("{err:?}")
    };
    let reached = ce.reached / 0.5;
    let fold = ce.fold.expect("the fold is located") / 0.5;
    // The continuation stops below the fold (located on the same, adapted mesh), within its
    // last steps of it; that fold is the fold moment to the adapted mesh's accuracy (the fold
    // moment itself is reported from the bisected mesh).
    assert!(
        reached <= fold && fold - reached < 1e-4 * fold,
        "{reached} {fold}"
    );
    assert!((fold - m).abs() < 1e-5 * m, "{fold} {m}");
    assert!(
        ce.suggestion.contains("folds (snap-through) at"),
        "{}",
        ce.suggestion
    );
}

/// The fold moment converges with the mesh: tightening the collocation tolerance 1000× moves it
/// by less than its reported error estimate.
#[test]
fn fold_moment_converges_with_the_mesh() {
    let c = cell(FRAC_PI_4);
    let coarse = fold_moment(&c, 1e-3, &SolveOptions::default()).unwrap();
    let fine = fold_moment(
        &c,
        1e-3,
        &SolveOptions {
            tol: 1e-7,
            ..SolveOptions::default()
        },
    )
    .unwrap();
    let (a, b) = (coarse.moment_hat.unwrap(), fine.moment_hat.unwrap());
    let estimate = coarse.equilibrium.unwrap().error_estimate;
    assert!(estimate < 1e-8, "{estimate}");
    assert!(
        (a - b).abs() <= estimate * a.abs().max(1e-3),
        "{a} {b} {estimate}"
    );
}

/// A fold in μ at fixed 𝒫 is a point of the fold curve in the (𝒫, μ) plane; tracing in 𝒫 at
/// that fixed μ must turn at the same 𝒫 (a pressure minimum: below it the cell cannot carry
/// the moment). An independent check of both the location and the family derivatives.
#[test]
fn moment_folds_and_pressure_folds_are_the_same_curve() {
    let c = cell(FRAC_PI_2);
    let opts = SolveOptions::default();
    let p_fold = 1e-4;
    let m = fold_moment(&c, p_fold, &opts).unwrap().moment_hat.unwrap();
    // Start at a higher pressure with the fold moment applied, decrease the pressure.
    let t = trace(
        &c,
        &Load {
            pressure: 1e-2,
            moment: m * 0.5,
        },
        &TraceOptions {
            vary: Vary::Pressure,
            direction: -1.0,
            range: (0.0, 1.0),
            max_points: 400,
            max_folds: Some(1),
            solve: opts,
        },
        |_, _| Ok(()),
    )
    .unwrap();
    let f = t.folds.first().expect("a pressure fold");
    eprintln!(
        "pressure fold {} est {} ; moment fold {m}",
        f.load_hat, t.points[f.point].equilibrium.error_estimate
    );
    assert_eq!(f.kind, FoldKind::Minimum);
    assert!(
        (f.load_hat - p_fold).abs() < 1e-8 * p_fold,
        "{} {p_fold}",
        f.load_hat
    );
}

/// Mirror symmetry: a symmetric cell folds at −μ_fold going down, with the mirrored state.
#[test]
fn symmetric_cells_fold_at_opposite_moments() {
    let c = cell(FRAC_PI_4);
    let up = moment_trace(&c, 1e-5, SolveOptions::default(), 1);
    let down = trace(
        &c,
        &Load {
            pressure: 1e-5,
            moment: 0.0,
        },
        &TraceOptions {
            vary: Vary::Moment,
            direction: -1.0,
            range: (-1.0, 1.0),
            max_points: 400,
            max_folds: Some(1),
            solve: SolveOptions::default(),
        },
        |_, _| Ok(()),
    )
    .unwrap();
    let (a, b) = (&up.folds[0], &down.folds[0]);
    assert_eq!((a.kind, b.kind), (FoldKind::Maximum, FoldKind::Minimum));
    assert!(
        (a.load_hat + b.load_hat).abs() < 1e-12,
        "{} {}",
        a.load_hat,
        b.load_hat
    );
    let (ea, eb) = (
        &up.points[a.point].equilibrium,
        &down.points[b.point].equilibrium,
    );
    assert!((ea.phi + eb.phi).abs() < 1e-10 && (ea.area_hat - eb.area_hat).abs() < 1e-10);
}

/// Stability (consistent closure): the natural branch is stable (0) up to the first fold and
/// has one unstable direction past it; the count changes by exactly one at each fold. The
/// paper's closure has no energy: no count, a note instead.
#[test]
fn stability_changes_by_one_at_each_fold() {
    let c = cell(FRAC_PI_2);
    let t = moment_trace(&c, 1e-6, consistent(), 2);
    assert!(t.stability_note.is_none(), "{:?}", t.stability_note);
    // Every state meets the error target (the start at μ = 0 included: its load is zero to
    // round-off, and a relative change of it is no error).
    for p in &t.points {
        assert!(
            p.equilibrium.error_estimate <= 1e-9,
            "{}",
            p.equilibrium.error_estimate
        );
    }
    let f = t.folds[0].point;
    let counts: Vec<usize> = t
        .points
        .iter()
        .map(|p| p.unstable_directions.unwrap())
        .collect();
    assert!(counts[..=f].iter().all(|&n| n == 0), "{counts:?}");
    assert_eq!(counts[f + 1], 1, "{counts:?}");
    for w in counts.windows(2) {
        assert!(w[0].abs_diff(w[1]) <= 1, "{counts:?}");
    }
    // Between folds the count is constant.
    let fold_points: Vec<usize> = t.folds.iter().map(|f| f.point).collect();
    for (j, w) in counts.windows(2).enumerate() {
        if w[0] != w[1] {
            assert!(fold_points.contains(&j) || fold_points.contains(&(j + 1)));
        }
    }
    let paper = moment_trace(&c, 1e-6, SolveOptions::default(), 1);
    assert!(paper.points.iter().all(|p| p.unstable_directions.is_none()));
    assert!(paper.stability_note.unwrap().contains("no energy"));
}

/// Every point of a trace is an equilibrium at its load: re-solving at fixed load away from
/// the folds reproduces its outputs within their estimates.
#[test]
fn trace_points_are_the_equilibria_at_their_loads() {
    let c = cell(FRAC_PI_4);
    let t = moment_trace(&c, 1e-3, consistent(), 1);
    let f = t.folds[0].point;
    for p in t.points[1..f].iter().step_by(3) {
        let eq = solve(
            &c,
            &Load {
                pressure: 1e-3,
                moment: p.load_hat * 0.5,
            },
            &consistent(),
        )
        .unwrap();
        let e = &p.equilibrium;
        let tol = 10.0 * (e.error_estimate + eq.error_estimate) + 1e-12;
        assert!((eq.phi - e.phi).abs() < tol, "{} {} {tol}", eq.phi, e.phi);
        assert!(
            (eq.area_hat - e.area_hat).abs() < tol * e.area_hat,
            "{}",
            p.load_hat
        );
    }
}

/// Energies along a consistent moment trace: the envelope relation `dΠ = −β dμ` (β = 2φ, in
/// the model's moment μ/(Ȳ L̄) = 𝒜 μ̂) holds between neighbouring points to the trapezoid rule's
/// accuracy, and past the fold the unstable branch lies above the stable one at equal moment
/// (the snap-through barrier).
#[test]
fn energies_obey_the_envelope_relation_and_the_unstable_branch_lies_above() {
    let c = cell(FRAC_PI_2);
    let t = moment_trace(&c, 1e-6, consistent(), 1);
    let pts = &t.points;
    // Π along the path against Π₀ − ∫ β dμ by the trapezoid rule on the trace's points (steps
    // of ≤ 0.1 in arclength, coarse in μ near the fold: the rule's error is 1.7e-2 of the
    // largest |Π − Π₀| here; a wrong factor or sign would be O(1)).
    let (mut integral, mut worst, mut scale) = (0.0f64, 0.0f64, 0.0f64);
    for w in pts.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        integral -= (a.equilibrium.phi + b.equilibrium.phi) * 0.5 * (b.load_hat - a.load_hat);
        let e = b.energy.unwrap() - pts[0].energy.unwrap();
        worst = worst.max((e - integral).abs());
        scale = scale.max(e.abs());
    }
    assert!(worst < 3e-2 * scale, "{worst} {scale}");
    let f = t.folds[0].point;
    // A state past the fold, and the stable state at its moment (interpolated in μ̂).
    let past = pts.last().unwrap();
    assert!(pts.len() > f + 1);
    let m = past.load_hat;
    let i = pts[..f].iter().position(|p| p.load_hat > m).unwrap();
    let (a, b) = (&pts[i - 1], &pts[i]);
    let s = (m - a.load_hat) / (b.load_hat - a.load_hat);
    let stable = a.energy.unwrap() + s * (b.energy.unwrap() - a.energy.unwrap());
    assert!(
        past.energy.unwrap() > stable,
        "{} {stable}",
        past.energy.unwrap()
    );
}
