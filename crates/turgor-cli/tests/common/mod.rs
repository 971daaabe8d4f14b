//! Helpers shared by the command-line integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Run the `turgor` binary (with `CI` set: no progress bars).
pub fn turgor(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_turgor"))
        .args(args)
        .env("CI", "1")
        .output()
        .expect("runs turgor")
}

/// The repository's `examples/`.
pub fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

/// Standard output of a successful run, parsed as JSON.
pub fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

/// Standard error as text.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).to_string()
}
