//! The application commands of paper §IV–V: `leaf`, `plant-cell`, `actuator`, `design`.
//! The computations are the library's (`turgor::leaf`, `turgor::actuator`, `turgor::design`);
//! this module parses arguments, prints tables and draws the plots.

use crate::figures::{names_of, register_font, render_png_svg};
use crate::files::{stdout, OutputDir, OutputFile};
use crate::output::csv_io;
use crate::{CliError, ModelArgs, SolverArgs};
use clap::Args;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::PathBuf;
use turgor::actuator::{curvature_curve, fit_modulus, parse_curvature_data};
use turgor::config::ModelChoice;
use turgor::design::{design, DesignSpace, DesignTarget};
use turgor::leaf::{parse_species, LeafAssumptions, SizeLimits, Species, ILLUSTRATIVE_SPECIES};
use turgor::units::{parse_angle, parse_quantity, Kind};
use turgor::{paper, solve, Closure, InputError, Load, SolveOptions, Variant};

/// A line into a `String` (infallible).
macro_rules! outln {
    ($s:expr, $($t:tt)*) => {{
        use std::fmt::Write as _;
        let _ = writeln!($s, $($t)*);
    }};
}

/// The solver options and the model of an application's flags (`--closure`, `--natural`).
fn options(solver: &SolverArgs, model: &ModelArgs) -> Result<SolveOptions, InputError> {
    Ok(SolveOptions {
        variant: model.variant(ModelChoice::default())?,
        ..solver.options()?
    })
}

/// `", closure consistent, natural …"` for a model other than the paper's, for headers (the
/// paper's model, the default, adds nothing: its outputs are the reference).
fn model_note(variant: Variant) -> String {
    match variant.closure {
        Closure::Paper => String::new(),
        Closure::Consistent => format!(", closure consistent, natural {}", variant.natural),
    }
}

/// Drawing errors as text.
fn t<T, E: std::fmt::Display>(r: Result<T, E>) -> Result<T, String> {
    r.map_err(|e| e.to_string())
}

fn pressure(name: &str, text: &str) -> Result<f64, InputError> {
    let v = parse_quantity(name, text, Kind::Pressure)?;
    turgor::error::require_non_negative(name, v)
}

#[derive(Args, Debug)]
pub struct LeafArgs {
    /// Species table (CSV; see examples/moss-species.csv) [default: the shipped illustrative table]
    species: Option<PathBuf>,
    /// Young's modulus of the cell walls
    #[arg(long, default_value = "100 MPa", allow_hyphen_values = true)]
    modulus: String,
    /// Tissue density (kg/m³)
    #[arg(long, default_value_t = 1000.0, allow_hyphen_values = true)]
    density: f64,
    /// Clamping angle Θ
    #[arg(long, default_value = "pi/4", allow_hyphen_values = true)]
    theta: String,
    /// Lowest turgor pressure
    #[arg(long, default_value = "0.8 MPa", allow_hyphen_values = true)]
    p_min: String,
    /// Highest turgor pressure
    #[arg(long, default_value = "2.1 MPa", allow_hyphen_values = true)]
    p_max: String,
    /// Write the table as CSV to this file
    #[arg(long)]
    out: Option<PathBuf>,
    /// Draw Figs. 7 and 9 (leaf_fig7, leaf_fig9 as SVG and PNG) into this directory
    #[arg(long)]
    figures: Option<PathBuf>,
    /// Also solve each species' half-lamina as a clamped chain of its cells under its own
    /// weight (docs/model.md §8; consistent closure, double shared walls, contents and walls
    /// of --density) and give its sag next to the cantilever estimate
    #[arg(long)]
    chain: bool,
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    solver: SolverArgs,
}

const LEAF_COLUMNS: [&str; 13] = [
    "species",
    "state",
    "p_Pa",
    "b_eff_Nm",
    "y_eff_N_per_m",
    "l_bg_m",
    "l_bend_m",
    "l_stretch_m",
    "half_width_m",
    "deflection_width",
    "strain_width",
    "deflection_length",
    "strain_length",
];

/// The columns `leaf --chain` adds.
const LEAF_CHAIN_COLUMNS: [&str; 6] = [
    "chain_cells",
    "chain_length_m",
    "chain_sag",
    "cantilever_sag",
    "chain_strain_max",
    "chain_error_estimate",
];

/// The largest strain in a half-lamina's chain.
fn chain_strain(r: &turgor::chain::studies::LeafSag) -> f64 {
    r.sag
        .chain
        .cells
        .iter()
        .map(|c| c.strain_max)
        .fold(0.0, f64::max)
}

fn leaf_row(s: &Species, state: &str, l: &SizeLimits) -> Vec<String> {
    let opt = |v: Option<f64>| v.map(|x| format!("{x:e}")).unwrap_or_default();
    vec![
        s.name.clone(),
        state.to_string(),
        format!("{:e}", l.pressure),
        format!("{:e}", l.b_eff),
        format!("{:e}", l.y_eff),
        format!("{:e}", l.l_bg),
        format!("{:e}", l.l_bend),
        format!("{:e}", l.l_stretch),
        format!("{:e}", s.leaf_width / 2.0),
        format!("{:e}", l.deflection_width),
        format!("{:e}", l.strain_width),
        opt(l.deflection_length),
        opt(l.strain_length),
    ]
}

/// Largest species table (rows).
pub const MAX_SPECIES: usize = 1000;
/// Largest `actuator --fit` data set (rows).
pub const MAX_FIT_POINTS: usize = 1000;
/// Largest `design --grid`.
pub const MAX_GRID: usize = 15;

pub fn run_leaf(args: LeafArgs) -> Result<(), CliError> {
    let opts = options(&args.solver, &args.model)?;
    let out = args
        .out
        .as_deref()
        .map(|p| OutputFile::new("--out", p))
        .transpose()?;
    let figures = args
        .figures
        .as_deref()
        .map(|d| OutputDir::new("--figures", d, &names_of(&LEAF_FIGURES)))
        .transpose()?;
    let text = match &args.species {
        Some(p) => std::fs::read_to_string(p).map_err(|e| {
            InputError::Config(format!("cannot read species table {}: {e}", p.display()))
        })?,
        None => ILLUSTRATIVE_SPECIES.to_string(),
    };
    let species = parse_species(&text)?;
    if species.len() > MAX_SPECIES {
        return Err(InputError::range(
            "species table rows",
            species.len() as f64,
            format!("at most {MAX_SPECIES}"),
        )
        .into());
    }
    let e = parse_quantity("--modulus", &args.modulus, Kind::Pressure)?;
    turgor::error::require_positive("--modulus", e)?;
    turgor::error::require_positive("--density", args.density)?;
    if !(DENSITY.0..=DENSITY.1).contains(&args.density) {
        return Err(InputError::range(
            "--density",
            args.density,
            format!("in [{:e}, {:e}] kg/m³", DENSITY.0, DENSITY.1),
        )
        .into());
    }
    let theta = parse_angle("--theta", &args.theta)?;
    let (p_lo, p_hi) = (
        pressure("--p-min", &args.p_min)?,
        pressure("--p-max", &args.p_max)?,
    );
    if p_hi < p_lo {
        return Err(InputError::range("--p-max", p_hi, format!("≥ --p-min = {p_lo}")).into());
    }
    let a = LeafAssumptions {
        youngs_modulus: e,
        density: args.density,
        clamp_angle: theta,
    };
    let mut table = Vec::new();
    for s in &species {
        let limits = s.size_limits(&a, &[0.0, p_lo, p_hi], &opts)?;
        table.push((s.clone(), limits));
    }
    let chains = if args.chain {
        let o = SolveOptions {
            variant: Variant::consistent(opts.variant.natural),
            ..opts
        };
        Some(crate::chain_studies::leaf_rows(
            &species,
            &a,
            &[0.0, p_lo, p_hi],
            &o,
        )?)
    } else {
        None
    };
    let mut text = String::new();
    if opts.variant.closure != Closure::Paper {
        outln!(
            text,
            "model: {}",
            model_note(opts.variant).trim_start_matches(", ")
        );
    }
    outln!(
        text,
        "{:<34} {:>9} {:>11} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "species",
        "p (MPa)",
        "B_eff (N·m)",
        "l_bg (mm)",
        "D(w/2)",
        "l_bend(mm)",
        "E(w/2)",
        "l_str (m)"
    );
    for (s, ls) in &table {
        for l in ls {
            outln!(
                text,
                "{:<34} {:>9.3} {:>11.3e} {:>10.3} {:>10.2e} {:>10.3} {:>10.2e} {:>10.3e}",
                s.name,
                l.pressure / 1e6,
                l.b_eff,
                l.l_bg * 1e3,
                l.deflection_width,
                l.l_bend * 1e3,
                l.strain_width,
                l.l_stretch
            );
        }
    }
    if let Some(rows) = &chains {
        outln!(
            text,
            "\nhalf-lamina as a clamped chain of cells under its weight (consistent closure, \
             natural {}, double shared walls; D(w/2) above is the paper's estimate):",
            opts.variant.natural
        );
        outln!(
            text,
            "{:<34} {:>9} {:>6} {:>10} {:>11} {:>11} {:>9} {:>8}",
            "species",
            "p (MPa)",
            "cells",
            "l=Nw (mm)",
            "chain sag",
            "cantilever",
            "eps_max",
            "error"
        );
        for r in rows {
            outln!(
                text,
                "{:<34} {:>9.3} {:>6} {:>10.4} {:>11.4e} {:>11.4e} {:>9.3} {:>8.1e}",
                r.name,
                r.pressure / 1e6,
                r.sag.cells,
                r.sag.length * 1e3,
                r.sag.sag,
                r.sag.beam,
                chain_strain(r),
                r.sag.chain.error_estimate
            );
        }
    }
    // Drawn before anything is written: a figure that cannot be drawn leaves no file.
    if let Some(file) = &out {
        file.write(|w| {
            let mut wr = csv::Writer::from_writer(w);
            let mut header: Vec<&str> = LEAF_COLUMNS.to_vec();
            if chains.is_some() {
                header.extend(LEAF_CHAIN_COLUMNS);
            }
            wr.write_record(&header).map_err(csv_io)?;
            let mut k = 0;
            for (s, ls) in &table {
                for (l, state) in ls.iter().zip(["flaccid", "turgid_min", "turgid_max"]) {
                    let mut row = leaf_row(s, state, l);
                    if let Some(rows) = &chains {
                        let r = &rows[k];
                        row.extend([
                            r.sag.cells.to_string(),
                            format!("{:e}", r.sag.length),
                            format!("{:e}", r.sag.sag),
                            format!("{:e}", r.sag.beam),
                            format!("{:e}", chain_strain(r)),
                            format!("{:e}", r.sag.chain.error_estimate),
                        ]);
                    }
                    k += 1;
                    wr.write_record(&row).map_err(csv_io)?;
                }
            }
            wr.flush()
        })?;
    }
    if let Some(dir) = &figures {
        register_font();
        for (stem, bend) in [("leaf_fig7", false), ("leaf_fig9", true)] {
            let files = render_png_svg(
                dir,
                stem,
                (1200, 520),
                &|a| draw_leaf(a, &table, bend),
                &|a| draw_leaf(a, &table, bend),
            )?;
            for f in files {
                note!("wrote {}", f.display());
            }
        }
    }
    stdout::print(&text)
}

/// The figures of `leaf --figures`.
const LEAF_FIGURES: [&str; 2] = ["leaf_fig7", "leaf_fig9"];
/// Bounds of `leaf --density` (kg/m³).
const DENSITY: (f64, f64) = (1e-3, 1e6);

/// Figs. 7 and 9: ℓ_width/2 against ℓ_bg (or ℓ_bend), flaccid and turgid, with the 𝒟 (or ℰ)
/// threshold lines; the region above the larger threshold is shaded.
fn draw_leaf<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    table: &[(Species, Vec<SizeLimits>)],
    bend: bool,
) -> Result<(), String> {
    let length = |l: &SizeLimits| if bend { l.l_bend } else { l.l_bg };
    let xs: Vec<f64> = table
        .iter()
        .flat_map(|(_, ls)| ls.iter().map(length))
        .collect();
    let ys: Vec<f64> = table.iter().map(|(s, _)| s.leaf_width / 2.0).collect();
    crate::figures::require_finite_plot("leaf lengths", xs.iter().chain(&ys).copied())?;
    let lo = xs.iter().chain(&ys).copied().fold(f64::INFINITY, f64::min) / 3.0;
    let hi = xs.iter().chain(&ys).copied().fold(0.0, f64::max) * 3.0;
    let panels = root.split_evenly((1, 2));
    let colours = [
        RED,
        BLUE,
        GREEN,
        MAGENTA,
        CYAN,
        RGBColor(0xe6, 0x9f, 0x00),
        RGBColor(0x80, 0x40, 0x00),
        BLACK,
        RGBColor(0x80, 0x80, 0x80),
    ];
    for (k, panel) in panels.iter().enumerate() {
        let title = match (bend, k) {
            (false, 0) => "Fig. 7(a): flaccid (p = 0)",
            (false, _) => "Fig. 7(b): turgid (bars: p range)",
            (true, 0) => "Fig. 9(a): flaccid (p = 0)",
            (true, _) => "Fig. 9(b): turgid (bars: p range)",
        };
        let mut chart = t(ChartBuilder::on(panel)
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .caption(title, ("sans-serif", 17))
            .build_cartesian_2d((lo..hi).log_scale(), (lo..hi).log_scale()))?;
        t(chart
            .configure_mesh()
            .x_desc(if bend {
                "ℓbend = [Beff/(ρ g ℓthick²)]^½ (m)"
            } else {
                "ℓbg = [Beff/(ρ g ℓthick)]^⅓ (m)"
            })
            .y_desc("ℓwidth / 2 (m)")
            .x_label_formatter(&|x| format!("{x:.0e}"))
            .y_label_formatter(&|y| format!("{y:.0e}"))
            .label_style(("sans-serif", 12))
            .axis_desc_style(("sans-serif", 14))
            .draw())?;
        // Threshold lines ℓ = 2 𝒟^{1/3} ℓ_bg (𝒟 = 1e-2, 1e-3) or ℓ = 2 ℰ^{1/2} ℓ_bend (ℰ = 1e-3, 1e-4).
        let (levels, exponent, name) = if bend {
            ([1e-3, 1e-4], 0.5, "ℰ")
        } else {
            ([1e-2, 1e-3], 1.0 / 3.0, "𝒟")
        };
        let top = 2.0 * f64::powf(levels[0], exponent);
        t(chart.draw_series(std::iter::once(Polygon::new(
            // The line y = top·x meets the right edge below the top (top < 1); plotters clamps
            // vertices to the axes, so the polygon is closed inside the box.
            vec![(lo, lo * top), (hi, hi * top), (hi, hi), (lo, hi)],
            RGBColor(0xd0, 0xd0, 0xd0).mix(0.6).filled(),
        ))))?;
        for (i, level) in levels.iter().enumerate() {
            let c = 2.0 * level.powf(exponent);
            let line = vec![(lo, lo * c), (hi, hi * c)];
            let style = BLACK.stroke_width(1);
            if i == 0 {
                t(chart.draw_series(DashedLineSeries::new(line, 8, 4, style)))?;
            } else {
                t(chart.draw_series(DashedLineSeries::new(line, 2, 3, style)))?;
            }
            let label = format!("{} = {level:.0e}", if name == "𝒟" { "D" } else { "E" });
            let x = hi / 8.0_f64.powi(i as i32 + 1);
            t(chart.draw_series(std::iter::once(Text::new(
                label,
                (x, x * c * 1.25),
                ("sans-serif", 12),
            ))))?;
        }
        for (i, (s, ls)) in table.iter().enumerate() {
            let colour = colours[i % colours.len()];
            let y = s.leaf_width / 2.0;
            if k == 0 {
                t(chart.draw_series(std::iter::once(Circle::new(
                    (length(&ls[0]), y),
                    5,
                    colour.filled(),
                ))))?
                .label(s.name.clone())
                .legend(move |(x, y)| Circle::new((x + 6, y), 4, colour.filled()));
            } else {
                let (a, b) = (length(&ls[1]), length(&ls[2]));
                t(chart.draw_series(std::iter::once(PathElement::new(
                    vec![(a, y), (b, y)],
                    colour.stroke_width(2),
                ))))?;
                t(chart.draw_series(std::iter::once(Circle::new(
                    ((a * b).sqrt(), y),
                    5,
                    colour.filled(),
                ))))?;
            }
        }
        if k == 0 {
            t(chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 11))
                .draw())?;
        }
    }
    Ok(())
}

pub fn run_plant_cell(args: SolverArgs) -> Result<(), CliError> {
    let opts = args.options()?;
    let mut text = String::new();
    let eq = solve(
        &paper::plant_cell(),
        &Load {
            pressure: paper::PLANT_CELL_PRESSURE,
            moment: 0.0,
        },
        &opts,
    )?;
    outln!(text, "Plant cell of paper §IV.A (Hofhuis et al.): h = 0.2 µm, L = 50 µm, 𝒜 = 0.4, E = 9000 MPa, Θ = π/2, p = 0.65 MPa");
    outln!(
        text,
        "{:<8} {:>10} {:>8} {:>8} {:>12}",
        "",
        "turgor",
        "paper",
        "FEM",
        "experiment"
    );
    outln!(
        text,
        "{:<8} {:>10.4} {:>8} {:>8} {:>12}",
        "R_len",
        eq.w_hat,
        "0.83",
        "0.91",
        "0.88"
    );
    outln!(
        text,
        "{:<8} {:>10.4} {:>8} {:>8} {:>12}",
        "R_vol",
        eq.area_hat,
        "1.53",
        "1.53",
        "1.53"
    );
    outln!(
        text,
        "(error estimate {:.1e}; R_len = ŵ₀ = w/L, R_vol = Â₀ = A/(L_L L))",
        eq.error_estimate
    );
    stdout::print(&text)
}

#[derive(Args, Debug)]
pub struct ActuatorArgs {
    /// Young's modulus of the elastomer
    #[arg(long, default_value = "1 MPa", allow_hyphen_values = true)]
    modulus: String,
    /// Largest pressure
    #[arg(long, default_value = "10 kPa", allow_hyphen_values = true)]
    pressure_max: String,
    /// Number of pressures from 0
    #[arg(long, default_value_t = 21)]
    points: usize,
    /// Fit the modulus to measured points (CSV: pressure_<unit>,kappa_1/m), starting from --modulus
    #[arg(long, value_name = "DATA.csv")]
    fit: Option<PathBuf>,
    /// Draw the curve (and the data) into this directory (actuator_fit.svg/png; with --cells
    /// the chain's, actuator_chain.svg/png)
    #[arg(long)]
    figures: Option<PathBuf>,
    /// Solve the device as the chain of N cells it is (single shared walls, the consistent
    /// closure, --natural) beside the periodic cell under both closures (docs/model.md §8)
    #[arg(long, value_name = "N")]
    cells: Option<usize>,
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    solver: SolverArgs,
}

/// The columns of `actuator --cells`.
const ACTUATOR_CHAIN_COLUMNS: &str = "dp_kPa,chain_mean_kappa_1/m,chain_end_kappa_1/m,\
chain_inner_kappa_1/m,row_consistent_kappa_1/m,row_paper_kappa_1/m,kappa_eff_consistent_1/m,\
kappa_eff_paper_1/m,chain_strain_max,chain_error_estimate";

/// `actuator --cells`: the device as a chain of `cells` cells at `pressures`, as a table, and
/// its figure (curves and outlines at the paper's photographs' pressures within range).
fn actuator_chain(
    e: f64,
    cells: usize,
    pressures: &[f64],
    opts: &SolveOptions,
    figures: Option<&OutputDir>,
    text: &mut String,
) -> Result<(), CliError> {
    use crate::chain_studies::{device_curve, draw_device, merged, DeviceData, PHOTO_PRESSURES};
    use turgor::chain::studies::row_mean_kappa;
    let pmax = pressures.last().copied().unwrap_or(0.0);
    let photos: Vec<f64> = PHOTO_PRESSURES
        .iter()
        .copied()
        .filter(|&p| p <= pmax)
        .collect();
    let with_photos = merged(pressures, &photos);
    let (curve, outlines) =
        device_curve(e, cells, opts.variant.natural, &with_photos, &photos, opts)?;
    outln!(
        text,
        "# E = {:.4} MPa: the device as {cells} cell(s), single shared walls, consistent \
         closure, natural {}; row_*: the periodic cell's 2φ/w (the chain's measure β/Σw), \
         kappa_eff_*: its 2 sin(φ)/w",
        e / 1e6,
        opts.variant.natural
    );
    outln!(text, "{ACTUATOR_CHAIN_COLUMNS}");
    let inner = cells / 2;
    let mut warned = false;
    for p in curve
        .points
        .iter()
        .filter(|p| pressures.contains(&p.pressure))
    {
        let eps = p
            .chain
            .cells
            .iter()
            .map(|c| c.strain_max)
            .fold(0.0, f64::max);
        outln!(
            text,
            "{:.4},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.4},{:.1e}",
            p.pressure / 1e3,
            p.chain.mean_kappa,
            p.chain.cells[0].kappa,
            p.chain.cells[inner].kappa,
            row_mean_kappa(&p.consistent),
            row_mean_kappa(&p.paper),
            p.consistent.kappa_eff,
            p.paper.kappa_eff,
            eps,
            p.chain.error_estimate
        );
        if !warned && !p.chain.warnings.is_empty() {
            note!(
                "warning: at Δp = {:.3} kPa: {}",
                p.pressure / 1e3,
                p.chain.warnings.join("; ")
            );
            warned = true;
        }
    }
    if let Some(dir) = figures {
        register_font();
        let data = DeviceData {
            curves: vec![curve],
            outline_modulus: e,
            outlines,
        };
        for f in render_png_svg(
            dir,
            "actuator_chain",
            (1400, 620),
            &|a| draw_device(a, &data),
            &|a| draw_device(a, &data),
        )? {
            note!("wrote {}", f.display());
        }
    }
    Ok(())
}

pub fn run_actuator(args: ActuatorArgs) -> Result<(), CliError> {
    let opts = options(&args.solver, &args.model)?;
    if let Some(n) = args.cells {
        if !(1..=turgor::chain::MAX_CELLS).contains(&n) {
            return Err(InputError::range(
                "--cells",
                n as f64,
                format!("an integer in [1, {}]", turgor::chain::MAX_CELLS),
            )
            .into());
        }
        if args.fit.is_some() {
            return Err(InputError::Config(
                "--fit with --cells: the fit uses the periodic cell; fit without --cells, then \
                 run --cells with the fitted --modulus"
                    .into(),
            )
            .into());
        }
    }
    let stems: &[&str] = if args.cells.is_some() {
        &["actuator_chain"]
    } else {
        &["actuator_fit"]
    };
    let figures = args
        .figures
        .as_deref()
        .map(|d| OutputDir::new("--figures", d, &names_of(stems)))
        .transpose()?;
    let mut text = String::new();
    let mut e = parse_quantity("--modulus", &args.modulus, Kind::Pressure)?;
    turgor::error::require_positive("--modulus", e)?;
    let pmax = pressure("--pressure-max", &args.pressure_max)?;
    turgor::error::require_positive("--pressure-max", pmax)?;
    if !(2..=10_000).contains(&args.points) {
        return Err(InputError::range("--points", args.points as f64, "in [2, 10000]").into());
    }
    let cell = paper::actuator_cell(e);
    let mut data = None;
    if let Some(path) = &args.fit {
        let csv = std::fs::read_to_string(path).map_err(|err| {
            InputError::Config(format!("cannot read data {}: {err}", path.display()))
        })?;
        let d = parse_curvature_data(&csv)?;
        if d.len() > MAX_FIT_POINTS {
            return Err(InputError::range(
                "--fit data rows",
                d.len() as f64,
                format!("at most {MAX_FIT_POINTS}"),
            )
            .into());
        }
        let fit = fit_modulus(&cell, &d, e, &opts)?;
        outln!(
            text,
            "fitted E = {:.4} ± {:.4} MPa (1σ), rms residual {:.3} 1/m, {} points, {} Gauss–Newton iterations",
            fit.youngs_modulus / 1e6,
            fit.standard_error / 1e6,
            fit.rms_residual,
            d.len(),
            fit.iterations
        );
        e = fit.youngs_modulus;
        data = Some(d);
    }
    let pressures: Vec<f64> = (0..args.points)
        .map(|i| pmax * (i as f64 / (args.points - 1) as f64))
        .collect();
    if let Some(n) = args.cells {
        actuator_chain(e, n, &pressures, &opts, figures.as_ref(), &mut text)?;
        return stdout::print(&text);
    }
    let curve = curvature_curve(&cell, e, &pressures, &opts)?;
    outln!(
        text,
        "dp_kPa,kappa_eff_1/m,dkappa_dp_1/(m·kPa)   # E = {:.4} MPa{}",
        e / 1e6,
        model_note(opts.variant)
    );
    for (p, k, dk) in &curve {
        outln!(text, "{:.4},{:.6},{:.6e}", p / 1e3, k, dk * 1e3);
    }
    if let Some(dir) = &figures {
        register_font();
        let d = data.unwrap_or_default();
        let files = render_png_svg(
            dir,
            "actuator_fit",
            (800, 520),
            &|a| draw_fit(a, &curve, &d, e, opts.variant),
            &|a| draw_fit(a, &curve, &d, e, opts.variant),
        )?;
        for f in files {
            note!("wrote {}", f.display());
        }
    }
    stdout::print(&text)
}

fn draw_fit<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    curve: &[(f64, f64, f64)],
    data: &[(f64, f64)],
    e: f64,
    variant: Variant,
) -> Result<(), String> {
    crate::figures::require_finite_plot(
        "actuator data",
        curve
            .iter()
            .flat_map(|c| [c.0, c.1])
            .chain(data.iter().flat_map(|d| [d.0, d.1])),
    )?;
    let pmax = curve
        .iter()
        .chain(
            data.iter()
                .map(|d| (d.0, d.1, 0.0))
                .collect::<Vec<_>>()
                .iter(),
        )
        .map(|c| c.0)
        .fold(0.0, f64::max)
        / 1e3;
    let kmax = curve
        .iter()
        .map(|c| c.1.abs())
        .chain(data.iter().map(|d| d.1.abs()))
        .fold(0.0, f64::max)
        * 1.1;
    let mut chart = t(ChartBuilder::on(root)
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .caption(
            format!(
                "actuator: model with E = {:.3} MPa against data{}",
                e / 1e6,
                model_note(variant)
            ),
            ("sans-serif", 16),
        )
        .build_cartesian_2d(0f64..pmax.max(1e-9), 0f64..kmax.max(1e-9)))?;
    t(chart
        .configure_mesh()
        .x_desc("Δp (kPa)")
        .y_desc("|κeff| (1/m)")
        .label_style(("sans-serif", 12))
        .draw())?;
    t(chart.draw_series(LineSeries::new(
        curve.iter().map(|c| (c.0 / 1e3, c.1.abs())),
        BLUE.stroke_width(2),
    )))?
    .label("model")
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], BLUE.stroke_width(2)));
    if !data.is_empty() {
        t(chart.draw_series(
            data.iter()
                .map(|d| Circle::new((d.0 / 1e3, d.1.abs()), 4, RED.filled())),
        ))?
        .label("data")
        .legend(|(x, y)| Circle::new((x + 8, y), 4, RED.filled()));
    }
    t(chart
        .configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE.mix(0.85))
        .label_font(("sans-serif", 12))
        .draw())?;
    Ok(())
}

#[derive(Args, Debug)]
pub struct DesignArgs {
    /// Target flaccid curvature κ₀ (1/m; positive curves downwards)
    #[arg(long, default_value_t = 15.0, allow_hyphen_values = true)]
    kappa0: f64,
    /// Relative tolerance on κ₀
    #[arg(long, default_value_t = 0.02, allow_hyphen_values = true)]
    kappa0_tolerance: f64,
    /// Pressure at which the cell must be flat
    #[arg(long, default_value = "10 kPa", allow_hyphen_values = true)]
    pressure: String,
    /// Flatness: |κ_eff| below this at --pressure (1/m)
    #[arg(long, default_value_t = 0.2, allow_hyphen_values = true)]
    flat: f64,
    /// Mean clamping angle (Θ₊ + Θ₋)/2
    #[arg(long, default_value = "pi/4", allow_hyphen_values = true)]
    theta_avg: String,
    /// Young's modulus of the walls (the geometry is the §V actuator's)
    #[arg(long, default_value = "1 MPa", allow_hyphen_values = true)]
    modulus: String,
    /// Grid points per design variable for the starting point, in [2, 15]
    #[arg(long, default_value_t = 7)]
    grid: usize,
    #[command(flatten)]
    model: ModelArgs,
    #[command(flatten)]
    solver: SolverArgs,
}

pub fn run_design(args: DesignArgs) -> Result<(), CliError> {
    let opts = options(&args.solver, &args.model)?;
    if !(2..=MAX_GRID).contains(&args.grid) {
        return Err(InputError::range(
            "--grid",
            args.grid as f64,
            format!("an integer in [2, {MAX_GRID}]"),
        )
        .into());
    }
    let mut text = String::new();
    let e = parse_quantity("--modulus", &args.modulus, Kind::Pressure)?;
    turgor::error::require_positive("--modulus", e)?;
    let theta_avg = parse_angle("--theta-avg", &args.theta_avg)?;
    if !(theta_avg > 0.0 && theta_avg < std::f64::consts::FRAC_PI_2) {
        return Err(InputError::range("--theta-avg", theta_avg, "in (0, π/2)").into());
    }
    let p1 = pressure("--pressure", &args.pressure)?;
    turgor::error::require_positive("--pressure", p1)?;
    turgor::error::require_finite("--kappa0", args.kappa0)?;
    if args.kappa0 == 0.0 {
        return Err(InputError::range(
            "--kappa0",
            0.0,
            "non-zero (a flat flaccid cell needs no design)",
        )
        .into());
    }
    turgor::error::require_positive("--kappa0-tolerance", args.kappa0_tolerance)?;
    turgor::error::require_positive("--flat", args.flat)?;
    let mut base = paper::actuator_cell(e);
    base.top.clamp_angle = theta_avg;
    base.bottom.clamp_angle = theta_avg;
    let space = DesignSpace {
        base,
        theta_avg,
        r_theta: (0.05, 1.0 / 0.05),
        r_length: (0.7, 1.0 / 0.7),
    };
    let target = DesignTarget {
        flaccid_curvature: args.kappa0,
        flaccid_tolerance: args.kappa0_tolerance,
        flat_pressure: p1,
        flat_tolerance: args.flat,
    };
    let d = design(&target, &space, args.grid, &opts)?;
    let c = &d.cell;
    outln!(
        text,
        "design (§V geometry: L_L = 10 mm, L̄ = 20 mm, h = 1 mm, E = {:.3} MPa{}):",
        e / 1e6,
        model_note(opts.variant)
    );
    outln!(
        text,
        "  R_Θ = {:.5}  (Θ₊ = {:.5} rad, Θ₋ = {:.5} rad)",
        d.r_theta,
        c.top.clamp_angle,
        c.bottom.clamp_angle
    );
    outln!(
        text,
        "  R_L = {:.5}  (L₊ = {:.4} mm, L₋ = {:.4} mm)",
        d.r_length,
        c.top.length * 1e3,
        c.bottom.length * 1e3
    );
    outln!(
        text,
        "  κ_eff(0) = {:.4} 1/m (target {}), κ_eff({:.3} kPa) = {:.4} 1/m (target |κ| < {})",
        d.kappa_flaccid,
        args.kappa0,
        p1 / 1e3,
        d.kappa_at_pressure,
        args.flat
    );
    outln!(
        text,
        "  target met (independent re-solve): {}  [{} evaluations in the search]",
        if d.meets_target { "yes" } else { "NO" },
        d.evaluations
    );
    let pressures: Vec<f64> = (0..=15).map(|i| 1.5 * p1 * i as f64 / 15.0).collect();
    let curve = curvature_curve(c, e, &pressures, &opts)?;
    outln!(text, "dp_kPa,kappa_eff_1/m");
    for (p, k, _) in curve {
        outln!(text, "{:.4},{:.6}", p / 1e3, k);
    }
    if !d.meets_target {
        // Not a result: the best design found is a diagnostic, on standard error.
        note!("{}", text.trim_end());
        return Err(CliError::Convergence(turgor::ConvergenceError {
            what: "design objective",
            reached: d.kappa_at_pressure,
            target: 0.0,
            attempted: 0.0,
            step: 0.0,
            residual: f64::NAN,
            cause: "no design in the search box meets both targets".into(),
            suggestion: "a smaller κ₀, a larger --flat tolerance, a higher --pressure or another --theta-avg".into(),
            fold: None,
        }));
    }
    stdout::print(&text)
}
