//! TOML descriptions of a general cell in physical units.
//!
//! ```toml
//! [top]                 # top surface wall (σ = +1)
//! E = "100 MPa"         # Young's modulus (Pa, or a string with a unit)
//! h = "1 um"            # thickness (m)
//! L = "50 um"           # relaxed length (m)
//! theta = "pi/4"        # exterior clamping angle in [0, π/2] (rad, "pi/4", "45 deg")
//!
//! [bottom]              # bottom surface wall (σ = −1), same keys
//! E = "100 MPa"
//! h = "1 um"
//! L = "50 um"
//! theta = "pi/4"
//!
//! [lateral]             # lateral walls
//! E = "100 MPa"
//! h = "1 um"
//! L = "25 um"
//!
//! [load]
//! p = "1 MPa"           # pressure (Pa)
//! moment = 0            # optional applied moment per unit depth (N)
//!
//! [sweep]               # optional, for `turgor sweep`
//! p_min = "1 kPa"
//! p_max = "2 MPa"
//! points = 41           # log-spaced
//! include_zero = true   # optional: also the flaccid state
//! ```
//!
//! Every key is required unless marked optional; unknown keys are errors.

use crate::error::{require_positive, InputError};
use crate::units::{parse_quantity, Kind};
use crate::walls::{Cell, LateralWall, Load, SurfaceWall};
use serde::Deserialize;

/// A number (SI units) or a string with a unit.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum Quantity {
    Number(f64),
    Text(String),
}

impl Quantity {
    fn get(&self, parameter: &str, kind: Kind) -> Result<f64, InputError> {
        match self {
            Quantity::Number(v) => {
                if v.is_finite() {
                    Ok(*v)
                } else {
                    Err(InputError::range(parameter, *v, "a finite number"))
                }
            }
            Quantity::Text(t) => parse_quantity(parameter, t, kind),
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSurface {
    #[serde(rename = "E")]
    e: Quantity,
    h: Quantity,
    #[serde(rename = "L")]
    l: Quantity,
    theta: Quantity,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLateral {
    #[serde(rename = "E")]
    e: Quantity,
    h: Quantity,
    #[serde(rename = "L")]
    l: Quantity,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLoad {
    p: Quantity,
    moment: Option<Quantity>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSweep {
    p_min: Quantity,
    p_max: Quantity,
    points: i64,
    include_zero: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawConfig {
    top: RawSurface,
    bottom: RawSurface,
    lateral: RawLateral,
    load: RawLoad,
    sweep: Option<RawSweep>,
}

/// The `[sweep]` table: log-spaced pressures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepRange {
    /// Smallest non-zero pressure (Pa).
    pub p_min: f64,
    /// Largest pressure (Pa).
    pub p_max: f64,
    /// Number of log-spaced points from `p_min` to `p_max`.
    pub points: usize,
    /// Prepend `p = 0`.
    pub include_zero: bool,
}

impl SweepRange {
    /// Validate and build.
    pub fn new(
        p_min: f64,
        p_max: f64,
        points: i64,
        include_zero: bool,
        names: [&str; 3],
    ) -> Result<Self, InputError> {
        require_positive(names[0], p_min)?;
        require_positive(names[1], p_max)?;
        if p_max < p_min {
            return Err(InputError::range(
                names[1],
                p_max,
                format!("≥ {} = {p_min}", names[0]),
            ));
        }
        if !(1..=100_000).contains(&points) {
            return Err(InputError::range(
                names[2],
                points as f64,
                "an integer in [1, 100000]",
            ));
        }
        if points == 1 && p_max != p_min {
            return Err(InputError::range(
                names[2],
                1.0,
                format!("≥ 2 when {} ≠ {}", names[0], names[1]),
            ));
        }
        Ok(Self {
            p_min,
            p_max,
            points: points as usize,
            include_zero,
        })
    }

    /// The pressures, ascending.
    pub fn pressures(&self) -> Vec<f64> {
        let mut v = Vec::with_capacity(self.points + 1);
        if self.include_zero {
            v.push(0.0);
        }
        if self.points == 1 {
            v.push(self.p_min);
            return v;
        }
        let (a, b) = (self.p_min.ln(), self.p_max.ln());
        for i in 0..self.points {
            let x = if i + 1 == self.points {
                self.p_max
            } else {
                (a + (b - a) * i as f64 / (self.points - 1) as f64).exp()
            };
            v.push(if i == 0 { self.p_min } else { x });
        }
        v
    }
}

/// A parsed configuration file.
#[derive(Debug, Clone, PartialEq)]
pub struct CellConfig {
    /// The cell.
    pub cell: Cell,
    /// The load.
    pub load: Load,
    /// The sweep range, if given.
    pub sweep: Option<SweepRange>,
}

fn surface(raw: &RawSurface, name: &str) -> Result<SurfaceWall, InputError> {
    Ok(SurfaceWall {
        youngs_modulus: raw.e.get(&format!("{name}.E"), Kind::Pressure)?,
        thickness: raw.h.get(&format!("{name}.h"), Kind::Length)?,
        length: raw.l.get(&format!("{name}.L"), Kind::Length)?,
        clamp_angle: raw.theta.get(&format!("{name}.theta"), Kind::Angle)?,
    })
}

/// Parse a configuration from TOML text.
pub fn parse_config(text: &str) -> Result<CellConfig, InputError> {
    let raw: RawConfig = toml::from_str(text)
        .map_err(|e| InputError::Config(format!("config: {}", e.to_string().trim_end())))?;
    let top = surface(&raw.top, "top")?;
    let bottom = surface(&raw.bottom, "bottom")?;
    let lateral = LateralWall {
        youngs_modulus: raw.lateral.e.get("lateral.E", Kind::Pressure)?,
        thickness: raw.lateral.h.get("lateral.h", Kind::Length)?,
        length: raw.lateral.l.get("lateral.L", Kind::Length)?,
    };
    let cell = Cell::new(top, bottom, lateral)?;
    let load = Load {
        pressure: raw.load.p.get("load.p", Kind::Pressure)?,
        moment: match &raw.load.moment {
            Some(m) => m.get("load.moment", Kind::Force)?,
            None => 0.0,
        },
    };
    load.validate().map_err(|e| match e {
        InputError::OutOfRange {
            parameter,
            value,
            range,
        } => InputError::OutOfRange {
            parameter: format!(
                "load.{}",
                if parameter == "pressure" {
                    "p"
                } else {
                    "moment"
                }
            ),
            value,
            range,
        },
        other => other,
    })?;
    let sweep = match &raw.sweep {
        Some(s) => Some(SweepRange::new(
            s.p_min.get("sweep.p_min", Kind::Pressure)?,
            s.p_max.get("sweep.p_max", Kind::Pressure)?,
            s.points,
            s.include_zero.unwrap_or(false),
            ["sweep.p_min", "sweep.p_max", "sweep.points"],
        )?),
        None => None,
    };
    Ok(CellConfig { cell, load, sweep })
}

/// Read and parse a configuration file.
pub fn load_config(path: &std::path::Path) -> Result<CellConfig, InputError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        InputError::Config(format!("cannot read config file {}: {e}", path.display()))
    })?;
    parse_config(&text).map_err(|e| match e {
        InputError::Config(m) => InputError::Config(format!("{}: {m}", path.display())),
        other => other,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const MOSS: &str = r#"
[top]
E = "100 MPa"
h = "1 um"
L = "50 um"
theta = "pi/4"
[bottom]
E = 100e6
h = 1e-6
L = 50e-6
theta = 0.7853981633974483
[lateral]
E = "100 MPa"
h = "1 um"
L = "25 um"
[load]
p = "1 MPa"
[sweep]
p_min = "1 kPa"
p_max = "1 MPa"
points = 4
include_zero = true
"#;

    #[test]
    fn parses_units_and_numbers_alike() {
        let c = parse_config(MOSS).unwrap();
        assert!((c.cell.top.youngs_modulus - c.cell.bottom.youngs_modulus).abs() < 1e-6);
        assert!((c.cell.top.length - 50e-6).abs() < 1e-18);
        assert_eq!(c.load.pressure, 1e6);
        let s = c.sweep.unwrap();
        let p = s.pressures();
        assert_eq!(p.len(), 5);
        assert_eq!(p[0], 0.0);
        assert_eq!(p[1], 1e3);
        assert_eq!(p[4], 1e6);
        assert!((p[2] - 1e4).abs() < 1e-9);
    }

    #[test]
    fn unknown_and_missing_keys_are_errors() {
        let e = parse_config(&MOSS.replace("theta = \"pi/4\"", "theta = \"pi/4\"\ncolour = 3"))
            .unwrap_err();
        assert!(e.to_string().contains("colour"), "{e}");
        let e =
            parse_config(&MOSS.replace("[lateral]\nE = \"100 MPa\"\n", "[lateral]\n")).unwrap_err();
        assert!(e.to_string().contains("E"), "{e}");
        let e = parse_config(&MOSS.replace(
            "h = \"1 um\"\nL = \"25 um\"",
            "h = \"-1 um\"\nL = \"25 um\"",
        ))
        .unwrap_err();
        assert!(e.to_string().contains("lateral.h"), "{e}");
        let e = parse_config(&MOSS.replace("p = \"1 MPa\"", "p = \"-1 MPa\"")).unwrap_err();
        assert!(e.to_string().contains("load.p"), "{e}");
        let e = parse_config(&MOSS.replace("theta = \"pi/4\"", "theta = \"3pi/4\"")).unwrap_err();
        assert!(e.to_string().contains("top.theta"), "{e}");
        let e = parse_config(&MOSS.replace("points = 4", "points = 0")).unwrap_err();
        assert!(e.to_string().contains("sweep.points"), "{e}");
        assert!(parse_config("not toml [").is_err());
    }
}
