//! cargo-fuzz target: `biopilot::untrusted::params_yaml` (see fuzz/README.md).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    biopilot::untrusted::params_yaml(data);
});
