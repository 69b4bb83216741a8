//! cargo-fuzz target: `biopilot::untrusted::model_file` (see fuzz/README.md).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    biopilot::untrusted::model_file(data);
});
