//! `turgor.Chain`: chains of cells (docs/model.md §8) from Python.

use crate::{input_err, options, to_py_err, PyCell, SIGNAL_CHECK};
use numpy::IntoPyArray;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use turgor::chain::config::{load_chain_config, Repeat};
use turgor::chain::{Chain, ChainCell, ChainEquilibrium, ChainLoad, Gravity, SharedWalls};
use turgor::{Error, Natural};

fn parse_shared(s: &str) -> PyResult<SharedWalls> {
    s.parse().map_err(input_err)
}

fn parse_natural(s: &str) -> PyResult<Natural> {
    s.parse()
        .map_err(|e: turgor::closure::UnknownVariant| PyValueError::new_err(e.to_string()))
}

/// A chain of N cells (lengths in m, moduli in Pa; or, built from `Cell.symmetric`, units
/// where L = Y = 1): `Chain(cell, n, shared_walls="double", natural="flaccid")` repeats one
/// cell, `Chain.from_cells([...])` takes one `Cell` per cell (their lateral walls the walls to
/// their left; the last cell's also the last wall), `Chain.from_config(path)` reads a chain
/// (or single-cell) TOML file. `solve` and `sweep` return the JSON keys of `turgor chain` as
/// floats and numpy arrays; chains always use the consistent closure.
#[pyclass(name = "Chain", module = "turgor", frozen)]
pub struct PyChain {
    chain: Chain,
    /// The load of the config file it was read from, if any.
    config_load: Option<ChainLoad>,
}

#[pymethods]
impl PyChain {
    #[new]
    #[pyo3(signature = (cell, n, shared_walls = "double", natural = "flaccid"))]
    fn new(cell: PyCell, n: usize, shared_walls: &str, natural: &str) -> PyResult<Self> {
        let chain = Chain::uniform(
            &cell.0,
            n,
            parse_shared(shared_walls)?,
            parse_natural(natural)?,
        )
        .map_err(input_err)?;
        Ok(Self {
            chain,
            config_load: None,
        })
    }

    /// One `Cell` per cell: their surface walls, and their lateral walls as the walls on
    /// their left (the last cell's lateral wall is also the last wall); shared walls doubled
    /// with `shared_walls="double"`.
    #[staticmethod]
    #[pyo3(signature = (cells, shared_walls = "double", natural = "flaccid"))]
    fn from_cells(cells: Vec<PyCell>, shared_walls: &str, natural: &str) -> PyResult<Self> {
        let shared = parse_shared(shared_walls)?;
        let natural = parse_natural(natural)?;
        let n = cells.len();
        if n == 0 {
            return Err(PyValueError::new_err("from_cells: at least one cell"));
        }
        let mut walls: Vec<_> = cells.iter().map(|c| c.0.lateral).collect();
        walls.push(cells[n - 1].0.lateral);
        for w in &mut walls[1..n] {
            *w = shared.shared(*w);
        }
        let chain = Chain {
            cells: cells
                .iter()
                .map(|c| ChainCell {
                    top: c.0.top,
                    bottom: c.0.bottom,
                    natural,
                })
                .collect(),
            walls,
        };
        chain.validate().map_err(input_err)?;
        Ok(Self {
            chain,
            config_load: None,
        })
    }

    /// A chain from a TOML file (a `[chain]` table, or a single cell repeated `cells` times);
    /// its load is `config_load`.
    #[staticmethod]
    #[pyo3(signature = (path, cells = 4, shared_walls = "double", natural = "flaccid"))]
    fn from_config(
        path: std::path::PathBuf,
        cells: usize,
        shared_walls: &str,
        natural: &str,
    ) -> PyResult<Self> {
        let repeat = Repeat {
            cells,
            shared: parse_shared(shared_walls)?,
            natural: parse_natural(natural)?,
        };
        let cfg = load_chain_config(&path, repeat).map_err(input_err)?;
        Ok(Self {
            chain: cfg.chain,
            config_load: Some(cfg.load),
        })
    }

    /// Number of cells.
    fn __len__(&self) -> usize {
        self.chain.len()
    }

    /// The config file's load as a dict (`pressures`, `couple`, `force`, `gravity`,
    /// `content_density`, `wall_density`), or None.
    #[getter]
    fn config_load<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(l) = &self.config_load else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("pressures", l.pressures.clone())?;
        d.set_item("couple", l.couple)?;
        d.set_item("force", (l.force[0], l.force[1]))?;
        d.set_item("gravity", l.gravity.acceleration)?;
        d.set_item("content_density", l.gravity.content_density)?;
        d.set_item("wall_density", l.gravity.wall_density)?;
        Ok(Some(d))
    }

    /// Solve one state: `pressure` (every cell's, or a list per cell; Pa), end `couple`
    /// (N·m per m) and `force` (N per m) at wall N, gravity `g` (m/s²) on contents of
    /// `content_density` and walls of `wall_density` (kg/m³). Returns a dict of the
    /// `turgor chain` JSON keys (`cells` and `walls` as dicts of arrays). `order`: 4 for the
    /// 4th-order outputs, 6 for MIRK6's, None (default) 6 (for a chain at every `error_tol`).
    /// GIL released.
    #[pyo3(signature = (pressure, couple = 0.0, force = (0.0, 0.0), *, g = 0.0, content_density = 0.0, wall_density = 0.0, tol = 1e-4, max_nodes = 20_000, error_tol = 1e-9, order = None))]
    #[allow(clippy::too_many_arguments)]
    fn solve<'py>(
        &self,
        py: Python<'py>,
        pressure: Bound<'py, PyAny>,
        couple: f64,
        force: (f64, f64),
        g: f64,
        content_density: f64,
        wall_density: f64,
        tol: f64,
        max_nodes: usize,
        error_tol: f64,
        order: Option<u8>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let n = self.chain.len();
        let pressures: Vec<f64> = match pressure.extract::<f64>() {
            Ok(p) => vec![p; n],
            Err(_) => pressure.extract()?,
        };
        let load = ChainLoad {
            pressures,
            couple,
            force: [force.0, force.1],
            gravity: Gravity {
                acceleration: g,
                content_density,
                wall_density,
            },
        };
        let opts = options(tol, max_nodes, error_tol, order)?;
        let chain = &self.chain;
        let eq = py
            .detach(|| turgor::chain::solve_chain(chain, &load, &opts))
            .map_err(|e| to_py_err(py, e))?;
        state_dict(py, &eq)
    }

    /// Solve at each uniform pressure of `pressures` (Pa, non-decreasing) along one
    /// continuation path, with the same end loads and gravity at each (keywords as `solve`).
    /// Returns a dict of arrays over the states (per-cell outputs as (states × N) arrays) and
    /// a `status` list. GIL released; Ctrl-C raises KeyboardInterrupt between states.
    #[pyo3(signature = (pressures, couple = 0.0, force = (0.0, 0.0), *, g = 0.0, content_density = 0.0, wall_density = 0.0, tol = 1e-4, max_nodes = 20_000, error_tol = 1e-9, order = None))]
    #[allow(clippy::too_many_arguments)]
    fn sweep<'py>(
        &self,
        py: Python<'py>,
        pressures: Vec<f64>,
        couple: f64,
        force: (f64, f64),
        g: f64,
        content_density: f64,
        wall_density: f64,
        tol: f64,
        max_nodes: usize,
        error_tol: f64,
        order: Option<u8>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let n = self.chain.len();
        let load = ChainLoad {
            pressures: vec![0.0; n],
            couple,
            force: [force.0, force.1],
            gravity: Gravity {
                acceleration: g,
                content_density,
                wall_density,
            },
        };
        let opts = options(tol, max_nodes, error_tol, order)?;
        let chain = &self.chain;
        let mut signal: Option<PyErr> = None;
        let mut checked = std::time::Instant::now();
        let rows = py.detach(|| {
            let mut rows: Vec<Result<ChainEquilibrium, String>> =
                Vec::with_capacity(pressures.len());
            turgor::chain::sweep_chain(chain, &pressures, &load, &opts, |row| {
                rows.push(row.map_err(|e| format!("no equilibrium: {e}")));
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
        sweep_dict(py, &rows, &pressures, n)
    }

    fn __repr__(&self) -> String {
        format!("Chain({} cells)", self.chain.len())
    }
}

/// The keys of [`scalar_values`].
const SCALAR_KEYS: [&str; 11] = [
    "rotation",
    "tip_x_hat",
    "tip_z_hat",
    "area_hat",
    "mean_kappa_hat",
    "mean_kappa",
    "force_x_hat",
    "force_z_hat",
    "couple_hat",
    "error_estimate",
    "nodes",
];

/// The scalar outputs of a state, in the order of [`SCALAR_KEYS`].
fn scalar_values(eq: &ChainEquilibrium) -> [f64; 11] {
    [
        eq.rotation,
        eq.tip_x_hat,
        eq.tip_z_hat,
        eq.area_hat,
        eq.mean_kappa_hat,
        eq.mean_kappa,
        eq.reaction.force_x_hat,
        eq.reaction.force_z_hat,
        eq.reaction.couple_hat,
        eq.error_estimate,
        eq.nodes as f64,
    ]
}

/// The keys of [`cell_values`].
const CELL_KEYS: [&str; 7] = [
    "w_hat",
    "area_hat",
    "kappa_hat",
    "strain_max",
    "w",
    "area",
    "kappa",
];

/// Per-cell outputs in the order of [`CELL_KEYS`].
fn cell_values(eq: &ChainEquilibrium) -> [Vec<f64>; 7] {
    let col = |f: fn(&turgor::chain::CellOutputs) -> f64| eq.cells.iter().map(f).collect();
    [
        col(|c| c.w_hat),
        col(|c| c.area_hat),
        col(|c| c.kappa_hat),
        col(|c| c.strain_max),
        col(|c| c.w),
        col(|c| c.area),
        col(|c| c.kappa),
    ]
}

/// Per-wall outputs by key.
fn wall_columns(eq: &ChainEquilibrium) -> [(&'static str, Vec<f64>); 4] {
    let col = |f: fn(&turgor::chain::WallOutputs) -> f64| eq.walls.iter().map(f).collect();
    [
        ("x_hat", col(|w| w.x_hat)),
        ("z_hat", col(|w| w.z_hat)),
        ("phi", col(|w| w.phi)),
        ("t_hat", col(|w| w.t_hat)),
    ]
}

fn state_dict<'py>(py: Python<'py>, eq: &ChainEquilibrium) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in SCALAR_KEYS.iter().zip(scalar_values(eq)) {
        if !k.starts_with("force_") && *k != "couple_hat" {
            d.set_item(*k, v)?;
        }
    }
    let reaction = PyDict::new(py);
    reaction.set_item("force_x_hat", eq.reaction.force_x_hat)?;
    reaction.set_item("force_z_hat", eq.reaction.force_z_hat)?;
    reaction.set_item("couple_hat", eq.reaction.couple_hat)?;
    d.set_item("reaction", reaction)?;
    let cells = PyDict::new(py);
    for (k, v) in CELL_KEYS.iter().zip(cell_values(eq)) {
        cells.set_item(*k, v.into_pyarray(py))?;
    }
    d.set_item("cells", cells)?;
    let walls = PyDict::new(py);
    for (k, v) in wall_columns(eq) {
        walls.set_item(k, v.into_pyarray(py))?;
    }
    d.set_item("walls", walls)?;
    d.set_item("warnings", eq.warnings.clone())?;
    Ok(d)
}

fn sweep_dict<'py>(
    py: Python<'py>,
    rows: &[Result<ChainEquilibrium, String>],
    pressures: &[f64],
    n: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("p", pressures.to_vec().into_pyarray(py))?;
    for (j, key) in SCALAR_KEYS.iter().enumerate() {
        let col: Vec<f64> = rows
            .iter()
            .map(|r| r.as_ref().map_or(f64::NAN, |eq| scalar_values(eq)[j]))
            .collect();
        d.set_item(*key, col.into_pyarray(py))?;
    }
    let mut columns: Vec<Vec<f64>> = vec![Vec::with_capacity(rows.len() * n); CELL_KEYS.len()];
    for r in rows {
        match r {
            Ok(eq) => {
                for (c, v) in columns.iter_mut().zip(cell_values(eq)) {
                    c.extend(v);
                }
            }
            Err(_) => {
                for c in &mut columns {
                    c.extend(std::iter::repeat_n(f64::NAN, n));
                }
            }
        }
    }
    for (key, flat) in CELL_KEYS.iter().zip(columns) {
        let arr = numpy::ndarray::Array2::from_shape_vec((rows.len(), n), flat)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        d.set_item(*key, arr.into_pyarray(py))?;
    }
    let status: Vec<String> = rows
        .iter()
        .map(|r| match r {
            Ok(_) => "ok".to_string(),
            Err(m) => m.clone(),
        })
        .collect();
    d.set_item("status", status)?;
    Ok(d)
}
