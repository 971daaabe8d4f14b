//! The report's section "Folds and snap-through" (issue 18, [`turgor::folds`]): moment–
//! curvature curves traced through their folds (`fold_curves`), the fold moment against the
//! pressure at the paper's five angles (`fold_moments`) and outlines along one branch
//! (`fold_outlines`). The data are computed once, in [`compute`].

use crate::closures::{line, style_entry, with, DASHED, DOTTED, MODELS};
use crate::figures::{
    legend, outline_element, pow10_label, require_finite_plot, Draw, OrText, FONT, THETA_COLOURS,
};
use crate::CliError;
use plotters::coord::Shift;
use plotters::prelude::*;
use rayon::prelude::*;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
use turgor::equilibrium::Shape;
use turgor::folds::{fold_moment, trace, Trace, TraceOptions, Vary};
use turgor::paper::{self, log_space};
use turgor::validity::Warning;
use turgor::{Cell, Equilibrium, Load, SolveOptions};

/// The stems of the figures [`draw`] writes.
pub const STEMS: [&str; 3] = ["fold_curves", "fold_moments", "fold_outlines"];

/// The pressures `𝒫` of the moment–curvature curves (and of the traces at 𝒫 = 0, which the
/// section's table shows but the figure does not: they are the 10⁻⁶ curves to the eye).
pub const CURVE_PRESSURES: [f64; 4] = [1e-6, 1e-4, 1e-3, 1e-2];

/// The clamping angles of the moment–curvature panels: a fold of a buckling surface wall at
/// Θ = π/2 (small 𝒫), folds at large rotations at Θ = π/4.
pub const CURVE_THETAS: [(f64, &str); 2] = [(FRAC_PI_2, "π/2"), (FRAC_PI_4, "π/4")];

/// Pressures of the fold-moment curves: log-spaced from 10⁻⁶ to 10⁻².
pub const MOMENT_PRESSURES: usize = 11;

/// The error target of the outputs along the traced curves (the report's speed: these are
/// plotted); the fold moments of the table and of `fold_moments` use the report's own.
pub const CURVE_ERROR_TOL: f64 = 1e-4;

/// Largest number of points of a traced curve.
pub const TRACE_POINTS: usize = 200;

/// The branch whose outlines are drawn: `(Θ, its label, 𝒫)`, consistent closure.
pub const OUTLINE_BRANCH: (f64, &str, f64) = (FRAC_PI_2, "π/2", 1e-6);

/// One state of a traced curve.
#[derive(Debug, Clone)]
pub struct CurvePoint {
    /// `L_L κ_eff`.
    pub kappa_hat: f64,
    /// `μ̂ = μ/(Ȳ L_L)`.
    pub moment_hat: f64,
    /// The rotation of the lateral walls.
    pub phi: f64,
    /// Unstable directions (consistent closure).
    pub unstable: Option<usize>,
    /// The walls touch or cross.
    pub contact: bool,
}

/// A moment branch from μ = 0 traced through its folds.
#[derive(Debug, Clone)]
pub struct Curve {
    /// Clamping angle.
    pub theta: f64,
    /// Its label.
    pub theta_label: &'static str,
    /// `𝒫`.
    pub pressure: f64,
    /// Index in [`MODELS`] (0: the paper's closure, 1: the consistent one).
    pub model: usize,
    /// The states in order of arclength.
    pub points: Vec<CurvePoint>,
    /// The folds' indices in `points`.
    pub folds: Vec<usize>,
    /// Why the trace ended.
    pub stop: String,
}

fn contact(eq: &Equilibrium) -> bool {
    eq.warnings().iter().any(Warning::is_contact)
}

impl Curve {
    fn of(theta: f64, theta_label: &'static str, pressure: f64, model: usize, t: &Trace) -> Self {
        Self {
            theta,
            theta_label,
            pressure,
            model,
            points: t
                .points
                .iter()
                .map(|p| CurvePoint {
                    kappa_hat: p.equilibrium.kappa_eff_hat,
                    moment_hat: p.load_hat,
                    phi: p.equilibrium.phi,
                    unstable: p.unstable_directions,
                    contact: contact(&p.equilibrium),
                })
                .collect(),
            folds: t.folds.iter().map(|f| f.point).collect(),
            stop: t.stop.clone(),
        }
    }

    /// The first fold's state.
    pub fn fold(&self) -> Option<&CurvePoint> {
        self.folds.first().map(|&i| &self.points[i])
    }

    /// The states past the first fold.
    pub fn past_fold(&self) -> &[CurvePoint] {
        self.folds
            .first()
            .map_or(&[][..], |&i| &self.points[i + 1..])
    }

    /// The smallest moment reached past the first fold (the branch's return towards μ = 0).
    pub fn return_minimum(&self) -> Option<&CurvePoint> {
        self.past_fold()
            .iter()
            .min_by(|a, b| a.moment_hat.total_cmp(&b.moment_hat))
    }

    /// The first state whose walls touch or cross.
    pub fn first_contact(&self) -> Option<&CurvePoint> {
        self.points.iter().find(|p| p.contact)
    }

    /// The unstable-direction counts before the first fold and between it and the next one
    /// (sorted, without repeats); empty without counts.
    pub fn counts_around_fold(&self) -> (Vec<usize>, Vec<usize>) {
        let Some(&f) = self.folds.first() else {
            return (vec![], vec![]);
        };
        let end = self.folds.get(1).copied().unwrap_or(self.points.len());
        let set = |pts: &[CurvePoint]| {
            let mut v: Vec<usize> = pts.iter().filter_map(|p| p.unstable).collect();
            v.sort_unstable();
            v.dedup();
            v
        };
        (set(&self.points[..f]), set(&self.points[f + 1..end]))
    }
}

/// The fold moment at one pressure.
#[derive(Debug, Clone, Copy)]
pub struct FoldMomentPoint {
    /// `𝒫`.
    pub pressure: f64,
    /// `μ̂` at the first fold, if there is one up to [`turgor::folds::FOLD_MOMENT_BOUND`].
    pub moment_hat: Option<f64>,
    /// The walls touch or cross at the fold (the model's fold, not the cell's).
    pub past_contact: bool,
}

/// The fold moment against the pressure at one angle under one closure.
#[derive(Debug, Clone)]
pub struct FoldMomentCurve {
    /// Index in [`paper::FIGURE_THETAS`] (and the colour).
    pub theta_index: usize,
    /// Index in [`MODELS`] (0 or 1).
    pub model: usize,
    /// Per pressure, increasing.
    pub points: Vec<FoldMomentPoint>,
}

impl FoldMomentCurve {
    /// The point at `pressure` (to 1e-9 relative).
    pub fn at(&self, pressure: f64) -> Option<&FoldMomentPoint> {
        self.points
            .iter()
            .find(|p| (p.pressure / pressure - 1.0).abs() < 1e-9)
    }
}

/// One outline of [`FoldData::outlines`].
pub struct OutlineState {
    /// What the state is ("μ = 0", "the fold", …).
    pub title: String,
    /// Its numbers.
    pub numbers: String,
    /// The outline.
    pub shape: Shape,
    /// Unstable directions.
    pub unstable: Option<usize>,
    /// The walls touch or cross.
    pub contact: bool,
}

/// Everything the section shows.
pub struct FoldData {
    /// The traced curves ([`CURVE_THETAS`] × (0 and [`CURVE_PRESSURES`]) × both closures).
    pub curves: Vec<Curve>,
    /// The fold moments ([`paper::FIGURE_THETAS`] × both closures).
    pub moments: Vec<FoldMomentCurve>,
    /// States of the [`OUTLINE_BRANCH`].
    pub outlines: Vec<OutlineState>,
}

/// The report's options for the traces: `opts` with the model `MODELS[model]` and the error
/// target `error_tol` (never tighter than `opts`').
pub fn fold_options(opts: &SolveOptions, model: usize, error_tol: f64) -> SolveOptions {
    SolveOptions {
        error_tol: opts.error_tol.max(error_tol),
        ..with(opts, MODELS[model])
    }
}

/// The outlines drawn: μ = 0, the fold, a state past it before contact, the first contact
/// and the last state followed.
fn outline_states(t: &Trace) -> Vec<OutlineState> {
    let Some(f) = t.folds.first().map(|f| f.point) else {
        return vec![];
    };
    let n = t.points.len();
    let past = (f + 1..n).find(|&i| t.points[i].equilibrium.phi >= 0.4);
    let touch = (f + 1..n).find(|&i| contact(&t.points[i].equilibrium));
    let picks = [
        (Some(0), "μ = 0"),
        (Some(f), "the fold (largest μ)"),
        (past.filter(|&i| Some(i) < touch), "past the fold"),
        (touch, "walls touch or cross"),
        (Some(n - 1), "last state followed"),
    ];
    picks
        .into_iter()
        .filter_map(|(i, title)| {
            let p = &t.points[i?];
            Some(OutlineState {
                title: title.to_string(),
                numbers: format!("μ̂ = {:.3e}, φ = {:.3}", p.load_hat, p.equilibrium.phi),
                shape: p.equilibrium.shape(),
                unstable: p.unstable_directions,
                contact: contact(&p.equilibrium),
            })
        })
        .collect()
}

/// Compute the section's data (in parallel).
pub fn compute(opts: &SolveOptions) -> Result<FoldData, CliError> {
    let mut jobs = Vec::new();
    for &(theta, label) in &CURVE_THETAS {
        for p in std::iter::once(0.0).chain(CURVE_PRESSURES) {
            for model in 0..2 {
                jobs.push((theta, label, p, model));
            }
        }
    }
    let traced: Result<Vec<(Curve, Vec<OutlineState>)>, turgor::Error> = jobs
        .into_par_iter()
        .map(|(theta, label, p, model)| {
            let cell = Cell::symmetric(paper::ASPECT, paper::BENDING, theta)?;
            let t = trace(
                &cell,
                &Load {
                    pressure: p,
                    moment: 0.0,
                },
                &TraceOptions {
                    vary: Vary::Moment,
                    direction: 1.0,
                    range: (-1.0, 1.0),
                    max_points: TRACE_POINTS,
                    max_folds: Some(2),
                    solve: fold_options(opts, model, CURVE_ERROR_TOL),
                },
                |_, _| Ok(()),
            )?;
            let outlines = if (theta, p, model) == (OUTLINE_BRANCH.0, OUTLINE_BRANCH.2, 1) {
                outline_states(&t)
            } else {
                vec![]
            };
            Ok((Curve::of(theta, label, p, model, &t), outlines))
        })
        .collect();
    let mut curves = Vec::new();
    let mut outlines = Vec::new();
    for (c, o) in traced? {
        curves.push(c);
        outlines.extend(o);
    }
    let pressures = log_space(1e-6, 1e-2, MOMENT_PRESSURES);
    let grid: Vec<(usize, usize, f64)> = (0..paper::FIGURE_THETAS.len())
        .flat_map(|i| (0..2).flat_map(move |m| (0..MOMENT_PRESSURES).map(move |k| (i, m, k))))
        .map(|(i, m, k)| (i, m, pressures[k]))
        .collect();
    let folds: Result<Vec<FoldMomentPoint>, turgor::Error> = grid
        .par_iter()
        .map(|&(i, m, p)| {
            let cell = Cell::symmetric(paper::ASPECT, paper::BENDING, paper::FIGURE_THETAS[i])?;
            let f = fold_moment(&cell, p, &fold_options(opts, m, opts.error_tol))?;
            Ok(FoldMomentPoint {
                pressure: p,
                moment_hat: f.moment_hat,
                past_contact: f.warnings.iter().any(Warning::is_contact),
            })
        })
        .collect();
    let moments = folds?
        .chunks(MOMENT_PRESSURES)
        .zip(grid.chunks(MOMENT_PRESSURES))
        .map(|(pts, g)| FoldMomentCurve {
            theta_index: g[0].0,
            model: g[0].1,
            points: pts.to_vec(),
        })
        .collect();
    Ok(FoldData {
        curves,
        moments,
        outlines,
    })
}

/// One colour per pressure of [`CURVE_PRESSURES`].
const PRESSURE_COLOURS: [RGBColor; 4] = [
    RGBColor(0x1f, 0x4e, 0xa8),
    RGBColor(0x21, 0x91, 0x8c),
    RGBColor(0xd9, 0x8c, 0x00),
    RGBColor(0xc0, 0x39, 0x2b),
];

/// `c` blended with white: the states past wall contact.
fn pale(c: RGBColor) -> RGBColor {
    let m = |v: u8| (0.35 * v as f64 + 0.65 * 255.0) as u8;
    RGBColor(m(c.0), m(c.1), m(c.2))
}

/// Split `pts` into runs of equal `key`, each run ending on the next one's first point (so
/// that the runs join).
fn runs<T, K: PartialEq + Copy>(pts: &[T], key: impl Fn(&T) -> K) -> Vec<(K, &[T])> {
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..=pts.len() {
        if i == pts.len() || key(&pts[i]) != key(&pts[start]) {
            out.push((key(&pts[start]), &pts[start..(i + 1).min(pts.len())]));
            start = i;
        }
    }
    out
}

/// Moment–curvature curves through the folds: one panel per angle of [`CURVE_THETAS`], one
/// colour per pressure; the consistent closure solid where stable and dashed where
/// unstable, the paper's dotted; pale past wall contact; folds circled (open: past contact).
pub fn draw_curves<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, data: &FoldData) -> Draw {
    require_finite_plot(
        "fold curves",
        data.curves
            .iter()
            .flat_map(|c| c.points.iter().flat_map(|p| [p.kappa_hat, p.moment_hat])),
    )?;
    let panels = root.split_evenly((1, 2));
    for (k, (&(theta, label), panel)) in CURVE_THETAS.iter().zip(panels.iter()).enumerate() {
        let shown: Vec<&Curve> = data
            .curves
            .iter()
            .filter(|c| c.theta == theta && c.pressure > 0.0)
            .collect();
        let all = || shown.iter().flat_map(|c| c.points.iter());
        let kmax = all().map(|p| p.kappa_hat).fold(1e-9, f64::max) * 1.03;
        let mmax = all().map(|p| p.moment_hat).fold(1e-12, f64::max) * 1.1;
        let mut chart = ChartBuilder::on(panel)
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .caption(
                format!(
                    "({}) Θ = {label} (A = 1/2, B = 10⁻⁴): moment against curvature",
                    if k == 0 { 'a' } else { 'b' }
                ),
                (FONT, 17),
            )
            .build_cartesian_2d(0f64..kmax, 0f64..mmax)
            .t()?;
        chart
            .configure_mesh()
            .x_desc("curvature L_L κeff")
            .y_desc("moment μ / (Y L_L)")
            .y_label_formatter(&|y| format!("{y:.3}"))
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 15))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .t()?;
        for c in &shown {
            let Some(j) = CURVE_PRESSURES.iter().position(|&p| p == c.pressure) else {
                continue;
            };
            let colour = PRESSURE_COLOURS[j];
            for ((unstable, touch), run) in runs(&c.points, |p| (p.unstable, p.contact)) {
                let dash = match (c.model, unstable) {
                    (0, _) => DOTTED,
                    (_, Some(0)) => None,
                    _ => DASHED,
                };
                let col = if touch { pale(colour) } else { colour };
                let pts = run.iter().map(|p| (p.kappa_hat, p.moment_hat)).collect();
                line(&mut chart, pts, col, dash)?;
            }
            for &f in &c.folds {
                let p = &c.points[f];
                let style = if p.contact {
                    colour.stroke_width(2)
                } else {
                    colour.filled()
                };
                chart
                    .draw_series(std::iter::once(Circle::new(
                        (p.kappa_hat, p.moment_hat),
                        6,
                        style,
                    )))
                    .t()?;
            }
            if c.model == 1 {
                chart
                    .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
                    .t()?
                    .label(format!("P = {}", pow10_label(c.pressure)))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3))
                    });
            }
        }
        if k == 0 {
            style_entry(&mut chart, "consistent, stable", BLACK, None)?;
            style_entry(
                &mut chart,
                "consistent, 1 unstable direction",
                BLACK,
                DASHED,
            )?;
            style_entry(&mut chart, "paper's closure (no energy)", BLACK, DOTTED)?;
            style_entry(&mut chart, "pale: walls touch or cross", pale(BLACK), None)?;
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .t()?
                .label("fold (open: past wall contact)")
                .legend(|(x, y)| Circle::new((x + 12, y), 5, BLACK.filled()));
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight, 12)?;
    }
    Ok(())
}

/// The fold moment `μ̂_max` against `𝒫` at the paper's five angles: the paper's closure
/// solid with circles, the consistent one dashed with triangles; open markers past wall
/// contact.
pub fn draw_moments<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, data: &FoldData) -> Draw {
    let values = || {
        data.moments
            .iter()
            .flat_map(|c| c.points.iter().filter_map(|p| p.moment_hat))
    };
    require_finite_plot("fold moments", values())?;
    let lo = values().fold(f64::INFINITY, f64::min).min(1e-2) / 1.15;
    let hi = values().fold(0.0, f64::max).max(lo * 2.0) * 1.15;
    let ticks: Vec<f64> = [
        1e-3, 2e-3, 3e-3, 4e-3, 5e-3, 6e-3, 8e-3, 1e-2, 1.5e-2, 2e-2, 3e-2, 5e-2, 1e-1,
    ]
    .into_iter()
    .filter(|t| (lo..=hi).contains(t))
    .collect();
    let mut chart = ChartBuilder::on(root)
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .caption(
            "Fold moment: the largest moment on the natural branch (A = 1/2, B = 10⁻⁴)",
            (FONT, 17),
        )
        .build_cartesian_2d(
            (1e-6f64 / 1.5..1e-2 * 1.5).log_scale(),
            (lo..hi).log_scale().with_key_points(ticks),
        )
        .t()?;
    chart
        .configure_mesh()
        .x_desc("pressure P = p L / Y")
        .y_desc("fold moment μmax / (Y L_L)")
        .x_label_formatter(&|x| pow10_label(*x))
        .y_label_formatter(&|y| format!("{y:.3}"))
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .t()?;
    for c in &data.moments {
        let colour = THETA_COLOURS[c.theta_index];
        let pts: Vec<(f64, f64, bool)> = c
            .points
            .iter()
            .filter_map(|p| p.moment_hat.map(|m| (p.pressure, m, p.past_contact)))
            .collect();
        let dash = if c.model == 0 { None } else { DASHED };
        line(
            &mut chart,
            pts.iter().map(|p| (p.0, p.1)).collect(),
            colour,
            dash,
        )?;
        let style = |past: bool| {
            if past {
                colour.stroke_width(2)
            } else {
                colour.filled()
            }
        };
        if c.model == 0 {
            chart
                .draw_series(
                    pts.iter()
                        .map(|&(p, m, past)| Circle::new((p, m), 5, style(past))),
                )
                .t()?
                .label(format!("Θ = {}", paper::FIGURE_THETA_LABELS[c.theta_index]))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3))
                });
        } else {
            chart
                .draw_series(
                    pts.iter()
                        .map(|&(p, m, _)| TriangleMarker::new((p, m), 7, colour.filled())),
                )
                .t()?;
            // Plotters fills every triangle: an open one is a white one inside.
            chart
                .draw_series(
                    pts.iter()
                        .filter(|q| q.2)
                        .map(|&(p, m, _)| TriangleMarker::new((p, m), 4, WHITE.filled())),
                )
                .t()?;
        }
    }
    style_entry(&mut chart, "paper's closure (circles)", BLACK, None)?;
    style_entry(&mut chart, "consistent closure (triangles)", BLACK, DASHED)?;
    chart
        .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
        .t()?
        .label("open marker: fold past wall contact")
        .legend(|(x, y)| Circle::new((x + 12, y), 5, BLACK.stroke_width(2)));
    legend(&mut chart, SeriesLabelPosition::UpperLeft, 12)
}

/// The largest coordinate of an outline (for a common scale).
fn extent(s: &Shape) -> f64 {
    let walls = [&s.top, &s.bottom]
        .into_iter()
        .flat_map(|w| w.x.iter().chain(&w.z).copied());
    let laterals = s
        .left_lateral
        .iter()
        .chain(&s.right_lateral)
        .flat_map(|p| *p);
    walls.chain(laterals).map(f64::abs).fold(1e-9, f64::max)
}

/// The outlines of [`FoldData::outlines`] side by side, to one scale: black where stable,
/// red where unstable, pale past wall contact.
pub fn draw_outlines<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, data: &FoldData) -> Draw {
    let states = &data.outlines;
    require_finite_plot("fold outlines", states.iter().map(|s| extent(&s.shape)))?;
    let (w, h) = root.dim_in_pixel();
    let (branch_theta, branch_p) = (OUTLINE_BRANCH.1, OUTLINE_BRANCH.2);
    root.draw(&Text::new(
        format!(
            "Along the moment branch of Θ = {branch_theta}, P = {}, consistent closure (A = 1/2, B = 10⁻⁴; to scale, unit L)",
            pow10_label(branch_p)
        ),
        (10, 6),
        (FONT, 16),
    ))
    .t()?;
    let cols = states.len().max(1) as i32;
    let cw = w as i32 / cols;
    let top = 34;
    let text_h = 44;
    let rh = h as i32 - top - text_h;
    let span = states.iter().map(|s| extent(&s.shape)).fold(1e-9, f64::max);
    let scale = 0.45 * (cw.min(rh) as f64) / span;
    for (c, s) in states.iter().enumerate() {
        let centre = (cw * c as i32 + cw / 2, top + rh / 2);
        let base = match s.unstable {
            Some(n) if n > 0 => RGBColor(0xc0, 0x39, 0x2b),
            _ => BLACK,
        };
        let colour = if s.contact { pale(base) } else { base };
        for e in outline_element(&s.shape, centre, scale, colour) {
            root.draw(&e).t()?;
        }
        let stability = match s.unstable {
            Some(0) => ", stable",
            Some(_) => ", unstable",
            None => "",
        };
        let x = cw * c as i32 + 8;
        root.draw(&Text::new(
            format!("{}{stability}", s.title),
            (x, top + rh + 2),
            (FONT, 14),
        ))
        .t()?;
        root.draw(&Text::new(
            s.numbers.clone(),
            (x, top + rh + 22),
            (FONT, 13),
        ))
        .t()?;
    }
    Ok(())
}

/// Draw the section's figures into `dir`.
pub fn draw(
    dir: &crate::files::OutputDir,
    data: &FoldData,
) -> Result<Vec<std::path::PathBuf>, CliError> {
    let mut files = Vec::new();
    files.extend(crate::figures::render_png_svg(
        dir,
        "fold_curves",
        (1400, 620),
        &|a| draw_curves(a, data),
        &|a| draw_curves(a, data),
    )?);
    files.extend(crate::figures::render_png_svg(
        dir,
        "fold_moments",
        (900, 620),
        &|a| draw_moments(a, data),
        &|a| draw_moments(a, data),
    )?);
    files.extend(crate::figures::render_png_svg(
        dir,
        "fold_outlines",
        (1300, 360),
        &|a| draw_outlines(a, data),
        &|a| draw_outlines(a, data),
    )?);
    Ok(files)
}
