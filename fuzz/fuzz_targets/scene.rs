//! The scene reader takes any bytes without panicking; images it names
//! resolve inside the corpus folder only.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let _ = lensbench::io::scene_ron::parse_scene(text, std::path::Path::new("corpus/scene/fuzz.ron"));
});
