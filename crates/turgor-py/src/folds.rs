//! `turgor.trace` and `turgor.fold_moment` (also `Cell.trace`, `Cell.fold_moment`): a cell's
//! equilibrium branch through folds (docs/model.md §9, [`turgor::folds`]) from Python.

use crate::{check, input_err, options, to_py_err, with_model, PyCell, SIGNAL_CHECK};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use turgor::folds::{FoldKind, Progress, Trace, TraceOptions, Vary, MAX_TRACE_POINTS};
use turgor::{Equilibrium, Error, InputError, Load, SolveOptions};

/// The text of a fold kind: "max" or "min" (the command line's JSON).
fn fold_text(kind: FoldKind) -> &'static str {
    match kind {
        FoldKind::Maximum => "max",
        FoldKind::Minimum => "min",
    }
}

/// The varied load named in Python (case-insensitive), or `ValueError` naming `vary`.
fn parse_vary(vary: &str) -> PyResult<Vary> {
    match vary.to_ascii_lowercase().as_str() {
        "moment" => Ok(Vary::Moment),
        "pressure" => Ok(Vary::Pressure),
        _ => Err(input_err(InputError::OutOfRange {
            parameter: "vary".into(),
            value: format!("{vary:?}"),
            range: "one of \"moment\", \"pressure\"".into(),
        })),
    }
}

/// A count given in Python (an int, possibly negative) in `[lo, hi]`, or `ValueError`
/// naming it.
fn count(name: &str, v: i64, lo: usize, hi: usize) -> PyResult<usize> {
    usize::try_from(v)
        .ok()
        .filter(|n| (lo..=hi).contains(n))
        .ok_or_else(|| {
            input_err(InputError::range(
                name,
                v as f64,
                format!("an integer in [{lo}, {hi}]"),
            ))
        })
}

/// Run `f` with the GIL released, passing it a progress callback (both phases of a trace:
/// the continuation and the outputs) that runs Python's signal handlers (at most every
/// [`SIGNAL_CHECK`]): Ctrl-C (or any handler raising) stops the computation and is the error
/// returned, as in `sweep`.
fn detached_with_signals<T: Send>(
    py: Python<'_>,
    f: impl Send + FnOnce(&mut dyn FnMut(Progress) -> Result<(), Error>) -> Result<T, Error>,
) -> PyResult<T> {
    let mut signal: Option<PyErr> = None;
    let mut checked = std::time::Instant::now();
    let result = py.detach(|| {
        let mut on_progress = |_: Progress| {
            let stopped = || Err(Error::Stopped("interrupted by a signal".into()));
            // Once stopped, every later phase stops too (the evaluation after the
            // continuation).
            if signal.is_some() {
                return stopped();
            }
            if checked.elapsed() < SIGNAL_CHECK {
                return Ok(());
            }
            checked = std::time::Instant::now();
            if let Err(e) = Python::attach(|py| py.check_signals()) {
                signal = Some(e);
                return stopped();
            }
            Ok(())
        };
        f(&mut on_progress)
    });
    if let Some(e) = signal {
        return Err(e);
    }
    // A signal since the last check (Ctrl-C in the last SIGNAL_CHECK) is raised here, not in
    // the first Python code run while converting the result (numpy's import would fail).
    py.check_signals()?;
    result.map_err(|e| to_py_err(py, e))
}

/// The warnings of a state (or a fold) as text.
fn warning_texts(w: &[turgor::validity::Warning]) -> Vec<String> {
    w.iter().map(|w| w.to_string()).collect()
}

/// The outputs of one state as a dict (the CLI's JSON keys; undefined ones omitted).
fn state_dict<'py>(py: Python<'py>, eq: &Equilibrium) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in eq.record() {
        match v {
            Some(v) if k == "nodes" => d.set_item(k, v as usize)?,
            Some(v) => d.set_item(k, v)?,
            None => {}
        }
    }
    Ok(d)
}

/// The dict of a traced branch: one numpy column per output, then the trace's own columns and
/// its folds.
fn trace_dict<'py>(py: Python<'py>, t: &Trace) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let records: Vec<_> = t.points.iter().map(|p| p.equilibrium.record()).collect();
    for (j, key) in Equilibrium::RECORD_KEYS.into_iter().enumerate() {
        // A column undefined at some state is left out (the moduli: infinite at folds).
        let col: Option<Vec<f64>> = records.iter().map(|r| r[j].1).collect();
        let modulus = matches!(
            key,
            "b_eff_hat" | "k2d_hat" | "y_eff_hat" | "b_eff" | "k2d" | "y_eff"
        );
        match col {
            Some(col) if !(col.is_empty() && modulus) => {
                d.set_item(key, col.into_pyarray(py))?;
            }
            _ => {}
        }
    }
    let arclength: Vec<f64> = t.points.iter().map(|p| p.arclength).collect();
    d.set_item("arclength", arclength.into_pyarray(py))?;
    let unstable: Vec<f64> = t
        .points
        .iter()
        .map(|p| p.unstable_directions.map_or(f64::NAN, |n| n as f64))
        .collect();
    d.set_item("unstable_directions", unstable.into_pyarray(py))?;
    let fold: Vec<Option<&str>> = t.points.iter().map(|p| p.fold.map(fold_text)).collect();
    d.set_item("fold", fold)?;
    let warnings: Vec<Vec<String>> = t
        .points
        .iter()
        .map(|p| warning_texts(&p.equilibrium.warnings()))
        .collect();
    d.set_item("warnings", warnings)?;
    let folds = PyList::empty(py);
    for f in &t.folds {
        let fd = PyDict::new(py);
        fd.set_item("load_hat", f.load_hat)?;
        fd.set_item("point", f.point)?;
        fd.set_item("index", f.point)?;
        fd.set_item("kind", fold_text(f.kind))?;
        fd.set_item("past_contact", f.past_contact())?;
        fd.set_item("warnings", warning_texts(&f.warnings))?;
        folds.append(fd)?;
    }
    d.set_item("folds", folds)?;
    d.set_item(
        "vary",
        match t.vary {
            Vary::Moment => "moment",
            Vary::Pressure => "pressure",
        },
    )?;
    d.set_item("stop", &t.stop)?;
    d.set_item("complete", t.complete)?;
    d.set_item("stability_note", &t.stability_note)?;
    Ok(d)
}

/// The body of `trace` and `Cell.trace`.
#[allow(clippy::too_many_arguments)]
fn run_trace<'py>(
    py: Python<'py>,
    cell: PyCell,
    vary: &str,
    pressure: f64,
    moment: f64,
    range: Option<(f64, f64)>,
    direction: f64,
    max_points: i64,
    max_folds: Option<i64>,
    solve: SolveOptions,
) -> PyResult<Bound<'py, PyDict>> {
    let vary = parse_vary(vary)?;
    check("pressure", pressure, |p| p >= 0.0, "a finite number ≥ 0")?;
    check("moment", moment, |_| true, "a finite number")?;
    check(
        "direction",
        direction,
        |d| d == 1.0 || d == -1.0,
        "+1 or −1",
    )?;
    let max_points = count("max_points", max_points, 2, MAX_TRACE_POINTS)?;
    let max_folds = max_folds
        .map(|n| count("max_folds", n, 1, usize::MAX))
        .transpose()?;
    let (lo, hi) = range.unwrap_or(match vary {
        Vary::Moment => (-1.0, 1.0),
        Vary::Pressure => (0.0, 1.0),
    });
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(input_err(InputError::Config(format!(
            "invalid range = ({lo}, {hi}): must be finite with lo < hi"
        ))));
    }
    if vary == Vary::Pressure && lo < 0.0 {
        return Err(input_err(InputError::range(
            "range",
            lo,
            "≥ 0 at its low end for vary=\"pressure\" (the model has no negative pressures)",
        )));
    }
    let c = &cell.0;
    let start = match vary {
        Vary::Moment => moment / (c.mean_stretching_modulus() * c.lateral.length),
        Vary::Pressure => c.pressure_hat(pressure),
    };
    if !(lo..=hi).contains(&start) {
        return Err(input_err(InputError::Config(format!(
            "invalid range = ({lo}, {hi}): the start's {} = {start} lies outside it",
            vary.name()
        ))));
    }
    let opts = TraceOptions {
        vary,
        direction,
        range: (lo, hi),
        max_points,
        max_folds,
        solve,
    };
    let load = Load { pressure, moment };
    let t = detached_with_signals(py, |on_progress| {
        turgor::folds::trace_with(c, &load, &opts, on_progress)
    })?;
    trace_dict(py, &t)
}

/// Follow the equilibrium branch of `cell` through folds (pseudo-arclength continuation,
/// docs/model.md §9) in the load `vary` ("moment": μ̂ = μ/(Ȳ L_L) at the fixed `pressure`;
/// "pressure": 𝒫 at the fixed `moment`), from its state at `pressure` (Pa; 𝒫 for
/// `Cell.symmetric`) and `moment` (N per unit depth; 𝒜μ̂ for `Cell.symmetric`), reached as
/// `solve` reaches it. The first step changes the load by the sign of `direction` (+1 or −1);
/// the trace stops when the dimensionless load leaves `range` (default (−1, 1) for the moment,
/// (0, 1) for the pressure), after `max_points` states or after `max_folds` folds. Returns a
/// dict: float64 numpy columns keyed like `sweep`'s (no moduli: they are infinite at folds),
/// `arclength`, `unstable_directions` (float64, NaN where undefined), `fold` ("max"/"min"/
/// None per state), `warnings` (per state), `folds`, `vary`, `stop`, `complete`,
/// `stability_note`. The GIL is released; Ctrl-C raises `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (cell, vary, pressure, moment = 0.0, *, range = None, direction = 1.0, max_points = 400, max_folds = None, tol = 1e-4, max_nodes = 20_000, error_tol = 1e-9, order = None, closure = None, natural = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn trace<'py>(
    py: Python<'py>,
    cell: PyCell,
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
    let solve = with_model(
        options(tol, max_nodes, error_tol, order)?,
        &cell,
        closure,
        natural,
    )?;
    run_trace(
        py, cell, vary, pressure, moment, range, direction, max_points, max_folds, solve,
    )
}

/// The body of `fold_moment` and `Cell.fold_moment`.
fn run_fold_moment<'py>(
    py: Python<'py>,
    cell: PyCell,
    pressure: f64,
    details: bool,
    solve: SolveOptions,
) -> PyResult<Bound<'py, PyAny>> {
    check("pressure", pressure, |p| p >= 0.0, "a finite number ≥ 0")?;
    let c = &cell.0;
    let f = detached_with_signals(py, |on_progress| {
        turgor::folds::fold_moment_with(c, pressure, &solve, on_progress)
    })?;
    if !details {
        return Ok(f.moment_hat.into_pyobject(py)?.into_any());
    }
    let d = PyDict::new(py);
    d.set_item("fold_moment_hat", f.moment_hat)?;
    d.set_item("fold_warnings", warning_texts(&f.warnings))?;
    d.set_item("fold_moment_note", &f.note)?;
    match &f.equilibrium {
        Some(eq) => d.set_item("fold_state", state_dict(py, eq)?)?,
        None => d.set_item("fold_state", py.None())?,
    }
    Ok(d.into_any())
}

/// The fold moment of `cell` at `pressure` (Pa; 𝒫 for `Cell.symmetric`): μ̂ = μ/(Ȳ L_L) at
/// the first fold of the branch from μ = 0 towards positive μ, the largest moment the cell
/// carries on its natural branch (`turgor solve --fold-moment`, JSON key `fold_moment_hat`);
/// searched up to μ̂ = 1. Returns the float, or None without a fold there. With
/// `details=True`, a dict of the CLI's keys: `fold_moment_hat` (float or None),
/// `fold_warnings` (the fold state's validity warnings: wall contact makes it the model's
/// fold), `fold_moment_note` (why there is no fold, else None) and `fold_state` (the fold
/// state's outputs, as `Equilibrium.as_dict()`, or None). The model and solver options as in
/// `solve`; the GIL is released; Ctrl-C raises `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (cell, pressure, *, details = false, tol = 1e-4, max_nodes = 20_000, error_tol = 1e-9, order = None, closure = None, natural = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn fold_moment<'py>(
    py: Python<'py>,
    cell: PyCell,
    pressure: f64,
    details: bool,
    tol: f64,
    max_nodes: usize,
    error_tol: f64,
    order: Option<u8>,
    closure: Option<&str>,
    natural: Option<&str>,
) -> PyResult<Bound<'py, PyAny>> {
    let solve = with_model(
        options(tol, max_nodes, error_tol, order)?,
        &cell,
        closure,
        natural,
    )?;
    run_fold_moment(py, cell, pressure, details, solve)
}
