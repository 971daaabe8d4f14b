//! The computations behind the API, free of HTTP: one equilibrium (`/api/solve`,
//! `/api/svg`) and the curves against pressure (`/api/sweep`), each answering with a
//! [`Reply`]. They run on a blocking thread; a sweep stops between states when its
//! [`Stop`] says so (the request was dropped, or its time bound passed).

use super::state::State;
use crate::output::{csv_io, json_object};
use crate::Mode;
use serde_json::{json, Map, Value};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;
use turgor::draw::{b_eff_normalized, key_numbers, svg_of, DrawOptions};
use turgor::{sweep_pressure_rows, Equilibrium, Error};

/// What an API call answers: a body and its kind, or a failure with its status.
#[derive(Debug, Clone, PartialEq)]
pub enum Reply {
    /// 200, `application/json`.
    Json(Value),
    /// 200, `text/csv` (the file name to offer).
    Csv(String, String),
    /// 200, `image/svg+xml`.
    Svg(String),
    /// 400: bad input (the command line's one-line message).
    BadRequest(String),
    /// 422: a valid state without an equilibrium (the solver's message).
    Unsolvable(String),
    /// 503: stopped (time bound, shutdown).
    Stopped(String),
}

/// Stops a sweep between states: set when the request is dropped (the client went away or
/// asked for a newer state) or its deadline passes.
#[derive(Debug, Clone)]
pub struct Stop {
    flag: Arc<AtomicBool>,
    server: Arc<AtomicBool>,
    deadline: Instant,
}

impl Stop {
    /// A stop at `deadline`, or earlier by [`Stop::flag`], or when `server` (the server's
    /// own flag, set when it is stopping) is set.
    pub fn new(deadline: Instant, server: Arc<AtomicBool>) -> Self {
        Self {
            flag: Arc::new(AtomicBool::new(false)),
            server,
            deadline,
        }
    }

    /// The flag that stops it.
    pub fn flag(&self) -> Arc<AtomicBool> {
        self.flag.clone()
    }

    fn reason(&self) -> Option<&'static str> {
        if self.server.load(Ordering::Relaxed) {
            Some("the server is stopping")
        } else if self.flag.load(Ordering::Relaxed) {
            Some("the request was cancelled")
        } else if Instant::now() >= self.deadline {
            Some("the time bound of the request passed")
        } else {
            None
        }
    }
}

fn failure(e: Error) -> Reply {
    match e {
        Error::Input(i) => Reply::BadRequest(i.to_string()),
        Error::Convergence(c) => Reply::Unsolvable(c.to_string()),
        Error::Stopped(s) => Reply::Stopped(format!("stopped: {s}")),
    }
}

fn ms(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}

/// The command line's JSON object of an equilibrium (`turgor solve --format json`), with
/// `b_eff_hat` also for an asymmetric cell (normalized by the mean modulus,
/// [`b_eff_normalized`]).
fn values(eq: &Equilibrium, state: &State) -> Value {
    let mut v = json_object(
        eq,
        Mode::Symmetric {
            aspect: state.aspect,
            bending: state.bending,
        },
    );
    if let (Some(b), Value::Object(m)) = (b_eff_normalized(eq), &mut v) {
        m.entry("b_eff_hat").or_insert(Value::from(b));
    }
    v
}

/// Options of the picture of `/api/solve` and `/api/svg`.
pub fn draw_options(numbers: bool) -> DrawOptions {
    DrawOptions {
        numbers,
        ..DrawOptions::default()
    }
}

/// One equilibrium: its state, the command line's JSON values, the key numbers with their
/// error bounds, the warnings, the outline as SVG and the timings (ms).
pub fn solve(state: &State) -> Reply {
    let start = Instant::now();
    let cell = match state.cell() {
        Ok(c) => c,
        Err(e) => return Reply::BadRequest(e.to_string()),
    };
    let eq = match turgor::solve(&cell, &state.load(), &state.options()) {
        Ok(eq) => eq,
        Err(e) => return failure(e),
    };
    let solve_ms = ms(start);
    let drawn = Instant::now();
    let shape = eq.shape();
    let warnings = eq.warnings();
    // The page shows the outline beside its table of numbers; the exported figure (and
    // /api/svg, and the notebooks) carry the numbers in the picture.
    let svg = svg_of(&eq, &shape, &warnings, &draw_options(false));
    let figure = svg_of(&eq, &shape, &warnings, &draw_options(true));
    let numbers: Vec<Value> = key_numbers(&eq)
        .into_iter()
        .map(|k| {
            json!({"key": k.key, "symbol": k.symbol, "meaning": k.meaning,
                   "value": k.value, "error": k.error})
        })
        .collect();
    Reply::Json(json!({
        "view": "cell",
        "state": state.to_json(),
        "values": values(&eq, state),
        "numbers": numbers,
        "error_estimate": eq.error_estimate,
        "warnings": warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
        "svg": svg,
        "figure_svg": figure,
        "timing": {"solve_ms": solve_ms, "draw_ms": ms(drawn)},
    }))
}

/// The outline alone, as an SVG document (with the key numbers).
pub fn svg(state: &State) -> Reply {
    let cell = match state.cell() {
        Ok(c) => c,
        Err(e) => return Reply::BadRequest(e.to_string()),
    };
    match turgor::solve(&cell, &state.load(), &state.options()) {
        Ok(eq) => Reply::Svg(turgor::draw::cell_svg(&eq, &draw_options(true))),
        Err(e) => failure(e),
    }
}

/// A chain: `turgor chain --format json`'s values, the key numbers with their error bounds,
/// the warnings, the chain drawn ([`turgor::draw::chain_svg`]) and the timings.
pub fn chain(state: &super::state::ChainState) -> Reply {
    let start = Instant::now();
    // Without the fold search of a failed end-loads continuation: the page must answer quickly.
    let eq = match turgor::chain::solve_chain_without_fold_search(
        &state.chain,
        &state.load,
        &turgor::SolveOptions::default(),
    ) {
        Ok(eq) => eq,
        Err(e) => return failure(e),
    };
    let solve_ms = ms(start);
    let drawn = Instant::now();
    let svg = turgor::draw::chain_svg(&eq, 1.0, &draw_options(false));
    let figure = turgor::draw::chain_svg(&eq, 1.0, &draw_options(true));
    let numbers: Vec<Value> = turgor::draw::chain_key_numbers(&eq)
        .into_iter()
        .map(|k| {
            json!({"key": k.key, "symbol": k.symbol, "meaning": k.meaning,
                   "value": k.value, "error": k.error})
        })
        .collect();
    Reply::Json(json!({
        "view": "chain",
        "state": state.echo,
        "values": crate::chain::json_state(&eq, crate::chain::Units::Dimensionless),
        "numbers": numbers,
        "error_estimate": eq.error_estimate,
        "warnings": eq.warnings,
        "svg": svg,
        "figure_svg": figure,
        "timing": {"solve_ms": solve_ms, "draw_ms": ms(drawn)},
    }))
}

/// Columns of the curves (JSON keys of each row and CSV header).
pub const SWEEP_COLUMNS: [&str; 24] = [
    "theta",
    "aspect",
    "bending",
    "r-e",
    "r-h",
    "r-l",
    "r-theta",
    "closure",
    "natural",
    "pressure",
    "moment",
    "phi",
    "t_hat",
    "w_hat",
    "area_hat",
    "strain_max",
    "kappa_eff_hat",
    "b_eff_hat",
    "k2d_hat",
    "y_eff_hat",
    "error_estimate",
    "nodes",
    "status",
    "warnings",
];

/// The curves: one continuation path through the state's pressures (at its moment), each
/// row with the outputs or why it has none; a path that stops keeps its rows.
pub fn sweep(state: &State, stop: &Stop) -> Reply {
    let start = Instant::now();
    let cell = match state.cell() {
        Ok(c) => c,
        Err(e) => return Reply::BadRequest(e.to_string()),
    };
    let pressures = state.sweep.pressures();
    let fixed: [(&str, Value); 9] = [
        ("theta", state.theta.into()),
        ("aspect", state.aspect.into()),
        ("bending", state.bending.into()),
        ("r-e", state.r_e.into()),
        ("r-h", state.r_h.into()),
        ("r-l", state.r_l.into()),
        ("r-theta", state.r_theta.into()),
        ("closure", state.variant.closure.to_string().into()),
        ("natural", state.variant.natural.to_string().into()),
    ];
    let mut rows: Vec<Map<String, Value>> = Vec::with_capacity(pressures.len());
    let mut next = 0usize;
    let result = sweep_pressure_rows(
        &cell,
        &pressures,
        state.load().moment,
        &state.options(),
        |row| {
            if let Some(why) = stop.reason() {
                return Err(Error::Stopped(why.into()));
            }
            let mut m: Map<String, Value> = fixed
                .iter()
                .map(|(k, v)| (k.to_string(), v.clone()))
                .collect();
            match row {
                Ok(eq) => {
                    if let Value::Object(v) = values(&eq, state) {
                        for (k, x) in v {
                            if SWEEP_COLUMNS.contains(&k.as_str()) && k != "theta" {
                                m.insert(k, x);
                            }
                        }
                    }
                    m.insert("status".into(), "ok".into());
                }
                Err(e) => {
                    m.insert("pressure".into(), pressures[next].into());
                    m.insert("moment".into(), state.moment.into());
                    m.insert("status".into(), format!("no equilibrium: {e}").into());
                }
            }
            next += 1;
            rows.push(m);
            Ok(())
        },
    );
    let stopped = match result {
        Ok(()) => None,
        Err(Error::Input(e)) => return Reply::BadRequest(e.to_string()),
        Err(e) => Some(match &e {
            Error::Stopped(s) => format!("stopped: {s}"),
            other => format!("stopped: {other}"),
        }),
    };
    if state.csv {
        return match csv_of(&rows, stopped.as_deref(), pressures.get(next).copied()) {
            Ok(text) => Reply::Csv(text, "turgor-curves.csv".into()),
            Err(e) => Reply::Stopped(format!("cannot write the CSV: {e}")),
        };
    }
    let n = rows.len();
    Reply::Json(json!({
        "view": "cell",
        "state": state.to_json(),
        "columns": SWEEP_COLUMNS,
        "rows": rows,
        "solved": n,
        "requested": pressures.len(),
        "stopped": stopped,
        "stopped_at": stopped.as_ref().and_then(|_| pressures.get(next)),
        "timing": {"sweep_ms": ms(start)},
    }))
}

/// The rows as CSV ([`SWEEP_COLUMNS`]; empty cells where undefined), then a row for the
/// pressure where the path stopped, if it did.
fn csv_of(
    rows: &[Map<String, Value>],
    stopped: Option<&str>,
    at: Option<f64>,
) -> std::io::Result<String> {
    let mut buf = Vec::new();
    {
        let mut w = csv::Writer::from_writer(&mut buf);
        w.write_record(SWEEP_COLUMNS).map_err(csv_io)?;
        let cell = |v: Option<&Value>| match v {
            Some(Value::Number(n)) => match n.as_f64() {
                Some(x) if n.is_f64() => format!("{x:e}"),
                _ => n.to_string(),
            },
            Some(Value::String(s)) => s.clone(),
            Some(Value::Array(a)) => a
                .iter()
                .filter_map(|x| x.as_str())
                .collect::<Vec<_>>()
                .join("; "),
            _ => String::new(),
        };
        for r in rows {
            w.write_record(SWEEP_COLUMNS.iter().map(|k| cell(r.get(*k))))
                .map_err(csv_io)?;
        }
        if let Some(msg) = stopped {
            let p = at.map(|p| format!("{p:e}")).unwrap_or_default();
            w.write_record(SWEEP_COLUMNS.iter().map(|k| match *k {
                "pressure" => p.clone(),
                "status" => msg.to_string(),
                _ => String::new(),
            }))
            .map_err(csv_io)?;
        }
        w.flush()?;
    }
    String::from_utf8(buf).map_err(std::io::Error::other)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    fn state(q: &str) -> State {
        State::from_query(q).unwrap()
    }

    fn far() -> Stop {
        Stop::new(
            Instant::now() + Duration::from_secs(60),
            Arc::new(AtomicBool::new(false)),
        )
    }

    #[test]
    fn solve_answers_the_command_lines_values_and_a_picture() {
        let Reply::Json(v) = solve(&state("")) else {
            panic!("not json")
        };
        let cell = turgor::Cell::symmetric(0.5, 1e-4, std::f64::consts::FRAC_PI_4).unwrap();
        let eq = turgor::solve(
            &cell,
            &turgor::Load {
                pressure: 0.1,
                moment: 0.0,
            },
            &turgor::SolveOptions::default(),
        )
        .unwrap();
        let cli = json_object(
            &eq,
            Mode::Symmetric {
                aspect: 0.5,
                bending: 1e-4,
            },
        );
        assert_eq!(v["values"], cli);
        assert!(v["svg"].as_str().unwrap().starts_with("<svg"));
        assert_eq!(v["warnings"].as_array().unwrap().len(), 1);
    }

    #[test]
    fn an_unsolvable_state_says_why_and_a_bad_cell_is_bad_input() {
        match solve(&state("pressure=1000")) {
            Reply::Unsolvable(m) => assert!(m.starts_with("no converged equilibrium"), "{m}"),
            other => panic!("{other:?}"),
        }
        match solve(&state("moment=0.1")) {
            Reply::Unsolvable(m) => assert!(m.contains("moment"), "{m}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn sweeps_stop_when_told_and_keep_their_rows() {
        let Reply::Json(v) = sweep(&state("points=11"), &far()) else {
            panic!()
        };
        assert_eq!(v["rows"].as_array().unwrap().len(), 11);
        assert!(v["stopped"].is_null());
        let stop = far();
        stop.flag().store(true, Ordering::Relaxed);
        let Reply::Json(v) = sweep(&state("points=11"), &stop) else {
            panic!()
        };
        assert_eq!(v["rows"].as_array().unwrap().len(), 0);
        assert_eq!(v["stopped"], "stopped: the request was cancelled");
        // Beyond the inflation limit the path stops; the rows before it stay.
        let Reply::Json(v) = sweep(&state("pressure-max=100&points=21"), &far()) else {
            panic!()
        };
        let n = v["rows"].as_array().unwrap().len();
        assert!(n > 5 && n < 21, "{n}");
        assert!(v["stopped"]
            .as_str()
            .unwrap()
            .contains("no converged equilibrium"));
        let Reply::Csv(text, _) = sweep(&state("points=5&format=csv&r-e=2"), &far()) else {
            panic!()
        };
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 6);
        assert_eq!(lines[0], SWEEP_COLUMNS.join(","));
        assert!(lines[1].contains(",paper,flaccid,1e-6,"), "{}", lines[1]);
    }
}
