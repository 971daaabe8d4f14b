//! Issue 14 ("Robustness II"): output files, write errors, limits, non-finite results and
//! inputs that used to fail obscurely. Devices, FIFOs and symlinks are made in temporary
//! folders, never under /dev.

use std::os::unix::fs::{FileTypeExt, PermissionsExt};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Instant;

fn cmd(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_turgor"));
    c.args(args).env("CI", "1").stdin(Stdio::null());
    c
}

fn turgor(args: &[&str]) -> Output {
    cmd(args).output().expect("runs turgor")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).to_string()
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).to_string()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

/// Exit 2, one line on stderr containing every word, nothing on stdout.
fn assert_rejected(out: &Output, words: &[&str]) {
    let e = stderr(out);
    assert_eq!(out.status.code(), Some(2), "{e}");
    assert!(out.stdout.is_empty(), "stdout: {}", stdout(out));
    assert_eq!(e.lines().count(), 1, "{e}");
    for w in words {
        assert!(e.contains(w), "{e:?} lacks {w:?}");
    }
}

const QUICK_SWEEP: [&str; 7] = [
    "sweep",
    "--quiet",
    "--theta",
    "pi/4",
    "--points",
    "3",
    "--pressure-max",
];

fn quick_sweep(out: &Path) -> Output {
    turgor(&[&QUICK_SWEEP[..], &["1e-3", "--out", s(out)]].concat())
}

#[test]
fn new_files_get_0666_less_the_umask_and_replaced_files_keep_their_mode() {
    let dir = tempfile::tempdir().unwrap();
    let new = dir.path().join("new.csv");
    let mut c = cmd(&[&QUICK_SWEEP[..], &["1e-3", "--out", s(&new)]].concat());
    // SAFETY: umask(2) is async-signal-safe.
    unsafe {
        c.pre_exec(|| {
            libc::umask(0o027);
            Ok(())
        });
    }
    assert!(c.output().unwrap().status.success());
    let mode = std::fs::metadata(&new).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o640, "{mode:o}");
    let old = dir.path().join("old.csv");
    std::fs::write(&old, "x").unwrap();
    std::fs::set_permissions(&old, std::fs::Permissions::from_mode(0o604)).unwrap();
    assert!(quick_sweep(&old).status.success());
    assert_eq!(
        std::fs::metadata(&old).unwrap().permissions().mode() & 0o777,
        0o604
    );
    assert!(std::fs::read_to_string(&old).unwrap().starts_with("theta,"));
}

#[test]
fn a_symlink_is_followed_and_its_target_replaced() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("real.csv");
    std::fs::write(&target, "old").unwrap();
    let link = dir.path().join("link.csv");
    std::os::unix::fs::symlink("real.csv", &link).unwrap();
    assert!(quick_sweep(&link).status.success());
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(std::fs::read_to_string(&target)
        .unwrap()
        .starts_with("theta,"));
    // A dangling link: its target is created, the link kept.
    let dangling = dir.path().join("dangling.csv");
    std::os::unix::fs::symlink("made.csv", &dangling).unwrap();
    assert!(quick_sweep(&dangling).status.success());
    assert!(std::fs::symlink_metadata(&dangling)
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(dir.path().join("made.csv").is_file());
    // Nothing else (no temporary file) is left.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(names.len(), 4, "{names:?}");
}

#[test]
fn fifos_and_devices_are_written_in_place_never_replaced() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo");
    let c = std::ffi::CString::new(s(&fifo)).unwrap();
    // SAFETY: a valid path; mkfifo(3) creates the FIFO.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0);
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    let out = quick_sweep(&fifo);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(reader.join().unwrap().starts_with("theta,"));
    assert!(std::fs::symlink_metadata(&fifo)
        .unwrap()
        .file_type()
        .is_fifo());
    // A null device made in the temporary folder (root only: mknod needs the privilege).
    let null = dir.path().join("null");
    let c = std::ffi::CString::new(s(&null)).unwrap();
    // SAFETY: a valid path; mknod(2) makes the character device 1:3 (null).
    let made = unsafe { libc::mknod(c.as_ptr(), libc::S_IFCHR | 0o666, libc::makedev(1, 3)) };
    if made != 0 {
        eprintln!("note: mknod not permitted here; the device case is not run");
        return;
    }
    assert!(quick_sweep(&null).status.success());
    assert!(turgor(&["solve", "--shape", s(&null)]).status.success());
    assert!(std::fs::symlink_metadata(&null)
        .unwrap()
        .file_type()
        .is_char_device());
    // A full device: writing there is an error (exit 1), and the device stays.
    let full = dir.path().join("full");
    let c = std::ffi::CString::new(s(&full)).unwrap();
    // SAFETY: as above, device 1:7 (full).
    assert_eq!(
        unsafe { libc::mknod(c.as_ptr(), libc::S_IFCHR | 0o666, libc::makedev(1, 7)) },
        0
    );
    let out = quick_sweep(&full);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stderr(&out).contains("No space left"), "{}", stderr(&out));
    // Standard output on a full device: one error line, exit 1, no panic (was exit 101).
    for args in [
        &["solve"][..],
        &["solve", "--format", "json"],
        &["plant-cell"],
        &["actuator", "--points", "3"],
    ] {
        let f = std::fs::OpenOptions::new().write(true).open(&full).unwrap();
        let out = cmd(args).stdout(f).output().unwrap();
        assert_eq!(out.status.code(), Some(1), "{args:?}: {}", stderr(&out));
        let e = stderr(&out);
        assert!(e.contains("cannot write to standard output"), "{e}");
        assert!(!e.contains("panicked"), "{e}");
    }
    assert!(std::fs::symlink_metadata(&full)
        .unwrap()
        .file_type()
        .is_char_device());
}

#[test]
fn a_link_to_standard_output_writes_to_standard_output() {
    let dir = tempfile::tempdir().unwrap();
    let link = dir.path().join("stdout");
    std::os::unix::fs::symlink("/proc/self/fd/1", &link).unwrap();
    let out = turgor(&["solve", "--shape", s(&link)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.starts_with("wall,s,x,z"), "{text:.200}");
    assert!(text.contains("w_hat"), "the table follows the shape");
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
}

#[test]
fn two_figure_runs_into_one_folder_do_not_collide() {
    let dir = tempfile::tempdir().unwrap();
    let d = s(dir.path()).to_string();
    let spawn = || {
        cmd(&["actuator", "--points", "3", "--figures", &d])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn(), spawn());
    for c in [a, b] {
        let out = c.wait_with_output().unwrap();
        assert!(out.status.success(), "{}", stderr(&out));
    }
    let mut names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["actuator_fit.png", "actuator_fit.svg"]);
}

#[test]
fn output_paths_are_checked_before_solving() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("file");
    std::fs::write(&file, "x").unwrap();
    let missing = dir.path().join("missing/x.csv");
    // A long sweep (5 Θ × 2000 states) would take many seconds: the check comes first.
    let heavy = ["sweep", "--quiet", "--points", "2000", "--out"];
    for (args, shown) in [
        ([&heavy[..], &[s(&missing)]].concat(), s(&missing)),
        ([&heavy[..], &[s(dir.path())]].concat(), s(dir.path())),
        (vec!["solve", "--shape", s(&missing)], s(&missing)),
        (vec!["figures", "--out", s(&file)], s(&file)),
        (vec!["report", "--out", s(&file)], s(&file)),
        (vec!["leaf", "--figures", s(&file)], s(&file)),
        (vec!["leaf", "--out", s(&missing)], s(&missing)),
        (
            vec!["actuator", "--figures", &format!("{}/sub", s(&file))],
            &format!("{}/sub", s(&file)),
        ),
    ] {
        let t = Instant::now();
        let out = turgor(&args);
        assert_rejected(&out, &[shown]);
        assert!(!stderr(&out).contains(".tmp.png"), "{}", stderr(&out));
        assert!(!stderr(&out).contains(".turgor-"), "{}", stderr(&out));
        assert!(
            t.elapsed().as_secs_f64() < 2.0,
            "{args:?} took {:?}",
            t.elapsed()
        );
    }
    // A read-only folder (root may write anyway: then there is nothing to check).
    let ro = dir.path().join("ro");
    std::fs::create_dir(&ro).unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
    if tempfile::tempfile_in(&ro).is_err() {
        let out = turgor(&["solve", "--shape", s(&ro.join("x.csv"))]);
        assert_rejected(&out, &[s(&ro.join("x.csv"))]);
    }
    // Nothing was created.
    assert!(!dir.path().join("missing").exists());
    assert!(!dir.path().join("figures").exists());
}

#[test]
fn a_closed_pipe_ends_quietly_and_a_closed_stdout_is_an_error() {
    // `turgor sweep | head -1`: the reader stops; exit 0 with nothing on stderr but notes.
    let mut child = cmd(&["sweep", "--quiet", "--points", "400"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    {
        use std::io::BufRead;
        let mut first = String::new();
        let mut r = std::io::BufReader::new(child.stdout.take().unwrap());
        r.read_line(&mut first).unwrap();
        assert!(first.starts_with("theta,"));
    } // the pipe is closed here
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(!stderr(&out).contains("error"), "{}", stderr(&out));
    // `turgor solve >&-`: an error (exit 1), like any Unix tool writing to a closed descriptor.
    for args in [&["solve"][..], &["sweep", "--quiet", "--points", "2"]] {
        let mut c = cmd(args);
        // SAFETY: close(2) is async-signal-safe.
        unsafe {
            c.pre_exec(|| {
                libc::close(1);
                Ok(())
            });
        }
        let out = c.output().unwrap();
        assert_eq!(out.status.code(), Some(1), "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains("standard output"), "{}", stderr(&out));
    }
}

#[test]
fn every_count_has_a_bound() {
    for (args, words) in [
        (
            &["sweep", "--threads", "100000"][..],
            &["--threads", "256"][..],
        ),
        (&["sweep", "--threads", "0"], &["--threads"]),
        (&["design", "--grid", "1000"], &["--grid", "15"]),
        (&["sweep", "--points", "1000000"], &["--points"]),
        (&["actuator", "--points", "100000"], &["--points"]),
        (&["solve", "--max-nodes", "10"], &["--max-nodes", "100"]),
        (&["solve", "--max-nodes", "100000000"], &["--max-nodes"]),
    ] {
        assert_rejected(&turgor(args), words);
    }
    let thetas = vec!["0.1"; 101].join(",");
    assert_rejected(&turgor(&["sweep", "--theta", &thetas]), &["--theta", "100"]);
    // The smallest node budget works.
    assert!(turgor(&["solve", "--max-nodes", "100"]).status.success());
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data.csv");
    let mut text = "pressure_kPa,kappa_1/m\n".to_string();
    for i in 0..1001 {
        text.push_str(&format!("{},{}\n", i as f64 * 0.01, 29.0 - i as f64 * 0.01));
    }
    std::fs::write(&data, text).unwrap();
    assert_rejected(&turgor(&["actuator", "--fit", s(&data)]), &["1000"]);
}

#[test]
fn no_figure_and_no_number_from_non_finite_data() {
    let dir = tempfile::tempdir().unwrap();
    let figs = dir.path().join("figs");
    let t = Instant::now();
    let out = turgor(&["leaf", "--density", "1e-320", "--figures", s(&figs)]);
    assert_rejected(&out, &["--density"]);
    assert!(t.elapsed().as_secs_f64() < 5.0);
    assert!(!figs.exists());
    // Absurd tables: an error naming the species, never `inf` in a table with exit 0.
    let header = "name,cell_width_um,cell_height_um,surface_wall_um,lateral_wall_um,lamina_thickness_um,leaf_width_mm\n";
    for row in ["x,20,15,1,0.5,1e-300,2", "x,20,15,1,0.5,40,1e300"] {
        let csv = dir.path().join("s.csv");
        std::fs::write(&csv, format!("{header}{row}\n")).unwrap();
        let out = turgor(&["leaf", s(&csv), "--out", s(&dir.path().join("o.csv"))]);
        assert_rejected(&out, &["\"x\""]);
        assert!(!dir.path().join("o.csv").exists());
    }
    let out = turgor(&["leaf", "--density", "1e308"]);
    assert_rejected(&out, &["--density"]);
    // A fit to absurd data: an error, not "E = 5.2e21 ± inf MPa" with exit 0.
    let data = dir.path().join("d.csv");
    std::fs::write(
        &data,
        "pressure_kPa,kappa_1/m\n1,1e300\n2,-1e300\n3,1e300\n",
    )
    .unwrap();
    let out = turgor(&["actuator", "--fit", s(&data)]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(out.stdout.is_empty());
}

fn moss_with(replace: &[(&str, &str)]) -> String {
    let mut text = std::fs::read_to_string(examples().join("moss.toml")).unwrap();
    for (a, b) in replace {
        assert!(text.contains(a), "{a}");
        text = text.replacen(a, b, 1);
    }
    text
}

#[test]
fn extreme_inputs_are_rejected_with_their_usable_range() {
    for (args, words) in [
        (
            &["solve", "--aspect", "1e-300"][..],
            &["--aspect", "1e-300", "[1e-6, 1e6]"][..],
        ),
        (&["solve", "--aspect", "1e308"], &["--aspect", "1e308"]),
        (&["solve", "--bending", "1e-300"], &["--bending", "1e-12"]),
        (&["solve", "--bending", "2"], &["--bending"]),
        (
            &["solve", "--error-tol", "1e-300"],
            &["--error-tol", "double-precision"],
        ),
        (&["solve", "--tol", "1e-20"], &["--tol"]),
        (&["design", "--kappa0", "0"], &["--kappa0"]),
        (&["design", "--flat", "-1"], &["--flat"]),
        (&["design", "--theta-avg", "2"], &["--theta-avg"]),
    ] {
        assert_rejected(&turgor(args), words);
    }
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("c.toml");
    for (edits, words) in [
        // Thickness ratio 1e-6 (took 141 s to fail): ℬ of the bottom wall out of range.
        (
            vec![(
                "h = \"1 um\"\nL = \"50 um\"\ntheta = \"pi/4\"\n\n[lateral]",
                "h = \"1e-12 m\"\nL = \"50 um\"\ntheta = \"pi/4\"\n\n[lateral]",
            )],
            vec!["bottom.h", "ℬ"],
        ),
        (vec![("h = \"1 um\"", "h = 1e-320")], vec!["top.h"]),
        (
            vec![
                ("L = \"50 um\"", "L = 1e-200"),
                ("L = \"50 um\"", "L = 1e-200"),
                ("L = \"25 um\"", "L = 1e-200"),
                ("h = \"1 um\"", "h = 1e-202"),
                ("h = \"1 um\"", "h = 1e-202"),
                ("h = \"1 um\"", "h = 1e-202"),
            ],
            vec!["cell scale"],
        ),
        (
            vec![
                ("E = \"500 MPa\"", "E = 1e300"),
                ("E = \"500 MPa\"", "E = 1e300"),
                ("E = \"500 MPa\"", "E = 1e300"),
            ],
            vec!["cell scale"],
        ),
    ] {
        std::fs::write(&cfg, moss_with(&edits)).unwrap();
        let out = turgor(&["solve", "--config", s(&cfg)]);
        let w: Vec<&str> = words.to_vec();
        assert_rejected(&out, &w);
    }
    // Walls thicker than the cell: `leaf` rejects ℬ > 1 like `solve`.
    let csv = dir.path().join("s.csv");
    std::fs::write(&csv, "name,cell_width_um,cell_height_um,surface_wall_um,lateral_wall_um,lamina_thickness_um,leaf_width_mm\nthick,20,15,100,0.5,40,2\n").unwrap();
    assert_rejected(&turgor(&["leaf", s(&csv)]), &["surface_wall", "thick"]);
}

#[test]
fn the_dimensionless_outputs_do_not_depend_on_the_units() {
    // Lengths ×1e-60 and moduli ×1e60 (Ȳ = E h unchanged, pressure scale ×1e60): the same
    // dimensionless problem; the outputs agree to round-off.
    let dir = tempfile::tempdir().unwrap();
    let scaled = dir.path().join("scaled.toml");
    std::fs::write(
        &scaled,
        "[top]\nE = 5e68\nh = 1e-66\nL = 5e-65\ntheta = \"pi/4\"\n[bottom]\nE = 5e68\nh = 1e-66\nL = 5e-65\ntheta = \"pi/4\"\n[lateral]\nE = 5e68\nh = 1e-66\nL = 2.5e-65\n[load]\np = 1e66\n",
    )
    .unwrap();
    let json = |cfg: &Path| -> serde_json::Value {
        let out = turgor(&["solve", "--format", "json", "--config", s(cfg)]);
        assert!(out.status.success(), "{}", stderr(&out));
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let a = json(&examples().join("moss.toml"));
    let b = json(&scaled);
    for key in [
        "pressure",
        "w_hat",
        "t_hat",
        "area_hat",
        "b_eff_hat",
        "k2d_hat",
        "y_eff_hat",
    ] {
        let (x, y) = (a[key].as_f64().unwrap(), b[key].as_f64().unwrap());
        assert!((x / y - 1.0).abs() < 1e-9, "{key}: {x} vs {y}");
    }
    let (w, ws) = (a["w"].as_f64().unwrap(), b["w"].as_f64().unwrap());
    assert!((ws / (w * 1e-60) - 1.0).abs() < 1e-9);
}

#[test]
fn continuation_and_tolerance_messages_say_what_to_do() {
    // A huge moment: the first step is reduced, and the real fold is reported (as for 1),
    // located exactly (pseudo-arclength): the same number for both.
    let fold = |m: &str| {
        let out = turgor(&["solve", "--moment", m]);
        assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
        let e = stderr(&out);
        let key = "folds (snap-through) at μ/(Ȳ L̄) = ";
        let at = e.find(key).unwrap() + key.len();
        e[at..]
            .split_whitespace()
            .next()
            .unwrap()
            .parse::<f64>()
            .unwrap()
    };
    let (huge, one) = (fold("1e26"), fold("1"));
    assert!(
        (huge / one - 1.0).abs() < 1e-12 && one > 0.02,
        "{huge} vs {one}"
    );
    let out = turgor(&["solve", "--tol", "1e-13"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("a looser --tol"), "{}", stderr(&out));
    assert!(!stderr(&out).contains("residual NaN"), "{}", stderr(&out));
}

#[test]
fn log_spaced_pressures_hit_their_decades_and_may_be_one_point() {
    let out = turgor(&[
        "sweep",
        "--quiet",
        "--theta",
        "pi/2",
        "--pressure-min",
        "1e-6",
        "--pressure-max",
        "1e-2",
        "--points",
        "41",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let mut rd = csv::Reader::from_reader(out.stdout.as_slice());
    let col = rd
        .headers()
        .unwrap()
        .iter()
        .position(|h| h == "pressure")
        .unwrap();
    let p: Vec<String> = rd.records().map(|r| r.unwrap()[col].to_string()).collect();
    for decade in ["1e-6", "1e-5", "1e-4", "1e-3", "1e-2"] {
        assert!(p.iter().any(|v| v == decade), "{decade} not in {p:?}");
    }
    let out = turgor(&[
        "sweep",
        "--quiet",
        "--theta",
        "0",
        "--pressure-min",
        "0.1",
        "--pressure-max",
        "0.1",
        "--points",
        "3",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        stdout(&out)
            .lines()
            .filter(|l| l.contains(",1e-1,"))
            .count(),
        3
    );
}

#[test]
fn byte_order_marks_and_config_errors() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("s.csv");
    let table = std::fs::read_to_string(examples().join("moss-species.csv")).unwrap();
    std::fs::write(&csv, format!("\u{feff}{table}")).unwrap();
    let out = turgor(&["leaf", s(&csv)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let cfg = dir.path().join("c.toml");
    std::fs::write(&cfg, format!("\u{feff}{}", moss_with(&[]))).unwrap();
    assert!(turgor(&["solve", "--config", s(&cfg)]).status.success());
    for (text, words) in [
        (
            moss_with(&[("E = \"500 MPa\"", "E = true")]),
            &["top.E", "a number"][..],
        ),
        (
            moss_with(&[("points = 25", "points = 2.5")]),
            &["sweep.points", "integer"],
        ),
        (moss_with(&[("[top]\n", "[top]\nE = \n")]), &["line 4"]),
        (
            moss_with(&[("h = \"1 um\"\n", "")]),
            &["top", "missing field `h`"],
        ),
        ("top = 3\n".to_string(), &["top", "a table"]),
    ] {
        std::fs::write(&cfg, text).unwrap();
        let out = turgor(&["sweep", "--config", s(&cfg)]);
        assert_rejected(&out, words);
        assert!(!stderr(&out).contains("untagged"), "{}", stderr(&out));
        assert!(!stderr(&out).contains("Raw"), "{}", stderr(&out));
    }
}

/// A moment a hair past the branch's fold (a census draw against the scipy peer: 𝒜 = 0.571,
/// ℬ = 1.8e-5, Θ = 0.539, 𝒫 = 2.5e-4; `--fold-moment` gives μ̂ = 1.1201505e-3, the moment's
/// continuation on its coarser meshes reaches 1.1201506e-3, and the finer meshes of the error
/// estimate have no equilibrium there): exit 1, and the message names the moment, not the
/// pressure, and says how to locate the fold.
#[test]
fn a_moment_a_hair_past_the_fold_says_so() {
    let out = turgor(&[
        "solve",
        "--aspect",
        "0.57059",
        "--bending",
        "1.83129e-05",
        "--theta",
        "0.53896",
        "--pressure",
        "0.000252526",
        "--moment=1.1201506e-3",
        "--format",
        "json",
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(stdout(&out).is_empty());
    let err = stderr(&out);
    for needle in ["beyond moment", "--fold-moment", "asked μ̂ = 1.1202e-3"] {
        assert!(err.contains(needle), "{needle}: {err}");
    }
}
