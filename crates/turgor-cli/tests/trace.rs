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
