#![no_main]
//! NFF text (any bytes) through decoding, parsing, validation and a tiny render.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    raytrace_fuzz::nff(data);
});
