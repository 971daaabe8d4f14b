//! Output formats: a readable table, JSON, CSV, wall-profile CSV. Files are written by
//! [`crate::files`].

use crate::Mode;
use serde_json::{Map, Value};
use std::io::Write;
use turgor::equilibrium::Shape;
use turgor::folds::{FoldKind, Trace, Vary};
use turgor::validity::Warning;
use turgor::{Closure, Equilibrium, Variant};

/// Keys that are dimensional (SI): reported for config-file cells only.
const DIMENSIONAL: [&str; 14] = [
    "k2d",
    "y_eff",
    "p",
    "mu",
    "w",
    "t",
    "area",
    "kappa_eff",
    "b_eff",
    "tension_top",
    "tension_bottom",
    "shear_top",
    "shear_bottom",
    "lateral_tension",
];

/// The names of the output fields for a mode, in order.
pub fn field_names(mode: Mode) -> Vec<&'static str> {
    let mut out = vec!["theta"];
    match mode {
        Mode::Symmetric { .. } => {
            out.extend(["aspect", "bending"]);
            out.extend(
                Equilibrium::RECORD_KEYS
                    .iter()
                    .filter(|k| !DIMENSIONAL.contains(k)),
            );
        }
        Mode::Physical => {
            out.push("theta_bottom");
            out.extend(Equilibrium::RECORD_KEYS);
        }
    }
    out
}

/// The output fields of an equilibrium for a mode, in the order of [`field_names`]:
/// `(key, value)`, `None` where the quantity is not defined (e.g. `b_eff_hat` at non-zero moment).
pub fn fields(eq: &Equilibrium, mode: Mode) -> Vec<(&'static str, Option<f64>)> {
    let mut out: Vec<(&'static str, Option<f64>)> = Vec::new();
    out.push(("theta", Some(eq.cell.top.clamp_angle)));
    match mode {
        Mode::Symmetric { aspect, bending } => {
            out.push(("aspect", Some(aspect)));
            out.push(("bending", Some(bending)));
            out.extend(
                eq.record()
                    .into_iter()
                    .filter(|(k, _)| !DIMENSIONAL.contains(k)),
            );
        }
        Mode::Physical => {
            out.push(("theta_bottom", Some(eq.cell.bottom.clamp_angle)));
            out.extend(eq.record());
        }
    }
    out
}

/// One row of a sweep: a converged state, or a state without one (where a Θ path stopped, or,
/// with a moment, a pressure at which the moment lies beyond the branch's fold).
pub enum SweepRow {
    /// A converged state and its validity warnings (computed once, in the worker thread).
    Done(Box<Equilibrium>, Vec<Warning>),
    /// No equilibrium for clamping angle `theta` at dimensionless pressure `pressure` (the
    /// message says why, and whether the path stopped there).
    Stopped {
        theta: f64,
        pressure: f64,
        message: String,
    },
}

impl SweepRow {
    /// A converged state, with its warnings.
    pub fn done(eq: Equilibrium) -> Self {
        let w = eq.warnings();
        SweepRow::Done(Box::new(eq), w)
    }
}

fn warnings_text(warnings: &[Warning]) -> String {
    warnings
        .iter()
        .map(|w| w.to_string())
        .collect::<Vec<_>>()
        .join("; ")
}

fn describe(key: &str) -> &'static str {
    match key {
        "theta" => "clamping angle Θ (top wall) [rad]",
        "theta_bottom" => "clamping angle Θ₋ of the bottom wall [rad]",
        "aspect" => "aspect ratio 𝒜 = L_L/L",
        "bending" => "bending parameter ℬ = B/(Y L²)",
        "pressure" => "dimensionless pressure 𝒫 = p L̄/Ȳ",
        "moment" => "dimensionless moment μ̂ = μ/(Ȳ L_L)",
        "phi" => "lateral-wall angle φ [rad]",
        "t_hat" => "lateral-wall length t̂ = t/L_L",
        "w_hat" => "cell width ŵ = w/L̄",
        "area_hat" => "enclosed area Â = A/(L_L L̄)",
        "strain_max" => "maximal wall strain ε_max = max|α − 1|",
        "kappa_eff_hat" => "effective curvature κ̂_eff = L_L κ_eff",
        "b_eff_hat" => "effective bending modulus B̂_eff = B_eff/(Y L_L²/2)",
        "k2d_hat" => "effective bulk modulus K̂_2D = K_2D L̄/Ȳ, K_2D = A dp/dA",
        "y_eff_hat" => "effective stretching modulus Ŷ_eff = Y_eff/Ȳ, Y_eff = w dτ/dw",
        "k2d" => "effective bulk modulus K_2D [Pa]",
        "y_eff" => "effective stretching modulus Y_eff [N/m]",
        "error_estimate" => "estimated error of the outputs (relative; φ, κ̂, ε absolute)",
        "p" => "pressure [Pa]",
        "mu" => "applied moment per unit depth [N]",
        "w" => "cell width [m]",
        "t" => "lateral-wall length [m]",
        "area" => "enclosed area per unit depth [m²]",
        "kappa_eff" => "effective curvature [1/m]",
        "b_eff" => "effective bending modulus (dκ_eff/dμ)⁻¹ [N·m]",
        "tension_top" => "horizontal force T₊ on the top wall [N/m]",
        "tension_bottom" => "horizontal force T₋ on the bottom wall [N/m]",
        "shear_top" => "vertical force N₊ on the top wall [N/m]",
        "shear_bottom" => "vertical force N₋ on the bottom wall [N/m]",
        "lateral_tension" => "lateral-wall tension T̃ [N/m]",
        "nodes" => "mesh nodes",
        _ => "",
    }
}

/// The lines of [`table`] that name a model other than the paper's (the paper's closure, the
/// default, adds none: its table is the reference output).
pub fn model_lines(variant: Variant) -> String {
    match variant.closure {
        Closure::Paper => String::new(),
        Closure::Consistent => format!(
            "{:<16} {:>20}  {}\n{:<16} {:>20}  {}\n",
            "closure",
            variant.closure.to_string(),
            "closing relations (docs/model.md §3.2)",
            "natural",
            variant.natural.to_string(),
            "natural curvature of the surface walls (docs/model.md §3.3)"
        ),
    }
}

/// A readable table: one line per output, the model if it is not the paper's, then the
/// validity warnings.
pub fn table(eq: &Equilibrium, mode: Mode, variant: Variant) -> String {
    let mut s = String::new();
    for (k, v) in fields(eq, mode) {
        let val = match v {
            Some(x) if k == "nodes" => format!("{x:.0}"),
            Some(x) => format!("{x:.12e}"),
            None => "—".to_string(),
        };
        s.push_str(&format!("{k:<16} {val:>20}  {}\n", describe(k)));
    }
    s.push_str(&model_lines(variant));
    for w in eq.warnings() {
        s.push_str(&format!("warning: {w}\n"));
    }
    s
}

/// The table lines of `solve --fold-moment`.
pub fn fold_moment_lines(f: &turgor::folds::FoldMoment) -> String {
    match f.moment_hat {
        Some(m) => {
            let mut s = format!(
                "{:<16} {:>20}  fold moment μ̂ at the first fold from μ = 0 (largest moment on the natural branch)\n",
                "fold_moment_hat",
                format!("{m:.12e}")
            );
            for w in &f.warnings {
                s.push_str(&format!("fold warning: {w}\n"));
            }
            s
        }
        None => format!(
            "{:<16} {:>20}  {}\n",
            "fold_moment_hat",
            "—",
            f.note.as_deref().unwrap_or("no fold")
        ),
    }
}

/// The keys of `solve --fold-moment`: `fold_moment_hat` and the fold state's `fold_warnings`,
/// or, without a fold up to the search bound, `fold_moment_note`.
pub fn add_fold_moment(v: &mut Value, f: &turgor::folds::FoldMoment) {
    match f.moment_hat {
        Some(m) => {
            v["fold_moment_hat"] = Value::from(m);
            v["fold_warnings"] = Value::Array(
                f.warnings
                    .iter()
                    .map(|w| Value::from(w.to_string()))
                    .collect(),
            );
        }
        None => v["fold_moment_note"] = Value::from(f.note.clone().unwrap_or_default()),
    }
}

/// A JSON object of the outputs (undefined quantities omitted), with the list of validity
/// `warnings`.
pub fn json_object(eq: &Equilibrium, mode: Mode) -> Value {
    json_values(eq, mode, &eq.warnings())
}

fn json_values(eq: &Equilibrium, mode: Mode, warnings: &[Warning]) -> Value {
    let mut m = Map::new();
    for (k, v) in fields(eq, mode) {
        if let Some(x) = v {
            let val = if k == "nodes" {
                Value::from(x as u64)
            } else {
                Value::from(x)
            };
            m.insert(k.to_string(), val);
        }
    }
    let warnings: Vec<Value> = warnings
        .iter()
        .map(|w| Value::from(w.to_string()))
        .collect();
    m.insert("warnings".into(), Value::Array(warnings));
    Value::Object(m)
}

/// The CSV cells of an equilibrium's fields ([`fields`]): empty where undefined.
fn csv_fields(eq: &Equilibrium, mode: Mode) -> Vec<String> {
    fields(eq, mode)
        .iter()
        .map(|(k, v)| match v {
            Some(x) if *k == "nodes" => format!("{x:.0}"),
            Some(x) => format!("{x:e}"),
            None => String::new(),
        })
        .collect()
}

/// CSV of sweep rows: a header of keys, one row per state, empty cells where undefined, and
/// two text columns: `status` (`ok`, or why a path stopped) and `warnings`.
pub fn write_csv(w: &mut dyn Write, rows: &[SweepRow], mode: Mode) -> std::io::Result<()> {
    let mut wr = csv::Writer::from_writer(w);
    let names = field_names(mode);
    wr.write_record(names.iter().copied().chain(["status", "warnings"]))
        .map_err(csv_io)?;
    for row in rows {
        match row {
            SweepRow::Done(eq, warnings) => {
                let mut rec = csv_fields(eq, mode);
                rec.push("ok".into());
                rec.push(warnings_text(warnings));
                wr.write_record(rec).map_err(csv_io)?;
            }
            SweepRow::Stopped {
                theta,
                pressure,
                message,
            } => {
                let rec: Vec<String> = names
                    .iter()
                    .map(|k| match *k {
                        "theta" => format!("{theta:e}"),
                        "pressure" => format!("{pressure:e}"),
                        _ => String::new(),
                    })
                    .chain([message.clone(), String::new()])
                    .collect();
                wr.write_record(rec).map_err(csv_io)?;
            }
        }
    }
    wr.flush()?;
    Ok(())
}

/// A JSON array of sweep rows (stopped paths as `{theta, pressure, status}`).
pub fn write_json_rows(w: &mut dyn Write, rows: &[SweepRow], mode: Mode) -> std::io::Result<()> {
    let arr: Vec<Value> = rows
        .iter()
        .map(|r| match r {
            SweepRow::Done(eq, warnings) => {
                let mut v = json_values(eq, mode, warnings);
                v["status"] = Value::from("ok");
                v
            }
            SweepRow::Stopped {
                theta,
                pressure,
                message,
            } => {
                serde_json::json!({ "theta": theta, "pressure": pressure, "status": message })
            }
        })
        .collect();
    serde_json::to_writer_pretty(&mut *w, &arr)?;
    writeln!(w)
}

/// Wall profiles as CSV: `wall,s,x,z,theta,alpha,moment` (SI units; for the dimensionless
/// symmetric cell, units of L and Y).
pub fn write_shape(w: &mut dyn Write, shape: &Shape) -> std::io::Result<()> {
    let mut wr = csv::Writer::from_writer(w);
    wr.write_record(["wall", "s", "x", "z", "theta", "alpha", "moment"])
        .map_err(csv_io)?;
    for (name, prof) in [("top", &shape.top), ("bottom", &shape.bottom)] {
        for i in 0..prof.s.len() {
            wr.write_record([
                name.to_string(),
                format!("{:e}", prof.s[i]),
                format!("{:e}", prof.x[i]),
                format!("{:e}", prof.z[i]),
                format!("{:e}", prof.theta[i]),
                format!("{:e}", prof.alpha[i]),
                format!("{:e}", prof.moment[i]),
            ])
            .map_err(csv_io)?;
        }
    }
    for (name, ends) in [
        ("lateral_left", &shape.left_lateral),
        ("lateral_right", &shape.right_lateral),
    ] {
        for (j, end) in ends.iter().enumerate() {
            wr.write_record([
                name.to_string(),
                format!("{j}"),
                format!("{:e}", end[0]),
                format!("{:e}", end[1]),
                String::new(),
                String::new(),
                String::new(),
            ])
            .map_err(csv_io)?;
        }
    }
    wr.flush()?;
    Ok(())
}

/// The I/O error inside a CSV writer's error, with its kind (a closed pipe stays
/// `BrokenPipe`; the `From` conversion would make it `Other`).
pub fn csv_io(e: csv::Error) -> std::io::Error {
    match e.into_kind() {
        csv::ErrorKind::Io(e) => e,
        other => std::io::Error::other(format!("{other:?}")),
    }
}

/// The text of a fold kind in trace output.
fn fold_text(f: Option<FoldKind>) -> &'static str {
    match f {
        Some(FoldKind::Maximum) => "max",
        Some(FoldKind::Minimum) => "min",
        None => "",
    }
}

/// The extra columns of a trace row, after the state's fields.
const TRACE_KEYS: [&str; 5] = [
    "arclength",
    "fold",
    "unstable_directions",
    "energy_hat",
    "warnings",
];

/// CSV of a traced branch: the fields of each state (as `sweep`), then its arclength, `fold`
/// (`max`/`min` at a located fold of the load, else empty), `unstable_directions` (empty for
/// the paper's closure), `energy_hat` (`Π/(Ȳ L̄)`, consistent closure) and the validity
/// `warnings`.
pub fn write_trace_csv(w: &mut dyn Write, trace: &Trace, mode: Mode) -> std::io::Result<()> {
    let mut wr = csv::Writer::from_writer(w);
    wr.write_record(field_names(mode).iter().copied().chain(TRACE_KEYS))
        .map_err(csv_io)?;
    for p in &trace.points {
        let mut rec = csv_fields(&p.equilibrium, mode);
        rec.push(format!("{:e}", p.arclength));
        rec.push(fold_text(p.fold).into());
        rec.push(
            p.unstable_directions
                .map_or(String::new(), |n| n.to_string()),
        );
        rec.push(p.energy.map_or(String::new(), |e| format!("{e:e}")));
        rec.push(warnings_text(&p.equilibrium.warnings()));
        wr.write_record(rec).map_err(csv_io)?;
    }
    wr.flush()?;
    Ok(())
}

/// JSON of a traced branch: `vary`, `points` (each state's fields with `arclength`, `fold`,
/// `unstable_directions` (null for the paper's closure), `energy_hat`, `warnings`), `folds` (`load_hat`,
/// `point`, `kind`, `past_contact`, `warnings`), `stop`, `complete`, `stability_note`.
pub fn trace_json(trace: &Trace, mode: Mode) -> Value {
    let points: Vec<Value> = trace
        .points
        .iter()
        .map(|p| {
            let mut v = json_object(&p.equilibrium, mode);
            v["arclength"] = Value::from(p.arclength);
            v["fold"] = match p.fold {
                Some(_) => Value::from(fold_text(p.fold)),
                None => Value::Null,
            };
            v["unstable_directions"] = p.unstable_directions.map_or(Value::Null, Value::from);
            v["energy_hat"] = p.energy.map_or(Value::Null, Value::from);
            v
        })
        .collect();
    let folds: Vec<Value> = trace
        .folds
        .iter()
        .map(|f| {
            serde_json::json!({
                "load_hat": f.load_hat,
                "point": f.point,
                "kind": fold_text(Some(f.kind)),
                "past_contact": f.past_contact(),
                "warnings": f.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
            })
        })
        .collect();
    serde_json::json!({
        "vary": match trace.vary { Vary::Moment => "moment", Vary::Pressure => "pressure" },
        "points": points,
        "folds": folds,
        "stop": trace.stop,
        "complete": trace.complete,
        "stability_note": trace.stability_note,
    })
}
