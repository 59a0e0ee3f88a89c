//! The Zemax importer takes any bytes without panicking.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = lensbench::io::zmx::parse_zmx_bytes(data, std::path::Path::new("fuzz.zmx"));
});
