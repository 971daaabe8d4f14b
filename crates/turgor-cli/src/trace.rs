//! `turgor trace`: follow a cell's equilibrium branch through folds in the moment or the
//! pressure (pseudo-arclength continuation, [`turgor::folds`]), or, with `--cells N`, a
//! chain's in its end couple ([`turgor::chain::trace_couple`]).

use crate::chain::{chain_inputs, json_state, state_columns, state_header, ChainFlags, Units};
use crate::files::{stdout, OutputFile};
use crate::{
    output, progress_bar, state_inputs, CellArgs, CliError, ModelArgs, SolverArgs, SweepFormat,
};
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use turgor::chain::{trace_couple, ChainTrace};
use turgor::folds::{trace_with, Progress, TraceOptions, Vary, MAX_TRACE_POINTS};
use turgor::InputError;

#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum VaryArg {
    Moment,
    Pressure,
}

#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
pub enum DirectionArg {
    Up,
    Down,
}

#[derive(Args, Debug)]
pub struct TraceArgs {
    /// The load varied: the moment μ̂ (at the fixed --pressure) or the pressure 𝒫 (at the
    /// fixed --moment)
    #[arg(long, value_enum)]
    vary: VaryArg,
    #[command(flatten)]
    cell: CellArgs,
    /// Clamping angle Θ in [0, π/2]: radians or expressions such as pi/4, 45deg [default: pi/4]
    #[arg(long, conflicts_with = "config", allow_hyphen_values = true)]
    theta: Option<String>,
    /// Dimensionless pressure 𝒫 = pL/Y ≥ 0 of the start [default: 0.1]
    #[arg(long, conflicts_with = "config", allow_hyphen_values = true)]
    pressure: Option<f64>,
    /// Dimensionless moment μ̂ = μ/(Y𝒜L) of the start [default: 0]
    #[arg(long, conflicts_with = "config", allow_hyphen_values = true)]
    moment: Option<f64>,
    /// The trace stops when the varied load (dimensionless: μ̂ or 𝒫, also for config cells)
    /// falls below this [default: −1 for the moment, 0 for the pressure]
    #[arg(long, allow_hyphen_values = true)]
    from: Option<f64>,
    /// … or rises above this [default: 1]
    #[arg(long, allow_hyphen_values = true)]
    to: Option<f64>,
    /// The direction of the first step of the load
    #[arg(long, value_enum, default_value_t = DirectionArg::Up)]
    direction: DirectionArg,
    /// Largest number of states written (folds included), in [2, 100000]
    #[arg(long, default_value_t = 400)]
    max_points: usize,
    /// Stop after this many folds (with the state past the last one)
    #[arg(long)]
    max_folds: Option<usize>,
    /// Write to this file instead of standard output (written atomically)
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Output format
    #[arg(long, value_enum, default_value_t = SweepFormat::Csv)]
    format: SweepFormat,
    /// No progress bar
    #[arg(long)]
    quiet: bool,
    /// Trace a chain of N cells in [1, 10000] (docs/model.md §8) in its end couple μ̂ =
    /// M/(Y L_L) (--vary moment) at fixed pressures, as `turgor chain` builds it (--aspect,
    /// --bending, --theta, --pressure, --moment (the start's couple), --gravity,
    /// --shared-walls, --natural; --config: a chain or a cell repeated N times); chains use
    /// the consistent closure
    #[arg(long)]
    cells: Option<usize>,
    /// With --cells: shared walls double (two periodic half-walls back to back) or single
    /// [default: double]
    #[arg(long, value_name = "double|single", requires = "cells")]
    shared_walls: Option<String>,
    /// With --cells: dimensionless gravity 𝒢 = ρ_c g L²/Y ≥ 0 on the cells' contents
    /// [default: 0]
    #[arg(
        long,
        requires = "cells",
        conflicts_with = "config",
        allow_hyphen_values = true
    )]
    gravity: Option<f64>,
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    solver: SolverArgs,
}

/// The varied load and its range `[--from, --to]`, checked (with the budgets).
fn range(args: &TraceArgs) -> Result<(Vary, f64, f64), CliError> {
    let vary = match args.vary {
        VaryArg::Moment => Vary::Moment,
        VaryArg::Pressure => Vary::Pressure,
    };
    let from = args.from.unwrap_or(match vary {
        Vary::Moment => -1.0,
        Vary::Pressure => 0.0,
    });
    let to = args.to.unwrap_or(1.0);
    turgor::error::require_finite("--from", from)?;
    turgor::error::require_finite("--to", to)?;
    if from >= to {
        return Err(
            InputError::Config(format!("--from ({from}) must be below --to ({to})")).into(),
        );
    }
    if vary == Vary::Pressure && from < 0.0 {
        return Err(InputError::range("--from", from, "≥ 0 for --vary pressure").into());
    }
    if !(2..=MAX_TRACE_POINTS).contains(&args.max_points) {
        return Err(InputError::range(
            "--max-points",
            args.max_points as f64,
            format!("an integer in [2, {MAX_TRACE_POINTS}]"),
        )
        .into());
    }
    if args.max_folds == Some(0) {
        return Err(InputError::range("--max-folds", 0.0, "≥ 1").into());
    }
    Ok((vary, from, to))
}

/// The start's load must lie in the range.
fn check_start(vary: Vary, start: f64, from: f64, to: f64) -> Result<(), CliError> {
    if !(from..=to).contains(&start) {
        return Err(InputError::Config(format!(
            "the start's {} = {start} lies outside [--from, --to] = [{from}, {to}]",
            vary.name()
        ))
        .into());
    }
    Ok(())
}

/// Set when Ctrl-C is pressed.
fn interrupt_flag() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    // Fails only if a handler is already installed (then that one is used).
    let _ = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst));
    stop
}

fn fold_name(kind: turgor::folds::FoldKind) -> &'static str {
    match kind {
        turgor::folds::FoldKind::Maximum => "maximum",
        turgor::folds::FoldKind::Minimum => "minimum",
    }
}

/// Write the output and say how the trace ended.
fn finish(
    out: Option<&OutputFile>,
    stop: &AtomicBool,
    (points, complete, why): (usize, bool, &str),
    write: impl Fn(&mut dyn std::io::Write) -> std::io::Result<()>,
) -> Result<(), CliError> {
    if stop.load(Ordering::SeqCst) {
        note!("interrupted (Ctrl-C): the {points} states traced are written");
    } else if !complete {
        note!("warning: {why}");
    }
    match out {
        Some(file) => file.write(write)?,
        None => stdout::write(write)?,
    }
    if stop.load(Ordering::SeqCst) {
        return Err(CliError::Interrupted("interrupted (Ctrl-C)".into()));
    }
    Ok(())
}

/// The trace's options from the flags (`range` in the varied load's dimensionless units).
fn trace_options(
    args: &TraceArgs,
    vary: Vary,
    range: (f64, f64),
    solve: turgor::SolveOptions,
) -> TraceOptions {
    TraceOptions {
        vary,
        direction: match args.direction {
            DirectionArg::Up => 1.0,
            DirectionArg::Down => -1.0,
        },
        range,
        max_points: args.max_points,
        max_folds: args.max_folds,
        solve,
    }
}

pub fn run_trace(args: TraceArgs) -> Result<(), CliError> {
    if args.cells.is_some() {
        return run_chain_trace(args);
    }
    let mut opts = args.solver.options()?;
    let out = args
        .out
        .as_deref()
        .map(|p| OutputFile::new("--out", p))
        .transpose()?;
    let (cell, load, mode) = state_inputs(
        &args.cell,
        args.theta.as_deref(),
        args.pressure,
        args.moment,
        &args.model,
        &mut opts,
    )?;
    let (vary, from, to) = range(&args)?;
    let start = match vary {
        Vary::Moment => load.moment / (cell.mean_stretching_modulus() * cell.lateral.length),
        Vary::Pressure => cell.pressure_hat(load.pressure),
    };
    check_start(vary, start, from, to)?;
    let topts = trace_options(&args, vary, (from, to), opts);
    let pb = progress_bar(args.max_points as u64, args.quiet);
    let stop = interrupt_flag();
    // Ctrl-C is noticed in both phases: the continuation, then each point's outputs.
    let t = trace_with(&cell, &load, &topts, |p| {
        if stop.load(Ordering::SeqCst) {
            return Err(turgor::Error::Stopped("interrupted (Ctrl-C)".into()));
        }
        match p {
            Progress::Point { load_hat, .. } => {
                pb.inc(1);
                pb.set_message(format!("{load_hat:.4e}"));
            }
            Progress::Evaluated { index, total } => {
                if index == 0 {
                    pb.set_length(total as u64);
                    pb.set_position(0);
                }
                pb.inc(1);
                pb.set_message("outputs and error estimates");
            }
        }
        Ok(())
    })?;
    pb.finish_and_clear();
    for f in &t.folds {
        let what = if f.past_contact() {
            " (past wall contact: the model's fold, not the cell's)"
        } else {
            ""
        };
        note!(
            "fold ({}) at {} = {:.10e}{what}",
            fold_name(f.kind),
            vary.name(),
            f.load_hat
        );
    }
    if let Some(n) = &t.stability_note {
        note!("note: {n}");
    }
    let write = |w: &mut dyn std::io::Write| match args.format {
        SweepFormat::Csv => output::write_trace_csv(w, &t, mode),
        SweepFormat::Json => {
            serde_json::to_writer_pretty(&mut *w, &output::trace_json(&t, mode))?;
            writeln!(w)
        }
    };
    finish(
        out.as_ref(),
        &stop,
        (t.points.len(), t.complete, &t.stop),
        write,
    )
}

/// `turgor trace --cells N`: a chain's branch in its end couple.
fn run_chain_trace(args: TraceArgs) -> Result<(), CliError> {
    let mut opts = args.solver.options()?;
    if opts.order == turgor::solve::Order::Sixth {
        return Err(InputError::Config(
            "--order 6: chain traces are solved at 4th order (Lobatto IIIA) only; use --order 4 or \
             auto"
                .into(),
        )
        .into());
    }
    if args.vary != VaryArg::Moment {
        return Err(InputError::Config(
            "--cells: a chain is traced in its end couple only (--vary moment)".into(),
        )
        .into());
    }
    if let Some(c) = args.model.closure.as_deref() {
        if !c.trim().eq_ignore_ascii_case("consistent") {
            return Err(InputError::Config(format!(
                "--closure {c}: chains use the consistent closure (every wall in force and \
                 moment equilibrium)"
            ))
            .into());
        }
    }
    let out = args
        .out
        .as_deref()
        .map(|p| OutputFile::new("--out", p))
        .transpose()?;
    let (chain, load, units, _) = chain_inputs(&ChainFlags {
        cells: args.cells,
        aspect: args.cell.aspect,
        bending: args.cell.bending,
        theta: args.theta.as_deref(),
        pressure: args.pressure,
        moment: args.moment,
        gravity: args.gravity,
        shared_walls: args.shared_walls.as_deref(),
        natural: args.model.natural.as_deref(),
        config: args.cell.config.as_deref(),
    })?;
    opts.variant = turgor::Variant::consistent(chain.cells[0].natural);
    let (vary, from, to) = range(&args)?;
    let start = load.couple / (chain.mean_stretching_modulus() * chain.lateral_length());
    check_start(vary, start, from, to)?;
    let topts = trace_options(&args, vary, (from, to), opts);
    let pb = progress_bar(args.max_points as u64, args.quiet);
    let stop = interrupt_flag();
    let t = trace_couple(&chain, &load, &topts, |_, couple_hat| {
        if stop.load(Ordering::SeqCst) {
            return Err(turgor::Error::Stopped("interrupted (Ctrl-C)".into()));
        }
        pb.inc(1);
        pb.set_message(format!("{couple_hat:.4e}"));
        Ok(())
    })?;
    pb.finish_and_clear();
    for f in &t.folds {
        note!(
            "fold ({}) at the end couple μ̂ = {:.10e}",
            fold_name(f.kind),
            f.couple_hat
        );
    }
    if let Some(n) = &t.stability_note {
        note!("note: {n}");
    }
    let n = chain.len();
    let write = |w: &mut dyn std::io::Write| match args.format {
        SweepFormat::Csv => write_chain_trace_csv(w, &t, n),
        SweepFormat::Json => {
            serde_json::to_writer_pretty(&mut *w, &chain_trace_json(&t, n, units))?;
            writeln!(w)
        }
    };
    finish(
        out.as_ref(),
        &stop,
        (t.points.len(), t.complete, &t.stop),
        write,
    )
}

/// `max`, `min` or empty.
fn fold_text(fold: Option<turgor::folds::FoldKind>) -> &'static str {
    match fold {
        Some(turgor::folds::FoldKind::Maximum) => "max",
        Some(turgor::folds::FoldKind::Minimum) => "min",
        None => "",
    }
}

/// CSV of a chain's trace: `moment` (the end couple μ̂ = M/(Y L_L), as the cell's trace), the columns of a
/// `turgor chain` sweep's states, `arclength`, `fold`, `unstable_directions`, `warnings`.
fn write_chain_trace_csv(
    w: &mut dyn std::io::Write,
    t: &ChainTrace,
    n: usize,
) -> std::io::Result<()> {
    let mut wr = csv::Writer::from_writer(w);
    let mut header = vec!["moment".to_string()];
    header.extend(state_header(n));
    header.extend(["arclength", "fold", "unstable_directions", "warnings"].map(String::from));
    wr.write_record(&header).map_err(output::csv_io)?;
    for p in &t.points {
        let mut rec = vec![format!("{:e}", p.couple_hat)];
        rec.extend(state_columns(&p.equilibrium));
        rec.push(format!("{:e}", p.arclength));
        rec.push(fold_text(p.fold).into());
        rec.push(
            p.unstable_directions
                .map_or(String::new(), |c| c.to_string()),
        );
        rec.push(p.equilibrium.warnings.join("; "));
        wr.write_record(rec).map_err(output::csv_io)?;
    }
    wr.flush()
}

/// JSON of a chain's trace: `vary` ("moment"), `cells`, `points` (each the `turgor chain`
/// state's keys with `moment` (μ̂), `arclength`, `fold`, `unstable_directions`), `folds`
/// (`load_hat`: μ̂ at the fold, `point`, `kind`, `warnings`), `stop`, `complete`, `stability_note`.
fn chain_trace_json(t: &ChainTrace, n: usize, units: Units) -> serde_json::Value {
    let points: Vec<serde_json::Value> = t
        .points
        .iter()
        .map(|p| {
            let mut v = json_state(&p.equilibrium, units);
            v["moment"] = p.couple_hat.into();
            v["arclength"] = p.arclength.into();
            v["fold"] = p
                .fold
                .map_or(serde_json::Value::Null, |k| fold_text(Some(k)).into());
            v["unstable_directions"] = p
                .unstable_directions
                .map_or(serde_json::Value::Null, Into::into);
            v
        })
        .collect();
    let folds: Vec<serde_json::Value> = t
        .folds
        .iter()
        .map(|f| {
            serde_json::json!({
                "load_hat": f.couple_hat,
                "point": f.point,
                "kind": fold_text(Some(f.kind)),
                "warnings": f.warnings,
            })
        })
        .collect();
    serde_json::json!({
        "vary": "moment",
        "cells": n,
        "points": points,
        "folds": folds,
        "stop": t.stop,
        "complete": t.complete,
        "stability_note": t.stability_note,
    })
}
