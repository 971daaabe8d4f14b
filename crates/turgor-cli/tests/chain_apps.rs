//! The chain applications: `turgor actuator --cells` (the §V device as a chain) and
//! `turgor leaf --chain` (each half-lamina sagging under its weight).

use std::process::Output;
mod common;
use common::turgor;

fn stdout(out: &Output) -> String {
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The rows of a CSV table on stdout after its header line `header`.
fn rows(text: &str, header: &str) -> Vec<Vec<f64>> {
    let mut lines = text.lines().skip_while(|l| !l.starts_with(header));
    let names = lines.next().expect("header").split(',').count();
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().expect("number")).collect();
            assert_eq!(v.len(), names, "{l}");
            v
        })
        .collect()
}

#[test]
fn actuator_cells_solves_the_device_as_a_chain() {
    let dir = tempfile::tempdir().unwrap();
    let figs = dir.path().join("figs");
    let out = turgor(&[
        "actuator",
        "--cells",
        "4",
        "--modulus",
        "0.8 MPa",
        "--pressure-max",
        "8 kPa",
        "--points",
        "5",
        "--figures",
        figs.to_str().unwrap(),
    ]);
    let text = stdout(&out);
    let r = rows(&text, "dp_kPa,chain_mean_kappa");
    assert_eq!(r.len(), 5);
    // Δp = 0: the stress-free chain is its periodic flaccid cell (β/Σw = 2φ/w), the same
    // under both closures.
    assert!((r[0][1] / r[0][4] - 1.0).abs() < 1e-6, "{:?}", r[0]);
    assert!((r[0][4] / r[0][5] - 1.0).abs() < 1e-6, "{:?}", r[0]);
    // 8 kPa against the independent scipy peer (bench/peer/chain_peer.py, converged to
    // ~1e-11): chain −8.3887001899, end cell −8.605851547, periodic κ_eff −9.0781296580 1/m.
    let last = &r[4];
    assert_eq!(last[0], 8.0);
    assert!((last[1] - -8.3887001899).abs() < 1e-5, "{last:?}");
    assert!((last[2] - -8.605851547).abs() < 1e-5, "{last:?}");
    assert!((last[6] - -9.0781296580).abs() < 1e-5, "{last:?}");
    for stem in ["actuator_chain.svg", "actuator_chain.png"] {
        assert!(figs.join(stem).is_file(), "{stem}");
    }
    // Past 5 % strain the run says so.
    assert!(String::from_utf8_lossy(&out.stderr).contains("Hooke"));
}

#[test]
fn chain_applications_reject_bad_input() {
    for (args, needle) in [
        (vec!["actuator", "--cells", "0"], "--cells"),
        (vec!["actuator", "--cells", "20000"], "--cells"),
        (
            vec!["actuator", "--cells", "4", "--fit", "x.csv"],
            "--fit with --cells",
        ),
        // Chain traces are 4th order only: asking for 6th is an error, not ignored.
        (
            vec!["trace", "--vary", "moment", "--cells", "2", "--order", "6"],
            "--order 6",
        ),
    ] {
        let out = turgor(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(out.stdout.is_empty());
    }
}

#[test]
fn leaf_chain_adds_the_sagging_half_lamina() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("leaf.csv");
    let text = stdout(&turgor(&[
        "leaf",
        "--chain",
        "--out",
        csv.to_str().unwrap(),
    ]));
    assert!(text.contains("half-lamina as a clamped chain"));
    let mut rd = csv::Reader::from_path(&csv).unwrap();
    let header = rd.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).expect(name);
    let (n, sag, beam, half) = (
        col("chain_cells"),
        col("chain_sag"),
        col("cantilever_sag"),
        col("half_width_m"),
    );
    let mut count = 0;
    for rec in rd.records() {
        let rec = rec.unwrap();
        let f = |i: usize| rec[i].parse::<f64>().unwrap();
        assert!(f(n) >= 1.0 && f(half) > 0.0);
        // The chain sags like the cantilever to within its cells' shear compliance.
        let ratio = f(sag) / f(beam);
        assert!((1.0..1.3).contains(&ratio), "{}: {ratio}", &rec[0]);
        count += 1;
    }
    assert_eq!(count, 27, "9 species × 3 states");
}
