//! The AGF catalog reader (and the other text formats) take any text
//! without panicking.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let _ = lensbench::io::agf::parse_agf(&text, "FUZZ", std::path::Path::new("fuzz.agf"));
    let _ = lensbench::io::dat::parse_dat(&text, std::path::Path::new("fuzz.dat"));
});
