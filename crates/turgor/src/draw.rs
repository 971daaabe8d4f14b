//! Pictures of equilibria as SVG text: the cell outline to scale, with its key numbers.
//!
//! One drawing for every place a cell is shown: the explorer page of `turgor serve` (its API
//! returns this SVG), the notebook display of the Python binding (`Equilibrium._repr_svg_`)
//! and anyone else. Plain text, no dependencies, no fonts to embed: the SVG is standalone
//! (inline styles only), so it can be saved, exported or embedded as it is.
//!
//! The outline is drawn in units of the mean surface-wall length `L̄` with equal scales on
//! both axes (to scale) and a scale bar of length `L̄`; `x` to the right and `z` up, the
//! origin (cross) midway between the lateral walls' midpoints (docs/model.md §1).

use crate::equilibrium::Shape;
use crate::solve::Equilibrium;
use crate::validity::Warning;
use std::fmt::Write as _;

/// How to draw a cell ([`cell_svg`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrawOptions {
    /// Width of the picture (CSS pixels).
    pub width: f64,
    /// Print the key numbers ([`key_numbers`]) and warnings below the outline.
    pub numbers: bool,
    /// Half-width and half-height of the frame, in units of `L̄`; `None`: fitted to the
    /// outline and rounded up to a multiple of [`FRAME_STEP`] (so that small changes keep the
    /// scale).
    pub extent: Option<[f64; 2]>,
    /// Largest number of vertices drawn per surface wall (the mesh nodes are subsampled
    /// evenly beyond it; the clamps' boundary layers keep their share of the adaptive mesh).
    pub max_points: usize,
}

impl Default for DrawOptions {
    fn default() -> Self {
        Self {
            width: 460.0,
            numbers: true,
            extent: None,
            max_points: 400,
        }
    }
}

/// How an output's error bound follows from the global error estimate
/// ([`Equilibrium::error_estimate`]: relative for some outputs, absolute for others).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// An input (no error).
    Exact,
    /// Bound `estimate × |value|`.
    Relative,
    /// Bound `estimate`.
    Absolute,
}

/// One key number of an equilibrium, as shown on the page and in notebooks.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyNumber {
    /// The output's key (the command line's JSON key, e.g. `w_hat`).
    pub key: &'static str,
    /// Its symbol (`ŵ`).
    pub symbol: &'static str,
    /// Its meaning, in a few words.
    pub meaning: &'static str,
    /// Its value.
    pub value: f64,
    /// Its error bound from the error estimate (`None` for inputs).
    pub error: Option<f64>,
}

/// `B_eff/(Ȳ L_L²/2)`: the paper's `B̂_eff` for a symmetric cell (the library's
/// `b_eff_hat`), and the same normalization, with the mean stretching modulus `Ȳ`, for an
/// asymmetric one. `None` at a non-zero moment (where `B_eff` is not defined).
pub fn b_eff_normalized(eq: &Equilibrium) -> Option<f64> {
    eq.b_eff_hat
        .or_else(|| eq.b_eff.map(|b| b / eq.cell.bending_modulus_scale()))
}

/// The key numbers of an equilibrium: the load, then `ŵ, t̂, Â, φ, κ̂_eff, B̂_eff, K̂_2D,
/// Ŷ_eff, ε_max` with their error bounds (undefined ones left out).
pub fn key_numbers(eq: &Equilibrium) -> Vec<KeyNumber> {
    use ErrorKind::*;
    let est = eq.error_estimate;
    let rows: [(&str, &str, &str, Option<f64>, ErrorKind); 11] = [
        (
            "pressure",
            "𝒫",
            "pressure pL̄/Ȳ",
            Some(eq.pressure_hat),
            Exact,
        ),
        (
            "moment",
            "μ̂",
            "moment μ/(Ȳ L_L)",
            Some(eq.moment_hat),
            Exact,
        ),
        ("w_hat", "ŵ", "width w/L̄", Some(eq.w_hat), Relative),
        (
            "t_hat",
            "t̂",
            "lateral length t/L_L",
            Some(eq.t_hat),
            Relative,
        ),
        (
            "area_hat",
            "Â",
            "area A/(L_L L̄)",
            Some(eq.area_hat),
            Relative,
        ),
        (
            "phi",
            "φ",
            "lateral-wall angle (rad)",
            Some(eq.phi),
            Absolute,
        ),
        (
            "kappa_eff_hat",
            "κ̂_eff",
            "curvature L_L κ_eff",
            Some(eq.kappa_eff_hat),
            Absolute,
        ),
        (
            "b_eff_hat",
            "B̂_eff",
            "bending modulus B_eff/(Ȳ L_L²/2)",
            b_eff_normalized(eq),
            Relative,
        ),
        (
            "k2d_hat",
            "K̂_2D",
            "bulk modulus K_2D L̄/Ȳ",
            eq.k2d_hat,
            Relative,
        ),
        (
            "y_eff_hat",
            "Ŷ_eff",
            "stretching modulus Y_eff/Ȳ",
            eq.y_eff_hat,
            Relative,
        ),
        (
            "strain_max",
            "ε_max",
            "largest wall strain",
            Some(eq.strain_max),
            Absolute,
        ),
    ];
    rows.into_iter()
        .filter_map(|(key, symbol, meaning, value, kind)| {
            let value = value?;
            let error = match kind {
                Exact => None,
                Relative => Some(est * value.abs()),
                Absolute => Some(est),
            };
            Some(KeyNumber {
                key,
                symbol,
                meaning,
                value,
                error,
            })
        })
        .collect()
}

/// `x` with `sig` significant digits, plainly between 1e-3 and 1e5, else as `1.2345×10⁻⁶`.
pub fn format_number(x: f64, sig: usize) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let sig = sig.max(1);
    let a = x.abs();
    if (1e-3..1e5).contains(&a) {
        let digits = a.log10().floor() as i32;
        let decimals = (sig as i32 - 1 - digits).max(0) as usize;
        let s = format!("{x:.decimals$}");
        // 0.99999 rounded may gain a digit; harmless.
        return s;
    }
    let s = format!("{x:.*e}", sig - 1);
    let (mantissa, exp) = s.split_once('e').unwrap_or((&s, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    format!("{mantissa}×10{}", superscript(exp))
}

/// A length in metres with a fitting unit (`50 µm`).
fn length(m: f64) -> String {
    let a = m.abs();
    let (scale, unit) = if a >= 1.0 || a == 0.0 {
        (1.0, "m")
    } else if a >= 1e-3 {
        (1e3, "mm")
    } else if a >= 1e-6 {
        (1e6, "µm")
    } else {
        (1e9, "nm")
    };
    format!("{} {unit}", format_number(m * scale, 3))
}

/// An error bound as `±7.5×10⁻¹²` (two significant digits).
fn format_error(e: f64) -> String {
    format!("±{}", format_number(e, 2))
}

fn superscript(n: i32) -> String {
    let digits = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if n < 0 {
        s.push('⁻');
    }
    for c in n.unsigned_abs().to_string().chars() {
        if let Some(d) = c.to_digit(10) {
            s.push(digits[d as usize]);
        }
    }
    s
}

/// Text with `&`, `<`, `>` and `"` escaped for XML.
pub fn escape(text: &str) -> String {
    let mut s = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => s.push_str("&amp;"),
            '<' => s.push_str("&lt;"),
            '>' => s.push_str("&gt;"),
            '"' => s.push_str("&quot;"),
            _ => s.push(c),
        }
    }
    s
}

/// Indices `0..n` subsampled to at most about `max` (first and last kept).
fn subsample(n: usize, max: usize) -> Vec<usize> {
    if n == 0 {
        return Vec::new();
    }
    let step = n.div_ceil(max.max(2)).max(1);
    let mut idx: Vec<usize> = (0..n).step_by(step).collect();
    if idx.last() != Some(&(n - 1)) {
        idx.push(n - 1);
    }
    idx
}

/// The closed outline in units of `lref`: top wall left to right, right lateral wall, bottom
/// wall right to left, left lateral wall (back to the start).
fn outline_points(shape: &Shape, lref: f64, max: usize) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
    let wall = |x: &[f64], z: &[f64]| -> Vec<[f64; 2]> {
        subsample(x.len().min(z.len()), max)
            .into_iter()
            .map(|i| [x[i] / lref, z[i] / lref])
            .collect()
    };
    (
        wall(&shape.top.x, &shape.top.z),
        wall(&shape.bottom.x, &shape.bottom.z),
    )
}

/// The cell's parameters in words: `𝒜, ℬ, Θ` of a symmetric cell; the walls' ratios too
/// for an asymmetric one.
fn cell_lines(c: &crate::walls::Cell) -> Vec<String> {
    if c.is_symmetric() {
        return vec![format!(
            "𝒜 = {}, ℬ = {}, Θ = {} ({}°)",
            format_number(c.aspect(), 5),
            format_number(c.bending_hat(), 4),
            format_number(c.top.clamp_angle, 5),
            format_number(c.top.clamp_angle.to_degrees(), 4)
        )];
    }
    vec![
        format!(
            "𝒜 = {}, ℬ₊ / ℬ₋ = {} / {}, Θ₊ / Θ₋ = {} / {}",
            format_number(c.aspect(), 4),
            format_number(c.top.bending_parameter(), 3),
            format_number(c.bottom.bending_parameter(), 3),
            format_number(c.top.clamp_angle, 4),
            format_number(c.bottom.clamp_angle, 4),
        ),
        format!(
            "L₋/L₊ = {}, Y₋/Y₊ = {}, E₋/E₊ = {}, h₋/h₊ = {}",
            format_number(c.bottom.length / c.top.length, 4),
            format_number(
                c.bottom.stretching_modulus() / c.top.stretching_modulus(),
                4
            ),
            format_number(c.bottom.youngs_modulus / c.top.youngs_modulus, 4),
            format_number(c.bottom.thickness / c.top.thickness, 4),
        ),
    ]
}

/// Write the scale bar at the bottom left of a plot `frame = (width, pad, plot height)` drawn
/// at `scale` pixels per `L̄`: the largest of `L̄`, `L̄/2`, `L̄/4`, `L̄/10`, … that fits beside
/// its label; `lref` is `L̄` in metres (1 for a dimensionless drawing); `note` is appended to
/// the label (dimensionless, physical).
fn scale_bar(s: &mut String, frame: (f64, f64, f64), scale: f64, lref: f64, note: (&str, &str)) {
    let (width, pad, plot_h) = frame;
    let room = width - 2.0 * pad - 90.0;
    let bar = [1.0, 0.5, 0.25, 0.1, 0.05, 0.025, 0.01]
        .into_iter()
        .find(|b| b * scale <= room)
        .unwrap_or(0.01);
    let by = plot_h - pad - 6.0;
    let fraction = if bar == 1.0 {
        String::new()
    } else {
        format!("{bar} ")
    };
    let label = if (lref - 1.0).abs() < 1e-12 {
        format!("{fraction}L̄{}", note.0)
    } else {
        format!("{fraction}L̄ = {}{}", length(bar * lref), note.1)
    };
    let _ = writeln!(
        s,
        r##"<g class="scalebar" stroke="#333" stroke-width="1.5"><line x1="{x1}" y1="{y}" x2="{x2}" y2="{y}"/><line x1="{x1}" y1="{ya}" x2="{x1}" y2="{yb}"/><line x1="{x2}" y1="{ya}" x2="{x2}" y2="{yb}"/></g><text x="{tx}" y="{ty}" fill="#333">{label}</text>"##,
        x1 = px(pad),
        x2 = px(pad + bar * scale),
        y = px(by),
        ya = px(by - 4.0),
        yb = px(by + 4.0),
        tx = px(pad + bar * scale + 6.0),
        ty = px(by + 4.5),
        label = escape(&label)
    );
}

/// A number for SVG coordinates (2 decimals of a pixel).
fn px(v: f64) -> String {
    let r = (v * 100.0).round() / 100.0;
    if r == 0.0 {
        "0".into()
    } else {
        format!("{r}")
    }
}

/// The frame's half-extent: the outline's largest |x| and |z| with a margin, rounded up to
/// a multiple of [`FRAME_STEP`] (so that a slider's small steps keep the scale).
fn fitted_extent(points: &[[f64; 2]]) -> [f64; 2] {
    let mut m = [0.0f64; 2];
    for p in points {
        for k in 0..2 {
            if p[k].is_finite() {
                m[k] = m[k].max(p[k].abs());
            }
        }
    }
    m.map(|v| ((v * 1.06 / FRAME_STEP).ceil() * FRAME_STEP).clamp(FRAME_STEP, 1e6))
}

/// The fitted frame grows in steps of this (units of `L̄`).
pub const FRAME_STEP: f64 = 0.25;

/// The cell outline of `eq` as a standalone SVG document, to scale, with a scale bar and
/// (with [`DrawOptions::numbers`]) the key numbers and warnings. The root element carries
/// the state as `data-` attributes (`data-pressure`, `data-moment`, `data-w-hat`, …, full
/// precision), the outline path `data-top-mid-z`/`data-bottom-mid-z` (the walls' mid-points,
/// units of `L̄`), for scripts and tests.
pub fn cell_svg(eq: &Equilibrium, opts: &DrawOptions) -> String {
    let shape = eq.shape();
    let warnings = crate::validity::warnings(eq);
    svg_of(eq, &shape, &warnings, opts)
}

/// [`cell_svg`] with the shape and warnings already computed.
pub fn svg_of(eq: &Equilibrium, shape: &Shape, warnings: &[Warning], opts: &DrawOptions) -> String {
    let lref = eq.cell.mean_length();
    let (top, bottom) = outline_points(shape, lref, opts.max_points.max(8));
    let lat = |e: [[f64; 2]; 2]| e.map(|p| [p[0] / lref, p[1] / lref]);
    let (left, right) = (lat(shape.left_lateral), lat(shape.right_lateral));
    let mut all: Vec<[f64; 2]> = top.iter().chain(&bottom).copied().collect();
    all.extend(left);
    all.extend(right);
    let [hx, hz] = match opts.extent {
        Some([x, z]) if x.is_finite() && z.is_finite() && x > 0.0 && z > 0.0 => [x, z],
        _ => fitted_extent(&all),
    };
    let width = if opts.width.is_finite() {
        opts.width.clamp(120.0, 4000.0)
    } else {
        460.0
    };
    let pad = 14.0;
    // Equal scales on both axes; a tall cell is limited to a square picture.
    let scale = ((width - 2.0 * pad) / (2.0 * hx)).min((width - 2.0 * pad) / (2.0 * hz));
    let plot_h = 2.0 * hz * scale + 2.0 * pad + 22.0; // room for the scale bar
    let cx = width / 2.0;
    let cz = pad + hz * scale;
    let to = |p: [f64; 2]| (cx + p[0] * scale, cz - p[1] * scale);

    let numbers = if opts.numbers {
        key_numbers(eq)
    } else {
        Vec::new()
    };
    let line_h = 17.0;
    let cols = 2usize;
    let rows = numbers.len().div_ceil(cols);
    let mut text_lines = rows;
    if opts.numbers {
        // The cell's lines, the error line, the warnings.
        text_lines += cell_lines(&eq.cell).len() + 1 + warnings.len();
    }
    let height = plot_h + text_lines as f64 * line_h + if opts.numbers { 8.0 } else { 0.0 };

    let mut s = String::with_capacity(16 * 1024);
    let record = [
        ("pressure", Some(eq.pressure_hat)),
        ("moment", Some(eq.moment_hat)),
        ("w-hat", Some(eq.w_hat)),
        ("t-hat", Some(eq.t_hat)),
        ("area-hat", Some(eq.area_hat)),
        ("phi", Some(eq.phi)),
        ("kappa-eff-hat", Some(eq.kappa_eff_hat)),
        ("b-eff-hat", b_eff_normalized(eq)),
        ("error-estimate", Some(eq.error_estimate)),
        ("scale", Some(scale)),
    ];
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" class="turgor-cell" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="Helvetica, Arial, sans-serif" font-size="13""#,
        w = px(width),
        h = px(height)
    );
    for (k, v) in record {
        if let Some(v) = v {
            let _ = write!(s, r#" data-{k}="{v:e}""#);
        }
    }
    s.push_str(">\n");
    let th = &eq.cell;
    let _ = writeln!(
        s,
        "<title>{}</title>",
        escape(&format!(
            "turgor cell: 𝒫 = {}, μ̂ = {}, Θ = {} / {}, 𝒜 = {}",
            format_number(eq.pressure_hat, 4),
            format_number(eq.moment_hat, 4),
            format_number(th.top.clamp_angle, 4),
            format_number(th.bottom.clamp_angle, 4),
            format_number(th.aspect(), 4)
        ))
    );
    let _ = writeln!(
        s,
        r##"<rect x="0" y="0" width="{}" height="{}" fill="#ffffff"/>"##,
        px(width),
        px(height)
    );
    // Axes through the origin (light) and the origin cross.
    let (x0, z0) = to([0.0, 0.0]);
    let _ = writeln!(
        s,
        r##"<g stroke="#c8c8c8" stroke-width="1" stroke-dasharray="4 4"><line x1="{}" y1="{}" x2="{}" y2="{}"/><line x1="{}" y1="{}" x2="{}" y2="{}"/></g>"##,
        px(pad),
        px(z0),
        px(width - pad),
        px(z0),
        px(x0),
        px(pad),
        px(x0),
        px(plot_h - 22.0 - pad)
    );
    // The interior, filled, as one closed path.
    let mut d = String::new();
    let mut first = true;
    let mut push = |p: [f64; 2], d: &mut String| {
        let (x, y) = to(p);
        let _ = write!(d, "{}{},{} ", if first { "M" } else { "L" }, px(x), px(y));
        first = false;
    };
    for &p in &top {
        push(p, &mut d);
    }
    push(right[0], &mut d);
    push(right[1], &mut d);
    for &p in bottom.iter().rev() {
        push(p, &mut d);
    }
    push(left[1], &mut d);
    push(left[0], &mut d);
    d.push('Z');
    let mid = |w: &crate::equilibrium::WallProfile| -> f64 {
        let n = w.z.len();
        if n == 0 {
            f64::NAN
        } else {
            w.z[n / 2] / lref
        }
    };
    let _ = writeln!(
        s,
        r##"<path class="outline" d="{d}" fill="#e3f1d9" stroke="none" data-top-mid-z="{:e}" data-bottom-mid-z="{:e}"/>"##,
        mid(&shape.top),
        mid(&shape.bottom)
    );
    let poly = |pts: &[[f64; 2]]| -> String {
        let mut t = String::new();
        for p in pts {
            let (x, y) = to(*p);
            let _ = write!(t, "{},{} ", px(x), px(y));
        }
        t.trim_end().to_string()
    };
    let _ = writeln!(
        s,
        r##"<polyline class="wall top" points="{}" fill="none" stroke="#2e6b1f" stroke-width="2.5" stroke-linejoin="round"/>"##,
        poly(&top)
    );
    let _ = writeln!(
        s,
        r##"<polyline class="wall bottom" points="{}" fill="none" stroke="#2e6b1f" stroke-width="2.5" stroke-linejoin="round"/>"##,
        poly(&bottom)
    );
    for (name, e) in [("left", left), ("right", right)] {
        let _ = writeln!(
            s,
            r##"<polyline class="wall lateral {name}" points="{}" fill="none" stroke="#7a5a2e" stroke-width="3.5" stroke-linecap="round"/>"##,
            poly(&e)
        );
    }
    let _ = writeln!(
        s,
        r##"<path d="M{},{} h8 M{},{} v8" stroke="#888" stroke-width="1" transform="translate(-4,-4)"/>"##,
        px(x0),
        px(z0 + 4.0),
        px(x0 + 4.0),
        px(z0)
    );
    scale_bar(&mut s, (width, pad, plot_h), scale, lref, ("", ""));
    if opts.numbers {
        let mut y = plot_h + 4.0;
        let c = &eq.cell;
        for line in cell_lines(c) {
            y += line_h;
            let _ = writeln!(
                s,
                r##"<text class="cell-line" x="{}" y="{}" fill="#333">{}</text>"##,
                px(pad),
                px(y),
                escape(&line)
            );
        }
        let colw = (width - 2.0 * pad) / cols as f64;
        for (i, k) in numbers.iter().enumerate() {
            let (r, col) = (i / cols, i % cols);
            let text = match k.error {
                Some(e) => format!(
                    "{} = {} {}",
                    k.symbol,
                    format_number(k.value, 7),
                    format_error(e)
                ),
                None => format!("{} = {}", k.symbol, format_number(k.value, 6)),
            };
            let _ = writeln!(
                s,
                r##"<text class="number" data-key="{}" data-value="{:e}" x="{}" y="{}" fill="#111">{}</text>"##,
                k.key,
                k.value,
                px(pad + col as f64 * colw),
                px(y + (r + 1) as f64 * line_h),
                escape(&text)
            );
        }
        y += (rows + 1) as f64 * line_h;
        let _ = writeln!(
            s,
            r##"<text class="error-line" x="{}" y="{}" fill="#555" font-size="12">error estimate {} ({} nodes, order {}); ± from it</text>"##,
            px(pad),
            px(y),
            escape(&format_number(eq.error_estimate, 2)),
            eq.nodes,
            eq.order()
        );
        for w in warnings {
            y += line_h;
            let _ = writeln!(
                s,
                r##"<text class="warning" x="{}" y="{}" fill="#b35900" font-size="12">⚠ {}</text>"##,
                px(pad),
                px(y),
                escape(&w.to_string())
            );
        }
    }
    s.push_str("</svg>\n");
    s
}

/// The key numbers of a chain ([`crate::chain::ChainEquilibrium`]): the rotation of its
/// last wall, the mean curvature, the tip, the total area and the largest strain, with their
/// bounds from the chain's error estimate (as it measures them: angles and curvatures
/// absolute, areas relative, positions relative to `1 +` the chain's extent).
pub fn chain_key_numbers(eq: &crate::chain::ChainEquilibrium) -> Vec<KeyNumber> {
    let est = eq.error_estimate;
    let strain = eq.cells.iter().map(|c| c.strain_max).fold(0.0, f64::max);
    let extent = eq
        .walls
        .iter()
        .map(|w| w.x_hat.abs().max(w.z_hat.abs()))
        .fold(0.0, f64::max);
    let rows: [(&'static str, &'static str, &'static str, f64, f64); 6] = [
        (
            "rotation",
            "β",
            "rotation φ₀ − φ_N of wall N (rad)",
            eq.rotation,
            est,
        ),
        (
            "mean_kappa_hat",
            "κ̂_mean",
            "mean curvature L_L β/Σw",
            eq.mean_kappa_hat,
            est,
        ),
        (
            "tip_x_hat",
            "x̂_tip",
            "wall N's centre x/L̄",
            eq.tip_x_hat,
            est * (1.0 + extent),
        ),
        (
            "tip_z_hat",
            "ẑ_tip",
            "wall N's centre z/L̄",
            eq.tip_z_hat,
            est * (1.0 + extent),
        ),
        (
            "area_hat",
            "Â",
            "total area A/(N L_L L̄)",
            eq.area_hat,
            est * eq.area_hat.abs(),
        ),
        ("strain_max", "ε_max", "largest wall strain", strain, est),
    ];
    rows.into_iter()
        .map(|(key, symbol, meaning, value, error)| KeyNumber {
            key,
            symbol,
            meaning,
            value,
            error: Some(error),
        })
        .collect()
}

/// A chain of cells as a standalone SVG document, to scale (units of `L̄`, `lref` in
/// metres for a physical chain, 1 for a dimensionless one): each cell filled, its surface walls
/// and the lateral walls drawn, wall 0 (clamped) marked, a scale bar, and with
/// [`DrawOptions::numbers`] the key numbers ([`chain_key_numbers`]) and warnings. The root
/// carries `data-cells`, `data-rotation`, `data-mean-kappa-hat`, `data-tip-x-hat`,
/// `data-tip-z-hat`; each cell's path is `class="cell"` with `data-cell` (1-based).
pub fn chain_svg(eq: &crate::chain::ChainEquilibrium, lref: f64, opts: &DrawOptions) -> String {
    let lref = if lref.is_finite() && lref > 0.0 {
        lref
    } else {
        1.0
    };
    let profiles = eq.profiles(lref, 1.0);
    let laterals: Vec<[[f64; 2]; 2]> = eq
        .lateral_walls(lref)
        .into_iter()
        .map(|w| w.map(|p| [p[0] / lref, p[1] / lref]))
        .collect();
    let n = eq.cells.len();
    let wall = |cell: usize, top: bool| -> Vec<[f64; 2]> {
        profiles
            .iter()
            .find(|p| p.cell == cell && p.top == top)
            .map(|p| {
                subsample(p.x.len().min(p.z.len()), opts.max_points.max(8))
                    .into_iter()
                    .map(|i| [p.x[i] / lref, p.z[i] / lref])
                    .collect()
            })
            .unwrap_or_default()
    };
    let cells: Vec<_> = (1..=n).map(|j| (wall(j, true), wall(j, false))).collect();
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in cells
        .iter()
        .flat_map(|(t, b)| t.iter().chain(b))
        .chain(laterals.iter().flatten())
    {
        for k in 0..2 {
            if p[k].is_finite() {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
    }
    if !(lo[0].is_finite() && hi[0].is_finite() && lo[1].is_finite() && hi[1].is_finite()) {
        (lo, hi) = ([-0.5, -0.5], [0.5, 0.5]);
    }
    let width = if opts.width.is_finite() {
        opts.width.clamp(120.0, 4000.0)
    } else {
        460.0
    };
    let pad = 14.0;
    let span = [
        (hi[0] - lo[0]).max(0.1) * 1.04,
        (hi[1] - lo[1]).max(0.1) * 1.04,
    ];
    let scale = ((width - 2.0 * pad) / span[0]).min(1.2 * (width - 2.0 * pad) / span[1]);
    let plot_h = span[1] * scale + 2.0 * pad + 22.0;
    let mid = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
    let to = |p: [f64; 2]| {
        (
            width / 2.0 + (p[0] - mid[0]) * scale,
            pad + span[1] * scale / 2.0 - (p[1] - mid[1]) * scale,
        )
    };
    let numbers = if opts.numbers {
        chain_key_numbers(eq)
    } else {
        Vec::new()
    };
    let line_h = 17.0;
    let rows = numbers.len().div_ceil(2);
    let text_lines = if opts.numbers {
        rows + 2 + eq.warnings.len()
    } else {
        0
    };
    let height = plot_h + text_lines as f64 * line_h + if opts.numbers { 8.0 } else { 0.0 };
    let mut s = String::with_capacity(32 * 1024);
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" class="turgor-chain" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="Helvetica, Arial, sans-serif" font-size="13" data-cells="{n}" data-rotation="{:e}" data-mean-kappa-hat="{:e}" data-tip-x-hat="{:e}" data-tip-z-hat="{:e}" data-error-estimate="{:e}" data-scale="{scale:e}">"#,
        eq.rotation,
        eq.mean_kappa_hat,
        eq.tip_x_hat,
        eq.tip_z_hat,
        eq.error_estimate,
        w = px(width),
        h = px(height),
    );
    s.push('\n');
    let _ = writeln!(
        s,
        "<title>{}</title>",
        escape(&format!(
            "turgor chain of {n} cells: rotation {}, mean κ̂ {}",
            format_number(eq.rotation, 4),
            format_number(eq.mean_kappa_hat, 4)
        ))
    );
    let _ = writeln!(
        s,
        r##"<rect x="0" y="0" width="{}" height="{}" fill="#ffffff"/>"##,
        px(width),
        px(height)
    );
    let poly = |pts: &[[f64; 2]]| -> String {
        let mut t = String::new();
        for p in pts {
            let (x, y) = to(*p);
            let _ = write!(t, "{},{} ", px(x), px(y));
        }
        t.trim_end().to_string()
    };
    for (j, (top, bottom)) in cells.iter().enumerate() {
        let (Some(l), Some(r)) = (laterals.get(j), laterals.get(j + 1)) else {
            continue;
        };
        let mut pts: Vec<[f64; 2]> = Vec::with_capacity(top.len() + bottom.len() + 4);
        pts.push(l[0]);
        pts.extend(top);
        pts.push(r[0]);
        pts.push(r[1]);
        pts.extend(bottom.iter().rev());
        pts.push(l[1]);
        let _ = writeln!(
            s,
            r##"<polygon class="cell" data-cell="{}" points="{}" fill="#e3f1d9" stroke="none"/>"##,
            j + 1,
            poly(&pts)
        );
        for w in [top, bottom] {
            let _ = writeln!(
                s,
                r##"<polyline class="wall surface" points="{}" fill="none" stroke="#2e6b1f" stroke-width="2" stroke-linejoin="round"/>"##,
                poly(w)
            );
        }
    }
    for (i, w) in laterals.iter().enumerate() {
        let colour = if i == 0 { "#333333" } else { "#7a5a2e" };
        let _ = writeln!(
            s,
            r##"<polyline class="wall lateral" data-wall="{i}" points="{}" fill="none" stroke="{colour}" stroke-width="{}" stroke-linecap="round"/>"##,
            poly(w),
            if i == 0 { 5 } else { 3 }
        );
    }
    scale_bar(
        &mut s,
        (width, pad, plot_h),
        scale,
        lref,
        (" · wall 0 clamped (dark)", " · wall 0 clamped"),
    );
    if opts.numbers {
        let mut y = plot_h + 4.0 + line_h;
        let _ = writeln!(
            s,
            r##"<text class="cell-line" x="{}" y="{}" fill="#333">{}</text>"##,
            px(pad),
            px(y),
            escape(&format!("a chain of {n} cells (consistent closure)"))
        );
        let colw = (width - 2.0 * pad) / 2.0;
        for (i, k) in numbers.iter().enumerate() {
            let text = match k.error {
                Some(e) => format!(
                    "{} = {} {}",
                    k.symbol,
                    format_number(k.value, 7),
                    format_error(e)
                ),
                None => format!("{} = {}", k.symbol, format_number(k.value, 6)),
            };
            let _ = writeln!(
                s,
                r##"<text class="number" data-key="{}" data-value="{:e}" x="{}" y="{}" fill="#111">{}</text>"##,
                k.key,
                k.value,
                px(pad + (i % 2) as f64 * colw),
                px(y + (i / 2 + 1) as f64 * line_h),
                escape(&text)
            );
        }
        y += (rows + 1) as f64 * line_h;
        let _ = writeln!(
            s,
            r##"<text class="error-line" x="{}" y="{}" fill="#555" font-size="12">error estimate {} ({} nodes); ± from it</text>"##,
            px(pad),
            px(y),
            escape(&format_number(eq.error_estimate, 2)),
            eq.nodes
        );
        for w in &eq.warnings {
            y += line_h;
            let _ = writeln!(
                s,
                r##"<text class="warning" x="{}" y="{}" fill="#b35900" font-size="12">⚠ {}</text>"##,
                px(pad),
                px(y),
                escape(w)
            );
        }
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{solve, Cell, Load, SolveOptions};

    fn default_eq() -> Equilibrium {
        let cell = Cell::symmetric(0.5, 1e-4, std::f64::consts::FRAC_PI_4).unwrap();
        solve(
            &cell,
            &Load {
                pressure: 0.1,
                moment: 0.0,
            },
            &SolveOptions::default(),
        )
        .unwrap()
    }

    #[test]
    fn numbers_format_plainly_or_with_powers_of_ten() {
        assert_eq!(format_number(0.8883098262, 6), "0.888310");
        assert_eq!(format_number(1.5224719, 4), "1.522");
        assert_eq!(format_number(7.54e-12, 2), "7.5×10⁻¹²");
        assert_eq!(format_number(-2.5e7, 3), "-2.50×10⁷");
        assert_eq!(format_number(0.0, 3), "0");
        assert_eq!(format_number(f64::NAN, 3), "NaN");
        assert_eq!(format_number(123.456, 4), "123.5");
        assert_eq!(escape("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
        assert_eq!(length(50e-6), "50.0 µm");
        assert_eq!(length(0.02), "20.0 mm");
    }

    #[test]
    fn the_svg_is_to_scale_and_carries_the_state() {
        let eq = default_eq();
        let svg = cell_svg(&eq, &DrawOptions::default());
        assert!(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
        assert!(svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains(&format!("data-w-hat=\"{:e}\"", eq.w_hat)));
        assert!(svg.contains("data-key=\"b_eff_hat\""));
        assert!(svg.contains("Hooke")); // ε_max = 0.051: the strain warning
                                        // Balanced tags (a cheap well-formedness check).
        for tag in ["svg", "text", "title", "g"] {
            let open =
                svg.matches(&format!("<{tag} ")).count() + svg.matches(&format!("<{tag}>")).count();
            let close = svg.matches(&format!("</{tag}>")).count();
            assert_eq!(open, close, "<{tag}>");
        }
        // Mid-points of the walls at ±(t/2 + arc height): symmetric about z = 0.
        let shape = eq.shape();
        let n = shape.top.z.len();
        assert!(svg.contains(&format!("data-top-mid-z=\"{:e}\"", shape.top.z[n / 2])));
        assert!((shape.top.z[n / 2] + shape.bottom.z[n / 2]).abs() < 1e-12);
        // Without numbers: no text but the scale bar's.
        let bare = cell_svg(
            &eq,
            &DrawOptions {
                numbers: false,
                ..DrawOptions::default()
            },
        );
        assert_eq!(bare.matches("<text").count(), 1);
    }

    #[test]
    fn key_numbers_bound_their_errors_from_the_estimate() {
        let eq = default_eq();
        let k = key_numbers(&eq);
        let w = k.iter().find(|k| k.key == "w_hat").unwrap();
        assert_eq!(w.value, eq.w_hat);
        assert_eq!(w.error, Some(eq.error_estimate * eq.w_hat));
        let p = k.iter().find(|k| k.key == "pressure").unwrap();
        assert_eq!(p.error, None);
        let b = k.iter().find(|k| k.key == "b_eff_hat").unwrap();
        assert_eq!(Some(b.value), eq.b_eff_hat);
    }

    #[test]
    fn a_chain_is_drawn_cell_by_cell() {
        use crate::chain::{solve_chain, Chain, ChainLoad, SharedWalls};
        let cell = Cell::symmetric(0.5, 1e-4, std::f64::consts::FRAC_PI_4).unwrap();
        let chain = Chain::uniform(&cell, 3, SharedWalls::Double, crate::Natural::Flaccid).unwrap();
        let mut load = ChainLoad::uniform(3, 0.05);
        load.couple = 1e-3 * cell.moment_scale();
        let eq = solve_chain(&chain, &load, &SolveOptions::default()).unwrap();
        let svg = chain_svg(&eq, 1.0, &DrawOptions::default());
        assert!(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"turgor-chain\""));
        assert_eq!(svg.matches("class=\"cell\"").count(), 3);
        assert_eq!(svg.matches("class=\"wall lateral\"").count(), 4);
        assert!(svg.contains(&format!("data-rotation=\"{:e}\"", eq.rotation)));
        assert!(svg.contains("data-key=\"mean_kappa_hat\""));
        for tag in ["svg", "text", "title", "g"] {
            let open =
                svg.matches(&format!("<{tag} ")).count() + svg.matches(&format!("<{tag}>")).count();
            assert_eq!(open, svg.matches(&format!("</{tag}>")).count(), "<{tag}>");
        }
    }

    #[test]
    fn asymmetric_cells_get_the_mean_normalized_bending_modulus() {
        use crate::paper::{asymmetric_cell, Asymmetry};
        let cell = asymmetric_cell(Asymmetry::YoungsModulus(2.0), 0.5, 1e-4, 0.8);
        let eq = solve(
            &cell,
            &Load {
                pressure: 0.01,
                moment: 0.0,
            },
            &SolveOptions::default(),
        )
        .unwrap();
        assert_eq!(eq.b_eff_hat, None);
        let b = b_eff_normalized(&eq).unwrap();
        assert!((b - eq.b_eff.unwrap() / cell.bending_modulus_scale()).abs() <= 1e-15 * b);
        let svg = cell_svg(&eq, &DrawOptions::default());
        assert!(svg.contains("Θ₊ / Θ₋ = "));
    }
}
