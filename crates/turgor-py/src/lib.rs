//! Python bindings of turgor: `import turgor`.
//!
//! A thin layer: every function converts its arguments, releases the GIL, calls the Rust
//! library and converts the result. Bad input raises `ValueError` (naming the parameter);
//! non-convergence raises `turgor.ConvergenceError` (a `RuntimeError`) with the attribute
//! `pressure_reached`.

use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use turgor::config::load_config;
use turgor::{asymptotics, membrane, paper, Error, InputError, Load, SolveOptions};

create_exception!(
    turgor,
    ConvergenceError,
    PyRuntimeError,
    "The solver could not follow the equilibrium branch to the requested load."
);

fn to_py_err(py: Python<'_>, e: Error) -> PyErr {
    match e {
        Error::Input(i) => PyValueError::new_err(i.to_string()),
        Error::Stopped(s) => pyo3::exceptions::PyKeyboardInterrupt::new_err(s),
        Error::Convergence(c) => {
            let err = ConvergenceError::new_err(c.to_string());
            let value = err.value(py);
            // Attributes for programmatic use; setting them cannot fail on a fresh exception.
            let _ = value.setattr("reached", c.reached);
            let _ = value.setattr("pressure_reached", c.reached);
            let _ = value.setattr("target", c.target);
            let _ = value.setattr("attempted", c.attempted);
            let _ = value.setattr("what", c.what);
            let _ = value.setattr("suggestion", c.suggestion);
            err
        }
    }
}

fn input_err(e: InputError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A surface wall: Young's modulus `E` (Pa), thickness `h` (m), relaxed length `L` (m) and
/// exterior clamping angle `theta` in [0, π/2] (rad).
#[pyclass(name = "SurfaceWall", module = "turgor", frozen, from_py_object)]
#[derive(Clone, Copy)]
struct PySurfaceWall(turgor::SurfaceWall);

#[pymethods]
impl PySurfaceWall {
    #[new]
    #[pyo3(signature = (*, E, h, L, theta))]
    #[allow(non_snake_case)]
    fn new(E: f64, h: f64, L: f64, theta: f64) -> Self {
        Self(turgor::SurfaceWall {
            youngs_modulus: E,
            thickness: h,
            length: L,
            clamp_angle: theta,
        })
    }
    /// Young's modulus (Pa).
    #[getter]
    #[allow(non_snake_case)]
    fn E(&self) -> f64 {
        self.0.youngs_modulus
    }
    /// Thickness (m).
    #[getter]
    fn h(&self) -> f64 {
        self.0.thickness
    }
    /// Relaxed length (m).
    #[getter]
    #[allow(non_snake_case)]
    fn L(&self) -> f64 {
        self.0.length
    }
    /// Clamping angle (rad).
    #[getter]
    fn theta(&self) -> f64 {
        self.0.clamp_angle
    }
    fn __repr__(&self) -> String {
        format!(
            "SurfaceWall(E={:e}, h={:e}, L={:e}, theta={})",
            self.0.youngs_modulus, self.0.thickness, self.0.length, self.0.clamp_angle
        )
    }
}

/// A lateral wall: Young's modulus `E` (Pa), thickness `h` (m), relaxed length `L` (m).
#[pyclass(name = "LateralWall", module = "turgor", frozen, from_py_object)]
#[derive(Clone, Copy)]
struct PyLateralWall(turgor::LateralWall);

#[pymethods]
impl PyLateralWall {
    #[new]
    #[pyo3(signature = (*, E, h, L))]
    #[allow(non_snake_case)]
    fn new(E: f64, h: f64, L: f64) -> Self {
        Self(turgor::LateralWall {
            youngs_modulus: E,
            thickness: h,
            length: L,
        })
    }
    /// Young's modulus (Pa).
    #[getter]
    #[allow(non_snake_case)]
    fn E(&self) -> f64 {
        self.0.youngs_modulus
    }
    /// Thickness (m).
    #[getter]
    fn h(&self) -> f64 {
        self.0.thickness
    }
    /// Relaxed length (m).
    #[getter]
    #[allow(non_snake_case)]
    fn L(&self) -> f64 {
        self.0.length
    }
    fn __repr__(&self) -> String {
        format!(
            "LateralWall(E={:e}, h={:e}, L={:e})",
            self.0.youngs_modulus, self.0.thickness, self.0.length
        )
    }
}

/// A pressurized cell: top and bottom surface walls and the lateral walls (SI units).
///
/// `Cell.symmetric(aspect, bending, theta)` builds the paper's symmetric cell in
/// dimensionless form (units where L = 1 and Y = E h = 1, so pressures are 𝒫 = pL/Y).
#[pyclass(name = "Cell", module = "turgor", frozen, from_py_object)]
#[derive(Clone, Copy)]
struct PyCell(turgor::Cell);

#[pymethods]
impl PyCell {
    #[new]
    #[pyo3(signature = (*, top, bottom, lateral))]
    fn new(top: PySurfaceWall, bottom: PySurfaceWall, lateral: PyLateralWall) -> PyResult<Self> {
        turgor::Cell::new(top.0, bottom.0, lateral.0)
            .map(Self)
            .map_err(input_err)
    }

    /// The symmetric cell of paper §II: aspect ratio 𝒜 = L_L/L, ℬ = h²/(12L²), Θ (rad).
    #[staticmethod]
    fn symmetric(aspect: f64, bending: f64, theta: f64) -> PyResult<Self> {
        turgor::Cell::symmetric(aspect, bending, theta)
            .map(Self)
            .map_err(input_err)
    }

    /// A cell (and its load, ignored here) from a TOML config file.
    #[staticmethod]
    fn from_config(path: std::path::PathBuf) -> PyResult<Self> {
        load_config(&path).map(|c| Self(c.cell)).map_err(input_err)
    }

    /// The plant cell of paper §IV.A (Hofhuis et al.); its turgor is 0.65 MPa.
    #[staticmethod]
    fn plant_cell() -> Self {
        Self(paper::plant_cell())
    }

    /// The 3D-printed actuator of paper §V with elastomer modulus `E` (Pa).
    #[staticmethod]
    #[pyo3(signature = (E = 1.0e6))]
    #[allow(non_snake_case)]
    fn actuator(E: f64) -> PyResult<Self> {
        let c = paper::actuator_cell(E);
        c.validate().map_err(input_err)?;
        Ok(Self(c))
    }

    /// Top surface wall.
    #[getter]
    fn top(&self) -> PySurfaceWall {
        PySurfaceWall(self.0.top)
    }
    /// Bottom surface wall.
    #[getter]
    fn bottom(&self) -> PySurfaceWall {
        PySurfaceWall(self.0.bottom)
    }
    /// Lateral walls.
    #[getter]
    fn lateral(&self) -> PyLateralWall {
        PyLateralWall(self.0.lateral)
    }
    /// True for the symmetric cell of paper §II (both surface walls and the lateral walls alike).
    #[getter]
    fn is_symmetric(&self) -> bool {
        self.0.is_symmetric()
    }
    /// 𝒜 = L_L / L̄.
    #[getter]
    fn aspect(&self) -> f64 {
        self.0.aspect()
    }
    /// 𝒫 = p L̄ / Ȳ for a pressure p (Pa).
    fn pressure_hat(&self, p: f64) -> f64 {
        self.0.pressure_hat(p)
    }
    /// The pressure (Pa) of a dimensionless 𝒫.
    fn pressure_from_hat(&self, p_hat: f64) -> f64 {
        self.0.pressure_from_hat(p_hat)
    }
    /// The same cell with top and bottom walls exchanged.
    fn flipped(&self) -> Self {
        Self(self.0.flipped())
    }
    fn __repr__(&self) -> String {
        format!(
            "Cell(top={}, bottom={}, lateral={})",
            PySurfaceWall(self.0.top).__repr__(),
            PySurfaceWall(self.0.bottom).__repr__(),
            PyLateralWall(self.0.lateral).__repr__()
        )
    }
}

/// A converged equilibrium: the outputs of MODEL.md §5 as attributes (the JSON keys of the
/// command line), its error estimate, and `shape()` for the wall profiles.
#[pyclass(name = "Equilibrium", module = "turgor", frozen)]
struct PyEquilibrium(turgor::Equilibrium);

/// The `#[pymethods]` block of `Equilibrium`: one getter per plain `f64` field, then the rest.
macro_rules! equilibrium_methods {
    (fields: $($name:ident => $doc:literal),* ; rest: $($rest:tt)*) => {
        #[pymethods]
        impl PyEquilibrium {
            $(
                #[doc = $doc]
                #[getter]
                fn $name(&self) -> f64 {
                    self.0.$name
                }
            )*
            $($rest)*
        }
    };
}

equilibrium_methods! {
    fields:
    phi => "Lateral-wall angle φ (rad).",
    t_hat => "t̂ = t/L_L.",
    w_hat => "ŵ = w/L̄.",
    area_hat => "Â = area/(L_L L̄).",
    strain_max => "ε_max = max |α − 1|.",
    kappa_eff_hat => "κ̂_eff = L_L κ_eff.",
    error_estimate => "Estimated error of the outputs (relative for ŵ, t̂, Â, B̂_eff, K̂_2D, Ŷ_eff; absolute for φ, κ̂_eff, ε_max).",
    w => "Cell width (m).",
    t => "Lateral-wall length (m).",
    area => "Enclosed area per unit depth (m²).",
    kappa_eff => "Effective curvature 2 sin φ / w (1/m).",
    lateral_tension => "Lateral-wall tension T̃ (N/m).";
    rest:
    /// 𝒫 = p L̄/Ȳ.
    #[getter]
    fn pressure(&self) -> f64 {
        self.0.pressure_hat
    }
    /// μ̂ = μ/(Ȳ L_L).
    #[getter]
    fn moment(&self) -> f64 {
        self.0.moment_hat
    }
    /// Pressure (Pa).
    #[getter]
    fn p(&self) -> f64 {
        self.0.load.pressure
    }
    /// Applied moment per unit depth (N).
    #[getter]
    fn mu(&self) -> f64 {
        self.0.load.moment
    }
    /// B̂_eff = B_eff/(Y L_L²/2) for a symmetric cell at zero moment, else None.
    #[getter]
    fn b_eff_hat(&self) -> Option<f64> {
        self.0.b_eff_hat
    }
    /// B_eff = (dκ_eff/dμ)⁻¹ at μ = 0 (N·m per unit depth), else None.
    #[getter]
    fn b_eff(&self) -> Option<f64> {
        self.0.b_eff
    }
    /// K̂_2D = K_2D L̄/Ȳ (zero moment only), else None.
    #[getter]
    fn k2d_hat(&self) -> Option<f64> {
        self.0.k2d_hat
    }
    /// Effective bulk modulus K_2D = A (dA/dp)⁻¹ (Pa), zero moment only.
    #[getter]
    fn k2d(&self) -> Option<f64> {
        self.0.k2d
    }
    /// Ŷ_eff = Y_eff/Ȳ (zero moment only), else None.
    #[getter]
    fn y_eff_hat(&self) -> Option<f64> {
        self.0.y_eff_hat
    }
    /// Effective stretching modulus Y_eff = w (dw/dτ)⁻¹ (N/m), zero moment only.
    #[getter]
    fn y_eff(&self) -> Option<f64> {
        self.0.y_eff
    }
    /// Forces (T₊, T₋) (N/m).
    #[getter]
    fn tension(&self) -> (f64, f64) {
        (self.0.tension[0], self.0.tension[1])
    }
    /// Forces (N₊, N₋) (N/m).
    #[getter]
    fn shear(&self) -> (f64, f64) {
        (self.0.shear[0], self.0.shear[1])
    }
    /// Mesh nodes of the reported solution.
    #[getter]
    fn nodes(&self) -> usize {
        self.0.nodes
    }
    /// The cell solved.
    #[getter]
    fn cell(&self) -> PyCell {
        PyCell(self.0.cell)
    }
    /// All scalar outputs as a dict (the command line's JSON keys; undefined ones omitted).
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in self.0.record() {
            if let Some(v) = v {
                if k == "nodes" {
                    d.set_item(k, v as usize)?;
                } else {
                    d.set_item(k, v)?;
                }
            }
        }
        Ok(d)
    }
    /// Wall profiles as numpy arrays (SI units, cell frame): keys `top_s, top_x, top_z,
    /// top_theta, top_alpha, top_moment`, the same for `bottom_`, and `left_lateral`,
    /// `right_lateral` (2×2: top end, bottom end).
    fn shape<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.0.shape();
        let d = PyDict::new(py);
        for (name, w) in [("top", &s.top), ("bottom", &s.bottom)] {
            for (k, v) in [("s", &w.s), ("x", &w.x), ("z", &w.z), ("theta", &w.theta), ("alpha", &w.alpha), ("moment", &w.moment)] {
                d.set_item(format!("{name}_{k}"), PyArray1::from_slice(py, v))?;
            }
        }
        for (name, ends) in [("left_lateral", s.left_lateral), ("right_lateral", s.right_lateral)] {
            let flat: Vec<f64> = ends.iter().flatten().copied().collect();
            d.set_item(name, PyArray1::from_vec(py, flat).reshape([2, 2])?)?;
        }
        Ok(d)
    }
    fn __repr__(&self) -> String {
        let e = &self.0;
        format!(
            "Equilibrium(pressure={:e}, phi={:e}, w_hat={}, t_hat={}, area_hat={}, b_eff_hat={}, error_estimate={:e})",
            e.pressure_hat,
            e.phi,
            e.w_hat,
            e.t_hat,
            e.area_hat,
            e.b_eff_hat.map_or("None".to_string(), |b| b.to_string()),
            e.error_estimate
        )
    }
}

fn options(
    tol: f64,
    max_nodes: usize,
    error_tol: f64,
    order: Option<u8>,
) -> PyResult<SolveOptions> {
    let order = match order {
        None => turgor::Order::Auto,
        Some(4) => turgor::Order::Fourth,
        Some(6) => turgor::Order::Sixth,
        Some(k) => {
            return Err(input_err(InputError::range(
                "order",
                k as f64,
                "4, 6 or None (6 when error_tol < 3e-8)",
            )))
        }
    };
    let o = SolveOptions {
        tol,
        max_nodes,
        error_tol,
        order,
        ..SolveOptions::default()
    };
    o.validate().map_err(input_err)?;
    Ok(o)
}

/// Solve one equilibrium of `cell` at `pressure` (Pa; 𝒫 for `Cell.symmetric`) and applied
/// `moment` (N per unit depth; 𝒜μ̂ for `Cell.symmetric`). Releases the GIL while solving.
#[pyfunction]
#[pyo3(signature = (cell, pressure, moment = 0.0, *, tol = 1e-4, max_nodes = 20_000, error_tol = 1e-9, order = None))]
#[allow(clippy::too_many_arguments)]
fn solve(
    py: Python<'_>,
    cell: PyCell,
    pressure: f64,
    moment: f64,
    tol: f64,
    max_nodes: usize,
    error_tol: f64,
    order: Option<u8>,
) -> PyResult<PyEquilibrium> {
    let opts = options(tol, max_nodes, error_tol, order)?;
    let load = Load { pressure, moment };
    py.detach(|| turgor::solve(&cell.0, &load, &opts))
        .map(PyEquilibrium)
        .map_err(|e| to_py_err(py, e))
}

/// Solve `cell` at each of `pressures` (non-decreasing, Pa) along one continuation path, in
/// Rust with the GIL released. Returns a dict of float64 numpy arrays keyed like the command
/// line's CSV columns (`pressure, phi, t_hat, w_hat, area_hat, strain_max, kappa_eff_hat,
/// b_eff_hat, error_estimate, p, w, …`); `b_eff_hat`/`b_eff` are present only where defined.
#[pyfunction]
#[pyo3(signature = (cell, pressures, moment = 0.0, *, tol = 1e-4, max_nodes = 20_000, error_tol = 1e-9, order = None))]
#[allow(clippy::too_many_arguments)]
fn sweep<'py>(
    py: Python<'py>,
    cell: PyCell,
    pressures: Vec<f64>,
    moment: f64,
    tol: f64,
    max_nodes: usize,
    error_tol: f64,
    order: Option<u8>,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = options(tol, max_nodes, error_tol, order)?;
    // Each row: its record, or (with a moment beyond the branch's fold there) its error.
    let rows = py.detach(|| {
        let mut rows = Vec::with_capacity(pressures.len());
        turgor::sweep_pressure_rows(&cell.0, &pressures, moment, &opts, |row| {
            rows.push(row.map(|eq| eq.record()));
            Ok(())
        })
        .map(|_| rows)
    });
    let rows = rows.map_err(|e| to_py_err(py, e))?;
    let Some(first) = rows.iter().find_map(|r| r.as_ref().ok()) else {
        // No state solved at all: the first failure is the answer.
        return match rows.into_iter().find_map(Result::err) {
            Some(e) => Err(to_py_err(py, e)),
            None => Ok(PyDict::new(py)),
        };
    };
    let d = PyDict::new(py);
    for (j, (key, first_value)) in first.iter().enumerate() {
        // A row without an equilibrium keeps its load and is NaN otherwise; a column that is
        // undefined for this cell (None) is left out.
        let col: Option<Vec<f64>> = rows
            .iter()
            .zip(&pressures)
            .map(|(r, &p)| match (r, *key) {
                (Ok(rec), _) => rec[j].1,
                (Err(_), "pressure") => Some(cell.0.pressure_hat(p)),
                (Err(_), "p") => Some(p),
                (Err(_), "moment" | "mu") => *first_value,
                (Err(_), _) => Some(f64::NAN),
            })
            .collect();
        if let Some(col) = col {
            d.set_item(*key, col.into_pyarray(py))?;
        }
    }
    let status: Vec<String> = rows
        .iter()
        .map(|r| match r {
            Ok(_) => "ok".to_string(),
            Err(e) => format!("no equilibrium: {e}"),
        })
        .collect();
    d.set_item("status", status)?;
    Ok(d)
}

/// Θ_max: the root of sin Θ = 𝒜(π/2 − Θ) (paper eq. 7).
#[pyfunction]
fn theta_max(aspect: f64) -> f64 {
    asymptotics::theta_max(aspect)
}

/// Flaccid width ŵ₀ = sin β/β, β = π/2 − Θ.
#[pyfunction]
fn flaccid_width(theta: f64) -> f64 {
    asymptotics::flaccid_width(theta)
}

/// Flaccid area Â₀(Θ, 𝒜).
#[pyfunction]
fn flaccid_area(theta: f64, aspect: f64) -> f64 {
    asymptotics::flaccid_area(theta, aspect)
}

/// Flaccid bending modulus B̂_eff⁰(Θ, 𝒜, ℬ) for any Θ (docs/asymptotics.md §1).
#[pyfunction]
fn flaccid_bending_modulus(theta: f64, aspect: f64, bending: f64) -> f64 {
    asymptotics::flaccid_bending_modulus(theta, aspect, bending)
}

/// Turgid bending modulus, paper eq. (8): 2R₀³t₀w₀p/(2R₀w₀ − Lt₀) in consistent units.
#[pyfunction]
fn turgid_bending_modulus(w0: f64, t0: f64, length: f64, pressure: f64) -> f64 {
    asymptotics::turgid_bending_modulus(w0, t0, length, pressure)
}

/// Turgid B̂_eff from ŵ₀, t̂₀ of a symmetric cell.
#[pyfunction]
fn turgid_bending_modulus_hat(w0_hat: f64, t0_hat: f64, aspect: f64, pressure_hat: f64) -> f64 {
    asymptotics::turgid_bending_modulus_hat(w0_hat, t0_hat, aspect, pressure_hat)
}

/// The membrane (turgid) limit of a cell at pressure `p` (Pa): dict with `w, t, phi,
/// radius_top, radius_bottom, kappa_eff, kappa_eff_hat`.
#[pyfunction]
fn membrane_limit<'py>(
    py: Python<'py>,
    cell: PyCell,
    pressure: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let m = membrane::membrane_limit(&cell.0, pressure).map_err(|e| to_py_err(py, e))?;
    let d = PyDict::new(py);
    d.set_item("w", m.w)?;
    d.set_item("t", m.t)?;
    d.set_item("phi", m.phi)?;
    d.set_item("radius_top", m.radius[0])?;
    d.set_item("radius_bottom", m.radius[1])?;
    d.set_item("kappa_eff", m.kappa_eff)?;
    d.set_item("kappa_eff_hat", m.kappa_eff_hat)?;
    Ok(d)
}

/// The flaccid state's curvature and width and their exact derivatives in pressure: dict with
/// `kappa_eff, dkappa_dp, w, dw_dp` (SI units); the small-pressure asymptote is κ₀ + p κ₁.
#[pyfunction]
fn flaccid_response<'py>(py: Python<'py>, cell: PyCell) -> PyResult<Bound<'py, PyDict>> {
    let r = py
        .detach(|| turgor::flaccid_response(&cell.0, &SolveOptions::default()))
        .map_err(|e| to_py_err(py, e))?;
    let d = PyDict::new(py);
    d.set_item("kappa_eff", r.kappa_eff)?;
    d.set_item("dkappa_dp", r.dkappa_dp)?;
    d.set_item("w", r.w)?;
    d.set_item("dw_dp", r.dw_dp)?;
    Ok(d)
}

#[pymodule]
fn _turgor(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySurfaceWall>()?;
    m.add_class::<PyLateralWall>()?;
    m.add_class::<PyCell>()?;
    m.add_class::<PyEquilibrium>()?;
    m.add("ConvergenceError", m.py().get_type::<ConvergenceError>())?;
    m.add_function(wrap_pyfunction!(solve, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(theta_max, m)?)?;
    m.add_function(wrap_pyfunction!(flaccid_width, m)?)?;
    m.add_function(wrap_pyfunction!(flaccid_area, m)?)?;
    m.add_function(wrap_pyfunction!(flaccid_bending_modulus, m)?)?;
    m.add_function(wrap_pyfunction!(turgid_bending_modulus, m)?)?;
    m.add_function(wrap_pyfunction!(turgid_bending_modulus_hat, m)?)?;
    m.add_function(wrap_pyfunction!(membrane_limit, m)?)?;
    m.add_function(wrap_pyfunction!(flaccid_response, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
