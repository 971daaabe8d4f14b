//! `turgor report`: one self-contained HTML page with the figures and a table of the paper's
//! stated numbers next to turgor's, and a section comparing the paper's closure with the
//! consistent one (docs/model.md §3).

use crate::closures::{with, MODELS};
use crate::figures::FigureData;
use crate::files::OutputDir;
use crate::CliError;
use std::f64::consts::FRAC_PI_2;
use std::path::PathBuf;
use turgor::asymptotics::{
    flaccid_bending_modulus, flaccid_bending_modulus_consistent, flaccid_bending_modulus_theta0,
    theta_max, turgid_bending_modulus_hat,
};
use turgor::paper;
use turgor::{solve, Cell, Load, SolveOptions};

/// One row of the comparison table.
pub struct Comparison {
    /// What is compared.
    pub quantity: String,
    /// Where the paper states it.
    pub source: String,
    /// The paper's value.
    pub paper: f64,
    /// turgor's value (the paper's closure).
    pub turgor: f64,
    /// turgor's value under the consistent closure (natural curvature `flaccid`; every row is
    /// a symmetric cell, which does not depend on it).
    pub consistent: f64,
    /// A remark (e.g. the paper's rounding).
    pub note: String,
}

impl Comparison {
    fn relative_difference(&self) -> f64 {
        (self.turgor - self.paper) / self.paper
    }

    /// How much the consistent closure changes turgor's value: `consistent/turgor − 1`.
    pub fn closure_change(&self) -> f64 {
        self.consistent / self.turgor - 1.0
    }
}

/// Changes below this are round-off: the closures agree there (symmetric cells at μ = 0).
const SAME: f64 = 1e-9;

/// The numbers the paper states, recomputed.
pub fn comparisons(data: &FigureData, opts: &SolveOptions) -> Result<Vec<Comparison>, CliError> {
    let mut rows = Vec::new();
    let consistent = with(opts, MODELS[1]);
    rows.push(Comparison {
        quantity: "Θ_max for 𝒜 = 1/2 (eq. 7)".into(),
        source: "§II.B, Fig. 2".into(),
        paper: 0.54,
        turgor: theta_max(0.5),
        consistent: theta_max(0.5),
        note: "paper rounds to 2 digits".into(),
    });
    let plant_load = Load {
        pressure: paper::PLANT_CELL_PRESSURE,
        moment: 0.0,
    };
    let plant = solve(&paper::plant_cell(), &plant_load, opts)?;
    let plant_c = solve(&paper::plant_cell(), &plant_load, &consistent)?;
    rows.push(Comparison {
        quantity: "plant cell R_len = ŵ₀".into(),
        source: "§IV.A".into(),
        paper: 0.83,
        turgor: plant.w_hat,
        consistent: plant_c.w_hat,
        note: "Hofhuis et al. FEM: 0.91, experiment 0.88".into(),
    });
    rows.push(Comparison {
        quantity: "plant cell R_vol = Â₀".into(),
        source: "§IV.A".into(),
        paper: 1.53,
        turgor: plant.area_hat,
        consistent: plant_c.area_hat,
        note: "FEM 1.53; docs/model.md §6: the model as written is ≈0.4 % above the rounded 1.53"
            .into(),
    });
    let sym = |theta: f64, p: f64, o: &SolveOptions| -> Result<turgor::Equilibrium, CliError> {
        Ok(solve(
            &Cell::symmetric(paper::ASPECT, paper::BENDING, theta)?,
            &Load {
                pressure: p,
                moment: 0.0,
            },
            o,
        )?)
    };
    let b_hat = |e: turgor::Equilibrium| e.b_eff_hat.unwrap_or(f64::NAN);
    let b90 = b_hat(sym(FRAC_PI_2, 0.0, opts)?);
    rows.push(Comparison {
        quantity: "flaccid B̂_eff at Θ = π/2".into(),
        source: "§II.C".into(),
        paper: 1.0,
        turgor: b90,
        consistent: b_hat(sym(FRAC_PI_2, 0.0, &consistent)?),
        note: "exact by the choice of scale (consistent closure: 1 + 4ℬ/𝒜², the sandwich beam)"
            .into(),
    });
    let b0 = b_hat(sym(0.0, 0.0, opts)?);
    rows.push(Comparison {
        quantity: "flaccid B̂_eff at Θ = 0, 𝒜 = 1/2, ℬ = 10⁻⁴".into(),
        source: "§II.C: 4π(π²+4/𝒜)ℬ/(π⁴ℬ+π²−8)".into(),
        paper: flaccid_bending_modulus_theta0(paper::ASPECT, paper::BENDING),
        turgor: b0,
        consistent: b_hat(sym(0.0, 0.0, &consistent)?),
        note: "paper's closed form evaluated".into(),
    });
    for target in [1e-2, 1e-1] {
        for ((theta, label, c, curve), (_, _, _, curve_c)) in data
            .symmetric
            .curves
            .iter()
            .zip(&data.closures.symmetric.curves)
        {
            if !matches!(c, Some(0) | Some(2) | Some(4)) {
                continue;
            }
            let at = |rows: &[turgor::Equilibrium]| {
                rows.iter()
                    .position(|e| (e.pressure_hat / target - 1.0).abs() < 1e-9)
            };
            if let Some(j) = at(curve) {
                let e = &curve[j];
                rows.push(Comparison {
                    quantity: format!("B̂_eff / turgid eq. (8) at 𝒫 = {target:e}, {label}"),
                    source: "§II.C, Fig. 3".into(),
                    paper: turgid_bending_modulus_hat(e.w_hat, e.t_hat, paper::ASPECT, e.pressure_hat),
                    turgor: e.b_eff_hat.unwrap_or(f64::NAN),
                    consistent: curve_c
                        .get(j)
                        .and_then(|e| e.b_eff_hat)
                        .unwrap_or(f64::NAN),
                    note: format!(
                        "ℬ = 10⁻⁴, Θ = {theta:.3}: asymptote valid for ℬ ≪ 𝒫, approached like (ℬ/𝒫)^½ (docs/model.md §6)"
                    ),
                });
            }
        }
    }
    let stiff_cell = Cell::symmetric(paper::ASPECT, 1e-8, std::f64::consts::FRAC_PI_4)?;
    let stiff_load = Load {
        pressure: 1e-2,
        moment: 0.0,
    };
    let stiff = solve(&stiff_cell, &stiff_load, opts)?;
    let stiff_c = solve(&stiff_cell, &stiff_load, &consistent)?;
    rows.push(Comparison {
        quantity: "B̂_eff / turgid eq. (8) at 𝒫 = 10⁻², ℬ = 10⁻⁸, Θ = π/4".into(),
        source: "§II.C; docs/model.md §6".into(),
        paper: turgid_bending_modulus_hat(stiff.w_hat, stiff.t_hat, paper::ASPECT, 1e-2),
        turgor: stiff.b_eff_hat.unwrap_or(f64::NAN),
        consistent: stiff_c.b_eff_hat.unwrap_or(f64::NAN),
        note: "deep in the turgid regime, ℬ/𝒫 = 10⁻⁶".into(),
    });
    Ok(rows)
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// `dir/stem.svg` inlined in a `<figure>` with its caption.
fn figure(dir: &OutputDir, stem: &str, caption: &str) -> Result<String, CliError> {
    let svg = std::fs::read_to_string(dir.path().join(format!("{stem}.svg")))
        .map_err(|e| CliError::Output(format!("cannot read {stem}.svg: {e}")))?;
    let svg = svg.trim_start_matches(|c| c != '<');
    let svg = match svg.find("<svg") {
        Some(i) => &svg[i..],
        None => svg,
    };
    Ok(format!(
        "<figure>{svg}<figcaption>{}</figcaption></figure>\n",
        escape(caption)
    ))
}

/// A reciprocity ratio: to 4 digits, or as `1 ± δ` when it is within 1e-6 of 1.
fn ratio_text(r: f64) -> String {
    if (r - 1.0).abs() < 1e-6 {
        format!(
            "1 {} {:.1e}",
            if r >= 1.0 { "+" } else { "−" },
            (r - 1.0).abs()
        )
    } else {
        format!("{r:.4}")
    }
}

/// The section "The paper's closure and the consistent one" (docs/model.md §3).
fn closure_section(
    dir: &OutputDir,
    data: &FigureData,
    rows: &[Comparison],
    opts: &SolveOptions,
) -> Result<String, CliError> {
    let c = &data.closures;
    let mut h = String::new();
    h.push_str("<h2 id=\"closures\">The paper's closure and the consistent one</h2>\n");
    h.push_str(
        "<p>The paper closes its model by the balance of the lateral wall, but leaves out of that \
         wall's moment balance the moments that the clamped surface walls exert on it \
         (docs/model.md §3.1). The numbers above are that model's, as they should be to \
         reproduce the paper. Without those moments the lateral wall is not in moment \
         equilibrium, the applied μ is not the moment the cell transmits, and the model has no \
         potential energy: Maxwell's reciprocity ∂A/∂μ|<sub>p</sub> = ∂(2φ)/∂p|<sub>μ</sub> \
         fails. turgor also solves the <b>consistent closure</b> (docs/model.md §3.2: \
         <code>--closure consistent</code>, Python <code>closure=\"consistent\"</code>, config \
         <code>[model] closure = \"consistent\"</code>), in which every wall is in force and \
         moment equilibrium. With the clamp moments in the balance the walls' stress-free \
         shape matters: <code>natural = flaccid</code> (default; the walls are stress-free in \
         the flaccid cell's arcs) or <code>straight</code> (§3.3). A symmetric cell does not \
         depend on it.</p>\n",
    );
    h.push_str(&figure(
        dir,
        "closure_fig3",
        "Fig. 3 under both closures: B̂_eff against 𝒫, the paper's closure solid, the consistent one dashed (𝒜 = 1/2, ℬ = 10⁻⁴). The states are the same (symmetric cells at μ = 0); their response to a moment is not. The closures differ most in nearly flaccid cells with small Θ and meet in the turgid regime, where the walls' bending — and with it the clamp moments — drops out (black: eq. (8), closure-independent).",
    )?);
    h.push_str(&figure(
        dir,
        "closure_flaccid",
        "(a) The flaccid bending modulus B̂_eff⁰(Θ) of both closures: lines the closed forms (docs/asymptotics.md §1 and §1b), markers the solver at 𝒫 = 0 (both natural curvatures of the consistent closure). (b) Their ratio: 1 + 4ℬ/𝒜² at Θ = π/2 (the sandwich beam), 1.9 at Θ = 0.",
    )?);
    let worst = c
        .flaccid
        .iter()
        .flat_map(|p| {
            let (a, b) = (paper::ASPECT, paper::BENDING);
            [
                (p.b_eff_hat[0] / flaccid_bending_modulus(p.theta, a, b) - 1.0).abs(),
                (p.b_eff_hat[1] / flaccid_bending_modulus_consistent(p.theta, a, b) - 1.0).abs(),
                (p.b_eff_hat[2] / flaccid_bending_modulus_consistent(p.theta, a, b) - 1.0).abs(),
            ]
        })
        .fold(0.0, f64::max);
    h.push_str(&format!(
        "<p>Numerics and closed forms of B̂_eff⁰ agree to {worst:.1e} (relative) at the {} angles drawn.</p>\n",
        c.flaccid.len()
    ));
    h.push_str(&figure(
        dir,
        "closure_actuator",
        "The §V actuator (Θ₊ = 0, Θ₋ = π/2): (a) |κ_eff| against Δp for the moduli of the actuator figure, the paper's closure solid, the consistent one dashed — the same flaccid curvature (stress-free flaccid arcs), a slower uncurling; (b) E = 1 MPa to 40 kPa, the three models, towards the membrane limit κ = 0 of its equal walls.",
    )?);
    // The stated numbers that change.
    h.push_str(
        "<h3>The paper's numbers under the consistent closure</h3>\n\
         <table><tr><th>quantity</th><th>paper</th><th>turgor, paper's closure</th>\
         <th>turgor, consistent closure</th><th>change</th></tr>\n",
    );
    let mut same = Vec::new();
    for r in rows {
        let change = r.closure_change();
        if change.abs() < SAME {
            same.push(r.quantity.clone());
            continue;
        }
        h.push_str(&format!(
            "<tr><td>{}</td><td class=\"n\">{:.6}</td><td class=\"n\">{:.6}</td><td class=\"n\">{:.6}</td><td class=\"n\">{:+.1} %</td></tr>\n",
            escape(&r.quantity),
            r.paper,
            r.turgor,
            r.consistent,
            100.0 * change
        ));
    }
    h.push_str("</table>\n");
    let stiff = rows
        .iter()
        .find(|r| r.quantity.contains("ℬ = 10⁻⁸"))
        .map(|r| 100.0 * r.closure_change())
        .unwrap_or(f64::NAN);
    h.push_str(&format!(
        "<p>Unchanged (below {SAME:.0e}): {} — the flaccid geometry and the states of symmetric \
         cells without moment are the same under both closures. For the eq. (8) rows the \
         \"paper\" column is the asymptote, which does not depend on the closure (bending drops \
         out of it); both closures tend to it as ℬ/𝒫 → 0, the consistent one from further \
         above ({stiff:.1} % apart at ℬ/𝒫 = 10⁻⁶).</p>\n",
        escape(&same.join("; "))
    ));
    // Reciprocity.
    h.push_str(
        "<h3>Maxwell reciprocity</h3>\n<p>The ratio (∂A/∂μ|<sub>p</sub>) / (∂(2φ)/∂p|<sub>μ</sub>), \
         both sides exact derivatives of the discrete solution (<code>turgor::reciprocity</code>, \
         Python <code>turgor.reciprocity(eq)</code>); 1 for a model with an energy.</p>\n\
         <table><tr><th>cell</th><th>load</th><th>paper's closure</th>\
         <th>consistent, flaccid natural</th><th>consistent, straight natural</th></tr>\n",
    );
    for r in &c.reciprocity {
        h.push_str(&format!(
            "<tr><td>{}</td><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td></tr>\n",
            escape(&r.cell),
            escape(&r.load),
            ratio_text(r.ratio[0]),
            ratio_text(r.ratio[1]),
            ratio_text(r.ratio[2])
        ));
    }
    h.push_str("</table>\n");
    // What it means.
    let at = |rows: &[turgor::Equilibrium], p: f64| {
        rows.iter()
            .find(|e| (e.load.pressure - p).abs() < 1e-6)
            .map(|e| e.kappa_eff)
            .unwrap_or(f64::NAN)
    };
    let one_mpa = |d: &[(f64, Vec<turgor::Equilibrium>)]| {
        d.iter()
            .find(|(e, _)| (*e - 1e6).abs() < 1.0)
            .map(|(_, r)| at(r, 5e3))
            .unwrap_or(f64::NAN)
    };
    let (k_paper, k_consistent) = (one_mpa(&data.actuator), one_mpa(&c.actuator));
    let fits = crate::closures::actuator_fits(opts)?;
    let fit = |k: usize| {
        fits.get(k)
            .map(|f| {
                format!(
                    "{:.3} ± {:.3} MPa",
                    f.youngs_modulus / 1e6,
                    f.standard_error / 1e6
                )
            })
            .unwrap_or_default()
    };
    let rms = |k: usize| {
        fits.get(k)
            .map(|f| format!("{:.3}", f.rms_residual))
            .unwrap_or_default()
    };
    let b0 = rows
        .iter()
        .find(|r| r.quantity.starts_with("flaccid B̂_eff at Θ = 0"))
        .map(|r| r.consistent / r.turgor)
        .unwrap_or(f64::NAN);
    h.push_str(&format!(
        "<h3>What this means for a user</h3>\n\
         <ul>\n\
         <li><b>To reproduce the paper</b> — its figures, its formulas, the numbers in the table \
         at the top — use the paper's closure, the default.</li>\n\
         <li><b>To predict a real structure</b> use <code>--closure consistent</code>. It is the \
         model with an energy (what a stability or energy argument needs, and what reciprocity \
         tests), its μ is the moment the sheet actually transmits, and chains of cells \
         (docs/model.md §8) are built on it.</li>\n\
         <li><b>Where the choice matters.</b> Symmetric cells without moment (shape, area, \
         ε_max, K_2D, Y_eff; the plant cell of §IV.A): not at all. Their bending stiffness: \
         by up to {b0:.2}× in the flaccid Θ = 0 cell, less as Θ → π/2 and as the cell becomes \
         turgid (ℬ ≪ 𝒫), where both closures tend to eq. (8) and the membrane limit. \
         Asymmetric cells: their curvature under pressure — the §V actuator with E = 1 MPa at \
         Δp = 5 kPa curves with κ_eff = {k_paper:.2} 1/m under the paper's closure and \
         {k_consistent:.2} 1/m under the consistent one. Quantities inferred from \
         measurements inherit the difference: fitting E to the synthetic κ(Δp) data of \
         <code>examples/actuator-data.csv</code> (made with the paper's closure and \
         E = 0.8 MPa) gives {} with the paper's closure, {} with the consistent one — \
         and both fit the data almost equally well (rms residuals {} and {} 1/m): the data cannot tell \
         the closures apart, the modulus inferred from them depends on the choice.</li>\n\
         <li><b>Natural curvature</b> matters only for the consistent closure and only for \
         asymmetric cells: <code>flaccid</code> (default) keeps the flaccid cell stress-free \
         and a purely mechanical asymmetry (R_E, R_h) flat when flaccid, as in the paper's \
         §III; <code>straight</code> walls carry bending moments in the flaccid arcs, which \
         curve an R_E ≠ 1 cell even without pressure.</li>\n\
         </ul>\n",
        fit(0),
        fit(1),
        rms(0),
        rms(1)
    ));
    Ok(h)
}

/// The geometric mean of `w[j]/w[j+1]` over the first `k` cells of a chain's deviations.
fn decay_per_cell(w: &[f64], k: usize) -> f64 {
    let k = k.min(w.len().saturating_sub(1)).max(1);
    (w[0].abs() / w[k].abs()).powf(1.0 / k as f64)
}

/// The section "Chains of cells" (docs/model.md §8).
fn chain_section(dir: &OutputDir, data: &FigureData) -> Result<String, CliError> {
    use turgor::chain::studies::row_mean_kappa;
    let c = &data.chains;
    let mut h = String::new();
    h.push_str("<h2 id=\"chains\">Chains of cells</h2>\n");
    h.push_str(
        "<p>The paper's cell is periodic: an infinite sheet. turgor also solves finite sheets \
         (docs/model.md §8; <code>turgor chain</code>, Python <code>turgor.Chain</code>): a row \
         of N cells, wall 0 clamped, each surface wall one rod on its own adaptive mesh, \
         coupled at the lateral walls by their force and moment balances, with end walls, \
         shared walls (<code>double</code>: two periodic half-walls back to back; \
         <code>single</code>: one real wall), an end couple and force, and gravity through \
         the cells' hydrostatic pressure. The chain's model is the consistent closure \
         (every wall in force and moment balance); a uniform double-walled chain is exactly \
         N of its periodic cells, which the tests check to round-off.</p>\n",
    );
    // The device.
    h.push_str(&figure(
        dir,
        "chain_device",
        "The §V device as the 4-cell chain it is (single shared walls; natural curvature flaccid): (a) its mean curvature β/Σw (β the rotation of the free end wall, Σw the sum of the cell widths) against Δp, solid, against a row of periodic cells (each turning by 2φ over its width w, the same measure) under the consistent closure, dashed, and the paper's, dotted, for Young's moduli typical of Agilus-30; (b) the chain to scale at the pressures of the paper's Fig. 8 photographs, clamped at the left wall. At Δp = 0 the chain is stress-free: every cell is the flaccid periodic cell (the paper's κ_eff = 2 sin φ/w is the circle through the junctions, 1.1 % below β/Σw there).",
    )?);
    let dev = c
        .device
        .curves
        .iter()
        .find(|d| d.modulus == c.device.outline_modulus);
    if let Some(dev) = dev {
        h.push_str(
            "<table><tr><th>Δp (kPa)</th><th>chain β/Σw (1/m)</th><th>end cell κ₁ (1/m)</th>\
             <th>inner cell κ₂ (1/m)</th><th>periodic, consistent 2φ/w</th>\
             <th>periodic, paper's 2φ/w</th><th>paper's κ_eff</th><th>chain ε_max</th>\
             <th>chain error estimate</th></tr>\n",
        );
        for p in dev.points.iter().filter(|p| {
            [0.0, 2e3, 4e3, 5.87e3, 8e3, 8.13e3]
                .iter()
                .any(|q| (p.pressure - q).abs() < 1e-9)
        }) {
            let eps = p
                .chain
                .cells
                .iter()
                .map(|x| x.strain_max)
                .fold(0.0, f64::max);
            h.push_str(&format!(
                "<tr><td class=\"n\">{:.2}</td><td class=\"n\">{:.4}</td><td class=\"n\">{:.4}</td>\
                 <td class=\"n\">{:.4}</td><td class=\"n\">{:.4}</td><td class=\"n\">{:.4}</td>\
                 <td class=\"n\">{:.4}</td><td class=\"n\">{:.3}</td><td class=\"n\">{:.1e}</td></tr>\n",
                p.pressure / 1e3,
                p.chain.mean_kappa,
                p.chain.cells[0].kappa,
                p.chain.cells[1.min(p.chain.cells.len() - 1)].kappa,
                row_mean_kappa(&p.consistent),
                row_mean_kappa(&p.paper),
                p.paper.kappa_eff,
                eps,
                p.chain.error_estimate
            ));
        }
        let hooke = dev
            .points
            .iter()
            .find(|p| p.chain.cells.iter().any(|x| x.strain_max > 0.05))
            .map(|p| {
                format!(
                    " From Δp = {:.1} kPa on the strain passes 5 % (Hooke's law is then \
                     doubtful; the warnings say so).",
                    p.pressure / 1e3
                )
            })
            .unwrap_or_default();
        h.push_str(&format!(
            "</table>\n<p>E = {:.2} MPa. The finite device uncurls faster than the periodic \
             cell of its own model: its inner cells tend to the periodic cell whose lateral \
             walls have half the modulus (a single shared wall, where the periodic cell has a \
             pair of walls), and its end cells curl more than the inner ones. The paper's \
             closure uncurls faster still.{hooke} The same data: \
             <code>turgor actuator --cells 4</code>.</p>\n",
            dev.modulus / 1e6
        ));
    }
    // End effects.
    let decay: Vec<String> = c
        .end_effects
        .iter()
        .filter_map(|d| {
            let run = d.runs.iter().max_by_key(|r| r.cells)?;
            Some(format!(
                "{:.0}× per cell at 𝒫 = {}",
                decay_per_cell(&run.width, 3),
                d.p_hat
            ))
        })
        .collect();
    h.push_str(&figure(
        dir,
        "chain_end_effects",
        &format!(
            "End effects of single shared walls (𝒜 = 1/2, ℬ = 10⁻⁴, Θ = π/4, end couple μ̂ = {}): each cell's (a) width and (b) curvature against the periodic consistent cell with half the lateral modulus (the interior limit: a single shared wall is half the periodic cell's pair), for chains of N = 2 … 20 cells; 𝒫 = 0.1 solid, 0.01 dashed; deviations within 3× the chain's error estimate are not drawn. The interior converges geometrically: {} (width, the first three cells of N = 20); the end cells stay different, and a chain of more than a few cells is its periodic cell in the middle.",
            crate::chain_studies::END_EFFECT_COUPLE,
            decay.join(", ")
        ),
    )?);
    // The leaf.
    let (drawn, _) = &c.leaf.drawn;
    h.push_str(&figure(
        dir,
        "chain_leaf",
        &format!(
            "A moss half-lamina sagging under its own weight (the illustrative species table, E = 100 MPa, Θ = π/4, contents and walls ρ = 1000 kg/m³, double shared walls): (a) {} when flaccid, its {} cells to scale, clamped at the midrib — chain sag δ/ℓ = {:.3}, the cantilever with the consistent cell's B_eff {:.3}, the paper's 𝒟 = {:.3}; (b) chains of 1 to {} of its cells: short chains sag more than the cantilever (their cells' shear compliance: sag/beam = 1 + c/N², here c = {:.2} from N = 4), long ones less (large deflection: the tip cannot drop below the clamp by more than ℓ).",
            drawn.name,
            drawn.sag.cells,
            drawn.sag.sag,
            drawn.sag.beam,
            drawn.paper,
            c.leaf.sweep.last().map(|s| s.cells).unwrap_or(1),
            c.leaf
                .sweep
                .iter()
                .find(|s| s.cells == 4)
                .map(|s| (s.sag / s.beam - 1.0) * 16.0)
                .unwrap_or(f64::NAN)
        ),
    )?);
    h.push_str(
        "<table><tr><th>species</th><th>turgor (MPa)</th><th>cells N</th><th>ℓ = N w (mm)</th>\
         <th>chain δ/ℓ</th><th>cantilever (consistent B_eff)</th><th>paper's 𝒟</th>\
         <th>chain / cantilever</th><th>chain ε_max</th></tr>\n",
    );
    for r in &c.leaf.species {
        let eps = r
            .sag
            .chain
            .cells
            .iter()
            .map(|x| x.strain_max)
            .fold(0.0, f64::max);
        h.push_str(&format!(
            "<tr><td>{}</td><td class=\"n\">{:.1}</td><td class=\"n\">{}</td><td class=\"n\">{:.3}</td>\
             <td class=\"n\">{:.3e}</td><td class=\"n\">{:.3e}</td><td class=\"n\">{:.3e}</td>\
             <td class=\"n\">{:.4}</td><td class=\"n\">{:.3}</td></tr>\n",
            escape(&r.name),
            r.pressure / 1e6,
            r.sag.cells,
            r.sag.length * 1e3,
            r.sag.sag,
            r.sag.beam,
            r.paper,
            r.sag.sag / r.sag.beam,
            eps
        ));
    }
    let ratios = c.leaf.species.iter().map(|r| r.sag.sag / r.sag.beam - 1.0);
    let (lo, hi) = ratios.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
        (a.min(r), b.max(r))
    });
    h.push_str(&format!(
        "</table>\n<p>The chain confirms the paper's §IV.B argument — a half-lamina sags like \
         a cantilever of the periodic cell's B_eff — to within its cells' shear compliance \
         (the chains sag {:.1}–{:.1} % more than the cantilever here). The paper's 𝒟 differs for two further reasons: its B_eff is the \
         paper's closure's, and its ℓ is the measured half-width, whereas a chain of N cells \
         grows with turgor (at 2.1 MPa the thin-walled species stretch far beyond Hooke's \
         law: see ε_max). The same table: <code>turgor leaf --chain</code>.</p>\n",
        100.0 * lo,
        100.0 * hi
    ));
    Ok(h)
}

/// A fold moment in the table: 7 digits, the full value in the tooltip, `†` past wall contact.
fn fold_cell(p: Option<&crate::fold_studies::FoldMomentPoint>, id: &str) -> String {
    match p {
        Some(crate::fold_studies::FoldMomentPoint {
            moment_hat: Some(m),
            past_contact,
            ..
        }) => format!(
            "<td class=\"n\" id=\"{id}\" title=\"{m:e}\">{m:.7e}{}</td>",
            if *past_contact { " †" } else { "" }
        ),
        _ => format!("<td class=\"n\" id=\"{id}\">none up to μ̂ = 1</td>"),
    }
}

/// The section "Folds and snap-through" (issue 18, `turgor::folds`).
fn fold_section(
    dir: &OutputDir,
    data: &FigureData,
    opts: &SolveOptions,
) -> Result<String, CliError> {
    use crate::fold_studies::{
        Curve, CURVE_ERROR_TOL, CURVE_PRESSURES, MOMENT_PRESSURES, OUTLINE_BRANCH, TRACE_POINTS,
    };
    let f = &data.folds;
    let mut h = String::new();
    h.push_str("<h2 id=\"folds\">Folds and snap-through</h2>\n");
    h.push_str(&format!(
        "<p>Under a growing applied moment μ a cell bends along its <b>natural branch</b> of \
         equilibria, which starts at μ = 0. That branch has a largest moment, a <b>fold</b> \
         (limit point): beyond it there is no nearby equilibrium, and a cell loaded by a moment \
         (load control) that is pushed past it must <b>snap through</b> to a distant state, if \
         there is one. The fold moment μ_max is therefore the largest moment the cell carries on \
         its natural branch — for a wilting leaf, the strength of its cells. turgor follows a \
         branch through its folds by pseudo-arclength continuation (<code>turgor trace --vary \
         moment</code>, library <code>turgor::folds::trace</code>), locating each fold to \
         solver accuracy, and reports the first one as <code>turgor solve --fold-moment</code> \
         (JSON key <code>fold_moment_hat</code>, μ̂ = μ/(Ȳ L_L), searched up to μ̂ = 1). Under \
         the consistent closure, which has an energy, each state gets its number of unstable \
         directions under load control; the paper's closure has no energy, so no stability. Every \
         state is checked for walls that touch or cross: the model lets walls pass through \
         each other, so a fold past wall contact is the model's fold, not the cell's. (For \
         speed the curves are computed to an error estimate of {CURVE_ERROR_TOL:.0e}, at most \
         {TRACE_POINTS} points each; the fold moments of the table and of the second figure to \
         the report's {:.0e}, and the test suite checks one against <code>turgor solve \
         --fold-moment</code>.)</p>\n",
        opts.error_tol
    ));
    h.push_str(&figure(
        dir,
        "fold_curves",
        "Moment–curvature curves traced from μ = 0 through the first fold (𝒜 = 1/2, ℬ = 10⁻⁴): (a) Θ = π/2, (b) Θ = π/4, one colour per pressure. Consistent closure: solid where stable, dashed with one unstable direction; the paper's closure dotted. Pale: states whose walls touch or cross. Circles: folds (open: past wall contact). At Θ = π/2, 𝒫 = 10⁻⁶ the fold is the spike at the left edge (κ̂ ≈ 0.01, a buckling surface wall); at Θ = π/4 the curves of 𝒫 = 10⁻⁶ and 10⁻⁴ lie on top of each other. Past the fold the moment falls while the curvature keeps growing, until the lateral walls approach φ = π/2, where the branch could not be followed further.",
    )?);
    // Fold moments table.
    let angles = turgor::paper::FIGURE_THETA_LABELS;
    let table_p = [1e-6, 1e-4, 1e-2];
    h.push_str(&figure(
        dir,
        "fold_moments",
        &format!(
            "The fold moment μ̂_max = μ_max/(Ȳ L_L) — the first fold of the branch from μ = 0 towards positive μ — against 𝒫 ({MOMENT_PRESSURES} pressures from 10⁻⁶ to 10⁻²) at the paper's five angles (𝒜 = 1/2, ℬ = 10⁻⁴): the paper's closure solid with circles, the consistent one dashed with triangles; open markers: the walls touch or cross at the fold."
        ),
    )?);
    h.push_str(
        "<h3>The fold moment μ̂_max</h3>\n<table><tr><th rowspan=\"2\">Θ</th>\
         <th colspan=\"3\">paper's closure</th><th colspan=\"3\">consistent closure</th></tr><tr>",
    );
    for _ in 0..2 {
        for p in table_p {
            h.push_str(&format!("<th>𝒫 = {p:.0e}</th>"));
        }
    }
    h.push_str("</tr>\n");
    for (i, label) in angles.iter().enumerate() {
        h.push_str(&format!("<tr><td>Θ = {label}</td>"));
        for model in 0..2 {
            let curve = f
                .moments
                .iter()
                .find(|c| c.theta_index == i && c.model == model);
            for p in table_p {
                let id = format!("fold-moment-{model}-{i}-{p:.0e}");
                h.push_str(&fold_cell(curve.and_then(|c| c.at(p)), &id));
            }
        }
        h.push_str("</tr>\n");
    }
    let past: usize = f
        .moments
        .iter()
        .map(|c| c.points.iter().filter(|p| p.past_contact).count())
        .sum();
    let total: usize = f.moments.iter().map(|c| c.points.len()).sum();
    h.push_str(&format!(
        "</table>\n<p>† the walls touch or cross at the fold (the model's fold). Of the {total} \
         folds of the figure, {past} are past wall contact. The same numbers: \
         <code>turgor solve --fold-moment --theta pi/2 --pressure 1e-6</code> (add \
         <code>--closure consistent</code>).</p>\n"
    ));
    // The traces: stability and the return towards μ = 0.
    h.push_str(
        "<h3>The branches past the fold</h3>\n<table><tr><th>Θ</th><th>𝒫</th><th>closure</th>\
         <th>fold μ̂_max</th><th>φ at the fold</th><th>walls at the fold</th>\
         <th>first wall contact at φ</th><th>unstable directions before / after the fold</th>\
         <th>smallest μ̂ past the fold (φ there)</th><th>states</th></tr>\n",
    );
    let counts = |v: &[usize]| {
        if v.is_empty() {
            "—".to_string()
        } else {
            v.iter()
                .map(|c| c.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        }
    };
    let mut stability_ok = true;
    let mut consistent_traces = 0;
    for c in &f.curves {
        let Some(fold) = c.fold() else {
            h.push_str(&format!(
                "<tr><td>{}</td><td class=\"n\">{}</td><td>{}</td><td colspan=\"7\">no fold: {}</td></tr>\n",
                c.theta_label,
                pressure_text(c.pressure),
                closure_name(c),
                escape(&c.stop)
            ));
            continue;
        };
        let (before, after) = c.counts_around_fold();
        if c.model == 1 {
            consistent_traces += 1;
            stability_ok &= before == [0] && after == [1];
        }
        let stab = if c.model == 0 {
            "no energy".to_string()
        } else {
            format!("{} / {}", counts(&before), counts(&after))
        };
        let ret = c
            .return_minimum()
            .map(|p| format!("{:.3e} ({:.6})", p.moment_hat, p.phi))
            .unwrap_or_else(|| "—".into());
        h.push_str(&format!(
            "<tr><td>{}</td><td class=\"n\">{}</td><td>{}</td><td class=\"n\">{:.7e}</td>\
             <td class=\"n\">{:.3}</td><td>{}</td><td class=\"n\">{}</td><td>{stab}</td>\
             <td class=\"n\">{ret}</td><td class=\"n\">{}</td></tr>\n",
            c.theta_label,
            pressure_text(c.pressure),
            closure_name(c),
            fold.moment_hat,
            fold.phi,
            if fold.contact {
                "touch or cross"
            } else {
                "clear"
            },
            c.first_contact()
                .map(|p| format!("{:.3}", p.phi))
                .unwrap_or_else(|| "—".into()),
            c.points.len()
        ));
    }
    h.push_str("</table>\n");
    let fold_phi = |model: usize, p: f64| {
        f.curves
            .iter()
            .find(|c| c.model == model && c.theta == FRAC_PI_2 && c.pressure == p)
            .and_then(Curve::fold)
            .map_or(f64::NAN, |q| q.phi)
    };
    h.push_str(&format!(
        "<p><b>Two kinds of fold.</b> At Θ = π/2 and small pressure the first fold is a surface \
         wall buckling into the cell at a small rotation (φ = {:.3} under the paper's closure, \
         {:.3} under the consistent one, at 𝒫 = 10⁻⁶; the outlines below), clear of any \
         contact; by 𝒫 = 10⁻⁴ the first fold is at a large rotation (φ = {:.3} and {:.3}) — \
         the step of the Θ = π/2 curves in the fold-moment figure. At the smaller angles \
         the folds are at large rotations throughout, and mostly past wall contact; the \
         consistent closure's folds come later (larger μ̂ and φ) than the paper's.</p>\n",
        fold_phi(0, 1e-6),
        fold_phi(1, 1e-6),
        fold_phi(0, 1e-4),
        fold_phi(1, 1e-4),
    ));
    h.push_str(&format!(
        "<p><b>Stability.</b> {} In every consistent-closure trace ({consistent_traces}) the \
         count is {} before the first fold and {} after it: the natural branch is stable up to \
         its fold and unstable beyond, as at a simple fold under load control.</p>\n",
        "The number of unstable directions changes by one at each simple fold (Maddocks 1987; \
         <code>turgor::folds</code>).",
        if stability_ok { "0" } else { "not always 0" },
        if stability_ok {
            "1"
        } else {
            "not always 1 (see the table)"
        },
    ));
    // Outlines.
    h.push_str(&figure(
        dir,
        "fold_outlines",
        &format!(
            "Outlines along the moment branch of Θ = {}, 𝒫 = {:e} (consistent closure): at μ = 0, at the fold, past it (unstable, red) and where the walls touch or cross (pale), to the last state followed. This fold is a surface wall buckling at a small rotation, before any contact.",
            OUTLINE_BRANCH.1, OUTLINE_BRANCH.2
        ),
    )?);
    // The inverted state.
    let zero: Vec<&Curve> = f.curves.iter().filter(|c| c.pressure == 0.0).collect();
    let min_return = |model: usize| {
        f.curves
            .iter()
            .filter(|c| c.model == model)
            .filter_map(|c| c.return_minimum().map(|p| (c, p)))
            .min_by(|a, b| a.1.moment_hat.total_cmp(&b.1.moment_hat))
    };
    let describe = |model: usize| {
        min_return(model)
            .map(|(c, p)| {
                format!(
                    "μ̂ = {:.2e} (Θ = {}, 𝒫 = {}, at φ = {:.6})",
                    p.moment_hat,
                    c.theta_label,
                    pressure_text(c.pressure),
                    p.phi
                )
            })
            .unwrap_or_else(|| "—".into())
    };
    let consistent_floor = zero
        .iter()
        .filter(|c| c.model == 1)
        .filter_map(|c| {
            c.return_minimum()
                .map(|p| format!("{:.2e} at Θ = {}", p.moment_hat, c.theta_label))
        })
        .collect::<Vec<_>>()
        .join(", ");
    h.push_str(&format!(
        "<h3>The inverted state</h3>\n<p>The paper notes that its beams may have a second, \
         inverted stable state. An argument says there is none at p = 0: in a symmetric state \
         at μ = 0 and p = 0 the walls carry no force, so the bending moment along each wall is \
         constant and each wall is an arc fixed by its clamps — the natural one. What was \
         measured agrees: the traced moment branches past their folds (𝒫 = 0 and {} at Θ = π/2 \
         and π/4, both closures, the table above) never return to μ = 0 inside the admissible \
         set. The moment falls while φ grows towards π/2 (lateral walls lying flat, where the \
         branch could not be followed); the walls touch or cross well before that. The \
         smallest moment reached: paper's closure {}, consistent closure {}; at 𝒫 = 0 the \
         consistent branches stay at μ̂ ≥ {consistent_floor}, while the paper's closure reaches \
         μ = 0 only in the limit φ → π/2, a degenerate cell. No inverted state was found for \
         these cells (𝒜 = 1/2, ℬ = 10⁻⁴, Θ = π/2 and π/4, 𝒫 = 0 … 10⁻²); other (Θ, 𝒜, ℬ) and \
         a search by constructed starts were not tried here.</p>\n",
        CURVE_PRESSURES
            .iter()
            .map(|p| format!("{p:e}"))
            .collect::<Vec<_>>()
            .join(", "),
        describe(0),
        describe(1),
    ));
    Ok(h)
}

/// `0` or `1e-6`.
fn pressure_text(p: f64) -> String {
    if p == 0.0 {
        "0".into()
    } else {
        format!("{p:e}")
    }
}

fn closure_name(c: &crate::fold_studies::Curve) -> &'static str {
    if c.model == 0 {
        "paper's"
    } else {
        "consistent"
    }
}

/// Write `dir/index.html` (figures inlined as SVG). The SVG files must already be in `dir`.
pub fn write_report(
    dir: &OutputDir,
    data: &FigureData,
    opts: &SolveOptions,
) -> Result<PathBuf, CliError> {
    let rows = comparisons(data, opts)?;
    let mut html = String::new();
    html.push_str(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>turgor report</title>\n\
         <style>body{font-family:sans-serif;max-width:1350px;margin:2em auto;padding:0 1em}\
         table{border-collapse:collapse}td,th{border:1px solid #999;padding:4px 8px;text-align:left}\
         td.n{text-align:right;font-family:monospace}figure{margin:1.5em 0}figcaption{max-width:900px}</style>\n\
         </head><body>\n<h1>turgor: the paper's results recomputed</h1>\n",
    );
    html.push_str(&format!(
        "<p>Chandler et al., <i>Mechanics of pressurized cellular sheets</i>, recomputed by turgor {} \
         (solver tolerance {:e}; every number carries an error estimate below 1e-8).</p>\n",
        env!("CARGO_PKG_VERSION"),
        opts.tol
    ));
    html.push_str(
        "<p>The model is the paper's (its closure, docs/model.md §3.1) throughout, except in the \
         last three sections, <a href=\"#closures\">The paper's closure and the consistent one</a>, \
         <a href=\"#chains\">Chains of cells</a> and <a href=\"#folds\">Folds and \
         snap-through</a> (both closures).</p>\n",
    );
    html.push_str("<h2>Paper vs turgor</h2>\n<table><tr><th>quantity</th><th>where</th><th>paper</th><th>turgor</th><th>relative difference</th><th>note</th></tr>\n");
    for r in &rows {
        html.push_str(&format!(
            "<tr><td>{}</td><td>{}</td><td class=\"n\">{:.6}</td><td class=\"n\">{:.6}</td><td class=\"n\">{:+.2e}</td><td>{}</td></tr>\n",
            escape(&r.quantity),
            escape(&r.source),
            r.paper,
            r.turgor,
            r.relative_difference(),
            escape(&r.note)
        ));
    }
    html.push_str("</table>\n");
    let captions = [
        ("fig2", "Fig. 2: (a) enclosed area Â₀ and (b) width ŵ₀ against 𝒫 for 𝒜 = 1/2, ℬ = 10⁻⁴, Θ from π/2 (yellow) to 0 (blue); Θ_max dashed; grey background: ε_max (mean over Θ of log ε_max); inset: flaccid Â₀(Θ), maximal at Θ_max."),
        ("fig3", "Fig. 3: effective bending modulus B̂_eff (points), flaccid asymptote B̂_eff⁰(Θ) (coloured lines, docs/asymptotics.md §1) and turgid asymptote eq. (8) (black); vertical dashed lines: ε_max = 10⁻⁴ … 10⁻¹."),
        ("fig5", "Fig. 5: effective curvature of asymmetric cells; (a) R_E = 2 with R_h = 2^{1/3} (its small-pressure equivalent) and R_h = 2 (its large-pressure equivalent) at Θ_avg = 3π/8 and π/8; (b) R_L = 1.2 and R_Θ = 1/2 at Θ_avg = π/4. Dashed: small-pressure asymptote (flaccid geometry and its tangent); solid: membrane limit. Averages as in the caption, with the mean surface length L̄ = 2L_L. Outlines at 𝒫 = 0, 10^{−5/2}, 10^{−1/2}."),
        ("actuator", "§V: the 3D-printed actuator's |κ_eff| against Δp for Young's moduli typical of Agilus-30."),
        ("outlines", "Cell outlines to scale in the three regimes of Fig. 2."),
    ];
    for (stem, caption) in captions {
        html.push_str(&figure(dir, stem, caption)?);
    }
    html.push_str(&closure_section(dir, data, &rows, opts)?);
    html.push_str(&chain_section(dir, data)?);
    html.push_str(&fold_section(dir, data, opts)?);
    html.push_str("</body></html>\n");
    let file = dir.file("index.html")?;
    file.write(|w| w.write_all(html.as_bytes()))?;
    Ok(file.path().to_path_buf())
}
