//! Fuzz target: arbitrary bytes as a scenario file (fuzz/harness.rs says how inputs are laid out).
#![no_main]

#[path = "../harness.rs"]
mod harness;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    harness::run(harness::Target::Scenario, data);
});
