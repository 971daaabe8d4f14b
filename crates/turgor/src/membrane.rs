//! The membrane (turgid) limit `ℬ ≪ 𝒫`: bending negligible, each surface wall a uniformly
//! stretched circular arc (docs/asymptotics.md §3).
//!
//! A membrane loaded by a pressure carries a uniform tension `p R_σ` and is a circular arc of
//! radius `R_σ` and half-angle `ψ_σ`; its stretch is `α_σ = 1 + p R_σ / Y_σ`. The closing
//! relations of docs/model.md §3 with `T_σ = p R_σ cos ψ_σ` (the wall's end force is tangent to the
//! arc; `N_σ = σ p R_σ sin ψ_σ` then satisfies the no-shear condition identically) give seven
//! equations for `w, t, φ, R±, ψ±`:
//!
//! ```text
//!   R₊ cos ψ₊ + R₋ cos ψ₋ = t cos φ                      (horizontal balance)
//!   w sin φ + cos φ (R₊ cos ψ₊ − R₋ cos ψ₋) = 0          (moment balance, μ = 0)
//!   t = L_L (1 + p w / (2 Y_L cos φ))                    (lateral wall)
//!   2 R_σ ψ_σ = L_σ (1 + p R_σ / Y_σ)                    (stretched arc length)
//!   2 R_σ sin ψ_σ = w + σ t sin φ                        (chord between the corners)
//! ```
//!
//! This is the large-pressure asymptote of `κ̂_eff` in the paper's Fig. 5 and the turgid
//! `w₀, t₀` entering eq. (8).

use crate::error::{ConvergenceError, Error};
use crate::flaccid::{flaccid_state, sinc};
use crate::model::CellModel;
use crate::walls::{Cell, Load};
use turgor_bvp::abd::dense_solve;

/// The membrane-limit state of a cell (physical units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MembraneState {
    /// Cell width `w` (m).
    pub w: f64,
    /// Lateral-wall length `t` (m).
    pub t: f64,
    /// Lateral-wall angle `φ` (rad).
    pub phi: f64,
    /// Arc radii `R₊, R₋` (m).
    pub radius: [f64; 2],
    /// Arc half-angles `ψ₊, ψ₋` (rad).
    pub half_angle: [f64; 2],
    /// Effective curvature `2 sin φ / w` (1/m).
    pub kappa_eff: f64,
    /// `κ̂_eff = L_L κ_eff`.
    pub kappa_eff_hat: f64,
}

fn residual(m: &CellModel, u: &[f64; 7], r: &mut [f64; 7]) {
    let [w, t, phi, rp, rm, pp, pm] = *u;
    let (sp, cp) = phi.sin_cos();
    let p = m.pressure;
    r[0] = rp * pp.cos() + rm * pm.cos() - t * cp;
    r[1] = w * sp + cp * (rp * pp.cos() - rm * pm.cos());
    r[2] = t - m.lateral_length * (1.0 + p * w / (2.0 * m.lateral_stretching * cp));
    for (i, (rad, psi)) in [(rp, pp), (rm, pm)].into_iter().enumerate() {
        let wall = &m.walls[i].rod;
        let len = 2.0 * wall.scale;
        r[3 + i] = 2.0 * rad * psi - len * (1.0 + p * rad / wall.stretching);
        r[5 + i] = 2.0 * rad * psi.sin() - (w + wall.sigma * t * sp);
    }
}

/// Inverse of `sin ψ / ψ` on `(0, π)` for `s ∈ (0, 1)`, by bisection.
fn inverse_sinc(s: f64) -> f64 {
    let (mut lo, mut hi) = (1e-9, std::f64::consts::PI - 1e-9);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if sinc(mid) > s {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Solve the membrane limit of `cell` at pressure `pressure` (Pa, > 0).
pub fn membrane_limit(cell: &Cell, pressure: f64) -> Result<MembraneState, Error> {
    cell.validate()?;
    crate::error::require_positive("pressure", pressure)?;
    let model = CellModel::new(
        cell,
        &Load {
            pressure,
            moment: 0.0,
        },
    );
    let fail = |why: String| {
        Error::Convergence(ConvergenceError {
            what: "membrane-limit pressure 𝒫",
            reached: 0.0,
            target: model.pressure,
            attempted: model.pressure,
            step: 0.0,
            residual: f64::NAN,
            cause: why,
            suggestion: "the membrane limit needs 𝒫 > 0 and walls long enough to bulge".into(),
            fold: None,
        })
    };
    // Guess: the flaccid corners, each wall an inextensible arc over its chord.
    let flaccid = flaccid_state(&CellModel::new(cell, &Load::default()))
        .ok_or_else(|| fail("no flaccid state".into()))?;
    let mut u = [flaccid.w, flaccid.t, flaccid.phi, 0.0, 0.0, 0.0, 0.0];
    for i in 0..2 {
        let wall = &model.walls[i].rod;
        let chord = flaccid.w + wall.sigma * flaccid.t * flaccid.phi.sin();
        let psi = inverse_sinc((chord / (2.0 * wall.scale)).clamp(0.05, 0.97));
        u[3 + i] = wall.scale / psi;
        u[5 + i] = psi;
    }
    let mut r = [0.0; 7];
    for _ in 0..100 {
        residual(&model, &u, &mut r);
        let norm = r.iter().map(|v| v.abs()).fold(0.0, f64::max);
        if !norm.is_finite() {
            return Err(fail("non-finite residual".into()));
        }
        if norm < 1e-14 {
            let lref = cell.mean_length();
            let [w, t, phi, rp, rm, pp, pm] = u;
            if !crate::model::admissible(&[w, phi, t]) {
                return Err(fail(format!(
                    "Newton converged to a root that is not a cell (w = {w:.3e}, t = {t:.3e}, \
                     φ = {phi:.3e})"
                )));
            }
            let kappa = 2.0 * phi.sin() / (w * lref);
            return Ok(MembraneState {
                w: w * lref,
                t: t * lref,
                phi,
                radius: [rp * lref, rm * lref],
                half_angle: [pp, pm],
                kappa_eff: kappa,
                kappa_eff_hat: kappa * cell.lateral.length,
            });
        }
        // Finite-difference Jacobian (7 × 7), Newton step with backtracking on |r|.
        let mut jac = vec![0.0; 49];
        let mut rp = [0.0; 7];
        for j in 0..7 {
            let h = 1e-7 * (1.0 + u[j].abs());
            let mut up = u;
            up[j] += h;
            residual(&model, &up, &mut rp);
            for i in 0..7 {
                jac[i * 7 + j] = (rp[i] - r[i]) / h;
            }
        }
        let mut step: Vec<f64> = r.iter().map(|v| -v).collect();
        dense_solve(&mut jac, &mut step).map_err(|e| fail(e.to_string()))?;
        let mut lambda = 1.0;
        loop {
            let mut trial = u;
            for j in 0..7 {
                trial[j] += lambda * step[j];
            }
            let valid = trial[5] > 0.0 && trial[6] > 0.0 && trial[3] > 0.0 && trial[4] > 0.0;
            residual(&model, &trial, &mut rp);
            let tn = rp.iter().map(|v| v.abs()).fold(0.0, f64::max);
            if valid && tn.is_finite() && (tn < norm || lambda < 1e-3) {
                u = trial;
                break;
            }
            lambda *= 0.5;
            if lambda < 1e-6 {
                return Err(fail("Newton stalled".into()));
            }
        }
    }
    Err(fail("Newton did not converge in 100 iterations".into()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::{solve, SolveOptions};

    #[test]
    fn symmetric_membrane_is_flat_and_matches_stiff_walls() {
        // ℬ = 1e-8 ≪ 𝒫 = 0.1: the full solution approaches the membrane limit (the boundary
        // layers of width ~1.5 √(ℬ/𝒫) L ≈ 5e-4 L change w by a comparable relative amount).
        let cell = Cell::symmetric(0.5, 1e-8, std::f64::consts::FRAC_PI_4).unwrap();
        let m = membrane_limit(&cell, 0.1).unwrap();
        assert!(m.phi.abs() < 1e-12);
        let full = solve(
            &cell,
            &Load {
                pressure: 0.1,
                moment: 0.0,
            },
            &SolveOptions::default(),
        )
        .unwrap();
        assert!((m.w / full.w - 1.0).abs() < 2e-3, "{} vs {}", m.w, full.w);
        assert!((m.t / full.t - 1.0).abs() < 2e-3);
    }

    #[test]
    fn asymmetric_membrane_matches_the_solver_at_small_bending() {
        // R_E = 2: the bottom wall is stiffer, the top wall stretches more → curved downwards.
        let top = crate::walls::SurfaceWall {
            youngs_modulus: 1.0,
            thickness: 1e-3,
            length: 1.0,
            clamp_angle: 0.6,
        };
        let bottom = crate::walls::SurfaceWall {
            youngs_modulus: 2.0,
            ..top
        };
        let lateral = crate::walls::LateralWall {
            youngs_modulus: 1.5,
            thickness: 1e-3,
            length: 0.5,
        };
        let cell = Cell::new(top, bottom, lateral).unwrap();
        let p = 0.3 * cell.mean_stretching_modulus() / cell.mean_length();
        let m = membrane_limit(&cell, p).unwrap();
        let full = solve(
            &cell,
            &Load {
                pressure: p,
                moment: 0.0,
            },
            &SolveOptions::default(),
        )
        .unwrap();
        assert!(m.kappa_eff > 0.0);
        assert!(
            (m.kappa_eff / full.kappa_eff - 1.0).abs() < 0.05,
            "{} vs {}",
            m.kappa_eff,
            full.kappa_eff
        );
    }
}
