//! Python bindings of turgor: `import turgor`.
//!
//! A thin layer: every function converts its arguments, releases the GIL, calls the Rust
//! library and converts the result. Bad input raises `ValueError` (naming the parameter);
//! non-convergence raises `turgor.ConvergenceError` (a `RuntimeError`) with the attributes
//! `reached` (also `pressure_reached`), `target`, `attempted`, `what`, `suggestion` and `fold`.

mod chain;
mod folds;

use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use turgor::config::{load_config, ModelChoice};
use turgor::{asymptotics, membrane, paper, Closure, Error, InputError, Load, SolveOptions};

create_exception!(
    turgor,
    ConvergenceError,
    PyRuntimeError,
    "The solver could not follow the equilibrium branch to the requested load."
);

pub(crate) fn to_py_err(py: Python<'_>, e: Error) -> PyErr {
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
            let _ = value.setattr("fold", c.fold);
            err
        }
    }
}

pub(crate) fn input_err(e: InputError) -> PyErr {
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
    fn new(E: f64, h: f64, L: f64, theta: f64) -> PyResult<Self> {
        let w = turgor::SurfaceWall {
            youngs_modulus: E,
            thickness: h,
            length: L,
            clamp_angle: theta,
        };
        w.validate("SurfaceWall").map_err(input_err)?;
        Ok(Self(w))
    }
    /// Pickle and copy: the constructor's keyword arguments.
    fn __getnewargs_ex__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        let d = PyDict::new(py);
        d.set_item("E", self.0.youngs_modulus)?;
        d.set_item("h", self.0.thickness)?;
        d.set_item("L", self.0.length)?;
        d.set_item("theta", self.0.clamp_angle)?;
        Ok((PyTuple::empty(py), d))
    }
    fn __eq__(&self, other: &Self) -> bool {
        self.0 == other.0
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
    fn new(E: f64, h: f64, L: f64) -> PyResult<Self> {
        let w = turgor::LateralWall {
            youngs_modulus: E,
            thickness: h,
            length: L,
        };
        w.validate("LateralWall").map_err(input_err)?;
        Ok(Self(w))
    }
    /// Pickle and copy: the constructor's keyword arguments.
    fn __getnewargs_ex__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        let d = PyDict::new(py);
        d.set_item("E", self.0.youngs_modulus)?;
        d.set_item("h", self.0.thickness)?;
        d.set_item("L", self.0.length)?;
        Ok((PyTuple::empty(py), d))
    }
    fn __eq__(&self, other: &Self) -> bool {
        self.0 == other.0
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

/// A pressurized cell: top and bottom surface walls and the lateral walls (SI units), and
/// optionally the model to solve it with (`closure`, `natural`: a config's `[model]` table).
///
/// `Cell.symmetric(aspect, bending, theta)` builds the paper's symmetric cell in
/// dimensionless form (units where L = 1 and Y = E h = 1, so pressures are 𝒫 = pL/Y).
#[pyclass(name = "Cell", module = "turgor", frozen, from_py_object)]
#[derive(Clone, Copy)]
pub(crate) struct PyCell(pub(crate) turgor::Cell, ModelChoice);

impl PyCell {
    /// A cell without a model of its own (the solve's keywords or the defaults apply).
    fn plain(cell: turgor::Cell) -> Self {
        Self(cell, ModelChoice::default())
    }
}

/// The model names given in Python (`closure=`, `natural=`; `None` where not given), checked:
/// a `ValueError` naming the keyword and the valid values.
fn model_choice(closure: Option<&str>, natural: Option<&str>) -> PyResult<ModelChoice> {
    ModelChoice::parse(closure, natural, ["closure", "natural"]).map_err(input_err)
}

/// The options of a solve of `cell`: its model where the keywords do not choose.
pub(crate) fn with_model(
    mut opts: SolveOptions,
    cell: &PyCell,
    closure: Option<&str>,
    natural: Option<&str>,
) -> PyResult<SolveOptions> {
    opts.variant = model_choice(closure, natural)?.or(cell.1).variant();
    Ok(opts)
}

#[pymethods]
impl PyCell {
    #[new]
    #[pyo3(signature = (*, top, bottom, lateral, closure = None, natural = None))]
    fn new(
        top: PySurfaceWall,
        bottom: PySurfaceWall,
        lateral: PyLateralWall,
        closure: Option<&str>,
        natural: Option<&str>,
    ) -> PyResult<Self> {
        let model = model_choice(closure, natural)?;
        turgor::Cell::new(top.0, bottom.0, lateral.0)
            .map(|c| Self(c, model))
            .map_err(input_err)
    }

    /// Pickle and copy: the constructor's keyword arguments (the walls, and the model if the
    /// cell has one).
    fn __getnewargs_ex__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        let d = PyDict::new(py);
        d.set_item("top", PySurfaceWall(self.0.top))?;
        d.set_item("bottom", PySurfaceWall(self.0.bottom))?;
        d.set_item("lateral", PyLateralWall(self.0.lateral))?;
        if let Some(c) = self.1.closure {
            d.set_item("closure", c.to_string())?;
        }
        if let Some(n) = self.1.natural {
            d.set_item("natural", n.to_string())?;
        }
        Ok((PyTuple::empty(py), d))
    }
    fn __eq__(&self, other: &Self) -> bool {
        self.0 == other.0 && self.1 == other.1
    }

    /// The symmetric cell of paper §II: aspect ratio 𝒜 = L_L/L, ℬ = h²/(12L²), Θ (rad).
    #[staticmethod]
    fn symmetric(aspect: f64, bending: f64, theta: f64) -> PyResult<Self> {
        turgor::Cell::symmetric(aspect, bending, theta)
            .map(Self::plain)
            .map_err(input_err)
    }

    /// A cell from a TOML config file, with the model of its `[model]` table (`closure`,
    /// `natural`; each None if the file does not set it). Its `[load]` and `[sweep]` are
    /// ignored here.
    #[staticmethod]
    fn from_config(path: std::path::PathBuf) -> PyResult<Self> {
        load_config(&path)
            .map(|c| Self(c.cell, c.model))
            .map_err(input_err)
    }

    /// The plant cell of paper §IV.A (Hofhuis et al.); its turgor is 0.65 MPa.
    #[staticmethod]
    fn plant_cell() -> Self {
        Self::plain(paper::plant_cell())
    }

    /// The 3D-printed actuator of paper §V with elastomer modulus `E` (Pa).
    #[staticmethod]
    #[pyo3(signature = (E = 1.0e6))]
    #[allow(non_snake_case)]
    fn actuator(E: f64) -> PyResult<Self> {
        let c = paper::actuator_cell(E);
        c.validate().map_err(input_err)?;
        Ok(Self::plain(c))
    }

    /// The closing relations this cell is to be solved with ("paper" or "consistent"), or
    /// None: then the solve's `closure` keyword or the default ("paper") applies.
    #[getter]
    fn closure(&self) -> Option<String> {
        self.1.closure.map(|c| c.to_string())
    }
    /// The walls' natural curvature ("flaccid" or "straight") this cell is to be solved with,
    /// or None (the solve's keyword or the default, "flaccid").
    #[getter]
    fn natural(&self) -> Option<String> {
        self.1.natural.map(|n| n.to_string())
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
    /// The same cell with top and bottom walls exchanged (and the same model).
    fn flipped(&self) -> Self {
        Self(self.0.flipped(), self.1)
    }
    /// `turgor.trace(cell, ...)`: follow this cell's equilibrium branch through folds in
    /// the moment or the pressure (see `turgor.trace`).
    #[pyo3(signature = (vary, pressure, moment = 0.0, *, range = None, direction = 1.0, max_points = 400, max_folds = None, tol = 1e-4, max_nodes = 20_000, error_tol = 1e-9, order = None, closure = None, natural = None))]
    #[allow(clippy::too_many_arguments)]
    fn trace<'py>(
        &self,
        py: Python<'py>,
        vary: &str,
        pressure: f64,
        moment: f64,
        range: Option<(f64, f64)>,
        direction: f64,
        max_points: i64,
        max_folds: Option<i64>,
        tol: f64,
        max_nodes: usize,
        error_tol: f64,
        order: Option<u8>,
        closure: Option<&str>,
        natural: Option<&str>,
    ) -> PyResult<Bound<'py, PyDict>> {
        folds::trace(
            py, *self, vary, pressure, moment, range, direction, max_points, max_folds, tol,
            max_nodes, error_tol, order, closure, natural,
        )
    }
    /// `turgor.fold_moment(cell, ...)`: μ̂ at the first fold of the moment branch from μ = 0
    /// at `pressure`, or None (see `turgor.fold_moment`).
    #[pyo3(signature = (pressure, *, details = false, tol = 1e-4, max_nodes = 20_000, error_tol = 1e-9, order = None, closure = None, natural = None))]
    #[allow(clippy::too_many_arguments)]
    fn fold_moment<'py>(
        &self,
        py: Python<'py>,
        pressure: f64,
        details: bool,
        tol: f64,
        max_nodes: usize,
        error_tol: f64,
        order: Option<u8>,
        closure: Option<&str>,
        natural: Option<&str>,
    ) -> PyResult<Bound<'py, PyAny>> {
        folds::fold_moment(
            py, *self, pressure, details, tol, max_nodes, error_tol, order, closure, natural,
        )
    }
    fn __repr__(&self) -> String {
        let mut model = String::new();
        if let Some(c) = self.1.closure {
            model.push_str(&format!(", closure={:?}", c.to_string()));
        }
        if let Some(n) = self.1.natural {
            model.push_str(&format!(", natural={:?}", n.to_string()));
        }
        format!(
            "Cell(top={}, bottom={}, lateral={}{model})",
            PySurfaceWall(self.0.top).__repr__(),
            PySurfaceWall(self.0.bottom).__repr__(),
            PyLateralWall(self.0.lateral).__repr__()
        )
    }
}

/// A converged equilibrium: the outputs of docs/model.md §5 as attributes (the JSON keys of
/// the command line), its error estimate, the model it was solved with (`closure`,
/// `natural`), and `shape()` for the wall profiles. Picklable: the outputs travel as they
/// are; the discrete solution behind `shape()` is solved again (the same solve, so bit for
/// bit the same) the first time an unpickled one needs it.
#[pyclass(name = "Equilibrium", module = "turgor", frozen)]
struct PyEquilibrium {
    /// The cell as given (with its own model, if any: `opts.variant` is the one solved).
    cell: PyCell,
    load: Load,
    opts: SolveOptions,
    /// The outputs ([`turgor::Equilibrium::record`]).
    record: Vec<(&'static str, Option<f64>)>,
    solved: std::sync::OnceLock<turgor::Equilibrium>,
}

impl PyEquilibrium {
    fn new(eq: turgor::Equilibrium, cell: PyCell, opts: SolveOptions) -> Self {
        let solved = std::sync::OnceLock::new();
        let (load, record) = (eq.load, eq.record());
        let _ = solved.set(eq);
        Self {
            cell,
            load,
            opts,
            record,
            solved,
        }
    }

    fn get(&self, key: &str) -> Option<f64> {
        self.record
            .iter()
            .find(|(k, _)| *k == key)
            .and_then(|(_, v)| *v)
    }

    fn value(&self, key: &str) -> f64 {
        self.get(key).unwrap_or(f64::NAN)
    }

    /// The full equilibrium (solved again after unpickling).
    fn solved(&self, py: Python<'_>) -> PyResult<&turgor::Equilibrium> {
        if let Some(eq) = self.solved.get() {
            return Ok(eq);
        }
        let eq = py
            .detach(|| turgor::solve(&self.cell.0, &self.load, &self.opts))
            .map_err(|e| to_py_err(py, e))?;
        Ok(self.solved.get_or_init(|| eq))
    }
}

/// The `#[pymethods]` block of `Equilibrium`: one getter per plain output, then the rest.
macro_rules! equilibrium_methods {
    (fields: $($name:ident => $doc:literal),* ; rest: $($rest:tt)*) => {
        #[pymethods]
        impl PyEquilibrium {
            $(
                #[doc = $doc]
                #[getter]
                fn $name(&self) -> f64 {
                    self.value(stringify!($name))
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
    lateral_tension => "Lateral-wall tension T̃ (N/m).",
    pressure => "𝒫 = p L̄/Ȳ.",
    moment => "μ̂ = μ/(Ȳ L_L).",
    p => "Pressure (Pa).",
    mu => "Applied moment per unit depth (N).";
    rest:
    /// B̂_eff = B_eff/(Y L_L²/2) for a symmetric cell at zero moment, else None.
    #[getter]
    fn b_eff_hat(&self) -> Option<f64> {
        self.get("b_eff_hat")
    }
    /// B_eff = (dκ_eff/dμ)⁻¹ at μ = 0 (N·m per unit depth), else None.
    #[getter]
    fn b_eff(&self) -> Option<f64> {
        self.get("b_eff")
    }
    /// K̂_2D = K_2D L̄/Ȳ (zero moment only), else None.
    #[getter]
    fn k2d_hat(&self) -> Option<f64> {
        self.get("k2d_hat")
    }
    /// Effective bulk modulus K_2D = A (dA/dp)⁻¹ (Pa), zero moment only.
    #[getter]
    fn k2d(&self) -> Option<f64> {
        self.get("k2d")
    }
    /// Ŷ_eff = Y_eff/Ȳ (zero moment only), else None.
    #[getter]
    fn y_eff_hat(&self) -> Option<f64> {
        self.get("y_eff_hat")
    }
    /// Effective stretching modulus Y_eff = w (dw/dτ)⁻¹ (N/m), zero moment only.
    #[getter]
    fn y_eff(&self) -> Option<f64> {
        self.get("y_eff")
    }
    /// Forces (T₊, T₋) (N/m).
    #[getter]
    fn tension(&self) -> (f64, f64) {
        (self.value("tension_top"), self.value("tension_bottom"))
    }
    /// Forces (N₊, N₋) (N/m).
    #[getter]
    fn shear(&self) -> (f64, f64) {
        (self.value("shear_top"), self.value("shear_bottom"))
    }
    /// Mesh nodes of the reported solution.
    #[getter]
    fn nodes(&self) -> usize {
        self.value("nodes") as usize
    }
    /// The cell solved (as given, with its own model if it has one).
    #[getter]
    fn cell(&self) -> PyCell {
        self.cell
    }
    /// The closing relations solved: "paper" or "consistent" (docs/model.md §3).
    #[getter]
    fn closure(&self) -> String {
        self.opts.variant.closure.to_string()
    }
    /// The walls' natural curvature of the model solved: "flaccid" or "straight" (it has no
    /// effect with the paper's closure).
    #[getter]
    fn natural(&self) -> String {
        self.opts.variant.natural.to_string()
    }
    /// All scalar outputs as a dict (the command line's JSON keys; undefined ones omitted).
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in &self.record {
            if let Some(v) = v {
                if *k == "nodes" {
                    d.set_item(*k, *v as usize)?;
                } else {
                    d.set_item(*k, *v)?;
                }
            }
        }
        Ok(d)
    }
    /// Wall profiles as numpy arrays (SI units, cell frame): keys `top_s, top_x, top_z,
    /// top_theta, top_alpha, top_moment`, the same for `bottom_`, and `left_lateral`,
    /// `right_lateral` (2×2: top end, bottom end).
    fn shape<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.solved(py)?.shape();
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
    /// Pickle and copy: the cell, the load, the options and the outputs.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let rebuild = py.import("turgor._turgor")?.getattr("_equilibrium")?;
        let values: Vec<Option<f64>> = self.record.iter().map(|(_, v)| *v).collect();
        let order = match self.opts.order {
            turgor::Order::Auto => None,
            turgor::Order::Fourth => Some(4u8),
            turgor::Order::Sixth => Some(6u8),
        };
        let args = (
            self.cell,
            self.load.pressure,
            self.load.moment,
            self.opts.tol,
            self.opts.max_nodes,
            self.opts.error_tol,
            order,
            values,
            self.opts.variant.closure.to_string(),
            self.opts.variant.natural.to_string(),
        );
        Ok((rebuild, args.into_pyobject(py)?))
    }
    /// The cell outline to scale, with its key numbers (error bounds) and warnings, as an SVG
    /// document: the drawing of `turgor serve`'s explorer (`turgor::draw`). `width` in CSS
    /// pixels; `numbers=False` draws the outline alone.
    #[pyo3(signature = (*, numbers = true, width = 460.0))]
    fn svg(&self, py: Python<'_>, numbers: bool, width: f64) -> PyResult<String> {
        let width = check("width", width, |w| (120.0..=4000.0).contains(&w), "in [120, 4000]")?;
        let opts = turgor::draw::DrawOptions {
            numbers,
            width,
            ..Default::default()
        };
        Ok(turgor::draw::cell_svg(self.solved(py)?, &opts))
    }
    /// Notebooks (Jupyter, VS Code) show an `Equilibrium` as its outline with its numbers.
    fn _repr_svg_(&self, py: Python<'_>) -> PyResult<String> {
        self.svg(py, true, turgor::draw::DrawOptions::default().width)
    }
    /// The same picture, for front ends that show HTML only.
    fn _repr_html_(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!("<div class=\"turgor-equilibrium\">{}</div>", self._repr_svg_(py)?))
    }
    fn __copy__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }
    fn __deepcopy__<'py>(slf: PyRef<'py, Self>, _memo: Bound<'py, PyAny>) -> PyRef<'py, Self> {
        slf
    }
    fn __repr__(&self) -> String {
        format!(
            "Equilibrium(pressure={:e}, phi={:e}, w_hat={}, t_hat={}, area_hat={}, b_eff_hat={}, error_estimate={:e})",
            self.value("pressure"),
            self.value("phi"),
            self.value("w_hat"),
            self.value("t_hat"),
            self.value("area_hat"),
            self.get("b_eff_hat").map_or("None".to_string(), |b| b.to_string()),
            self.value("error_estimate")
        )
    }
}

/// Unpickle an `Equilibrium` (see `Equilibrium.__reduce__`; pickles made before the model
/// was recorded are the paper's model).
#[pyfunction]
#[pyo3(signature = (cell, pressure, moment, tol, max_nodes, error_tol, order, values, closure = "paper", natural = "flaccid"))]
#[allow(clippy::too_many_arguments)]
fn _equilibrium(
    cell: PyCell,
    pressure: f64,
    moment: f64,
    tol: f64,
    max_nodes: usize,
    error_tol: f64,
    order: Option<u8>,
    values: Vec<Option<f64>>,
    closure: &str,
    natural: &str,
) -> PyResult<PyEquilibrium> {
    let keys = turgor::Equilibrium::RECORD_KEYS;
    if values.len() != keys.len() {
        return Err(PyValueError::new_err(format!(
            "Equilibrium state has {} values, expected {}",
            values.len(),
            keys.len()
        )));
    }
    let mut opts = options(tol, max_nodes, error_tol, order)?;
    opts.variant = model_choice(Some(closure), Some(natural))?.variant();
    Ok(PyEquilibrium {
        cell,
        load: Load { pressure, moment },
        opts,
        record: keys.into_iter().zip(values).collect(),
        solved: std::sync::OnceLock::new(),
    })
}

pub(crate) fn options(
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
                "4, 6 or None (6 for chains, and for cells when error_tol < 3e-8)",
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
/// `moment` (N per unit depth; 𝒜μ̂ for `Cell.symmetric`). `closure` ("paper" or
/// "consistent") and `natural` ("flaccid" or "straight", no effect with "paper") choose the
/// model (docs/model.md §3); each one not given is the cell's (`Cell.from_config`), else the
/// default. Releases the GIL while solving.
#[pyfunction]
#[pyo3(signature = (cell, pressure, moment = 0.0, *, tol = 1e-4, max_nodes = 20_000, error_tol = 1e-9, order = None, closure = None, natural = None))]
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
    closure: Option<&str>,
    natural: Option<&str>,
) -> PyResult<PyEquilibrium> {
    let opts = with_model(
        options(tol, max_nodes, error_tol, order)?,
        &cell,
        closure,
        natural,
    )?;
    let load = Load { pressure, moment };
    py.detach(|| turgor::solve(&cell.0, &load, &opts))
        .map(|eq| PyEquilibrium::new(eq, cell, opts))
        .map_err(|e| to_py_err(py, e))
}

/// How often a sweep runs Python's signal handlers (between states).
pub(crate) const SIGNAL_CHECK: std::time::Duration = std::time::Duration::from_millis(20);

/// Solve `cell` at each of `pressures` (non-decreasing, Pa) along one continuation path, in
/// Rust with the GIL released. Returns a dict of float64 numpy arrays keyed like the command
/// line's CSV columns (`pressure, phi, t_hat, w_hat, area_hat, strain_max, kappa_eff_hat,
/// b_eff_hat, error_estimate, p, w, …`); `b_eff_hat`/`b_eff` are present only where defined.
/// `closure` and `natural` choose the model as in `solve`.
#[pyfunction]
#[pyo3(signature = (cell, pressures, moment = 0.0, *, tol = 1e-4, max_nodes = 20_000, error_tol = 1e-9, order = None, closure = None, natural = None))]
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
    closure: Option<&str>,
    natural: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = with_model(
        options(tol, max_nodes, error_tol, order)?,
        &cell,
        closure,
        natural,
    )?;
    // Each row: its record, or (with a moment beyond the branch's fold there) its error.
    // Between states the GIL is taken back briefly to run Python's signal handlers: Ctrl-C
    // (or any handler raising) stops the sweep with that exception.
    // (At most every SIGNAL_CHECK, so that concurrent sweeps in threads rarely meet at the
    // GIL.)
    let mut signal: Option<PyErr> = None;
    let mut checked = std::time::Instant::now();
    let rows = py.detach(|| {
        let mut rows = Vec::with_capacity(pressures.len());
        turgor::sweep_pressure_rows(&cell.0, &pressures, moment, &opts, |row| {
            rows.push(row.map(|eq| eq.record()));
            if checked.elapsed() < SIGNAL_CHECK {
                return Ok(());
            }
            checked = std::time::Instant::now();
            if let Err(e) = Python::attach(|py| py.check_signals()) {
                signal = Some(e);
                return Err(Error::Stopped("interrupted by a signal".into()));
            }
            Ok(())
        })
        .map(|_| rows)
    });
    if let Some(e) = signal {
        return Err(e);
    }
    let rows = rows.map_err(|e| to_py_err(py, e))?;
    if pressures.is_empty() {
        return empty_sweep(py, &cell.0, moment);
    }
    let Some(first) = rows.iter().find_map(|r| r.as_ref().ok()) else {
        // No state solved at all: the first failure is the answer.
        return match rows.into_iter().find_map(Result::err) {
            Some(e) => Err(to_py_err(py, e)),
            None => empty_sweep(py, &cell.0, moment),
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

/// The dict of a sweep with no states: every column the sweep would have, empty.
fn empty_sweep<'py>(
    py: Python<'py>,
    cell: &turgor::Cell,
    moment: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for key in turgor::Equilibrium::RECORD_KEYS {
        // The columns a non-empty sweep leaves out: the moduli are defined at μ = 0 only,
        // the dimensionless B̂_eff for symmetric cells only.
        let defined = match key {
            "b_eff_hat" => moment == 0.0 && cell.is_symmetric(),
            "b_eff" | "k2d" | "k2d_hat" | "y_eff" | "y_eff_hat" => moment == 0.0,
            _ => true,
        };
        if defined {
            d.set_item(key, Vec::<f64>::new().into_pyarray(py))?;
        }
    }
    d.set_item("status", Vec::<String>::new())?;
    Ok(d)
}

/// A finite number in a range, or `ValueError` naming the parameter.
pub(crate) fn check(name: &str, v: f64, ok: impl Fn(f64) -> bool, range: &str) -> PyResult<f64> {
    if v.is_finite() && ok(v) {
        Ok(v)
    } else {
        Err(input_err(InputError::range(name, v, range)))
    }
}

fn check_theta(theta: f64) -> PyResult<f64> {
    check(
        "theta",
        theta,
        |t| (0.0..=std::f64::consts::FRAC_PI_2).contains(&t),
        "in [0, π/2] (radians)",
    )
}

fn check_positive(name: &str, v: f64) -> PyResult<f64> {
    check(name, v, |v| v > 0.0, "a finite number > 0")
}

/// Θ_max: the root of sin Θ = 𝒜(π/2 − Θ) (paper eq. 7), for 𝒜 > 0.
#[pyfunction]
fn theta_max(aspect: f64) -> PyResult<f64> {
    Ok(asymptotics::theta_max(check_positive("aspect", aspect)?))
}

/// Flaccid width ŵ₀ = sin β/β, β = π/2 − Θ.
#[pyfunction]
fn flaccid_width(theta: f64) -> PyResult<f64> {
    Ok(asymptotics::flaccid_width(check_theta(theta)?))
}

/// Flaccid area Â₀(Θ, 𝒜).
#[pyfunction]
fn flaccid_area(theta: f64, aspect: f64) -> PyResult<f64> {
    Ok(asymptotics::flaccid_area(
        check_theta(theta)?,
        check_positive("aspect", aspect)?,
    ))
}

/// Flaccid bending modulus B̂_eff⁰(Θ, 𝒜, ℬ) for any Θ, ℬ in (0, 1]: the paper's closure
/// (docs/asymptotics.md §1) or, with `closure="consistent"`, the consistent one (§1b; the
/// same for both natural curvatures).
#[pyfunction]
#[pyo3(signature = (theta, aspect, bending, *, closure = "paper"))]
fn flaccid_bending_modulus(theta: f64, aspect: f64, bending: f64, closure: &str) -> PyResult<f64> {
    let bending = check("bending", bending, |b| b > 0.0 && b <= 1.0, "in (0, 1]")?;
    let (theta, aspect) = (check_theta(theta)?, check_positive("aspect", aspect)?);
    let closure = model_choice(Some(closure), None)?.variant().closure;
    Ok(match closure {
        Closure::Paper => asymptotics::flaccid_bending_modulus(theta, aspect, bending),
        Closure::Consistent => {
            asymptotics::flaccid_bending_modulus_consistent(theta, aspect, bending)
        }
    })
}

/// The value of an asymptote, or `ValueError` where the formula has none (its denominator
/// vanishes or changes sign: outside the turgid regime).
fn finite_result(name: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(PyValueError::new_err(format!(
            "{name}: the formula has no finite value for these arguments ({v})"
        )))
    }
}

/// Turgid bending modulus, paper eq. (8): 2R₀³t₀w₀p/(2R₀w₀ − Lt₀) in consistent units (all
/// arguments finite and positive).
#[pyfunction]
fn turgid_bending_modulus(w0: f64, t0: f64, length: f64, pressure: f64) -> PyResult<f64> {
    let v = asymptotics::turgid_bending_modulus(
        check_positive("w0", w0)?,
        check_positive("t0", t0)?,
        check_positive("length", length)?,
        check_positive("pressure", pressure)?,
    );
    finite_result("turgid_bending_modulus", v)
}

/// Turgid B̂_eff from ŵ₀, t̂₀ of a symmetric cell (all arguments finite and positive).
#[pyfunction]
fn turgid_bending_modulus_hat(
    w0_hat: f64,
    t0_hat: f64,
    aspect: f64,
    pressure_hat: f64,
) -> PyResult<f64> {
    let v = asymptotics::turgid_bending_modulus_hat(
        check_positive("w0_hat", w0_hat)?,
        check_positive("t0_hat", t0_hat)?,
        check_positive("aspect", aspect)?,
        check_positive("pressure_hat", pressure_hat)?,
    );
    finite_result("turgid_bending_modulus_hat", v)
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
/// `closure` and `natural` choose the model as in `solve`.
#[pyfunction]
#[pyo3(signature = (cell, *, closure = None, natural = None))]
fn flaccid_response<'py>(
    py: Python<'py>,
    cell: PyCell,
    closure: Option<&str>,
    natural: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = with_model(SolveOptions::default(), &cell, closure, natural)?;
    let r = py
        .detach(|| turgor::flaccid_response(&cell.0, &opts))
        .map_err(|e| to_py_err(py, e))?;
    let d = PyDict::new(py);
    d.set_item("kappa_eff", r.kappa_eff)?;
    d.set_item("dkappa_dp", r.dkappa_dp)?;
    d.set_item("w", r.w)?;
    d.set_item("dw_dp", r.dw_dp)?;
    Ok(d)
}

/// Maxwell reciprocity at the equilibrium `eq` (docs/model.md §5): dict with `darea_dmoment`
/// (∂A/∂μ at fixed p, m²/N), `drotation_dpressure` (∂(2φ)/∂p at fixed μ, 1/Pa; for
/// `Cell.symmetric` cells both in the model's units) and their `ratio`, exact derivatives of
/// the discrete solution of the model `eq` was solved with. A model with an energy (the
/// consistent closure) gives ratio 1 to the solver's accuracy; the paper's closure does not.
/// At a mirror-symmetric state (symmetric cell, zero moment) both sides vanish and the ratio
/// is NaN.
#[pyfunction]
fn reciprocity<'py>(py: Python<'py>, eq: &PyEquilibrium) -> PyResult<Bound<'py, PyDict>> {
    let solved = eq.solved(py)?;
    let r = py
        .detach(|| turgor::reciprocity::reciprocity(solved))
        .map_err(|e| to_py_err(py, e))?;
    let d = PyDict::new(py);
    d.set_item("darea_dmoment", r.darea_dmoment)?;
    d.set_item("drotation_dpressure", r.drotation_dpressure)?;
    d.set_item("ratio", r.ratio())?;
    Ok(d)
}

#[pymodule]
fn _turgor(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySurfaceWall>()?;
    m.add_class::<PyLateralWall>()?;
    m.add_class::<PyCell>()?;
    m.add_class::<PyEquilibrium>()?;
    m.add_class::<chain::PyChain>()?;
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
    m.add_function(wrap_pyfunction!(reciprocity, m)?)?;
    m.add_function(wrap_pyfunction!(folds::trace, m)?)?;
    m.add_function(wrap_pyfunction!(folds::fold_moment, m)?)?;
    m.add_function(wrap_pyfunction!(_equilibrium, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
