//! The Fig. 3 sweep once, for profilers (the instruction counts quoted in the README and the
//! issue notes):
//!
//! ```text
//! cargo build --release --example profile
//! valgrind --tool=callgrind target/release/examples/profile matched   # or: default
//! ```
use turgor_bench::*;

fn main() {
    let opts = match std::env::args().nth(1).as_deref() {
        Some("default") => default_options(),
        _ => matched_options(),
    };
    println!("{} states", fig3_sweep(&opts));
}
