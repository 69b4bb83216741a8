//! cargo-fuzz target: `biopilot::untrusted::cdr_input` (see fuzz/README.md).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    biopilot::untrusted::cdr_input(data);
});
