//! Command-line integration tests: outputs, files and errors (exit codes 0 / 1 / 2).

use std::process::Command;
mod common;
use common::{examples, json, stderr, turgor};

#[test]
fn solve_prints_a_table_by_default() {
    let out = turgor(&["solve"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for key in [
        "phi",
        "t_hat",
        "w_hat",
        "area_hat",
        "strain_max",
        "kappa_eff_hat",
        "b_eff_hat",
        "error_estimate",
    ] {
        assert!(
            text.lines().any(|l| l.starts_with(key)),
            "missing {key} in\n{text}"
        );
    }
}

#[test]
fn looser_error_target_stays_within_its_claim() {
    // `--tol 1e-4 --error-tol 3e-7` (the fast setting suggested by `--help`; 4th-order
    // outputs): the claimed estimate meets the target and the outputs stay within it of the
    // default (1e-9, 6th-order) solution. (Its mesh is not smaller than the default's: the
    // 6th-order outputs need fewer nodes for 1e-9 than the 4th-order ones for 3e-7.)
    let args = [
        "solve",
        "--theta",
        "pi/8",
        "--pressure",
        "0.3",
        "--format",
        "json",
    ];
    let fine = json(&turgor(&args));
    let fast = json(&turgor(
        &[&args[..], &["--tol", "1e-4", "--error-tol", "3e-7"]].concat(),
    ));
    let claim = fast["error_estimate"].as_f64().unwrap();
    assert!(claim <= 3e-7, "claimed {claim}");
    for key in [
        "w_hat",
        "area_hat",
        "t_hat",
        "b_eff_hat",
        "k2d_hat",
        "y_eff_hat",
    ] {
        let (a, b) = (fast[key].as_f64().unwrap(), fine[key].as_f64().unwrap());
        assert!(
            (a / b - 1.0).abs() <= claim + 1e-9,
            "{key}: {a} vs {b}, claim {claim}"
        );
    }
}

#[test]
fn solve_json_flaccid_limits() {
    let v = json(&turgor(&[
        "solve",
        "--theta",
        "pi/2",
        "--pressure",
        "0",
        "--format",
        "json",
    ]));
    assert!((v["b_eff_hat"].as_f64().unwrap() - 1.0).abs() < 1e-10);
    assert!((v["area_hat"].as_f64().unwrap() - 1.0).abs() < 1e-12);
    let v = json(&turgor(&[
        "solve",
        "--theta",
        "0",
        "--pressure",
        "0",
        "--format",
        "json",
        "--aspect",
        "1",
        "--bending",
        "1e-3",
    ]));
    let pi = std::f64::consts::PI;
    let exact = 4.0 * pi * (pi * pi + 4.0) * 1e-3 / (pi.powi(4) * 1e-3 + pi * pi - 8.0);
    assert!((v["b_eff_hat"].as_f64().unwrap() / exact - 1.0).abs() < 1e-8);
    for key in [
        "phi",
        "t_hat",
        "w_hat",
        "area_hat",
        "strain_max",
        "kappa_eff_hat",
        "error_estimate",
    ] {
        assert!(v[key].is_number(), "{key}");
    }
    assert!(
        v.get("w").is_none(),
        "dimensional keys only for config cells"
    );
}

#[test]
fn solve_with_moment_has_no_bending_modulus_and_flips_sign() {
    let a = json(&turgor(&["solve", "--moment", "1e-3", "--format", "json"]));
    let b = json(&turgor(&["solve", "--moment", "-1e-3", "--format", "json"]));
    assert!(a.get("b_eff_hat").is_none());
    let (pa, pb) = (a["phi"].as_f64().unwrap(), b["phi"].as_f64().unwrap());
    assert!(pa > 0.0 && (pa + pb).abs() < 1e-12);
}

#[test]
fn config_cells_report_dimensional_outputs() {
    for name in ["moss.toml", "plant-cell.toml", "actuator.toml"] {
        let path = examples().join(name);
        let v = json(&turgor(&[
            "solve",
            "--config",
            path.to_str().unwrap(),
            "--format",
            "json",
        ]));
        for key in ["w", "t", "kappa_eff", "b_eff", "w_hat", "phi"] {
            assert!(v[key].is_number(), "{name}: {key}");
        }
        if name == "plant-cell.toml" {
            assert!((v["w_hat"].as_f64().unwrap() - 0.83).abs() < 0.005);
            assert!((v["area_hat"].as_f64().unwrap() - 1.53).abs() < 0.01);
            assert!(v["b_eff_hat"].is_number());
        }
        if name == "actuator.toml" {
            // Asymmetric: curved, no dimensionless B̂_eff.
            assert!(v["kappa_eff"].as_f64().unwrap().abs() > 1.0);
            assert!(v.get("b_eff_hat").is_none());
        }
    }
}

#[test]
fn sweep_writes_csv_rows() {
    let out = turgor(&[
        "sweep",
        "--theta",
        "pi/4",
        "--theta",
        "0",
        "--points",
        "3",
        "--include-zero",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    let mut rd = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = rd.headers().unwrap().iter().map(String::from).collect();
    for key in [
        "theta",
        "pressure",
        "phi",
        "t_hat",
        "w_hat",
        "area_hat",
        "strain_max",
        "kappa_eff_hat",
        "b_eff_hat",
        "error_estimate",
    ] {
        assert!(header.iter().any(|h| h == key), "missing column {key}");
    }
    let rows: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 8);
    let p = header.iter().position(|h| h == "pressure").unwrap();
    assert_eq!(rows[0][p].parse::<f64>().unwrap(), 0.0);
    assert_eq!(rows[1][p].parse::<f64>().unwrap(), 1e-6);
    assert_eq!(rows[3][p].parse::<f64>().unwrap(), 1.0);
}

#[test]
fn sweep_to_file_and_json() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.json");
    let out = turgor(&[
        "sweep",
        "--theta",
        "3pi/8",
        "--points",
        "2",
        "--format",
        "json",
        "--out",
        path.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(v.as_array().unwrap().len(), 2);
    let cfg = examples().join("actuator.toml");
    let path = dir.path().join("act.csv");
    let out = turgor(&[
        "sweep",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        path.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(std::fs::read_to_string(&path).unwrap().lines().count(), 23);
}

#[test]
fn shape_file_has_both_walls() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("shape.csv");
    let out = turgor(&["solve", "--shape", path.to_str().unwrap()]);
    assert!(out.status.success());
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with("wall,s,x,z,theta,alpha,moment"));
    assert!(text.lines().filter(|l| l.starts_with("top,")).count() > 20);
    assert!(text.lines().filter(|l| l.starts_with("bottom,")).count() > 20);
    assert_eq!(
        text.lines()
            .filter(|l| l.starts_with("lateral_left,"))
            .count(),
        2
    );
}

fn assert_input_error(args: &[&str], words: &[&str]) {
    let out = turgor(args);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
    let msg = stderr(&out);
    assert_eq!(
        msg.trim().lines().count(),
        1,
        "one-line error expected: {msg}"
    );
    for w in words {
        assert!(msg.contains(w), "{args:?}: {msg:?} lacks {w:?}");
    }
}

#[test]
fn bad_input_exits_2_naming_the_parameter() {
    assert_input_error(&["solve", "--aspect", "-1"], &["--aspect", "-1", "> 0"]);
    assert_input_error(&["solve", "--aspect", "0"], &["--aspect"]);
    assert_input_error(&["solve", "--bending", "NaN"], &["--bending", "NaN"]);
    assert_input_error(&["solve", "--bending", "inf"], &["--bending"]);
    assert_input_error(&["solve", "--theta", "2"], &["--theta", "2", "π/2"]);
    assert_input_error(&["solve", "--theta", "-pi/4"], &["--theta"]);
    assert_input_error(&["solve", "--theta", "abc"], &["--theta", "abc"]);
    assert_input_error(&["solve", "--pressure", "-0.1"], &["--pressure", "-0.1"]);
    assert_input_error(&["solve", "--moment", "nan"], &["--moment"]);
    assert_input_error(&["solve", "--tol", "0"], &["--tol"]);
    assert_input_error(&["solve", "--error-tol", "0"], &["--error-tol", "0"]);
    assert_input_error(&["sweep", "--error-tol", "-1e-7"], &["--error-tol"]);
    assert_input_error(&["sweep", "--points", "0"], &["--points"]);
    assert_input_error(&["sweep", "--pressure-min", "-1"], &["--pressure-min"]);
    assert_input_error(
        &["sweep", "--pressure-min", "1", "--pressure-max", "0.1"],
        &["--pressure-max"],
    );
    assert_input_error(
        &["solve", "--config", "/nonexistent/cell.toml"],
        &["/nonexistent/cell.toml"],
    );
}

#[test]
fn bad_config_files_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(examples().join("moss.toml")).unwrap();
    let cases = [
        (
            base.replace(
                "E = \"500 MPa\"\nh = \"1 um\"\nL = \"25 um\"",
                "E = \"-500 MPa\"\nh = \"1 um\"\nL = \"25 um\"",
            ),
            "lateral.E",
        ),
        (
            base.replacen("theta = \"pi/4\"", "theta = \"pi/4\"\nfoo = 1", 1),
            "foo",
        ),
        (base.replacen("h = \"1 um\"\n", "", 1), "h"),
        (
            base.replacen("L = \"50 um\"", "L = \"50 furlongs\"", 1),
            "top.L",
        ),
        (base.replace("p = \"1 MPa\"", "p = \"-1 MPa\""), "load.p"),
        ("[top".to_string(), "config"),
    ];
    for (i, (text, word)) in cases.iter().enumerate() {
        let path = dir.path().join(format!("bad{i}.toml"));
        std::fs::write(&path, text).unwrap();
        let out = turgor(&["solve", "--config", path.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2), "case {i}: {}", stderr(&out));
        assert!(stderr(&out).contains(word), "case {i}: {}", stderr(&out));
    }
    // Config and symmetric flags together are a usage error.
    let path = examples().join("moss.toml");
    let out = turgor(&[
        "solve",
        "--config",
        path.to_str().unwrap(),
        "--aspect",
        "0.5",
    ]);
    assert_eq!(out.status.code(), Some(2));
}

/// With a moment, the low pressures where it lies beyond the fold of the loaded branch (the
/// nearly flaccid cell's thin walls buckle: at Θ = π/2 it carries μ̂ ≈ 0.0038 at 𝒫 = 1e-6, the
/// scipy peer agreeing to 1e-5) are rows without an equilibrium; the path goes on, and the
/// stiffer states at higher pressure are solved.
#[test]
fn a_moment_sweep_goes_on_past_states_beyond_the_fold() {
    let out = turgor(&[
        "sweep",
        "--moment",
        "0.01",
        "--theta",
        "pi/2",
        "--points",
        "4",
        "--pressure-max",
        "0.1",
        "--format",
        "json",
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let rows: Vec<serde_json::Value> = serde_json::from_slice(&out.stdout).unwrap();
    let status: Vec<&str> = rows.iter().map(|r| r["status"].as_str().unwrap()).collect();
    assert_eq!(status.len(), 4, "{status:?}");
    assert!(status[..3]
        .iter()
        .all(|s| s.starts_with("no equilibrium") && s.contains("fold")));
    assert_eq!(status[3], "ok");
    // The solved row is the state `solve` finds on its own.
    let alone = json(&turgor(&[
        "solve",
        "--theta",
        "pi/2",
        "--pressure",
        "0.1",
        "--moment",
        "0.01",
        "--format",
        "json",
    ]));
    let phi = rows[3]["phi"].as_f64().unwrap();
    assert!(
        (phi - alone["phi"].as_f64().unwrap()).abs() < 1e-9 && phi > 0.05,
        "{}",
        rows[3]
    );
    assert!(stderr(&out).contains("1 of 4 states"), "{}", stderr(&out));
}

#[test]
fn non_convergence_exits_1_and_keeps_the_rows_done() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sweep.csv");
    // A node budget far too small for the boundary layers at 𝒫 = 1, ℬ = 1e-7 (the
    // continuation needs 128 nodes there at the default --tol).
    let out = turgor(&[
        "sweep",
        "--theta",
        "pi/4",
        "--bending",
        "1e-7",
        "--points",
        "7",
        "--max-nodes",
        "100",
        "--out",
        path.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let msg = stderr(&out);
    assert!(msg.contains("pressure") && msg.contains("Try"), "{msg}");
    // The rows finished are written (atomically), and the stopped path is marked.
    let text = std::fs::read_to_string(&path).unwrap();
    let mut rd = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = rd.headers().unwrap().iter().map(String::from).collect();
    let status = header.iter().position(|h| h == "status").unwrap();
    let rows: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
    assert!(rows.len() >= 2, "{text}");
    assert!(rows[..rows.len() - 1].iter().all(|r| &r[status] == "ok"));
    assert!(
        rows.last().unwrap()[status].starts_with("stopped"),
        "{text}"
    );
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "no temporary files left"
    );
}

#[test]
fn ctrl_c_leaves_a_valid_file_of_the_rows_done() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("long.csv");
    let child = Command::new(env!("CARGO_BIN_EXE_turgor"))
        .args([
            // Long enough (5 × 4000 stiff states at a tight target, ~10 s) to be interrupted
            // after 1.5 s on any machine (400 default states finished in 1.5 s once the
            // 6th-order outputs made them faster).
            "sweep",
            "--bending",
            "1e-7",
            "--points",
            "4000",
            "--error-tol",
            "1e-11",
            "--threads",
            "1",
            "--out",
            path.to_str().unwrap(),
        ])
        .env("CI", "1")
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let out = child.wait_with_output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&path).unwrap();
    let mut rd = csv::Reader::from_reader(text.as_bytes());
    let rows: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
    assert!(
        rows.len() > 1 && rows.len() < 5 * 4000,
        "{} rows",
        rows.len()
    );
    assert!(text.contains("interrupted"));
}

#[test]
fn large_strain_is_warned_not_failed() {
    let out = turgor(&["solve", "--pressure", "0.5", "--format", "json"]);
    let v = json(&out);
    assert!(v["warnings"][0].as_str().unwrap().contains("Hooke"));
    assert!(stderr(&out).contains("warning"));
    let v = json(&turgor(&[
        "solve",
        "--pressure",
        "0.001",
        "--format",
        "json",
    ]));
    assert_eq!(v["warnings"].as_array().unwrap().len(), 0);
}

/// Beyond 𝒫 ≈ 2.15 the default cell has no equilibrium (its Hookean walls inflate without
/// bound). Newton used to converge there to an inside-out root (t̂ = −2.26, B̂_eff = −33.5 at
/// 𝒫 = 3, reported with a 5e-11 error estimate); now the run fails and says why — and so
/// does a chain of such cells (its cells 6e3 L̄ wide at 𝒫 = 2.15; before the twelfth session
/// it suggested a larger node budget or a looser tolerance instead).
#[test]
fn unbounded_inflation_is_an_error_not_an_inside_out_cell() {
    for args in [
        &["solve", "--pressure", "3", "--format", "json"][..],
        &[
            "chain",
            "--cells",
            "2",
            "--pressure",
            "3",
            "--format",
            "json",
        ],
    ] {
        let out = turgor(args);
        assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
        assert!(out.stdout.is_empty());
        let msg = stderr(&out);
        for w in ["target 3.000000e0", "inflates without bound", "Hooke"] {
            assert!(msg.contains(w), "{args:?}: {msg:?} lacks {w:?}");
        }
    }
}

#[test]
fn unwritable_output_exits_2_before_solving() {
    let out = turgor(&[
        "sweep",
        "--points",
        "2",
        "--pressure-max",
        "1e-5",
        "--theta",
        "0",
        "--out",
        "/nonexistent-dir/x.csv",
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("--out /nonexistent-dir/x.csv"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn report_writes_figures_and_html() {
    let dir = tempfile::tempdir().unwrap();
    let out = turgor(&["report", "--out", dir.path().to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    for stem in [
        "fig2",
        "fig3",
        "fig5",
        "actuator",
        "outlines",
        "closure_fig3",
        "closure_flaccid",
        "closure_actuator",
        "chain_device",
        "chain_end_effects",
        "chain_leaf",
        "fold_curves",
        "fold_moments",
        "fold_outlines",
    ] {
        for ext in ["svg", "png"] {
            let p = dir.path().join(format!("{stem}.{ext}"));
            let len = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
            assert!(len > 10_000, "{} is {len} bytes", p.display());
        }
    }
    let html = std::fs::read_to_string(dir.path().join("index.html")).unwrap();
    assert!(html.contains("plant cell R_len") && html.matches("<svg").count() == 14);
    // The section on the two closures: their figures, the numbers that change, reciprocity.
    for text in [
        "The paper's closure and the consistent one",
        "The paper's numbers under the consistent closure",
        "Maxwell reciprocity",
        "What this means for a user",
        // The section on chains: the device, end effects, the sagging leaf.
        "Chains of cells",
        "turgor actuator --cells 4",
        "The interior converges geometrically",
        "turgor leaf --chain",
        // The section on folds: fold moments, stability, the inverted state.
        "Folds and snap-through",
        "The fold moment μ̂_max",
        "The branches past the fold",
        "the count is 0 before the first fold and 1 after it",
        "The inverted state",
    ] {
        assert!(html.contains(text), "no {text:?} in the report");
    }
    // The report's fold moments are `turgor solve --fold-moment`'s (at its default, tighter
    // error target: the fold loads do not depend on it).
    for (closure, id) in [
        ("paper", "fold-moment-0-0-1e-6"),
        ("consistent", "fold-moment-1-0-1e-6"),
    ] {
        let tag = format!("id=\"{id}\" title=\"");
        let at = html
            .find(&tag)
            .unwrap_or_else(|| panic!("no {id} in the report"))
            + tag.len();
        let reported: f64 = html[at..at + html[at..].find('"').unwrap()]
            .parse()
            .unwrap();
        let v = json(&turgor(&[
            "solve",
            "--fold-moment",
            "--theta",
            "pi/2",
            "--pressure",
            "1e-6",
            "--closure",
            closure,
            "--format",
            "json",
        ]));
        let direct = v["fold_moment_hat"].as_f64().unwrap();
        assert!(
            (reported - direct).abs() <= 1e-9 * direct,
            "{closure}: report {reported}, solve --fold-moment {direct}"
        );
    }
    // No temporary files left behind.
    assert!(std::fs::read_dir(dir.path()).unwrap().all(|e| !e
        .unwrap()
        .file_name()
        .to_string_lossy()
        .starts_with('.')));
}

#[test]
fn figures_reject_bad_moduli() {
    let dir = tempfile::tempdir().unwrap();
    assert_input_error(
        &[
            "figures",
            "--out",
            dir.path().to_str().unwrap(),
            "--moduli",
            "-1 MPa",
        ],
        &["--moduli"],
    );
}

#[test]
fn plant_cell_reports_the_paper_comparison() {
    let out = turgor(&["plant-cell"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    let r_len: f64 = text
        .lines()
        .find(|l| l.starts_with("R_len"))
        .unwrap()
        .split_whitespace()
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    assert!((r_len - 0.83).abs() < 0.005, "{text}");
}

#[test]
fn leaf_writes_a_table_and_figures() {
    let dir = tempfile::tempdir().unwrap();
    let csv_path = dir.path().join("leaf.csv");
    let out = turgor(&[
        "leaf",
        "--out",
        csv_path.to_str().unwrap(),
        "--figures",
        dir.path().to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(&csv_path).unwrap();
    assert_eq!(text.lines().count(), 1 + 9 * 3);
    assert!(text.starts_with("species,state,p_Pa,b_eff_Nm"));
    for f in [
        "leaf_fig7.png",
        "leaf_fig7.svg",
        "leaf_fig9.png",
        "leaf_fig9.svg",
    ] {
        assert!(dir.path().join(f).exists(), "{f}");
    }
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "name,cell_width\nx,1\n").unwrap();
    assert_input_error(&["leaf", bad.to_str().unwrap()], &["unit"]);
    assert_input_error(&["leaf", "--density", "-1"], &["--density"]);
}

#[test]
fn actuator_fit_recovers_the_synthetic_modulus() {
    let data = examples().join("actuator-data.csv");
    let out = turgor(&["actuator", "--fit", data.to_str().unwrap(), "--points", "3"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().next().unwrap();
    let e: f64 = line.split_whitespace().nth(3).unwrap().parse().unwrap();
    let s: f64 = line.split_whitespace().nth(5).unwrap().parse().unwrap();
    assert!((e - 0.8).abs() < 3.0 * s, "{line}");
    assert_input_error(&["actuator", "--modulus", "-1 MPa"], &["--modulus"]);
}

#[test]
fn design_meets_the_default_target() {
    let out = turgor(&["design", "--grid", "5"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("target met (independent re-solve): yes"),
        "{text}"
    );
    assert_input_error(&["design", "--kappa0", "0"], &["kappa0"]);
}
