//! `turgor`: the command line of the turgor toolkit.
//!
//! Exit codes: 0 success (also when the reader of standard output closed it early), 1 no
//! convergence (or an output that could not be written), 2 bad input (including
//! command-line usage errors and output paths that cannot be written), 130 interrupted.

/// A line on standard error; a failing standard error is ignored (there is nowhere else to
/// report it), never a panic.
macro_rules! note {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($t)*);
    }};
}

mod apps;
mod chain;
mod chain_studies;
mod closures;
mod figures;
mod files;
mod fold_studies;
mod output;
mod report;
mod serve;
mod trace;

use clap::{Args, Parser, Subcommand, ValueEnum};
use files::{stdout, OutputDir, OutputFile};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use output::SweepRow;
use rayon::prelude::*;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use thiserror::Error;
use turgor::config::{load_config, ModelChoice, SweepRange};
use turgor::units::parse_angle;
use turgor::{solve, sweep_pressure_rows, Cell, InputError, Load, Order, SolveOptions, Variant};

#[derive(Parser, Debug)]
#[command(
    name = "turgor",
    version,
    about = "Mechanics of pressurized cellular sheets: the 2D pressurized cell of Chandler et al.",
    long_about = "Solve the pressurized cell of \"Mechanics of pressurized cellular sheets\": the \
                  symmetric cell in dimensionless form (--aspect, --bending, --theta, --pressure) or a \
                  general cell in physical units (--config FILE.toml)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Solve one equilibrium and print its outputs.
    Solve(SolveArgs),
    /// Follow a branch through its folds (pseudo-arclength) in the moment or the pressure: CSV/JSON rows with folds and stability.
    Trace(trace::TraceArgs),
    /// Solve over a log-spaced pressure range (one continuation path per Θ) and write CSV.
    Sweep(SweepArgs),
    /// Recompute and draw the paper's figures (SVG and PNG): Figs. 2, 3, 5, the actuator, outlines.
    Figures(FiguresArgs),
    /// The figures plus one self-contained HTML page comparing turgor with the paper's numbers.
    Report(FiguresArgs),
    /// Size limits of monolayer leaves (§IV.B, appendix B) for a species table; Figs. 7 and 9.
    Leaf(apps::LeafArgs),
    /// The plant cell of §IV.A: R_len and R_vol against the paper's and the FEM values.
    PlantCell(SolverArgs),
    /// The 3D-printed actuator of §V: κ_eff against Δp; fit the Young's modulus to data.
    Actuator(apps::ActuatorArgs),
    /// Design a gripper cell: curvature κ₀ when flaccid, flat at a pressure (search over R_Θ, R_L).
    Design(apps::DesignArgs),
    /// A chain of N cells (end walls, shared walls, gravity, end couple): one state or a sweep.
    Chain(chain::ChainArgs),
    /// The interactive explorer: a local web page (sliders, the cell to scale, curves against 𝒫).
    Serve(serve::ServeArgs),
}

#[derive(Args, Debug)]
struct FiguresArgs {
    /// Output directory [default: figures/ for `figures`, report/ for `report`]
    #[arg(long)]
    out: Option<PathBuf>,
    /// Young's moduli of the actuator's elastomer (comma-separated, with units) [default: 0.5,0.75,1,1.5 MPa]
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    moduli: Vec<String>,
    #[command(flatten)]
    solver: SolverArgs,
}

/// The cell: symmetric dimensionless parameters, or a config file.
#[derive(Args, Debug)]
struct CellArgs {
    /// Aspect ratio 𝒜 = L_L/L of the symmetric cell (> 0) [default: 0.5]
    #[arg(long, conflicts_with = "config", allow_hyphen_values = true)]
    aspect: Option<f64>,
    /// Bending parameter ℬ = B/(Y L²) = h²/(12 L²) of the symmetric cell, in (0, 1] [default: 1e-4]
    #[arg(long, conflicts_with = "config", allow_hyphen_values = true)]
    bending: Option<f64>,
    /// A general cell in physical units (TOML: [top], [bottom], [lateral], [load], optional [sweep])
    #[arg(long, value_name = "FILE.toml")]
    config: Option<PathBuf>,
}

/// Solver settings.
#[derive(Args, Debug)]
pub struct SolverArgs {
    /// RMS relative residual target of the collocation solution, in [1e-13, 1e-2] (below
    /// about 1e-10 the node budget may not suffice)
    #[arg(long, default_value_t = SolveOptions::default().tol, allow_hyphen_values = true)]
    tol: f64,
    /// Node budget of the adaptive mesh, in [100, 1e7]
    #[arg(long, default_value_t = SolveOptions::default().max_nodes)]
    max_nodes: usize,
    /// Target of the reported error estimate, in [1e-14, 1]: the mesh is bisected until it is
    /// met (below 1e-14 double-precision round-off dominates).
    /// `--error-tol 3e-7` (the benchmarks' setting matched to scipy's accuracy) is 1.5–2×
    /// faster, with errors still below 3e-7
    #[arg(long, default_value_t = SolveOptions::default().error_tol, allow_hyphen_values = true)]
    error_tol: f64,
    /// Order of the discretization of the reported values: 6 (MIRK6) or 4 (Lobatto IIIA, the
    /// continuation's); auto: for cells 6 when --error-tol is below 3e-8, for chains always 6
    /// (chain traces are 4th order)
    #[arg(long, value_enum, default_value_t = OrderArg::Auto)]
    order: OrderArg,
}

/// The model solved (docs/model.md §3). The flags override a config's `[model]` table, key
/// by key.
#[derive(Args, Debug, Clone, Default)]
pub struct ModelArgs {
    /// Closing relations (docs/model.md §3): paper (the paper's: the clamp moments are left out
    /// of the lateral wall's moment balance) or consistent (every wall in force and moment
    /// equilibrium: a model with an energy, Maxwell reciprocity holds). Overrides the config's
    /// [model] closure [default: paper]
    #[arg(long, value_name = "paper|consistent", allow_hyphen_values = true)]
    closure: Option<String>,
    /// Natural curvature of the surface walls for --closure consistent: flaccid (stress-free in
    /// the flaccid cell's arcs) or straight. Has no effect with --closure paper. Overrides the
    /// config's [model] natural [default: flaccid]
    #[arg(long, value_name = "flaccid|straight", allow_hyphen_values = true)]
    natural: Option<String>,
}

impl ModelArgs {
    /// The model variant: these flags over `config` (a config's `[model]` table, or
    /// [`ModelChoice::default`]), then the defaults. Unknown names are errors naming the flag
    /// and the valid values.
    pub fn variant(&self, config: ModelChoice) -> Result<Variant, InputError> {
        let flags = ModelChoice::parse(
            self.closure.as_deref(),
            self.natural.as_deref(),
            ["--closure", "--natural"],
        )?;
        Ok(flags.or(config).variant())
    }
}

#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
enum OrderArg {
    Auto,
    #[value(name = "4")]
    Four,
    #[value(name = "6")]
    Six,
}

impl SolverArgs {
    /// The solver options, checked; errors name the flags (`--tol`, not `tol`).
    pub fn options(&self) -> Result<SolveOptions, InputError> {
        let opts = self.unchecked();
        if !(MIN_NODES..=MAX_NODES).contains(&opts.max_nodes) {
            return Err(InputError::range(
                "--max-nodes",
                opts.max_nodes as f64,
                format!("an integer in [{MIN_NODES}, {MAX_NODES}]"),
            ));
        }
        opts.validate().map_err(|e| match e {
            InputError::OutOfRange {
                parameter,
                value,
                range,
            } => InputError::OutOfRange {
                parameter: format!("--{}", parameter.replace('_', "-")),
                value,
                range,
            },
            other => other,
        })?;
        Ok(opts)
    }

    fn unchecked(&self) -> SolveOptions {
        SolveOptions {
            tol: self.tol,
            max_nodes: self.max_nodes,
            error_tol: self.error_tol,
            order: match self.order {
                OrderArg::Auto => Order::Auto,
                OrderArg::Four => Order::Fourth,
                OrderArg::Six => Order::Sixth,
            },
            ..SolveOptions::default()
        }
    }
}

/// Bounds of `--max-nodes`: the continuation starts on 21 nodes and the error estimate
/// bisects the mesh, so fewer than 100 nodes cannot resolve even the flaccid cell.
const MIN_NODES: usize = 100;
const MAX_NODES: usize = 10_000_000;

/// Largest `--threads`.
const MAX_THREADS: usize = 256;
/// Largest number of `--theta` values of one sweep.
const MAX_THETAS: usize = 100;

#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
enum SolveFormat {
    Table,
    Json,
}

#[derive(Clone, Copy, Debug, ValueEnum, PartialEq, Eq)]
enum SweepFormat {
    Csv,
    Json,
}

#[derive(Args, Debug)]
struct SolveArgs {
    #[command(flatten)]
    cell: CellArgs,
    /// Clamping angle Θ in [0, π/2]: radians or expressions such as pi/4, 3pi/8, 45deg [default: pi/4]
    #[arg(long, conflicts_with = "config", allow_hyphen_values = true)]
    theta: Option<String>,
    /// Dimensionless pressure 𝒫 = pL/Y ≥ 0 [default: 0.1]
    #[arg(long, conflicts_with = "config", allow_hyphen_values = true)]
    pressure: Option<f64>,
    /// Dimensionless applied moment μ̂ = μ/(Y𝒜L) [default: 0]
    #[arg(long, conflicts_with = "config", allow_hyphen_values = true)]
    moment: Option<f64>,
    /// Output format
    #[arg(long, value_enum, default_value_t = SolveFormat::Table)]
    format: SolveFormat,
    /// Write the wall profiles (CSV) to this file
    #[arg(long, value_name = "FILE.csv")]
    shape: Option<PathBuf>,
    /// Also find the fold moment at this pressure: μ̂ at the first fold of the branch from
    /// μ = 0 towards positive μ (pseudo-arclength continuation), the largest moment the cell
    /// carries on its natural branch; searched up to μ̂ = 1 (JSON key fold_moment_hat, absent
    /// if there is no fold up to there, with fold_moment_note saying why)
    #[arg(long)]
    fold_moment: bool,
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    solver: SolverArgs,
}

/// Θ values of the paper's Figs. 2–3.
const FIGURE_THETAS: [&str; 5] = ["pi/2", "3pi/8", "pi/4", "pi/8", "0"];

#[derive(Args, Debug)]
struct SweepArgs {
    #[command(flatten)]
    cell: CellArgs,
    /// Clamping angles Θ (repeat or comma-separate) [default: pi/2,3pi/8,pi/4,pi/8,0]
    #[arg(
        long,
        value_delimiter = ',',
        conflicts_with = "config",
        allow_hyphen_values = true
    )]
    theta: Vec<String>,
    /// Smallest non-zero dimensionless pressure 𝒫 (> 0) [default: 1e-6]
    #[arg(long, conflicts_with = "config", allow_hyphen_values = true)]
    pressure_min: Option<f64>,
    /// Largest dimensionless pressure 𝒫 [default: 1]
    #[arg(long, conflicts_with = "config", allow_hyphen_values = true)]
    pressure_max: Option<f64>,
    /// Number of log-spaced pressures [default: 61]
    #[arg(long, conflicts_with = "config", allow_hyphen_values = true)]
    points: Option<i64>,
    /// Also solve the flaccid state 𝒫 = 0
    #[arg(long, conflicts_with = "config")]
    include_zero: bool,
    /// Dimensionless applied moment μ̂ = μ/(Y𝒜L) [default: 0]
    #[arg(long, conflicts_with = "config", allow_hyphen_values = true)]
    moment: Option<f64>,
    /// Write to this file instead of standard output (written atomically)
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Output format
    #[arg(long, value_enum, default_value_t = SweepFormat::Csv)]
    format: SweepFormat,
    /// No progress bar
    #[arg(long)]
    quiet: bool,
    /// Worker threads for the Θ paths, in [1, 256] (default: all cores; never more than
    /// the number of Θ paths)
    #[arg(long)]
    threads: Option<usize>,
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    solver: SolverArgs,
}

/// A failed command, with its exit code.
#[derive(Debug, Error)]
pub enum CliError {
    #[error(transparent)]
    Input(#[from] InputError),
    #[error(transparent)]
    Convergence(#[from] turgor::ConvergenceError),
    #[error("{0}")]
    Output(String),
    #[error("{0}")]
    Interrupted(String),
    /// An output path that cannot be written, found before any work (exit 2).
    #[error("{0}")]
    OutputPath(String),
    /// The reader closed standard output: the command ends quietly (exit 0).
    #[error("standard output closed")]
    Closed,
}

impl From<turgor::Error> for CliError {
    fn from(e: turgor::Error) -> Self {
        match e {
            turgor::Error::Input(i) => CliError::Input(i),
            turgor::Error::Convergence(c) => CliError::Convergence(c),
            turgor::Error::Stopped(s) => CliError::Interrupted(s),
        }
    }
}

impl CliError {
    fn code(&self) -> u8 {
        match self {
            CliError::Closed => 0,
            CliError::Input(_) | CliError::OutputPath(_) => 2,
            CliError::Convergence(_) | CliError::Output(_) => 1,
            CliError::Interrupted(_) => 130,
        }
    }
}

/// Whether the cell came from the symmetric dimensionless flags or a config file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mode {
    /// Symmetric cell in dimensionless form: outputs are dimensionless.
    Symmetric { aspect: f64, bending: f64 },
    /// Config-file cell: dimensional outputs too.
    Physical,
}

fn symmetric_params(cell: &CellArgs) -> (f64, f64) {
    (cell.aspect.unwrap_or(0.5), cell.bending.unwrap_or(1e-4))
}

/// The cell and load of `solve` and `trace`: a config file, or the symmetric dimensionless
/// flags (`--aspect --bending --theta --pressure --moment`); sets `opts.variant` from the
/// model flags over the config's `[model]`.
fn state_inputs(
    cell: &CellArgs,
    theta: Option<&str>,
    pressure: Option<f64>,
    moment: Option<f64>,
    model: &ModelArgs,
    opts: &mut SolveOptions,
) -> Result<(Cell, Load, Mode), CliError> {
    Ok(match &cell.config {
        Some(path) => {
            let cfg = load_config(path)?;
            opts.variant = model.variant(cfg.model)?;
            (cfg.cell, cfg.load, Mode::Physical)
        }
        None => {
            opts.variant = model.variant(ModelChoice::default())?;
            let (aspect, bending) = symmetric_params(cell);
            let theta = parse_angle("--theta", theta.unwrap_or("pi/4"))?;
            let cell = symmetric_cell(aspect, bending, theta)?;
            let pressure = pressure.unwrap_or(0.1);
            let moment = moment.unwrap_or(0.0);
            turgor::error::require_non_negative("--pressure", pressure)?;
            turgor::error::require_finite("--moment", moment)?;
            // μ = μ̂ Y 𝒜 L with Y = L = 1.
            (
                cell,
                Load {
                    pressure,
                    moment: moment * aspect,
                },
                Mode::Symmetric { aspect, bending },
            )
        }
    })
}

fn run_solve(args: SolveArgs) -> Result<(), CliError> {
    let mut opts = args.solver.options()?;
    let (cell, load, mode) = state_inputs(
        &args.cell,
        args.theta.as_deref(),
        args.pressure,
        args.moment,
        &args.model,
        &mut opts,
    )?;
    let shape = args
        .shape
        .as_deref()
        .map(|p| OutputFile::new("--shape", p))
        .transpose()?;
    let eq = solve(&cell, &load, &opts)?;
    let fold = args
        .fold_moment
        .then(|| turgor::folds::fold_moment(&cell, load.pressure, &opts))
        .transpose()?;
    warn_unmet_target(eq.error_estimate, 1, &opts);
    if args.format == SolveFormat::Json {
        for w in eq.warnings() {
            note!("warning: {w}");
        }
    }
    if let Some(file) = &shape {
        file.write(|w| output::write_shape(w, &eq.shape()))?;
    }
    let text = match args.format {
        SolveFormat::Table => {
            let mut t = output::table(&eq, mode, opts.variant);
            if let Some(f) = &fold {
                t.push_str(&output::fold_moment_lines(f));
            }
            t
        }
        SolveFormat::Json => {
            let mut v = output::json_object(&eq, mode);
            if let Some(f) = &fold {
                output::add_fold_moment(&mut v, f);
            }
            v.to_string() + "\n"
        }
    };
    stdout::print(&text)
}

/// Say when the error estimate of `count` states (the worst is `worst`) is above the target
/// (the node budget was reached first, or round-off dominates).
fn warn_unmet_target(worst: f64, count: usize, opts: &SolveOptions) {
    if worst > opts.error_tol && count > 0 {
        note!(
            "warning: error estimate {worst:.2e} above --error-tol {:e} in {count} state(s): the node budget (--max-nodes {}) or double-precision round-off limits the accuracy",
            opts.error_tol,
            opts.max_nodes
        );
    }
}

fn symmetric_cell(aspect: f64, bending: f64, theta: f64) -> Result<Cell, InputError> {
    Cell::symmetric(aspect, bending, theta).map_err(|e| match e {
        InputError::OutOfRange {
            parameter,
            value,
            range,
        } => InputError::OutOfRange {
            parameter: format!("--{parameter}"),
            value,
            range,
        },
        other => other,
    })
}

fn progress_bar(total: u64, quiet: bool) -> ProgressBar {
    let visible = !quiet && std::io::stderr().is_terminal() && std::env::var_os("CI").is_none();
    if !visible {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {pos}/{len} states  {elapsed} (eta {eta})  {msg}")
    {
        pb.set_style(style);
    }
    pb
}

fn run_sweep(args: SweepArgs) -> Result<(), CliError> {
    let mut opts = args.solver.options()?;
    let out = args
        .out
        .as_deref()
        .map(|p| OutputFile::new("--out", p))
        .transpose()?;
    // (label Θ, cell, pressures in Pa, moment in N)
    let (jobs, mode): (Vec<(f64, Cell)>, Mode);
    let pressures: Vec<f64>;
    let moment: f64;
    match &args.cell.config {
        Some(path) => {
            let cfg = load_config(path)?;
            let range = cfg.sweep.ok_or_else(|| {
                InputError::Config(format!(
                    "{}: `turgor sweep` needs a [sweep] table (p_min, p_max, points)",
                    path.display()
                ))
            })?;
            opts.variant = args.model.variant(cfg.model)?;
            jobs = vec![(cfg.cell.top.clamp_angle, cfg.cell)];
            pressures = range.pressures();
            moment = cfg.load.moment;
            mode = Mode::Physical;
        }
        None => {
            opts.variant = args.model.variant(ModelChoice::default())?;
            let (aspect, bending) = symmetric_params(&args.cell);
            let thetas: Vec<String> = if args.theta.is_empty() {
                FIGURE_THETAS.iter().map(|s| s.to_string()).collect()
            } else {
                args.theta.clone()
            };
            if thetas.len() > MAX_THETAS {
                return Err(InputError::range(
                    "--theta",
                    thetas.len() as f64,
                    format!("at most {MAX_THETAS} angles (values given)"),
                )
                .into());
            }
            let mut js = Vec::with_capacity(thetas.len());
            for t in &thetas {
                let theta = parse_angle("--theta", t)?;
                js.push((theta, symmetric_cell(aspect, bending, theta)?));
            }
            jobs = js;
            let range = SweepRange::new(
                args.pressure_min.unwrap_or(1e-6),
                args.pressure_max.unwrap_or(1.0),
                args.points.unwrap_or(61),
                args.include_zero,
                ["--pressure-min", "--pressure-max", "--points"],
            )?;
            pressures = range.pressures();
            let mu_hat = args.moment.unwrap_or(0.0);
            turgor::error::require_finite("--moment", mu_hat)?;
            moment = mu_hat * aspect;
            mode = Mode::Symmetric { aspect, bending };
        }
    }
    if let Some(t) = args.threads {
        if !(1..=MAX_THREADS).contains(&t) {
            return Err(InputError::range(
                "--threads",
                t as f64,
                format!("an integer in [1, {MAX_THREADS}]"),
            )
            .into());
        }
    }
    // No more workers than paths (each path is sequential).
    let threads = args
        .threads
        .unwrap_or_else(rayon::current_num_threads)
        .min(jobs.len())
        .max(1);
    // Only fails if a global pool already exists, which is then used as it is.
    let _ = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build_global();
    let pb = progress_bar((jobs.len() * pressures.len()) as u64, args.quiet);
    // Ctrl-C stops every path at its next state; the rows done are still written.
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    {
        let stop = stop.clone();
        // Fails only if a handler is already installed (then that one is used).
        let _ = ctrlc::set_handler(move || stop.store(true, std::sync::atomic::Ordering::SeqCst));
    }
    // One continuation path per Θ, in parallel across paths (each path is sequential). A path
    // that fails keeps the rows it finished.
    let per_job: Vec<(Vec<SweepRow>, Option<turgor::Error>)> = jobs
        .par_iter()
        .map(|(theta, cell)| {
            let mut rows = Vec::with_capacity(pressures.len());
            let mut next = 0usize;
            // A state whose moment lies beyond its branch's fold is a row without an
            // equilibrium; the path goes on to the next pressure.
            let mut row_error = None;
            let result = sweep_pressure_rows(cell, &pressures, moment, &opts, |row| {
                if stop.load(std::sync::atomic::Ordering::SeqCst) {
                    return Err(turgor::Error::Stopped("interrupted (Ctrl-C)".into()));
                }
                match row {
                    Ok(eq) => rows.push(SweepRow::done(eq)),
                    Err(e) => {
                        rows.push(SweepRow::Stopped {
                            theta: *theta,
                            pressure: cell.pressure_hat(pressures[next]),
                            message: format!("no equilibrium: {e}"),
                        });
                        row_error.get_or_insert(e);
                    }
                }
                next += 1;
                pb.inc(1);
                Ok(())
            });
            let err = result.err();
            if let Some(e) = &err {
                let pressure = pressures
                    .get(next)
                    .map(|&p| cell.pressure_hat(p))
                    .unwrap_or(f64::NAN);
                rows.push(SweepRow::Stopped {
                    theta: *theta,
                    pressure,
                    message: format!("stopped: {e}"),
                });
            }
            (rows, err.or(row_error))
        })
        .collect();
    pb.finish_and_clear();
    let mut rows: Vec<SweepRow> = Vec::with_capacity(jobs.len() * pressures.len());
    let mut first_error = None;
    for (r, e) in per_job {
        rows.extend(r);
        if first_error.is_none() {
            first_error = e;
        }
    }
    // Bad input is found before any state is solved: then there is nothing to write.
    if let Some(turgor::Error::Input(e)) = first_error {
        return Err(e.into());
    }
    report_warnings(&rows);
    let (unmet, worst) = rows.iter().fold((0, 0.0f64), |(n, w), r| match r {
        SweepRow::Done(eq, _) if eq.error_estimate > opts.error_tol => {
            (n + 1, w.max(eq.error_estimate))
        }
        _ => (n, w),
    });
    warn_unmet_target(worst, unmet, &opts);
    let write = |w: &mut dyn std::io::Write| match args.format {
        SweepFormat::Csv => output::write_csv(w, &rows, mode),
        SweepFormat::Json => output::write_json_rows(w, &rows, mode),
    };
    match &out {
        Some(file) => file.write(write)?,
        None => stdout::write(write)?,
    }
    match first_error {
        None => Ok(()),
        Some(e) => {
            let done = rows
                .iter()
                .filter(|r| matches!(r, SweepRow::Done(..)))
                .count();
            note!(
                "{done} of {} states were solved and written; the others are marked in the status column",
                jobs.len() * pressures.len()
            );
            Err(e.into())
        }
    }
}

/// Summarise the validity warnings of a sweep on standard error (one line per kind).
fn report_warnings(rows: &[SweepRow]) {
    let mut strain = (0usize, f64::NAN, f64::NAN);
    let mut crossing = (0usize, f64::NAN, f64::NAN);
    for r in rows {
        if let SweepRow::Done(eq, warnings) = r {
            for w in warnings {
                let slot = match w {
                    turgor::validity::Warning::LargeStrain { .. } => &mut strain,
                    _ => &mut crossing,
                };
                if slot.0 == 0 {
                    slot.1 = eq.cell.top.clamp_angle;
                    slot.2 = eq.pressure_hat;
                }
                slot.0 += 1;
            }
        }
    }
    if strain.0 > 0 {
        note!(
            "warning: ε_max > {} in {} states (first at Θ = {:.4}, 𝒫 = {:.3e}): Hooke's law is doubtful there (see the warnings column)",
            turgor::validity::STRAIN_WARNING,
            strain.0,
            strain.1,
            strain.2
        );
    }
    if crossing.0 > 0 {
        note!(
            "warning: walls cross in {} states (first at Θ = {:.4}, 𝒫 = {:.3e}): not physical",
            crossing.0,
            crossing.1,
            crossing.2
        );
    }
}

fn actuator_moduli(text: &[String]) -> Result<Vec<f64>, InputError> {
    if text.is_empty() {
        return Ok(turgor::paper::AGILUS30_MODULI.to_vec());
    }
    text.iter()
        .map(|t| {
            let v = turgor::units::parse_quantity("--moduli", t, turgor::units::Kind::Pressure)?;
            turgor::error::require_positive("--moduli", v)
        })
        .collect()
}

fn run_figures(args: FiguresArgs, report: bool) -> Result<(), CliError> {
    let opts = args.solver.options()?;
    let moduli = actuator_moduli(&args.moduli)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(if report { "report" } else { "figures" }));
    let mut names = figures::file_names();
    if report {
        names.push("index.html".into());
    }
    let dir = OutputDir::new("--out", &out, &names)?;
    let start = std::time::Instant::now();
    let data = figures::compute(&moduli, &opts)?;
    let mut files = figures::draw_all(&dir, &data)?;
    if report {
        files.push(report::write_report(&dir, &data, &opts)?);
    }
    let mut text = String::new();
    for f in &files {
        text.push_str(&format!("{}\n", f.display()));
    }
    stdout::print(&text)?;
    note!(
        "{} files in {:.2} s",
        files.len(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

fn main() -> ExitCode {
    stdout::init();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Solve(a) => run_solve(a),
        Command::Trace(a) => trace::run_trace(a),
        Command::Sweep(a) => run_sweep(a),
        Command::Figures(a) => run_figures(a, false),
        Command::Report(a) => run_figures(a, true),
        Command::Leaf(a) => apps::run_leaf(a),
        Command::PlantCell(a) => apps::run_plant_cell(a),
        Command::Actuator(a) => apps::run_actuator(a),
        Command::Design(a) => apps::run_design(a),
        Command::Chain(a) => chain::run_chain(a),
        Command::Serve(a) => serve::run(a),
    };
    match result {
        Ok(()) | Err(CliError::Closed) => ExitCode::SUCCESS,
        Err(e) => {
            note!("error: {e}");
            ExitCode::from(e.code())
        }
    }
}
