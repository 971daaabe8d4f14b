//! `turgor trace` (a branch through its folds) and `turgor solve --fold-moment`.

mod common;
use common::{json, stderr, turgor};

#[test]
fn trace_csv_has_the_state_columns_and_flags_the_fold() {
    let out = turgor(&[
        "trace",
        "--vary",
        "moment",
        "--theta",
        "pi/2",
        "--pressure",
        "1e-6",
        "--max-folds",
        "1",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    let mut rows = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = rows.headers().unwrap().iter().map(String::from).collect();
    for key in [
        "moment",
        "phi",
        "kappa_eff_hat",
        "area_hat",
        "arclength",
        "fold",
        "unstable_directions",
        "warnings",
    ] {
        assert!(header.iter().any(|h| h == key), "{key} in {header:?}");
    }
    let col = |k: &str| header.iter().position(|h| h == k).unwrap();
    let recs: Vec<csv::StringRecord> = rows.records().map(|r| r.unwrap()).collect();
    let folds: Vec<&csv::StringRecord> = recs.iter().filter(|r| &r[col("fold")] == "max").collect();
    assert_eq!(folds.len(), 1);
    let m: f64 = folds[0][col("moment")].parse().unwrap();
    assert!((m - 3.762114451338676e-3).abs() < 1e-11, "{m}");
    // The paper's closure: no stability count, and stderr says why.
    assert!(recs
        .iter()
        .all(|r| r[col("unstable_directions")].is_empty()));
    assert!(stderr(&out).contains("no energy"), "{}", stderr(&out));
    assert!(stderr(&out).contains("fold (maximum)"));
}

#[test]
fn trace_json_consistent_has_stability_and_folds() {
    let v = json(&turgor(&[
        "trace",
        "--vary",
        "moment",
        "--theta",
        "pi/2",
        "--pressure",
        "1e-6",
        "--closure",
        "consistent",
        "--max-folds",
        "1",
        "--format",
        "json",
    ]));
    assert_eq!(v["vary"], "moment");
    let folds = v["folds"].as_array().unwrap();
    assert_eq!(folds.len(), 1);
    assert_eq!(folds[0]["kind"], "max");
    assert_eq!(folds[0]["past_contact"], false);
    let i = folds[0]["point"].as_u64().unwrap() as usize;
    let points = v["points"].as_array().unwrap();
    assert_eq!(points[0]["unstable_directions"], 0);
    assert_eq!(points[i + 1]["unstable_directions"], 1);
    assert!(v["stability_note"].is_null());
    assert_eq!(v["complete"], true);
}

#[test]
fn solve_fold_moment_adds_the_key() {
    let v = json(&turgor(&[
        "solve",
        "--theta",
        "pi/2",
        "--pressure",
        "1e-6",
        "--fold-moment",
        "--format",
        "json",
    ]));
    let m = v["fold_moment_hat"].as_f64().unwrap();
    assert!((m - 3.762114451338676e-3).abs() < 1e-11, "{m}");
    assert_eq!(v["fold_warnings"].as_array().unwrap().len(), 0);
    let table = turgor(&[
        "solve",
        "--theta",
        "pi/2",
        "--pressure",
        "1e-6",
        "--fold-moment",
    ]);
    assert!(String::from_utf8_lossy(&table.stdout).contains("fold_moment_hat"));
}

#[test]
fn a_moment_beyond_the_fold_names_the_fold() {
    let out = turgor(&[
        "solve",
        "--theta",
        "pi/2",
        "--pressure",
        "1e-6",
        "--moment",
        "0.004",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let e = stderr(&out);
    assert!(
        e.contains("folds (snap-through) at") && e.contains("μ̂ = μ/(Ȳ L_L) = 3.7621"),
        "{e}"
    );
}

#[test]
fn trace_rejects_bad_input() {
    for (args, word) in [
        (vec!["--from", "1", "--to", "0"], "--from"),
        (vec!["--max-points", "1"], "--max-points"),
        (vec!["--max-folds", "0"], "--max-folds"),
        (vec!["--to", "-0.5"], "outside"),
    ] {
        let out = turgor(&[&["trace", "--vary", "moment"], &args[..]].concat());
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(word), "{args:?}: {}", stderr(&out));
        assert!(out.stdout.is_empty());
    }
    let out = turgor(&["trace", "--vary", "pressure", "--from", "-1"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--from"));
}

/// `turgor trace --cells N`: a chain's branch in its end couple, with the chain's columns.
#[test]
fn trace_cells_follows_the_chains_couple_through_its_fold() {
    let args = [
        "trace",
        "--vary",
        "moment",
        "--cells",
        "2",
        "--theta",
        "pi/2",
        "--pressure",
        "1e-6",
        "--max-folds",
        "1",
    ];
    let out = turgor(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    let mut rows = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = rows.headers().unwrap().iter().map(String::from).collect();
    for key in [
        "moment",
        "rotation",
        "tip_x_hat",
        "tip_z_hat",
        "area_hat",
        "mean_kappa_hat",
        "w_hat_2",
        "kappa_hat_1",
        "error_estimate",
        "arclength",
        "fold",
        "unstable_directions",
        "warnings",
    ] {
        assert!(header.iter().any(|h| h == key), "{key} in {header:?}");
    }
    let col = |k: &str| header.iter().position(|h| h == k).unwrap();
    let recs: Vec<csv::StringRecord> = rows.records().map(|r| r.unwrap()).collect();
    let i = recs.iter().position(|r| &r[col("fold")] == "max").unwrap();
    assert_eq!(
        recs.iter().filter(|r| !r[col("fold")].is_empty()).count(),
        1
    );
    // The double-walled uniform chain is N copies of the cell: its fold is the consistent
    // cell's fold moment (μ̂ ≈ 3.6129e-3, README).
    let m: f64 = recs[i][col("moment")].parse().unwrap();
    assert!((m - 3.6129e-3).abs() < 1e-7, "{m}");
    // 0 up to the fold; not given past it for N > 1 (several directions may go unstable
    // together: the cells are copies).
    for (j, r) in recs.iter().enumerate() {
        let expected = if j > i { "" } else { "0" };
        assert_eq!(&r[col("unstable_directions")], expected, "row {j}");
    }
    assert!(stderr(&out).contains("fold (maximum) at the end couple"));

    // JSON, single shared walls: the chain's keys per point, the fold listed.
    let v = json(&turgor(
        &[&args[..], &["--shared-walls", "single", "--format", "json"]].concat(),
    ));
    assert_eq!(v["vary"], "moment");
    assert_eq!(v["cells"], 2);
    assert_eq!(v["complete"], true);
    let folds = v["folds"].as_array().unwrap();
    assert_eq!(folds.len(), 1);
    assert_eq!(folds[0]["kind"], "max");
    let k = folds[0]["point"].as_u64().unwrap() as usize;
    let points = v["points"].as_array().unwrap();
    assert_eq!(points[k]["fold"], "max");
    assert_eq!(points[k]["moment"], folds[0]["load_hat"]);
    assert!(points[k + 1]["unstable_directions"].is_null());
    assert_eq!(points[k]["unstable_directions"], 0);
    assert_eq!(points[0]["cells"].as_array().unwrap().len(), 2);
    for key in [
        "rotation",
        "mean_kappa_hat",
        "tip_x_hat",
        "area_hat",
        "arclength",
    ] {
        assert!(points[k][key].is_number(), "{key}");
    }
}

#[test]
fn trace_cells_rejects_what_a_chain_cannot_trace() {
    for (args, word) in [
        (vec!["--vary", "pressure", "--cells", "2"], "end couple"),
        (
            vec!["--vary", "moment", "--cells", "2", "--closure", "paper"],
            "consistent",
        ),
        (vec!["--vary", "moment", "--cells", "0"], "--cells"),
        (
            vec!["--vary", "moment", "--shared-walls", "single"],
            "--cells",
        ),
        (
            vec![
                "--vary",
                "moment",
                "--cells",
                "2",
                "--shared-walls",
                "triple",
            ],
            "--shared-walls",
        ),
        (
            vec!["--vary", "moment", "--cells", "2", "--to", "-0.5"],
            "outside",
        ),
    ] {
        let out = turgor(&[&["trace"], &args[..]].concat());
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(word), "{args:?}: {}", stderr(&out));
        assert!(out.stdout.is_empty());
    }
}
