//! cargo-fuzz target: `biopilot::untrusted::ros_args` (see fuzz/README.md).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    biopilot::untrusted::ros_args(data);
});
