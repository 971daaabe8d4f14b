//! `turgor figures`: the paper's figures recomputed and drawn (SVG and PNG).
//!
//! The data come from the library (`turgor::paper` parameter sets, `solve`, the asymptotics);
//! this module only draws. Text uses the embedded DejaVu Sans font, so it renders on machines
//! without system fonts.

use crate::files::OutputDir;
use crate::CliError;
use plotters::coord::Shift;
use plotters::prelude::*;
use rayon::prelude::*;
use std::f64::consts::PI;
use std::path::PathBuf;
use turgor::asymptotics::{
    flaccid_area, flaccid_bending_modulus, theta_max, turgid_bending_modulus_hat,
};
use turgor::equilibrium::Shape;
use turgor::membrane::membrane_limit;
use turgor::paper::{self, log_space};
use turgor::{flaccid_response, solve, sweep_pressures, Cell, Equilibrium, Load, SolveOptions};

pub(crate) const FONT: &str = "sans-serif";

/// Register the embedded font once.
pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // Only fails on an invalid font file, which the embedded one is not.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font(FONT, FontStyle::Italic, dejavu::sans::oblique());
        let _ = plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold());
    });
}

/// Result of a drawing step (plotters' errors as text).
pub(crate) type Draw = Result<(), String>;

pub(crate) trait OrText<T> {
    fn t(self) -> Result<T, String>;
}
impl<T, E: std::fmt::Display> OrText<T> for Result<T, E> {
    fn t(self) -> Result<T, String> {
        self.map_err(|e| e.to_string())
    }
}

/// Yellow (Θ = π/2) to blue (Θ = 0), viridis-like.
pub(crate) const THETA_COLOURS: [RGBColor; 5] = [
    RGBColor(0xe8, 0xc8, 0x10),
    RGBColor(0x5e, 0xc9, 0x62),
    RGBColor(0x21, 0x91, 0x8c),
    RGBColor(0x3b, 0x52, 0x8b),
    RGBColor(0x44, 0x01, 0x54),
];

/// Superscript digits for tick labels such as 10⁻⁶.
fn sup(n: i32) -> String {
    let digits = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if n < 0 {
        s.push('⁻');
    }
    for c in n.abs().to_string().chars() {
        s.push(digits[c.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

pub(crate) fn pow10_label(x: f64) -> String {
    let e = x.log10().round();
    if (x.log10() - e).abs() < 1e-6 {
        format!("10{}", sup(e as i32))
    } else {
        String::new()
    }
}

/// Render one figure to `stem.svg` and `stem.png` in `dir`, each written atomically (see
/// [`crate::files`]). A drawing error writes nothing.
pub fn render_png_svg(
    dir: &OutputDir,
    stem: &str,
    size: (u32, u32),
    draw: &dyn Fn(&DrawingArea<SVGBackend, Shift>) -> Draw,
    draw_png: &dyn Fn(&DrawingArea<BitMapBackend, Shift>) -> Draw,
) -> Result<Vec<PathBuf>, CliError> {
    let fail = |e: String| CliError::Output(format!("drawing {stem}: {e}"));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).t().map_err(fail)?;
        draw(&root).map_err(fail)?;
        root.present().t().map_err(fail)?;
    }
    let svg_file = dir.file(&format!("{stem}.svg"))?;
    svg_file.write(|w| w.write_all(svg.as_bytes()))?;
    let png_file = dir.file(&format!("{stem}.png"))?;
    png_file.write_via_path(".png", |tmp| {
        let root = BitMapBackend::new(tmp, size).into_drawing_area();
        root.fill(&WHITE).t()?;
        draw_png(&root)?;
        root.present().t()
    })?;
    Ok(vec![
        svg_file.path().to_path_buf(),
        png_file.path().to_path_buf(),
    ])
}

/// The stems of the figures [`draw_all`] draws (then those of [`crate::closures::STEMS`] and
/// [`crate::chain_studies::STEMS`] and [`crate::fold_studies::STEMS`]).
pub const FIGURE_STEMS: [&str; 5] = ["fig2", "fig3", "fig5", "actuator", "outlines"];

/// The files [`draw_all`] writes.
pub fn file_names() -> Vec<String> {
    let mut v = names_of(&FIGURE_STEMS);
    v.extend(names_of(&crate::closures::STEMS));
    v.extend(names_of(&crate::chain_studies::STEMS));
    v.extend(names_of(&crate::fold_studies::STEMS));
    v
}

/// `stem.svg` and `stem.png` of each stem.
pub fn names_of(stems: &[&str]) -> Vec<String> {
    stems
        .iter()
        .flat_map(|s| [format!("{s}.svg"), format!("{s}.png")])
        .collect()
}

/// Check that plot data are finite (plotters loops forever on a non-finite axis range).
pub fn require_finite_plot(what: &str, values: impl IntoIterator<Item = f64>) -> Draw {
    match values.into_iter().find(|v| !v.is_finite()) {
        Some(v) => Err(format!("{what}: non-finite value {v} cannot be plotted")),
        None => Ok(()),
    }
}

/// Data of the symmetric figures (2 and 3): one sweep per Θ.
pub struct SymmetricData {
    /// `(Θ, label, colour index or None for Θ_max, rows at 𝒫 = 0 and the log-spaced 𝒫)`.
    pub curves: Vec<(f64, String, Option<usize>, Vec<Equilibrium>)>,
}

/// Solve the sweeps of Figs. 2–3 (𝒜 = 1/2, ℬ = 1e-4, 𝒫 = 0 and 10⁻⁶…1), in parallel over Θ.
pub fn symmetric_data(points: usize, opts: &SolveOptions) -> Result<SymmetricData, CliError> {
    let tm = theta_max(paper::ASPECT);
    let mut jobs: Vec<(f64, String, Option<usize>)> = paper::FIGURE_THETAS
        .iter()
        .zip(paper::FIGURE_THETA_LABELS)
        .enumerate()
        .map(|(i, (&t, l))| (t, format!("Θ = {l}"), Some(i)))
        .collect();
    jobs.push((tm, format!("Θ = Θmax = {tm:.3}"), None));
    let mut pressures = vec![0.0];
    pressures.extend(log_space(1e-6, 1.0, points));
    let curves: Result<Vec<_>, turgor::Error> = jobs
        .into_par_iter()
        .map(|(theta, label, colour)| {
            let cell = Cell::symmetric(paper::ASPECT, paper::BENDING, theta)?;
            let mut rows = Vec::with_capacity(pressures.len());
            sweep_pressures(&cell, &pressures, 0.0, opts, |eq| {
                rows.push(eq);
                Ok(())
            })?;
            Ok((theta, label, colour, rows))
        })
        .collect();
    Ok(SymmetricData { curves: curves? })
}

fn colour_of(c: Option<usize>) -> RGBColor {
    c.map(|i| THETA_COLOURS[i]).unwrap_or(BLACK)
}

/// Mean of log10 ε_max over the Θ curves at each pressure (the background of Figs. 2–3).
fn mean_log_strain(data: &SymmetricData) -> Vec<(f64, f64)> {
    let rows = &data.curves[0].3;
    (1..rows.len())
        .map(|j| {
            let p = rows[j].pressure_hat;
            let m = data
                .curves
                .iter()
                .map(|c| c.3[j].strain_max.max(1e-12).log10())
                .sum::<f64>()
                / data.curves.len() as f64;
            (p, m)
        })
        .collect()
}

/// Grey level for log10 ε ∈ [−8, 0].
fn grey(log_eps: f64) -> RGBColor {
    let f = ((log_eps + 8.0) / 8.0).clamp(0.0, 1.0);
    let v = (255.0 - 150.0 * f) as u8;
    RGBColor(v, v, v)
}

/// Vertical strips shaded by ε_max, between the midpoints (in log 𝒫) of the samples.
fn shade<DB: DrawingBackend, Y: Ranged<ValueType = f64>>(
    chart: &mut ChartContext<DB, Cartesian2d<plotters::coord::combinators::LogCoord<f64>, Y>>,
    strain: &[(f64, f64)],
    y: (f64, f64),
) -> Draw {
    shade_any(strain, |x0, x1, c| {
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(x0, y.0), (x1, y.1)],
                c.filled(),
            )))
            .map(|_| ())
            .t()
    })
}

fn shade_any(strain: &[(f64, f64)], mut rect: impl FnMut(f64, f64, RGBColor) -> Draw) -> Draw {
    for j in 0..strain.len() {
        let (p, e) = strain[j];
        let lo = if j == 0 {
            p
        } else {
            (p * strain[j - 1].0).sqrt()
        };
        let hi = if j + 1 == strain.len() {
            p
        } else {
            (p * strain[j + 1].0).sqrt()
        };
        rect(lo, hi, grey(e))?;
    }
    Ok(())
}

/// A vertical colour bar of ε_max (log scale 10⁻⁸…1) in `area`.
fn colour_bar<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>) -> Draw {
    let mut chart = ChartBuilder::on(area)
        .margin_top(40)
        .margin_bottom(55)
        .margin_right(5)
        .y_label_area_size(48)
        .build_cartesian_2d(0f64..1f64, (1e-8f64..1f64).log_scale())
        .t()?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .disable_x_axis()
        .y_desc("εmax")
        .y_label_formatter(&|y| pow10_label(*y))
        .y_labels(9)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .draw()
        .t()?;
    for k in 0..80 {
        let e0 = -8.0 + 8.0 * k as f64 / 80.0;
        let e1 = -8.0 + 8.0 * (k + 1) as f64 / 80.0;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(0.0, 10f64.powf(e0)), (1.0, 10f64.powf(e1))],
                grey(0.5 * (e0 + e1)).filled(),
            )))
            .t()?;
    }
    Ok(())
}

/// One Θ curve of Figs. 2–3: coloured points, or the dashed black Θ_max curve, with its
/// legend entry.
fn theta_curve<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    pts: Vec<(f64, f64)>,
    label: &str,
    colour: Option<usize>,
) -> Draw
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    match colour {
        Some(i) => {
            let c = THETA_COLOURS[i];
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, c.filled())))
                .t()?
                .label(label)
                .legend(move |(x, y)| Circle::new((x + 8, y), 4, c.filled()));
        }
        None => {
            chart
                .draw_series(DashedLineSeries::new(pts, 6, 4, BLACK.stroke_width(2)))
                .t()?
                .label(label)
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], BLACK.stroke_width(2))
                });
        }
    }
    Ok(())
}

/// The legend box, in one style for every figure.
pub(crate) fn legend<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    position: SeriesLabelPosition,
    size: u32,
) -> Draw
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, size))
        .draw()
        .t()
}

/// Fig. 2: (a) Â₀ and (b) ŵ₀ against 𝒫, with the inset of the flaccid Â₀(Θ).
fn draw_fig2<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, data: &SymmetricData) -> Draw {
    let (main, bar) = root.split_horizontally(root.dim_in_pixel().0 - 90);
    let panels = main.split_evenly((1, 2));
    let strain = mean_log_strain(data);
    for (k, panel) in panels.iter().enumerate() {
        // The ticks are given: plotters' log axis labels only 1.0 in (b)'s narrow range.
        type Get = fn(&Equilibrium) -> f64;
        let (ylab, yr, ticks, get): (&str, (f64, f64), Vec<f64>, Get) = if k == 0 {
            (
                "Fig. 2(a): area Â₀ = A/(L_L L)",
                (0.9, 5.0),
                vec![1.0, 2.0, 3.0, 4.0, 5.0],
                |e| e.area_hat,
            )
        } else {
            (
                "Fig. 2(b): width ŵ₀ = w/L",
                (0.6, 1.7),
                vec![0.6, 0.7, 0.8, 0.9, 1.0, 1.2, 1.4, 1.6],
                |e| e.w_hat,
            )
        };
        let mut chart = ChartBuilder::on(panel)
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .caption(ylab, (FONT, 18))
            .build_cartesian_2d(
                (1e-6f64..1f64).log_scale(),
                (yr.0..yr.1).log_scale().with_key_points(ticks),
            )
            .t()?;
        shade(&mut chart, &strain, yr)?;
        chart
            .configure_mesh()
            .x_desc("pressure P = pL/Y")
            .x_label_formatter(&|x| pow10_label(*x))
            .y_label_formatter(&|y| format!("{y:.1}"))
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 15))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .t()?;
        for (_, label, c, rows) in &data.curves {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .skip(1)
                .map(|e| (e.pressure_hat, get(e)))
                .collect();
            theta_curve(&mut chart, pts, label, *c)?;
        }
        legend(
            &mut chart,
            if k == 0 {
                SeriesLabelPosition::UpperLeft
            } else {
                SeriesLabelPosition::LowerLeft
            },
            13,
        )?;
        if k == 0 {
            // Inset: flaccid Â₀(Θ), maximal at Θ_max.
            let (w, h) = panel.dim_in_pixel();
            let inset = panel.clone().shrink(
                ((w as f64 * 0.42) as i32, (h as f64 * 0.10) as i32),
                ((w as f64 * 0.44) as u32, (h as f64 * 0.40) as u32),
            );
            inset.fill(&WHITE).t()?;
            let mut ic = ChartBuilder::on(&inset)
                .margin(6)
                .x_label_area_size(28)
                .y_label_area_size(40)
                .build_cartesian_2d(0f64..PI / 2.0, 1.0f64..1.65)
                .t()?;
            ic.configure_mesh()
                .x_desc("Θ")
                .y_desc("Â₀ (P = 0)")
                .x_labels(4)
                .y_labels(4)
                .label_style((FONT, 11))
                .axis_desc_style((FONT, 12))
                .light_line_style(WHITE.mix(0.0))
                .draw()
                .t()?;
            let curve: Vec<(f64, f64)> = (0..=100)
                .map(|i| {
                    let t = PI / 2.0 * i as f64 / 100.0;
                    (t, flaccid_area(t, paper::ASPECT))
                })
                .collect();
            ic.draw_series(LineSeries::new(curve, BLACK)).t()?;
            let tm = theta_max(paper::ASPECT);
            ic.draw_series(std::iter::once(Circle::new(
                (tm, flaccid_area(tm, paper::ASPECT)),
                4,
                RED.filled(),
            )))
            .t()?;
            ic.draw_series(std::iter::once(Text::new(
                format!("Θmax ≈ {tm:.2}"),
                (tm + 0.08, 1.58),
                (FONT, 12),
            )))
            .t()?;
            for (t, _, c, rows) in &data.curves {
                if let Some(i) = c {
                    ic.draw_series(std::iter::once(Circle::new(
                        (*t, rows[0].area_hat),
                        3,
                        THETA_COLOURS[*i].filled(),
                    )))
                    .t()?;
                }
            }
        }
    }
    colour_bar(&bar)
}

/// Fig. 3: B̂_eff against 𝒫 with the flaccid and turgid asymptotes.
fn draw_fig3<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, data: &SymmetricData) -> Draw {
    let (main, bar) = root.split_horizontally(root.dim_in_pixel().0 - 90);
    let yr = (3e-3f64, 30.0f64);
    let mut chart = ChartBuilder::on(&main)
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(65)
        .caption(
            "Fig. 3: effective bending modulus (A = 1/2, B = 10⁻⁴)",
            (FONT, 18),
        )
        .build_cartesian_2d((1e-6f64..1f64).log_scale(), (yr.0..yr.1).log_scale())
        .t()?;
    let strain = mean_log_strain(data);
    shade(&mut chart, &strain, yr)?;
    chart
        .configure_mesh()
        .x_desc("pressure P = pL/Y")
        .y_desc("Beff / (Y L_L² / 2)")
        .x_label_formatter(&|x| pow10_label(*x))
        .y_label_formatter(&|y| pow10_label(*y))
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .t()?;
    // ε_max contour lines (vertical dashed) at 1e-4 … 1e-1.
    for level in [-4.0, -3.0, -2.0, -1.0] {
        if let Some(w) = strain
            .windows(2)
            .find(|w| w[0].1 < level && w[1].1 >= level)
        {
            let f = (level - w[0].1) / (w[1].1 - w[0].1);
            let p = (w[0].0.ln() + f * (w[1].0.ln() - w[0].0.ln())).exp();
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(p, yr.0), (p, yr.1)],
                    5,
                    5,
                    BLACK.mix(0.6).stroke_width(1),
                ))
                .t()?;
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("ε={}", pow10_label(10f64.powf(level))),
                    (p * 1.15, yr.1 * 0.6),
                    (FONT, 12),
                )))
                .t()?;
        }
    }
    // The turgid asymptotes are drawn after every Θ curve (their legend entry after the Θs').
    let mut turgid_lines = Vec::new();
    for (theta, label, c, rows) in &data.curves {
        let colour = colour_of(*c);
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .skip(1)
            .filter_map(|e| e.b_eff_hat.map(|b| (e.pressure_hat, b)))
            .collect();
        theta_curve(&mut chart, pts, label, *c)?;
        if c.is_some() {
            // Flaccid asymptote B̂_eff⁰(Θ) (coloured line, small pressures).
            let b0 = flaccid_bending_modulus(*theta, paper::ASPECT, paper::BENDING);
            chart
                .draw_series(LineSeries::new(
                    vec![(1e-6, b0), (1e-2, b0)],
                    colour.stroke_width(2),
                ))
                .t()?;
            // Turgid asymptote, eq. (8), from the numerical w₀, t₀ (black, large pressures).
            let turgid: Vec<(f64, f64)> = rows
                .iter()
                .skip(1)
                .filter(|e| e.pressure_hat >= 1e-3)
                .map(|e| {
                    (
                        e.pressure_hat,
                        turgid_bending_modulus_hat(e.w_hat, e.t_hat, paper::ASPECT, e.pressure_hat),
                    )
                })
                .collect();
            turgid_lines.push(turgid);
        }
    }
    for (k, turgid) in turgid_lines.into_iter().enumerate() {
        let s = chart
            .draw_series(LineSeries::new(turgid, BLACK.stroke_width(1)))
            .t()?;
        if k == 0 {
            s.label("turgid asymptote, eq. (8)")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], BLACK));
        }
    }
    legend(&mut chart, SeriesLabelPosition::UpperLeft, 13)?;
    colour_bar(&bar)
}

/// Data of Fig. 5: κ̂_eff against 𝒫 per asymmetric cell, with both asymptotes.
pub struct AsymmetricCurve {
    panel: char,
    label: String,
    rows: Vec<Equilibrium>,
    small: Vec<(f64, f64)>,
    large: Vec<(f64, f64)>,
    outlines: Vec<Shape>,
}

/// Solve the cells of Fig. 5.
pub fn asymmetric_data(
    points: usize,
    opts: &SolveOptions,
) -> Result<Vec<AsymmetricCurve>, CliError> {
    let pressures = log_space(1e-6, 1.0, points);
    let outline_p = [0.0, 10f64.powf(-2.5), 10f64.powf(-0.5)];
    let out: Result<Vec<_>, turgor::Error> = paper::figure5_cells()
        .into_par_iter()
        .map(|(panel, th, asym, cell)| {
            let mut rows = Vec::new();
            sweep_pressures(&cell, &pressures, 0.0, opts, |e| {
                rows.push(e);
                Ok(())
            })?;
            let resp = flaccid_response(&cell, opts)?;
            let small = pressures
                .iter()
                .filter(|&&p| p <= 1e-3)
                .map(|&p| (p, resp.kappa_eff_hat(&cell, cell.pressure_from_hat(p))))
                .collect();
            let large = pressures
                .iter()
                .filter(|&&p| p >= 1e-3)
                .filter_map(|&p| {
                    membrane_limit(&cell, cell.pressure_from_hat(p))
                        .ok()
                        .map(|m| (p, m.kappa_eff_hat))
                })
                .collect();
            let mut outlines = Vec::new();
            for &p in &outline_p {
                outlines.push(
                    solve(
                        &cell,
                        &Load {
                            pressure: cell.pressure_from_hat(p),
                            moment: 0.0,
                        },
                        opts,
                    )?
                    .shape(),
                );
            }
            let label = format!("{}, Θavg = {th}", asym.label());
            Ok(AsymmetricCurve {
                panel,
                label,
                rows,
                small,
                large,
                outlines,
            })
        })
        .collect();
    Ok(out?)
}

const ASYM_COLOURS: [RGBColor; 8] = [
    RGBColor(0x1f, 0x4e, 0xa8),
    RGBColor(0x4a, 0x8f, 0xd8),
    RGBColor(0x8e, 0xc3, 0xf0),
    RGBColor(0xd9, 0xb4, 0x00),
    RGBColor(0x3c, 0xa0, 0x3c),
    RGBColor(0x9a, 0xd0, 0x6a),
    RGBColor(0x1f, 0x4e, 0xa8),
    RGBColor(0x3c, 0xa0, 0x3c),
];

/// Draw a cell outline (both walls and lateral walls) scaled into the pixel box.
pub(crate) fn outline_element(
    shape: &Shape,
    centre: (i32, i32),
    scale: f64,
    colour: RGBColor,
) -> Vec<PathElement<(i32, i32)>> {
    let px = |x: f64, z: f64| (centre.0 + (x * scale) as i32, centre.1 - (z * scale) as i32);
    let wall = |p: &turgor::equilibrium::WallProfile| {
        p.x.iter()
            .zip(&p.z)
            .map(|(&x, &z)| px(x, z))
            .collect::<Vec<_>>()
    };
    let style = colour.stroke_width(2);
    vec![
        PathElement::new(wall(&shape.top), style),
        PathElement::new(wall(&shape.bottom), style),
        PathElement::new(
            shape
                .left_lateral
                .iter()
                .map(|p| px(p[0], p[1]))
                .collect::<Vec<_>>(),
            style,
        ),
        PathElement::new(
            shape
                .right_lateral
                .iter()
                .map(|p| px(p[0], p[1]))
                .collect::<Vec<_>>(),
            style,
        ),
    ]
}

fn draw_fig5<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, data: &[AsymmetricCurve]) -> Draw {
    let panels = root.split_evenly((1, 2));
    for (k, panel) in panels.iter().enumerate() {
        let name = if k == 0 { 'a' } else { 'b' };
        let curves: Vec<(usize, &AsymmetricCurve)> = data
            .iter()
            .enumerate()
            .filter(|(_, c)| c.panel == name)
            .collect();
        let (plot, strip) = panel.split_vertically(panel.dim_in_pixel().1 - 150);
        let lo = curves
            .iter()
            .flat_map(|(_, c)| c.rows.iter().map(|e| e.kappa_eff_hat))
            .fold(f64::INFINITY, f64::min)
            .min(0.0);
        let hi = curves
            .iter()
            .flat_map(|(_, c)| c.rows.iter().map(|e| e.kappa_eff_hat))
            .fold(f64::NEG_INFINITY, f64::max)
            .max(0.0);
        let pad = 0.1 * (hi - lo).max(1e-3);
        let mut chart = ChartBuilder::on(&plot)
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(65)
            .caption(
                if k == 0 {
                    "Fig. 5(a): mechanical asymmetry"
                } else {
                    "Fig. 5(b): geometric asymmetry"
                },
                (FONT, 18),
            )
            .build_cartesian_2d((1e-6f64..1f64).log_scale(), (lo - pad)..(hi + pad))
            .t()?;
        chart
            .configure_mesh()
            .x_desc("pressure P = p L̄ / Ȳ")
            .y_desc("L_L κeff")
            .x_label_formatter(&|x| pow10_label(*x))
            // A tick at −0 (round-off) was labelled "-0.000".
            .y_label_formatter(&|y| format!("{:.3}", if y.abs() < 1e-12 { 0.0 } else { *y }))
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 15))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .t()?;
        for (i, c) in &curves {
            let colour = ASYM_COLOURS[*i % ASYM_COLOURS.len()];
            let pts: Vec<(f64, f64)> = c
                .rows
                .iter()
                .map(|e| (e.pressure_hat, e.kappa_eff_hat))
                .collect();
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                .t()?
                .label(c.label.clone())
                .legend(move |(x, y)| Circle::new((x + 8, y), 4, colour.filled()));
            chart
                .draw_series(DashedLineSeries::new(
                    c.small.clone(),
                    6,
                    4,
                    colour.stroke_width(2),
                ))
                .t()?;
            chart
                .draw_series(LineSeries::new(c.large.clone(), colour.stroke_width(2)))
                .t()?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft, 12)?;
        chart
            .draw_series(std::iter::once(Text::new(
                "dashed: small-P asymptote; solid: membrane limit",
                (2e-6, lo - 0.6 * pad),
                (FONT, 12),
            )))
            .t()?;
        // Cell outlines at P = 0, 10^-2.5, 10^-0.5 (left to right), one row per curve.
        let (w, h) = strip.dim_in_pixel();
        // Outlines of the first asymmetry of each Θ_avg (R_E in panel a), to keep them legible.
        let shown: Vec<&(usize, &AsymmetricCurve)> = curves
            .iter()
            .filter(|(_, c)| !c.label.starts_with("R_h"))
            .collect();
        let rows = shown.len().max(1) as i32;
        let cell_w = w as i32 / 3;
        let row_h = h as i32 / rows;
        let scale = 0.6 * (row_h as f64).min(0.5 * cell_w as f64);
        strip
            .draw(&Text::new(
                "outlines at P = 0, 10⁻²·⁵, 10⁻⁰·⁵",
                (5, 0),
                (FONT, 12),
            ))
            .t()?;
        for (r, (i, c)) in shown.iter().enumerate() {
            let colour = ASYM_COLOURS[*i % ASYM_COLOURS.len()];
            for (j, s) in c.outlines.iter().enumerate() {
                let centre = (
                    cell_w * j as i32 + cell_w / 2,
                    row_h * r as i32 + row_h / 2 + 6,
                );
                for e in outline_element(s, centre, scale / 1.0, colour) {
                    strip.draw(&e).t()?;
                }
            }
        }
    }
    Ok(())
}

/// The actuator of §V: κ_eff against Δp for a range of moduli.
pub fn actuator_data(
    moduli: &[f64],
    opts: &SolveOptions,
) -> Result<Vec<(f64, Vec<Equilibrium>)>, CliError> {
    let pressures: Vec<f64> = (0..=20).map(|i| 500.0 * i as f64).collect();
    let out: Result<Vec<_>, turgor::Error> = moduli
        .par_iter()
        .map(|&e| {
            let mut rows = Vec::new();
            sweep_pressures(&paper::actuator_cell(e), &pressures, 0.0, opts, |eq| {
                rows.push(eq);
                Ok(())
            })?;
            Ok((e, rows))
        })
        .collect();
    Ok(out?)
}

fn draw_actuator<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    data: &[(f64, Vec<Equilibrium>)],
) -> Draw {
    require_finite_plot(
        "actuator curvatures",
        data.iter().flat_map(|(_, r)| r.iter().map(|e| e.kappa_eff)),
    )?;
    let hi = (data
        .iter()
        .flat_map(|(_, r)| r.iter().map(|e| e.kappa_eff.abs()))
        .fold(0.0, f64::max)
        * 1.1)
        .max(1e-9);
    let mut chart = ChartBuilder::on(root)
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(65)
        .caption(
            "3D-printed actuator (L_L = 10 mm, L± = 20 mm, h = 1 mm, Θ₊ = 0, Θ₋ = π/2)",
            (FONT, 16),
        )
        .build_cartesian_2d(0f64..10f64, 0f64..hi)
        .t()?;
    chart
        .configure_mesh()
        .x_desc("Δp (kPa)")
        .y_desc("|κeff| (1/m)")
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .draw()
        .t()?;
    for (i, (e, rows)) in data.iter().enumerate() {
        let colour = THETA_COLOURS[i % THETA_COLOURS.len()];
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .map(|r| (r.load.pressure / 1e3, r.kappa_eff.abs()))
            .collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))
            .t()?
            .label(format!("E = {:.2} MPa", e / 1e6))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2))
            });
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 2, colour.filled())))
            .t()?;
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight, 13)
}

/// Per clamping angle its label and the shapes at several 𝒫 ([`outline_data`]).
pub type Outlines = Vec<(String, Vec<(f64, Shape)>)>;

/// Outlines to scale: the three regimes of Fig. 2 (Θ > Θ_max, Θ_max, Θ < Θ_max) at several 𝒫.
pub fn outline_data(opts: &SolveOptions) -> Result<Outlines, CliError> {
    let tm = theta_max(paper::ASPECT);
    let thetas = [
        (3.0 * PI / 8.0, "① Θ = 3π/8 > Θmax".to_string()),
        (tm, format!("② Θ = Θmax = {tm:.3}")),
        (PI / 8.0, "③ Θ = π/8 < Θmax".to_string()),
    ];
    let pressures = [0.0, 1e-3, 1e-1, 0.5];
    let out: Result<Vec<_>, turgor::Error> = thetas
        .into_par_iter()
        .map(|(t, label)| {
            let cell = Cell::symmetric(paper::ASPECT, paper::BENDING, t)?;
            let mut v = Vec::new();
            sweep_pressures(&cell, &pressures, 0.0, opts, |e| {
                v.push((e.pressure_hat, e.shape()));
                Ok(())
            })?;
            Ok((label, v))
        })
        .collect();
    Ok(out?)
}

fn draw_outlines<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    data: &[(String, Vec<(f64, Shape)>)],
) -> Draw {
    let (w, h) = root.dim_in_pixel();
    let rows = data.len() as i32;
    let cols = data.first().map(|d| d.1.len()).unwrap_or(1) as i32;
    let cw = w as i32 / cols;
    let rh = (h as i32 - 30) / rows;
    let scale = 0.3 * cw.min(rh * 2) as f64;
    root.draw(&Text::new(
        "cell outlines to scale (A = 1/2, B = 10⁻⁴; unit length L)",
        (10, 5),
        (FONT, 16),
    ))
    .t()?;
    for (r, (label, shapes)) in data.iter().enumerate() {
        let y0 = 30 + rh * r as i32;
        root.draw(&Text::new(label.clone(), (10, y0 + 4), (FONT, 14)))
            .t()?;
        for (c, (p, shape)) in shapes.iter().enumerate() {
            let centre = (cw * c as i32 + cw / 2, y0 + rh / 2 + 10);
            let colour = THETA_COLOURS[(r * 2).min(4)];
            for e in outline_element(shape, centre, scale, colour) {
                root.draw(&e).t()?;
            }
            let txt = if *p == 0.0 {
                "P = 0".to_string()
            } else {
                format!("P = {p:e}")
            };
            root.draw(&Text::new(txt, (centre.0 - 30, y0 + rh - 18), (FONT, 13)))
                .t()?;
        }
    }
    Ok(())
}

/// Everything `turgor figures` and `turgor report` compute.
pub struct FigureData {
    /// Figs. 2–3.
    pub symmetric: SymmetricData,
    /// Fig. 5.
    pub asymmetric: Vec<AsymmetricCurve>,
    /// §V actuator.
    pub actuator: Vec<(f64, Vec<Equilibrium>)>,
    /// Outlines.
    pub outlines: Vec<(String, Vec<(f64, Shape)>)>,
    /// The same under the consistent closure (docs/model.md §3.2), and reciprocity.
    pub closures: crate::closures::ClosureData,
    /// Chains of cells (docs/model.md §8): the device, end effects, a sagging leaf.
    pub chains: crate::chain_studies::ChainData,
    /// Folds and snap-through (issue 18): moment branches through their folds, fold moments.
    pub folds: crate::fold_studies::FoldData,
}

/// Compute all figure data.
pub fn compute(moduli: &[f64], opts: &SolveOptions) -> Result<FigureData, CliError> {
    Ok(FigureData {
        symmetric: symmetric_data(61, opts)?,
        asymmetric: asymmetric_data(49, opts)?,
        actuator: actuator_data(moduli, opts)?,
        outlines: outline_data(opts)?,
        closures: crate::closures::compute(moduli, opts)?,
        chains: crate::chain_studies::compute(moduli, opts)?,
        folds: crate::fold_studies::compute(opts)?,
    })
}

/// Draw all figures into `dir` (created if needed). Returns the files written.
pub fn draw_all(dir: &OutputDir, data: &FigureData) -> Result<Vec<PathBuf>, CliError> {
    register_font();
    // One drawing function serves both backends (closures cannot be generic, hence the macro).
    macro_rules! figure {
        ($stem:literal, $size:expr, $draw:ident, $data:expr) => {
            render_png_svg(dir, $stem, $size, &|a| $draw(a, $data), &|a| {
                $draw(a, $data)
            })?
        };
    }
    let mut files = Vec::new();
    files.extend(figure!("fig2", (1300, 560), draw_fig2, &data.symmetric));
    files.extend(figure!("fig3", (900, 620), draw_fig3, &data.symmetric));
    files.extend(figure!("fig5", (1300, 720), draw_fig5, &data.asymmetric));
    files.extend(figure!(
        "actuator",
        (900, 560),
        draw_actuator,
        &data.actuator
    ));
    files.extend(figure!(
        "outlines",
        (1000, 560),
        draw_outlines,
        &data.outlines
    ));
    // The closures compared (the report's section on them).
    let c = &data.closures;
    use crate::closures::{draw_actuator as act, draw_fig3 as fig3, draw_flaccid as flaccid};
    files.extend(render_png_svg(
        dir,
        "closure_fig3",
        (900, 620),
        &|a| fig3(a, &data.symmetric, &c.symmetric),
        &|a| fig3(a, &data.symmetric, &c.symmetric),
    )?);
    files.extend(render_png_svg(
        dir,
        "closure_flaccid",
        (1300, 560),
        &|a| flaccid(a, &c.flaccid),
        &|a| flaccid(a, &c.flaccid),
    )?);
    files.extend(render_png_svg(
        dir,
        "closure_actuator",
        (1300, 560),
        &|a| act(a, &data.actuator, &c.actuator, &c.actuator_wide),
        &|a| act(a, &data.actuator, &c.actuator, &c.actuator_wide),
    )?);
    files.extend(crate::chain_studies::draw(dir, &data.chains)?);
    files.extend(crate::fold_studies::draw(dir, &data.folds)?);
    Ok(files)
}
