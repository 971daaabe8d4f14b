//! Property tests over the parameter box 𝒜 ∈ [0.1, 2], ℬ ∈ [1e-7, 1e-2], Θ ∈ [0, π/2],
//! 𝒫 ∈ [0, 1], small μ̂ and random asymmetries: every case either converges with finite outputs
//! that satisfy the model's invariants, or returns a typed error (never a panic or a NaN).

use proptest::prelude::*;
use std::f64::consts::FRAC_PI_2;
use turgor::{solve, Cell, Equilibrium, Error, Load, SolveOptions};

fn check_finite(eq: &Equilibrium) {
    for (k, v) in eq.record() {
        if let Some(v) = v {
            assert!(v.is_finite(), "{k} = {v}");
        }
    }
    let s = eq.shape();
    assert!(s
        .top
        .x
        .iter()
        .chain(&s.top.z)
        .chain(&s.bottom.x)
        .chain(&s.bottom.z)
        .all(|v| v.is_finite()));
}

/// The independent checks of a converged solution: finite outputs, a small ODE defect of the
/// returned interpolant at points the solver never used, and a small claimed error.
fn check_solution(eq: &Equilibrium, opts: &SolveOptions) {
    check_finite(eq);
    // The solver controls the RMS residual to `tol` on the coarse mesh; the reported solution
    // lives on a bisected mesh, where the pointwise defect is of the same order or smaller.
    assert!(
        eq.max_defect() < 10.0 * opts.tol,
        "defect {:e}",
        eq.max_defect()
    );
    assert!(
        eq.error_estimate <= opts.error_tol * 1.0001 || eq.nodes * 2 > opts.max_nodes,
        "error {:e}",
        eq.error_estimate
    );
    assert!(eq.t > 0.0 && eq.w > 0.0 && eq.area > 0.0);
}

fn pressure() -> impl Strategy<Value = f64> {
    prop_oneof![1 => Just(0.0), 9 => (-6.0f64..0.0).prop_map(|e| 10f64.powf(e))]
}

fn symmetric_params() -> impl Strategy<Value = (f64, f64, f64, f64)> {
    (0.1f64..2.0, -7.0f64..-2.0, 0.0f64..FRAC_PI_2, pressure())
        .prop_map(|(a, lb, th, p)| (a, 10f64.powf(lb), th, p))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn symmetric_cells_are_upright_and_odd_in_the_moment((a, b, th, p) in symmetric_params(), mu in 1e-6f64..1e-3) {
        let opts = SolveOptions::default();
        let cell = Cell::symmetric(a, b, th).unwrap();
        match solve(&cell, &Load { pressure: p, moment: 0.0 }, &opts) {
            Ok(eq) => {
                check_solution(&eq, &opts);
                prop_assert!(eq.phi.abs() < 1e-12, "φ = {}", eq.phi);
                prop_assert!(eq.b_eff_hat.unwrap() > 0.0);
                // Odd symmetry in μ (μ = 𝒜 μ̂ in these units).
                let up = solve(&cell, &Load { pressure: p, moment: mu * a }, &opts);
                let down = solve(&cell, &Load { pressure: p, moment: -mu * a }, &opts);
                if let (Ok(up), Ok(down)) = (up, down) {
                    check_finite(&up);
                    prop_assert!(up.phi > 0.0);
                    prop_assert!((up.phi + down.phi).abs() <= 1e-9 * up.phi.abs() + 1e-14, "{} {}", up.phi, down.phi);
                    prop_assert!((up.w_hat - down.w_hat).abs() < 1e-10);
                }
            }
            Err(Error::Convergence(c)) => prop_assert!(c.reached < p, "typed failure must report progress"),
            Err(e) => prop_assert!(false, "unexpected input error {e}"),
        }
    }

    #[test]
    fn asymmetric_cells_flip_with_the_walls(
        (a, b, th, p) in symmetric_params(),
        re in 0.5f64..2.0, rh in 0.7f64..1.4, rl in 0.8f64..1.25, th2 in 0.0f64..FRAC_PI_2,
    ) {
        let opts = SolveOptions::default();
        let mut cell = Cell::symmetric(a, b, th).unwrap();
        cell.bottom.youngs_modulus *= re;
        cell.bottom.thickness *= rh;
        cell.bottom.length *= rl;
        cell.bottom.clamp_angle = th2;
        let load = Load { pressure: cell.pressure_from_hat(p), moment: 0.0 };
        let one = solve(&cell, &load, &opts);
        let two = solve(&cell.flipped(), &load, &opts);
        match (one, two) {
            (Ok(x), Ok(y)) => {
                check_solution(&x, &opts);
                check_solution(&y, &opts);
                let tol = 10.0 * (x.error_estimate + y.error_estimate) + 1e-12;
                prop_assert!((x.phi + y.phi).abs() < tol, "φ {} vs {}", x.phi, y.phi);
                prop_assert!((x.w_hat / y.w_hat - 1.0).abs() < tol);
                prop_assert!((x.area_hat / y.area_hat - 1.0).abs() < tol);
            }
            (Err(Error::Convergence(_)), _) | (_, Err(Error::Convergence(_))) => {}
            (Err(e), _) | (_, Err(e)) => prop_assert!(false, "unexpected input error {e}"),
        }
    }

    #[test]
    fn bad_numbers_are_typed_errors(x in prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(-1.0), Just(0.0), Just(f64::NEG_INFINITY)]) {
        prop_assert!(Cell::symmetric(x, 1e-4, 0.5).is_err());
        prop_assert!(Cell::symmetric(0.5, x, 0.5).is_err());
        let cell = Cell::symmetric(0.5, 1e-4, 0.5).unwrap();
        if !(x == 0.0) {
            let r = solve(&cell, &Load { pressure: x, moment: 0.0 }, &SolveOptions::default());
            prop_assert!(matches!(r, Err(Error::Input(_))), "pressure {}", x);
        }
        if !x.is_finite() {
            let r = solve(&cell, &Load { pressure: 0.1, moment: x }, &SolveOptions::default());
            prop_assert!(matches!(r, Err(Error::Input(_))), "moment {}", x);
            prop_assert!(Cell::symmetric(0.5, 1e-4, x).is_err());
        }
    }
}
