//! `turgor trace`: follow a cell's equilibrium branch through folds in the moment or the
//! pressure (pseudo-arclength continuation, [`turgor::folds`]).

use crate::files::{stdout, OutputFile};
use crate::{
    output, progress_bar, state_inputs, CellArgs, CliError, ModelArgs, SolverArgs, SweepFormat,
};
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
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
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    solver: SolverArgs,
}

pub fn run_trace(args: TraceArgs) -> Result<(), CliError> {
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
    let start = match vary {
        Vary::Moment => load.moment / (cell.mean_stretching_modulus() * cell.lateral.length),
        Vary::Pressure => cell.pressure_hat(load.pressure),
    };
    if !(from..=to).contains(&start) {
        return Err(InputError::Config(format!(
            "the start's {} = {start} lies outside [--from, --to] = [{from}, {to}]",
            vary.name()
        ))
        .into());
    }
    let topts = TraceOptions {
        vary,
        direction: match args.direction {
            DirectionArg::Up => 1.0,
            DirectionArg::Down => -1.0,
        },
        range: (from, to),
        max_points: args.max_points,
        max_folds: args.max_folds,
        solve: opts,
    };
    let pb = progress_bar(args.max_points as u64, args.quiet);
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // Fails only if a handler is already installed (then that one is used).
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst));
    }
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
            match f.kind {
                turgor::folds::FoldKind::Maximum => "maximum",
                turgor::folds::FoldKind::Minimum => "minimum",
            },
            vary.name(),
            f.load_hat
        );
    }
    if let Some(n) = &t.stability_note {
        note!("note: {n}");
    }
    if stop.load(Ordering::SeqCst) {
        note!(
            "interrupted (Ctrl-C): the {} states traced are written",
            t.points.len()
        );
    } else if !t.complete {
        note!("warning: {}", t.stop);
    }
    let write = |w: &mut dyn std::io::Write| match args.format {
        SweepFormat::Csv => output::write_trace_csv(w, &t, mode),
        SweepFormat::Json => {
            serde_json::to_writer_pretty(&mut *w, &output::trace_json(&t, mode))?;
            writeln!(w)
        }
    };
    match &out {
        Some(file) => file.write(write)?,
        None => stdout::write(write)?,
    }
    if stop.load(Ordering::SeqCst) {
        return Err(CliError::Interrupted("interrupted (Ctrl-C)".into()));
    }
    Ok(())
}
