//! cargo-fuzz target: `biopilot::node::untrusted::model_file` (see fuzz/README.md).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    biopilot::node::untrusted::model_file(data);
});
