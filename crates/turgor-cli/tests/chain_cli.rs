//! `turgor chain`: the fixed JSON keys, configs, sweeps, shapes and errors.

mod common;
use common::{examples, json, turgor};

#[test]
fn chain_json_has_the_fixed_keys() {
    let v = json(&turgor(&[
        "chain", "--cells", "2", "--moment", "1e-3", "--format", "json",
    ]));
    for key in [
        "cells",
        "walls",
        "rotation",
        "tip_x_hat",
        "tip_z_hat",
        "area_hat",
        "reaction",
        "mean_kappa_hat",
        "error_estimate",
        "warnings",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    let cells = v["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 2);
    for key in ["w_hat", "area_hat", "kappa_hat", "strain_max"] {
        assert!(cells[0][key].is_number(), "cells[].{key}");
    }
    assert!(
        cells[0].get("w").is_none(),
        "SI keys only for config chains"
    );
    assert_eq!(v["walls"].as_array().unwrap().len(), 3);
    for key in ["x_hat", "z_hat", "phi", "t_hat"] {
        assert!(v["walls"][0][key].is_number(), "walls[].{key}");
    }
    for key in ["force_x_hat", "force_z_hat", "couple_hat"] {
        assert!(v["reaction"][key].is_number(), "reaction.{key}");
    }
    // The clamp balances the couple: C = M (over Ȳ L_L).
    assert!((v["reaction"]["couple_hat"].as_f64().unwrap() - 1e-3).abs() < 1e-12);
    // Positive couple: concave down (β > 0).
    assert!(v["rotation"].as_f64().unwrap() > 0.0);
}

#[test]
fn a_single_cell_config_is_repeated_and_si_keys_appear() {
    let cfg = examples().join("actuator.toml");
    let v = json(&turgor(&[
        "chain",
        "--config",
        cfg.to_str().unwrap(),
        "--cells",
        "2",
        "--shared-walls",
        "single",
        "--format",
        "json",
    ]));
    assert_eq!(v["cells"].as_array().unwrap().len(), 2);
    assert!(v["cells"][0]["kappa"].is_number());
    assert!(v["mean_kappa"].is_number());
}

#[test]
fn chain_sweep_writes_one_row_per_pressure() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("chain.csv");
    let o = turgor(&[
        "chain",
        "--cells",
        "2",
        "--pressure-min",
        "1e-3",
        "--pressure-max",
        "1e-1",
        "--points",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 4);
    assert!(lines[0].starts_with("pressure,status,rotation"));
    assert!(lines[0].contains("w_hat_2"));
    assert!(lines[3].starts_with("1e-1,ok,"));
}

#[test]
fn chain_shape_has_every_wall() {
    let dir = tempfile::tempdir().unwrap();
    let shape = dir.path().join("shape.csv");
    let o = turgor(&["chain", "--cells", "3", "--shape", shape.to_str().unwrap()]);
    assert!(o.status.success());
    let text = std::fs::read_to_string(&shape).unwrap();
    assert!(text.starts_with("cell,wall,s,x,z,theta,alpha,moment,n_x,n_z"));
    for c in ["1,top", "3,bottom"] {
        assert!(text.contains(&format!("\n{c},")), "{c}");
    }
}

#[test]
fn bad_chain_input_exits_2_naming_the_parameter() {
    for (args, needle) in [
        (vec!["chain", "--cells", "0"], "--cells"),
        (vec!["chain", "--cells", "20000"], "--cells"),
        (vec!["chain", "--gravity", "-1"], "--gravity"),
        (vec!["chain", "--shared-walls", "triple"], "double, single"),
        (vec!["chain", "--natural", "bent"], "flaccid, straight"),
        (vec!["chain", "--format", "csv"], "sweeps"),
        (vec!["chain", "--pressure", "-0.1"], "--pressure"),
    ] {
        let o = turgor(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(o.stdout.is_empty());
    }
}

/// A couple the chain cannot carry (its branch folds at μ̂ ≈ 1.556e-2 on the way): exit 1, no
/// output, and the message says where the branch folds and which command follows it.
#[test]
fn a_chain_couple_past_its_fold_says_where_the_branch_folds() {
    let o = turgor(&[
        "chain",
        "--cells",
        "2",
        "--moment",
        "1",
        "--pressure",
        "0.01",
        "--format",
        "json",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(o.stdout.is_empty());
    let err = String::from_utf8_lossy(&o.stderr);
    for needle in [
        "folds (snap-through) at τ = 1.55",
        "end couple μ̂ = M/(Ȳ L_L) = 1.5555",
        "turgor trace --cells N --vary moment",
    ] {
        assert!(err.contains(needle), "{needle}: {err}");
    }
}

/// A path whose linear steps jump the branch's fold (census case `force000`: one asymmetric
/// cell under a couple and an end force; its branch folds at τ = 0.43348, below which direct
/// solves of 0.433 of the loads succeed and of 0.434 fail at the fold, while the steps to the
/// full loads passed it onto another branch and failed there at τ = 0.874): the error gives
/// the fold of the unloaded chain's branch and says that the steps jumped it.
#[test]
fn a_fold_the_steps_jumped_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("force000.toml");
    std::fs::write(
        &config,
        r#"[chain]
cells = 1
shared_walls = "single"
natural = "flaccid"

[top]
E = 84.43958301278367
h = 0.011999291999092058
L = 0.935021608349369
theta = 1.4029402574587484

[bottom]
E = 83.21039600286657
h = 0.01185891228199468
L = 1.064978391650631
theta = 1.4975517425412517

[lateral]
E = 100.0
h = 0.01
L = 0.726583

[load]
p = 0.0004105
couple = 0.0017166584186179999
force_x = -1.8937e-05
force_z = -1.558e-06
"#,
    )
    .unwrap();
    let o = turgor(&["chain", "--config", config.to_str().unwrap(), "--quiet"]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    for needle in [
        "folds (snap-through) at τ = 4.33481",
        "jumped this fold onto another branch and failed on it at τ = 8.74",
    ] {
        assert!(err.contains(needle), "{needle}: {err}");
    }
    // At half those loads the steps jump the fold and converge on another branch: the state
    // is reported, with a warning that gives the fold (τ = 0.43348 / 0.5 of these loads).
    let half = std::fs::read_to_string(&config)
        .unwrap()
        .replace(
            "couple = 0.0017166584186179999",
            "couple = 0.00085832920930899995",
        )
        .replace("force_x = -1.8937e-05", "force_x = -9.4685e-06")
        .replace("force_z = -1.558e-06", "force_z = -7.79e-07");
    std::fs::write(&config, half).unwrap();
    let o = turgor(&[
        "chain",
        "--config",
        config.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let warnings = json(&o)["warnings"].to_string();
    for needle in [
        "passed a singular point",
        "folds (snap-through) at τ = 8.66962",
        "which the steps jumped",
    ] {
        assert!(warnings.contains(needle), "{needle}: {warnings}");
    }
}

#[test]
fn chain_order_selects_the_scheme_of_the_outputs() {
    // 6th order (the default) and 4th order agree within their estimates.
    let at = |order: &str| {
        json(&turgor(&[
            "chain", "--cells", "2", "--moment", "1e-3", "--format", "json", "--order", order,
        ]))
    };
    let (six, four) = (at("6"), at("4"));
    let est = six["error_estimate"].as_f64().unwrap() + four["error_estimate"].as_f64().unwrap();
    let (b6, b4) = (
        six["rotation"].as_f64().unwrap(),
        four["rotation"].as_f64().unwrap(),
    );
    assert!((b6 - b4).abs() <= est, "{b6} vs {b4}, estimates {est:e}");
    assert_eq!(at("auto")["rotation"], six["rotation"]);
}
