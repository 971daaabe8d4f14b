//! `turgor chain`: a chain of `N` cells (docs/model.md §8) — one state, or a sweep in
//! pressure along one continuation path.

use crate::files::{stdout, OutputFile};
use crate::{progress_bar, CliError, SolveFormat, SolverArgs, SweepFormat};
use clap::Args;
use serde_json::{json, Value};
use std::io::Write;
use std::path::{Path, PathBuf};
use turgor::chain::config::{load_chain_config, ChainConfig, Repeat};
use turgor::chain::{
    solve_chain, sweep_chain, Chain, ChainEquilibrium, ChainLoad, Gravity, SharedWalls,
};
use turgor::config::SweepRange;
use turgor::units::parse_angle;
use turgor::{InputError, Natural};

/// Largest `--cells` (the library's bound).
const MAX_CELLS: usize = turgor::chain::MAX_CELLS;

#[derive(Args, Debug)]
pub struct ChainArgs {
    /// Number of cells N, in [1, 10000] [default: 4; with --config a [chain] table sets it]
    #[arg(long)]
    cells: Option<usize>,
    /// Aspect ratio 𝒜 = L_L/L of every cell (> 0) [default: 0.5]
    #[arg(long, conflicts_with = "config", allow_hyphen_values = true)]
    aspect: Option<f64>,
    /// Bending parameter ℬ = h²/(12 L²) of every wall, in (0, 1] [default: 1e-4]
    #[arg(long, conflicts_with = "config", allow_hyphen_values = true)]
    bending: Option<f64>,
    /// Clamping angle Θ in [0, π/2] (radians, pi/4, 45deg) [default: pi/4]
    #[arg(long, conflicts_with = "config", allow_hyphen_values = true)]
    theta: Option<String>,
    /// Dimensionless pressure 𝒫 = pL/Y ≥ 0 of every cell [default: 0.1]
    #[arg(long, conflicts_with = "config", allow_hyphen_values = true)]
    pressure: Option<f64>,
    /// Dimensionless end couple μ̂ = M/(Y L_L) at wall N [default: 0]
    #[arg(long, conflicts_with = "config", allow_hyphen_values = true)]
    moment: Option<f64>,
    /// Dimensionless gravity 𝒢 = ρ_c g L²/Y ≥ 0 on the cells' contents (hydrostatic) [default: 0]
    #[arg(long, conflicts_with = "config", allow_hyphen_values = true)]
    gravity: Option<f64>,
    /// Shared walls: double (two periodic half-walls back to back: twice the end walls' thickness) or single
    #[arg(long, value_name = "double|single")]
    shared_walls: Option<String>,
    /// The surface walls' natural curvature: flaccid (stress-free flaccid arcs) or straight
    /// (chains always use the consistent closure)
    #[arg(long, value_name = "flaccid|straight")]
    natural: Option<String>,
    /// A chain (TOML with a [chain] table) or a single cell repeated N times (the `solve
    /// --config` format), in physical units
    #[arg(long, value_name = "FILE.toml")]
    config: Option<PathBuf>,
    /// Sweep: smallest non-zero 𝒫 (> 0); with --pressure-max and --points
    #[arg(long, conflicts_with = "config", allow_hyphen_values = true)]
    pressure_min: Option<f64>,
    /// Sweep: largest 𝒫
    #[arg(long, conflicts_with = "config", allow_hyphen_values = true)]
    pressure_max: Option<f64>,
    /// Sweep: number of log-spaced pressures
    #[arg(long, conflicts_with = "config", allow_hyphen_values = true)]
    points: Option<i64>,
    /// Sweep: also the flaccid state
    #[arg(long, conflicts_with = "config")]
    include_zero: bool,
    /// Sweep over the config's [sweep] table
    #[arg(long, requires = "config")]
    sweep: bool,
    /// Output format of one state (table or json); of a sweep, csv or json
    #[arg(long, value_name = "table|json|csv")]
    format: Option<String>,
    /// Write the surface walls' profiles (CSV) to this file (one state)
    #[arg(long, value_name = "FILE.csv")]
    shape: Option<PathBuf>,
    /// Write a sweep to this file instead of standard output (written atomically)
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// No progress bar
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    solver: SolverArgs,
}

/// What the chain's outputs are reported in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Units {
    /// Dimensionless flags: dimensionless outputs only.
    Dimensionless,
    /// A config file: SI lengths and curvatures too, with the chain's scales `(L̄, Ȳ)`.
    Physical { lref: f64, yref: f64 },
}

/// The chain, its loads and, for a sweep, its pressures (Pa).
struct Job {
    chain: Chain,
    load: ChainLoad,
    sweep: Option<Vec<f64>>,
    units: Units,
}

fn parse_shared(text: Option<&str>) -> Result<SharedWalls, InputError> {
    match text {
        None => Ok(SharedWalls::Double),
        Some(t) => t.parse().map_err(|_| {
            InputError::Config(format!(
                "invalid --shared-walls {t:?}: valid values are double, single"
            ))
        }),
    }
}

fn parse_natural(text: Option<&str>) -> Result<Natural, InputError> {
    match text {
        None => Ok(Natural::Flaccid),
        Some(t) => t
            .parse()
            .map_err(|e: turgor::closure::UnknownVariant| InputError::Config(format!("--{e}"))),
    }
}

fn cells_arg(cells: Option<usize>) -> Result<usize, InputError> {
    let n = cells.unwrap_or(4);
    if !(1..=MAX_CELLS).contains(&n) {
        return Err(InputError::range(
            "--cells",
            n as f64,
            format!("an integer in [1, {MAX_CELLS}]"),
        ));
    }
    Ok(n)
}

/// The chain flags shared by `turgor chain` and `turgor trace --cells`.
pub(crate) struct ChainFlags<'a> {
    pub cells: Option<usize>,
    pub aspect: Option<f64>,
    pub bending: Option<f64>,
    pub theta: Option<&'a str>,
    pub pressure: Option<f64>,
    pub moment: Option<f64>,
    pub gravity: Option<f64>,
    pub shared_walls: Option<&'a str>,
    pub natural: Option<&'a str>,
    pub config: Option<&'a Path>,
}

/// The chain, its loads and what its outputs are reported in, from the chain flags (a
/// config's chain, or `N` symmetric cells from the dimensionless flags); the config's
/// `[sweep]` table, if any.
pub(crate) fn chain_inputs(
    f: &ChainFlags,
) -> Result<(Chain, ChainLoad, Units, Option<SweepRange>), InputError> {
    let shared = parse_shared(f.shared_walls)?;
    let natural = parse_natural(f.natural)?;
    let n = cells_arg(f.cells)?;
    if let Some(path) = f.config {
        let repeat = Repeat {
            cells: n,
            shared,
            natural,
        };
        let ChainConfig { chain, load, sweep } = load_chain_config(path, repeat)?;
        let units = Units::Physical {
            lref: chain.mean_length(),
            yref: chain.mean_stretching_modulus(),
        };
        return Ok((chain, load, units, sweep));
    }
    let aspect = f.aspect.unwrap_or(0.5);
    let bending = f.bending.unwrap_or(1e-4);
    let theta = parse_angle("--theta", f.theta.unwrap_or("pi/4"))?;
    let cell = crate::symmetric_cell(aspect, bending, theta)?;
    let chain = Chain::uniform(&cell, n, shared, natural)?;
    let pressure = f.pressure.unwrap_or(0.1);
    turgor::error::require_non_negative("--pressure", pressure)?;
    let moment = f.moment.unwrap_or(0.0);
    turgor::error::require_finite("--moment", moment)?;
    let gravity = f.gravity.unwrap_or(0.0);
    turgor::error::require_non_negative("--gravity", gravity)?;
    // Units L = Y = 1: p = 𝒫, M = μ̂ 𝒜, ρ_c g = 𝒢.
    let load = ChainLoad {
        pressures: vec![pressure; n],
        couple: moment * cell.moment_scale(),
        force: [0.0; 2],
        gravity: Gravity {
            acceleration: 1.0,
            content_density: gravity,
            wall_density: 0.0,
        },
    };
    Ok((chain, load, Units::Dimensionless, None))
}

fn job(args: &ChainArgs) -> Result<Job, InputError> {
    let (chain, load, units, config_sweep) = chain_inputs(&ChainFlags {
        cells: args.cells,
        aspect: args.aspect,
        bending: args.bending,
        theta: args.theta.as_deref(),
        pressure: args.pressure,
        moment: args.moment,
        gravity: args.gravity,
        shared_walls: args.shared_walls.as_deref(),
        natural: args.natural.as_deref(),
        config: args.config.as_deref(),
    })?;
    if let Some(path) = &args.config {
        let sweep = if args.sweep {
            Some(
                config_sweep
                    .ok_or_else(|| {
                        InputError::Config(format!(
                            "{}: `turgor chain --sweep` needs a [sweep] table (p_min, p_max, points)",
                            path.display()
                        ))
                    })?
                    .pressures(),
            )
        } else {
            None
        };
        return Ok(Job {
            chain,
            load,
            sweep,
            units,
        });
    }
    let sweeping =
        args.pressure_min.is_some() || args.pressure_max.is_some() || args.points.is_some();
    let sweep = if sweeping {
        Some(
            SweepRange::new(
                args.pressure_min.unwrap_or(1e-4),
                args.pressure_max.unwrap_or(0.1),
                args.points.unwrap_or(11),
                args.include_zero,
                ["--pressure-min", "--pressure-max", "--points"],
            )?
            .pressures(),
        )
    } else {
        None
    };
    Ok(Job {
        chain,
        load,
        sweep,
        units,
    })
}

/// The JSON object of one chain state (docs/model.md §8.5; SI keys for config chains).
pub(crate) fn json_state(eq: &ChainEquilibrium, units: Units) -> Value {
    let cells: Vec<Value> = eq
        .cells
        .iter()
        .map(|c| {
            let mut v = json!({
                "w_hat": c.w_hat,
                "area_hat": c.area_hat,
                "kappa_hat": c.kappa_hat,
                "strain_max": c.strain_max,
            });
            if matches!(units, Units::Physical { .. }) {
                v["w"] = json!(c.w);
                v["area"] = json!(c.area);
                v["kappa"] = json!(c.kappa);
            }
            v
        })
        .collect();
    let walls: Vec<Value> = eq
        .walls
        .iter()
        .map(|w| json!({"x_hat": w.x_hat, "z_hat": w.z_hat, "phi": w.phi, "t_hat": w.t_hat}))
        .collect();
    let mut v = json!({
        "cells": cells,
        "walls": walls,
        "rotation": eq.rotation,
        "tip_x_hat": eq.tip_x_hat,
        "tip_z_hat": eq.tip_z_hat,
        "area_hat": eq.area_hat,
        "reaction": {
            "force_x_hat": eq.reaction.force_x_hat,
            "force_z_hat": eq.reaction.force_z_hat,
            "couple_hat": eq.reaction.couple_hat,
        },
        "mean_kappa_hat": eq.mean_kappa_hat,
        "error_estimate": eq.error_estimate,
        "nodes": eq.nodes,
        "warnings": eq.warnings,
    });
    if matches!(units, Units::Physical { .. }) {
        v["mean_kappa"] = json!(eq.mean_kappa);
    }
    v
}

fn table(eq: &ChainEquilibrium, units: Units) -> String {
    let mut s = String::new();
    let n = eq.cells.len();
    s.push_str(&format!(
        "chain of {n} cells: rotation β = {:.10} rad, mean κ̂ = {:.10}, tip ({:.10}, {:.10}) L̄\n",
        eq.rotation, eq.mean_kappa_hat, eq.tip_x_hat, eq.tip_z_hat
    ));
    if let Units::Physical { .. } = units {
        s.push_str(&format!("mean κ = {:.6e} 1/m\n", eq.mean_kappa));
    }
    s.push_str(&format!(
        "total Â = {:.10}; clamp reaction: force ({:.6e}, {:.6e}) Ȳ, couple {:.6e} Ȳ L_L\n",
        eq.area_hat, eq.reaction.force_x_hat, eq.reaction.force_z_hat, eq.reaction.couple_hat
    ));
    s.push_str(&format!(
        "error estimate {:.2e}, {} nodes\n",
        eq.error_estimate, eq.nodes
    ));
    s.push_str("cell        w_hat     area_hat    kappa_hat   strain_max\n");
    for (j, c) in eq.cells.iter().enumerate() {
        s.push_str(&format!(
            "{:>4} {:>12.8} {:>12.8} {:>12.6e} {:>12.4e}\n",
            j + 1,
            c.w_hat,
            c.area_hat,
            c.kappa_hat,
            c.strain_max
        ));
    }
    for w in &eq.warnings {
        s.push_str(&format!("warning: {w}\n"));
    }
    s
}

fn write_profiles(
    w: &mut dyn Write,
    eq: &ChainEquilibrium,
    lref: f64,
    yref: f64,
) -> std::io::Result<()> {
    let mut out = csv::Writer::from_writer(w);
    out.write_record([
        "cell", "wall", "s", "x", "z", "theta", "alpha", "moment", "n_x", "n_z",
    ])
    .map_err(crate::output::csv_io)?;
    for p in eq.profiles(lref, yref) {
        let wall = if p.top { "top" } else { "bottom" };
        for i in 0..p.s.len() {
            let row = [
                p.s[i],
                p.x[i],
                p.z[i],
                p.theta[i],
                p.alpha[i],
                p.moment[i],
                p.n_x[i],
                p.n_z[i],
            ];
            let mut rec = vec![p.cell.to_string(), wall.to_string()];
            rec.extend(row.iter().map(|v| format!("{v:e}")));
            out.write_record(&rec).map_err(crate::output::csv_io)?;
        }
    }
    out.flush()
}

/// The chain's scales for SI outputs: the config's, or `L = Y = 1` of the dimensionless flags.
fn scales(units: Units) -> (f64, f64) {
    match units {
        Units::Physical { lref, yref } => (lref, yref),
        Units::Dimensionless => (1.0, 1.0),
    }
}

/// One sweep row: the state's outputs, or why there is none.
enum Row {
    Done(f64, Box<ChainEquilibrium>),
    Failed(f64, String),
}

/// The CSV columns of a sweep of `n` cells.
fn csv_header(n: usize) -> Vec<String> {
    let mut h: Vec<String> = vec!["pressure".into(), "status".into()];
    h.extend(state_header(n));
    h
}

/// The CSV columns of one chain state of `n` cells (after a sweep's or a trace's own).
pub(crate) fn state_header(n: usize) -> Vec<String> {
    let mut h: Vec<String> = [
        "rotation",
        "tip_x_hat",
        "tip_z_hat",
        "area_hat",
        "mean_kappa_hat",
        "force_x_hat",
        "force_z_hat",
        "couple_hat",
        "error_estimate",
        "nodes",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for key in ["w_hat", "area_hat", "kappa_hat", "strain_max"] {
        for j in 1..=n {
            h.push(format!("{key}_{j}"));
        }
    }
    h
}

fn csv_row(row: &Row, n: usize) -> Vec<String> {
    match row {
        Row::Done(p, eq) => {
            let mut r = vec![format!("{p:e}"), "ok".to_string()];
            r.extend(state_columns(eq));
            r
        }
        Row::Failed(p, m) => {
            let mut r = vec![format!("{p:e}"), m.clone()];
            r.resize(12 + 4 * n, String::new());
            r
        }
    }
}

/// The values of [`state_header`]'s columns.
pub(crate) fn state_columns(eq: &ChainEquilibrium) -> Vec<String> {
    let mut r: Vec<String> = [
        eq.rotation,
        eq.tip_x_hat,
        eq.tip_z_hat,
        eq.area_hat,
        eq.mean_kappa_hat,
        eq.reaction.force_x_hat,
        eq.reaction.force_z_hat,
        eq.reaction.couple_hat,
        eq.error_estimate,
        eq.nodes as f64,
    ]
    .iter()
    .map(|v| format!("{v:e}"))
    .collect();
    for k in 0..4 {
        for c in &eq.cells {
            let v = [c.w_hat, c.area_hat, c.kappa_hat, c.strain_max][k];
            r.push(format!("{v:e}"));
        }
    }
    r
}

fn write_sweep(
    w: &mut dyn Write,
    rows: &[Row],
    n: usize,
    json_format: bool,
    units: Units,
) -> std::io::Result<()> {
    if json_format {
        let list: Vec<Value> = rows
            .iter()
            .map(|r| match r {
                Row::Done(p, eq) => {
                    let mut v = json_state(eq, units);
                    v["pressure"] = json!(p);
                    v["status"] = json!("ok");
                    v
                }
                Row::Failed(p, m) => json!({"pressure": p, "status": m}),
            })
            .collect();
        writeln!(w, "{}", Value::Array(list))?;
        return w.flush();
    }
    let mut out = csv::Writer::from_writer(w);
    out.write_record(csv_header(n))
        .map_err(crate::output::csv_io)?;
    for r in rows {
        out.write_record(csv_row(r, n))
            .map_err(crate::output::csv_io)?;
    }
    out.flush()
}

pub fn run_chain(args: ChainArgs) -> Result<(), CliError> {
    let opts = args.solver.options()?;
    let job = job(&args)?;
    let sweeping = job.sweep.is_some();
    let format = args
        .format
        .as_deref()
        .unwrap_or(if sweeping { "csv" } else { "table" });
    let (one, many) = match format {
        "table" => (Some(SolveFormat::Table), None),
        "json" => (Some(SolveFormat::Json), Some(SweepFormat::Json)),
        "csv" => (None, Some(SweepFormat::Csv)),
        other => {
            return Err(InputError::Config(format!(
                "invalid --format {other:?}: valid values are table, json (one state) and csv, json (a sweep)"
            ))
            .into())
        }
    };
    let (lref, yref) = scales(job.units);
    let n = job.chain.len();
    match job.sweep {
        None => {
            let Some(fmt) = one else {
                return Err(InputError::Config(
                    "--format csv is for sweeps (--pressure-min/--pressure-max/--points or --sweep)".into(),
                )
                .into());
            };
            let shape = args
                .shape
                .as_deref()
                .map(|p| OutputFile::new("--shape", p))
                .transpose()?;
            let eq = solve_chain(&job.chain, &job.load, &opts)?;
            if let Some(file) = &shape {
                file.write(|w| write_profiles(w, &eq, lref, yref))?;
            }
            let text = match fmt {
                SolveFormat::Table => table(&eq, job.units),
                SolveFormat::Json => {
                    for w in &eq.warnings {
                        note!("warning: {w}");
                    }
                    json_state(&eq, job.units).to_string() + "\n"
                }
            };
            stdout::print(&text)
        }
        Some(pressures) => {
            let Some(fmt) = many else {
                return Err(InputError::Config(
                    "--format table is for one state; a sweep writes csv or json".into(),
                )
                .into());
            };
            let out = args
                .out
                .as_deref()
                .map(|p| OutputFile::new("--out", p))
                .transpose()?;
            let pb = progress_bar(pressures.len() as u64, args.quiet);
            let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
            {
                let stop = stop.clone();
                let _ = ctrlc::set_handler(move || {
                    stop.store(true, std::sync::atomic::Ordering::SeqCst)
                });
            }
            let mut rows = Vec::with_capacity(pressures.len());
            let to_hat = lref / yref;
            let mut next = 0usize;
            let result = sweep_chain(&job.chain, &pressures, &job.load, &opts, |row| {
                if stop.load(std::sync::atomic::Ordering::SeqCst) {
                    return Err(turgor::Error::Stopped("interrupted (Ctrl-C)".into()));
                }
                let p = pressures[next] * to_hat;
                next += 1;
                rows.push(match row {
                    Ok(eq) => Row::Done(p, Box::new(eq)),
                    Err(e) => Row::Failed(p, format!("no equilibrium: {e}")),
                });
                pb.inc(1);
                Ok(())
            });
            pb.finish_and_clear();
            if let Err(turgor::Error::Input(e)) = result {
                return Err(e.into());
            }
            if let Err(e) = &result {
                let p = pressures.get(next).map_or(f64::NAN, |p| p * to_hat);
                rows.push(Row::Failed(p, format!("stopped: {e}")));
            }
            let write =
                |w: &mut dyn Write| write_sweep(w, &rows, n, fmt == SweepFormat::Json, job.units);
            match &out {
                Some(file) => file.write(write)?,
                None => stdout::write(write)?,
            }
            let failed = rows.iter().any(|r| matches!(r, Row::Failed(..)));
            match result {
                Err(e) => Err(e.into()),
                Ok(()) if failed => Err(CliError::Output(
                    "some pressures have no equilibrium (see the status column)".into(),
                )),
                Ok(()) => Ok(()),
            }
        }
    }
}
