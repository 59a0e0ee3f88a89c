//! File formats at the edge of the library: lens files (our RON, pbrt
//! `.dat`), glass catalogs, and the embedded lens library.

pub mod agf;
pub mod catalog;
pub mod dat;
pub mod error;
pub mod glass_csv;
pub mod image_io;
pub mod library;
pub mod ron_lens;
pub mod scene_ron;
pub mod zmx;

use std::path::Path;

pub use error::FileError;

use crate::optics::Lens;

/// Reads a lens file, choosing the format by extension (`.ron`, `.dat`,
/// `.zmx`); import warnings are dropped (see [`load_lens_with_warnings`]).
pub fn load_lens(path: &Path) -> Result<Lens, FileError> {
    load_lens_with_warnings(path).map(|(lens, _)| lens)
}

/// Reads a lens file with the import's warnings (Zemax glass fallbacks,
/// automatic apertures; none for our own formats).
pub fn load_lens_with_warnings(path: &Path) -> Result<(Lens, Vec<String>), FileError> {
    let bytes = std::fs::read(path).map_err(|source| FileError::Io {
        path: path.to_owned(),
        source,
    })?;
    if is_zmx(path) {
        let import = zmx::parse_zmx_bytes(&bytes, path)?;
        return Ok((import.lens, import.warnings));
    }
    let text = String::from_utf8(bytes).map_err(|_| FileError::parse(path, 0, "not UTF-8 text"))?;
    parse_lens(&text, path).map(|lens| (lens, Vec::new()))
}

fn is_zmx(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("zmx"))
}

/// Parses lens text; the extension of `path` picks the format.
pub fn parse_lens(text: &str, path: &Path) -> Result<Lens, FileError> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("dat") => dat::parse_dat(text, path),
        Some("ron") => ron_lens::parse_ron_lens(text, path),
        Some("zmx") => zmx::parse_zmx(text, path).map(|z| z.lens),
        _ => Err(FileError::UnknownFormat { path: path.to_owned() }),
    }
}
