//! The model flags `--closure paper|consistent` and `--natural flaccid|straight`, and the
//! config's `[model]` table (docs/model.md §3).

use serde_json::Value;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
mod common;
use common::{examples, stderr, turgor};

fn json(args: &[&str]) -> Value {
    let out = turgor(&[args, &["--format", "json"]].concat());
    assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

fn keys(v: &Value) -> BTreeSet<String> {
    v.as_object().unwrap().keys().cloned().collect()
}

fn f(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing in {v}"))
}

/// Exit 2 with one line on standard error containing every word, nothing on standard output.
fn assert_input_error(args: &[&str], words: &[&str]) {
    let out = turgor(args);
    let msg = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {msg}");
    assert_eq!(
        msg.trim().lines().count(),
        1,
        "one-line error expected: {msg}"
    );
    assert!(out.stdout.is_empty(), "{args:?} wrote to standard output");
    for w in words {
        assert!(msg.contains(w), "{args:?}: {msg:?} lacks {w:?}");
    }
}

/// The actuator example with a `[model]` table appended, in a temporary folder.
fn config_with_model(dir: &Path, name: &str, model: &str) -> PathBuf {
    let text = std::fs::read_to_string(examples().join("actuator.toml")).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, format!("{text}\n[model]\n{model}")).unwrap();
    path
}

#[test]
fn consistent_solves_print_the_same_json_keys() {
    let config = examples().join("actuator.toml");
    let config = config.to_str().unwrap();
    for cell in [
        vec!["--theta", "pi/4", "--pressure", "0.01"],
        vec!["--theta", "pi/4", "--pressure", "0.01", "--moment", "1e-3"],
        vec!["--theta", "0", "--pressure", "0"],
        vec!["--config", config],
    ] {
        let paper = json(&[&["solve"], &cell[..]].concat());
        for natural in ["flaccid", "straight"] {
            let consistent = json(
                &[
                    &["solve"],
                    &cell[..],
                    &["--closure", "consistent", "--natural", natural],
                ]
                .concat(),
            );
            assert_eq!(keys(&paper), keys(&consistent), "{cell:?} {natural}");
            assert!(f(&consistent, "error_estimate") <= 1e-9, "{consistent}");
        }
        // `--closure paper` is the default, bit for bit; `--natural` has no effect with it.
        assert_eq!(
            json(&[&["solve"], &cell[..], &["--closure", "paper"]].concat()),
            paper
        );
        assert_eq!(
            json(&[&["solve"], &cell[..], &["--natural", "straight"]].concat()),
            paper
        );
    }
}

#[test]
fn the_closures_agree_where_they_must_and_differ_where_they_should() {
    let base = ["solve", "--theta", "pi/8", "--pressure", "0.05"];
    let paper = json(&base);
    let consistent = json(&[&base[..], &["--closure", "consistent"]].concat());
    // A symmetric cell at μ = 0: the same state to round-off, ...
    for key in ["w_hat", "t_hat", "area_hat", "strain_max", "k2d_hat"] {
        let (a, b) = (f(&paper, key), f(&consistent, key));
        assert!((a / b - 1.0).abs() < 1e-9, "{key}: {a} vs {b}");
    }
    // ... but not the same response to a moment.
    let (a, b) = (f(&paper, "b_eff_hat"), f(&consistent, "b_eff_hat"));
    assert!(b / a > 1.01, "B̂_eff: paper {a}, consistent {b}");
    // The flaccid Θ = π/2 cell: the sandwich beam 1 + 4ℬ/𝒜² (docs/asymptotics.md §1b).
    let v = json(&[
        "solve",
        "--theta",
        "pi/2",
        "--pressure",
        "0",
        "--closure",
        "consistent",
    ]);
    assert!(
        (f(&v, "b_eff_hat") / (1.0 + 4e-4 / 0.25) - 1.0).abs() < 1e-9,
        "{v}"
    );
    // The asymmetric actuator: the closures and the natural curvatures differ.
    let config = examples().join("actuator.toml");
    let cfg = ["solve", "--config", config.to_str().unwrap()];
    let k = |extra: &[&str]| f(&json(&[&cfg[..], extra].concat()), "kappa_eff");
    let (kp, kf, ks) = (
        k(&[]),
        k(&["--closure", "consistent"]),
        k(&["--closure", "consistent", "--natural", "straight"]),
    );
    assert!(
        (kf / kp - 1.0).abs() > 0.1 && (ks / kf - 1.0).abs() > 1e-3,
        "{kp} {kf} {ks}"
    );
}

#[test]
fn flags_override_the_config_model_table_key_by_key() {
    let dir = tempfile::tempdir().unwrap();
    let plain = examples().join("actuator.toml");
    let plain = plain.to_str().unwrap();
    let straight = config_with_model(
        dir.path(),
        "straight.toml",
        "closure = \"consistent\"\nnatural = \"straight\"\n",
    );
    let straight = straight.to_str().unwrap();
    let only_natural = config_with_model(dir.path(), "natural.toml", "natural = \"straight\"\n");
    let only_natural = only_natural.to_str().unwrap();
    let empty = config_with_model(dir.path(), "empty.toml", "");
    let empty = empty.to_str().unwrap();
    let solve =
        |config: &str, flags: &[&str]| json(&[&["solve", "--config", config], flags].concat());
    // The table is honoured ...
    assert_eq!(
        solve(straight, &[]),
        solve(plain, &["--closure", "consistent", "--natural", "straight"])
    );
    // ... and each flag overrides its own key only.
    assert_eq!(solve(straight, &["--closure", "paper"]), solve(plain, &[]));
    assert_eq!(
        solve(straight, &["--natural", "flaccid"]),
        solve(plain, &["--closure", "consistent"])
    );
    assert_eq!(
        solve(only_natural, &["--closure", "consistent"]),
        solve(plain, &["--closure", "consistent", "--natural", "straight"])
    );
    // A natural curvature alone has no effect (the closure stays the paper's); so has an empty
    // table.
    assert_eq!(solve(only_natural, &[]), solve(plain, &[]));
    assert_eq!(solve(empty, &[]), solve(plain, &[]));
    // `turgor sweep` honours the table and the flags the same way.
    let sweep = |config: &str, flags: &[&str]| {
        let out = turgor(&[&["sweep", "--config", config, "--quiet"], flags].concat());
        assert!(out.status.success(), "{}", stderr(&out));
        out.stdout
    };
    let consistent = sweep(straight, &[]);
    assert_eq!(
        consistent,
        sweep(plain, &["--closure", "consistent", "--natural", "straight"])
    );
    assert_ne!(consistent, sweep(plain, &[]));
    assert_eq!(sweep(straight, &["--closure", "paper"]), sweep(plain, &[]));
}

#[test]
fn unknown_model_names_exit_2_naming_the_valid_values() {
    for cmd in [
        vec!["solve"],
        vec!["sweep"],
        vec!["leaf"],
        vec!["actuator"],
        vec!["design"],
    ] {
        assert_input_error(
            &[&cmd[..], &["--closure", "bogus"]].concat(),
            &["--closure", "\"bogus\"", "paper, consistent"],
        );
        assert_input_error(
            &[&cmd[..], &["--natural", "curly"]].concat(),
            &["--natural", "\"curly\"", "flaccid, straight"],
        );
        // No value: clap's usage error, exit 2.
        let out = turgor(&[&cmd[..], &["--closure"]].concat());
        assert_eq!(out.status.code(), Some(2), "{cmd:?}");
    }
    // Names are case-insensitive.
    assert_eq!(
        json(&["solve", "--closure", "Consistent"]),
        json(&["solve", "--closure", "consistent"])
    );
}

#[test]
fn bad_model_tables_exit_2_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    for (model, words) in [
        (
            "closure = \"energy\"\n",
            vec!["model.closure", "\"energy\"", "paper, consistent"],
        ),
        (
            "natural = \"bent\"\n",
            vec!["model.natural", "\"bent\"", "flaccid, straight"],
        ),
        ("closure = 1\n", vec!["model.closure"]),
        ("closures = \"paper\"\n", vec!["closures"]),
    ] {
        let path = config_with_model(dir.path(), "bad.toml", model);
        for cmd in ["solve", "sweep"] {
            assert_input_error(&[cmd, "--config", path.to_str().unwrap()], &words);
        }
    }
    // A good flag does not hide a bad table.
    let path = config_with_model(dir.path(), "bad.toml", "closure = \"energy\"\n");
    assert_input_error(
        &[
            "solve",
            "--config",
            path.to_str().unwrap(),
            "--closure",
            "paper",
        ],
        &["model.closure"],
    );
}

#[test]
fn the_table_names_a_model_other_than_the_papers() {
    let out = turgor(&["solve", "--closure", "consistent", "--natural", "straight"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    let line = |key: &str| {
        text.lines()
            .find(|l| l.split_whitespace().next() == Some(key))
            .unwrap_or_else(|| panic!("no {key} line in\n{text}"))
            .to_string()
    };
    assert!(line("closure").contains("consistent"));
    assert!(line("natural").contains("straight"));
    // The paper's model (the reference output) adds no line.
    let out = turgor(&["solve"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        !text.contains("closure") && !text.contains("natural"),
        "{text}"
    );
    // The applications say so in their headers.
    let out = turgor(&["actuator", "--points", "2", "--closure", "consistent"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(String::from_utf8_lossy(&out.stdout).contains("closure consistent, natural flaccid"));
    let out = turgor(&["actuator", "--points", "2"]);
    assert!(!String::from_utf8_lossy(&out.stdout).contains("closure"));
}

#[test]
fn applications_solve_the_chosen_model() {
    let curve = |flags: &[&str]| {
        let out = turgor(&[&["actuator", "--points", "3"], flags].concat());
        assert!(out.status.success(), "{}", stderr(&out));
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(1).unwrap().parse::<f64>().unwrap())
            .collect::<Vec<f64>>()
    };
    let (paper, consistent) = (curve(&[]), curve(&["--closure", "consistent"]));
    // The same flaccid state (stress-free flaccid arcs), a different response to pressure.
    assert!(
        (paper[0] / consistent[0] - 1.0).abs() < 1e-9,
        "{paper:?} {consistent:?}"
    );
    assert!(
        (paper[2] / consistent[2] - 1.0).abs() > 0.05,
        "{paper:?} {consistent:?}"
    );
    // `leaf`: symmetric cells, B_eff changes with the closure.
    let leaf = |flags: &[&str]| {
        let out = turgor(&[&["leaf"], flags].concat());
        assert!(out.status.success(), "{}", stderr(&out));
        String::from_utf8_lossy(&out.stdout).to_string()
    };
    let (a, b) = (leaf(&[]), leaf(&["--closure", "consistent"]));
    assert!(b.starts_with("model: closure consistent"), "{b}");
    assert_ne!(a.lines().nth(1), b.lines().nth(2));
    assert_eq!(a.lines().count() + 1, b.lines().count());
}

#[test]
fn help_says_natural_has_no_effect_with_the_papers_closure() {
    for cmd in ["solve", "sweep", "leaf", "actuator", "design"] {
        let out = turgor(&[cmd, "--help"]);
        let text = String::from_utf8_lossy(&out.stdout).replace('\n', " ");
        let text = text.split_whitespace().collect::<Vec<_>>().join(" ");
        assert!(
            text.contains("--closure <paper|consistent>")
                && text.contains("--natural <flaccid|straight>")
                && text.contains("no effect with --closure paper"),
            "{cmd} --help:\n{text}"
        );
    }
}
