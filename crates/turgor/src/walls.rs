//! The cell's walls in physical units (MODEL.md §1) and the load on the cell.

use crate::error::{require_finite, require_non_negative, require_positive, InputError};
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// A surface wall (top `σ = +1` or bottom `σ = −1`): a Kirchhoff beam clamped to the ends of
/// the lateral walls at exterior angle `Θ` (paper eqs. 2–5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SurfaceWall {
    /// Young's modulus `E` (Pa).
    pub youngs_modulus: f64,
    /// Thickness `h` (m).
    pub thickness: f64,
    /// Relaxed length `L` (m).
    pub length: f64,
    /// Exterior clamping angle `Θ ∈ [0, π/2]` (rad).
    pub clamp_angle: f64,
}

impl SurfaceWall {
    /// Stretching modulus `Y = E h` (N/m).
    pub fn stretching_modulus(&self) -> f64 {
        self.youngs_modulus * self.thickness
    }
    /// Bending modulus `B = E h³ / 12` (N·m).
    pub fn bending_modulus(&self) -> f64 {
        self.youngs_modulus * self.thickness.powi(3) / 12.0
    }
    fn validate(&self, name: &str) -> Result<(), InputError> {
        require_positive(&format!("{name}.E"), self.youngs_modulus)?;
        require_positive(&format!("{name}.h"), self.thickness)?;
        require_positive(&format!("{name}.L"), self.length)?;
        let t = self.clamp_angle;
        if !(t.is_finite() && (0.0..=FRAC_PI_2).contains(&t)) {
            return Err(InputError::range(
                format!("{name}.theta"),
                t,
                "in [0, π/2] (radians)",
            ));
        }
        Ok(())
    }
}

/// A lateral wall: straight, stretching under the tension `T̃` (paper eq. 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LateralWall {
    /// Young's modulus `E_L` (Pa).
    pub youngs_modulus: f64,
    /// Thickness `h_L` (m).
    pub thickness: f64,
    /// Relaxed length `L_L` (m).
    pub length: f64,
}

impl LateralWall {
    /// Stretching modulus `Y_L = E_L h_L` (N/m).
    pub fn stretching_modulus(&self) -> f64 {
        self.youngs_modulus * self.thickness
    }
}

/// One periodic, left–right symmetric cell (MODEL.md §1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// Top surface wall (`σ = +1`).
    pub top: SurfaceWall,
    /// Bottom surface wall (`σ = −1`).
    pub bottom: SurfaceWall,
    /// The lateral walls (both alike).
    pub lateral: LateralWall,
}

impl Cell {
    /// A validated cell.
    pub fn new(
        top: SurfaceWall,
        bottom: SurfaceWall,
        lateral: LateralWall,
    ) -> Result<Self, InputError> {
        let cell = Self {
            top,
            bottom,
            lateral,
        };
        cell.validate()?;
        Ok(cell)
    }

    /// The symmetric cell of paper §II in dimensionless form: aspect ratio `𝒜 = L_L/L`,
    /// bending parameter `ℬ = B/(Y L²) = h²/(12 L²)` and clamping angle `Θ`.
    ///
    /// Built in units where `L = 1` and `Y = E h = 1`, so dimensional outputs equal the
    /// dimensionless ones (pressure `p = 𝒫`, moment `μ = 𝒜 μ̂`).
    pub fn symmetric(aspect: f64, bending: f64, theta: f64) -> Result<Self, InputError> {
        require_positive("aspect", aspect)?;
        require_positive("bending", bending)?;
        if !(theta.is_finite() && (0.0..=FRAC_PI_2).contains(&theta)) {
            return Err(InputError::range("theta", theta, "in [0, π/2] (radians)"));
        }
        if bending > 1.0 {
            return Err(InputError::range(
                "bending",
                bending,
                "in (0, 1] (ℬ = h²/(12 L²))",
            ));
        }
        let h = (12.0 * bending).sqrt();
        let wall = SurfaceWall {
            youngs_modulus: 1.0 / h,
            thickness: h,
            length: 1.0,
            clamp_angle: theta,
        };
        let lateral = LateralWall {
            youngs_modulus: 1.0 / h,
            thickness: h,
            length: aspect,
        };
        Cell::new(wall, wall, lateral)
    }

    /// Check every property (finite, positive, angles in range).
    pub fn validate(&self) -> Result<(), InputError> {
        self.top.validate("top")?;
        self.bottom.validate("bottom")?;
        require_positive("lateral.E", self.lateral.youngs_modulus)?;
        require_positive("lateral.h", self.lateral.thickness)?;
        require_positive("lateral.L", self.lateral.length)?;
        Ok(())
    }

    /// True when the two surface walls are identical and the lateral walls have the same `E`
    /// and `h` as they do: the symmetric cell of paper §II, for which `𝒜, ℬ, B̂_eff` are defined.
    pub fn is_symmetric(&self) -> bool {
        self.top == self.bottom
            && self.lateral.youngs_modulus == self.top.youngs_modulus
            && self.lateral.thickness == self.top.thickness
    }

    /// Same cell with top and bottom exchanged (flips `φ` and `κ_eff`).
    pub fn flipped(&self) -> Self {
        Self {
            top: self.bottom,
            bottom: self.top,
            lateral: self.lateral,
        }
    }

    /// Mean relaxed surface-wall length `L̄ = (L₊ + L₋)/2`: the reference length (MODEL.md §5).
    pub fn mean_length(&self) -> f64 {
        0.5 * (self.top.length + self.bottom.length)
    }

    /// Reference stretching modulus `Ȳ = (Y₊ + Y₋)/2`: the force scale of the solver.
    pub fn mean_stretching_modulus(&self) -> f64 {
        0.5 * (self.top.stretching_modulus() + self.bottom.stretching_modulus())
    }

    /// Dimensionless pressure `𝒫 = p L̄ / Ȳ` (= `pL/Y` for a symmetric cell).
    pub fn pressure_hat(&self, p: f64) -> f64 {
        p * self.mean_length() / self.mean_stretching_modulus()
    }

    /// Dimensional pressure from `𝒫`.
    pub fn pressure_from_hat(&self, p_hat: f64) -> f64 {
        p_hat * self.mean_stretching_modulus() / self.mean_length()
    }

    /// Aspect ratio `𝒜 = L_L / L̄`.
    pub fn aspect(&self) -> f64 {
        self.lateral.length / self.mean_length()
    }

    /// `ℬ = B/(Y L²)` of the top wall (the symmetric cell's bending parameter).
    pub fn bending_hat(&self) -> f64 {
        self.top.bending_modulus() / (self.top.stretching_modulus() * self.top.length.powi(2))
    }

    /// Moment scale of `μ̂ = μ / (Y 𝒜 L)` = `μ / (Ȳ L_L)`.
    pub fn moment_scale(&self) -> f64 {
        self.mean_stretching_modulus() * self.lateral.length
    }

    /// Bending-modulus scale `B_eff⁰ = Y (𝒜L)² / 2` (paper §II.C).
    pub fn bending_modulus_scale(&self) -> f64 {
        0.5 * self.mean_stretching_modulus() * self.lateral.length.powi(2)
    }
}

/// The load on a cell: internal pressure and applied moment (per unit depth).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Load {
    /// Pressure `p ≥ 0` (Pa).
    pub pressure: f64,
    /// Applied moment `μ` (N, per unit depth), positive bending the cell downwards.
    pub moment: f64,
}

impl Load {
    /// Validate: non-negative finite pressure, finite moment.
    pub fn validate(&self) -> Result<(), InputError> {
        require_non_negative("pressure", self.pressure)?;
        require_finite("moment", self.moment)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symmetric_cell_has_unit_scales() {
        let c = Cell::symmetric(0.5, 1e-4, 0.3).unwrap();
        assert!((c.top.stretching_modulus() - 1.0).abs() < 1e-15);
        assert!((c.bending_hat() - 1e-4).abs() < 1e-18);
        assert!((c.aspect() - 0.5).abs() < 1e-15);
        assert!(c.is_symmetric());
        assert_eq!(c.pressure_hat(0.1), 0.1);
    }

    #[test]
    fn bad_walls_are_named() {
        let e = Cell::symmetric(-1.0, 1e-4, 0.3).unwrap_err();
        assert!(e.to_string().contains("aspect"), "{e}");
        let e = Cell::symmetric(0.5, f64::NAN, 0.3).unwrap_err();
        assert!(e.to_string().contains("bending"), "{e}");
        let e = Cell::symmetric(0.5, 1e-4, 2.0).unwrap_err();
        assert!(
            e.to_string().contains("theta") && e.to_string().contains("π/2"),
            "{e}"
        );
        let mut c = Cell::symmetric(0.5, 1e-4, 0.3).unwrap();
        c.lateral.thickness = 0.0;
        assert!(c.validate().unwrap_err().to_string().contains("lateral.h"));
        assert!(Load {
            pressure: -1.0,
            moment: 0.0
        }
        .validate()
        .is_err());
    }
}
