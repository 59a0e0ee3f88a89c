//! The RON lens reader takes any bytes without panicking, and what it
//! accepts is a lens validation accepts.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(lens) = lensbench::io::ron_lens::parse_ron_lens(text, std::path::Path::new("fuzz.ron")) {
        assert!(lensbench::optics::validate::validate(&lens).is_ok(), "a read lens is valid");
    }
});
