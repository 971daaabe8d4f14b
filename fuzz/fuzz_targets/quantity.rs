//! Fuzz the unit-string and angle-expression parsers.
#![no_main]
use libfuzzer_sys::fuzz_target;
use turgor::units::{parse_angle, parse_quantity, Kind};

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        for kind in [Kind::Pressure, Kind::Length, Kind::Angle, Kind::Force] {
            if let Ok(v) = parse_quantity("x", text, kind) {
                assert!(v.is_finite(), "{text:?} parsed to {v}");
            }
        }
        if let Ok(v) = parse_angle("theta", text) {
            assert!(v.is_finite());
        }
    }
});
