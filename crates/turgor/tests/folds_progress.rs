//! `turgor::folds::trace_with`: the caller is told of both phases of a trace (the
//! continuation, then each point's outputs) and can stop it in either (Ctrl-C from Python).

use std::f64::consts::FRAC_PI_2;
use turgor::folds::{fold_moment_with, trace, trace_with, Progress, TraceOptions, Vary};
use turgor::{Cell, Error, Load, Natural, SolveOptions, Variant};

fn setup() -> (Cell, Load, TraceOptions) {
    let cell = Cell::symmetric(0.5, 1e-4, FRAC_PI_2).unwrap();
    let load = Load {
        pressure: 1e-6,
        moment: 0.0,
    };
    let opts = TraceOptions {
        vary: Vary::Moment,
        direction: 1.0,
        range: (-1.0, 1.0),
        max_points: 400,
        max_folds: Some(1),
        solve: SolveOptions {
            variant: Variant::consistent(Natural::Flaccid),
            ..SolveOptions::default()
        },
    };
    (cell, load, opts)
}

#[test]
fn both_phases_are_reported_and_the_trace_equals_the_plain_one() {
    let (cell, load, opts) = setup();
    let (mut found, mut evaluated) = (0, Vec::new());
    let t = trace_with(&cell, &load, &opts, |p| {
        match p {
            Progress::Point { count, .. } => {
                assert_eq!(count, found);
                found += 1;
            }
            Progress::Evaluated { index, total } => evaluated.push((index, total)),
        }
        Ok(())
    })
    .unwrap();
    let n = t.points.len();
    assert!(n >= 3 && found == n, "{n} points, {found} found");
    assert_eq!(evaluated, (0..n).map(|i| (i, n)).collect::<Vec<_>>());
    // (Compared as text: the refined meshes' solutions carry `max_residual = NaN`, which
    // `==` never equals.)
    let plain = trace(&cell, &load, &opts, |_, _| Ok(())).unwrap();
    assert_eq!(format!("{t:?}"), format!("{plain:?}"));
}

#[test]
fn stopping_while_evaluating_keeps_the_points_evaluated() {
    let (cell, load, opts) = setup();
    let t = trace_with(&cell, &load, &opts, |p| match p {
        Progress::Evaluated { index: 1, .. } => Err(Error::Stopped("interrupted".into())),
        _ => Ok(()),
    })
    .unwrap();
    assert_eq!(t.points.len(), 2);
    assert!(!t.complete);
    assert!(
        t.stop.starts_with("stopped by the caller after 2 of"),
        "{}",
        t.stop
    );
    assert!(t.folds.is_empty());
}

#[test]
fn a_stopped_fold_moment_search_says_so() {
    let (cell, _, opts) = setup();
    let f = fold_moment_with(&cell, 1e-6, &opts.solve, |p| match p {
        Progress::Point { count: 2, .. } => Err(Error::Stopped("interrupted".into())),
        _ => Ok(()),
    })
    .unwrap();
    assert_eq!(f.moment_hat, None);
    let note = f.note.unwrap();
    assert!(
        note.starts_with("the search for a fold was stopped by the caller"),
        "{note}"
    );
    let f = fold_moment_with(&cell, 1e-6, &opts.solve, |_| Ok(())).unwrap();
    // `--tol 1e-8` gives 3.6128526688108e-3.
    assert!((f.moment_hat.unwrap() - 3.6128526688108e-3).abs() < 1e-12);
}
