//! Fuzz the TOML cell parser: any text gives a config or a typed error, never a panic or hang.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(cfg) = turgor::config::parse_config(text) {
            // A parsed config is a valid cell: finite, positive, angles in range.
            assert!(cfg.cell.validate().is_ok());
            assert!(cfg.load.validate().is_ok());
            if let Some(s) = cfg.sweep {
                let p = s.pressures();
                assert!(p.iter().all(|v| v.is_finite() && *v >= 0.0));
            }
        }
    }
});
