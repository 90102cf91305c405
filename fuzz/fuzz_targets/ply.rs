#![no_main]
// The body lives in lustre_fuzz, shared with the stable driver that `cargo test` runs.
libfuzzer_sys::fuzz_target!(|data: &[u8]| lustre_fuzz::ply(data));
