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

pub use catalog::GlassCatalog;
pub use error::FileError;

use crate::optics::Lens;

/// Reads a lens file, choosing the format by extension (`.ron`, `.dat`,
/// `.zmx`); import warnings are dropped (see [`load_lens_with_warnings`]).
pub fn load_lens(path: &Path) -> Result<Lens, FileError> {
    load_lens_with_warnings(path).map(|(lens, _)| lens)
}

/// Reads a lens file with the import's warnings (Zemax glass fallbacks,
/// automatic apertures; none for our own formats), glasses from the
/// built-in catalogs.
pub fn load_lens_with_warnings(path: &Path) -> Result<(Lens, Vec<String>), FileError> {
    load_lens_in(path, GlassCatalog::builtin())
}

/// Reads a lens file with its warnings, resolving glasses in `catalog`
/// (the built-in catalogs plus the user's AGF files, see
/// [`GlassCatalog::with_agf_files`]).
pub fn load_lens_in(path: &Path, catalog: &GlassCatalog) -> Result<(Lens, Vec<String>), FileError> {
    let bytes = std::fs::read(path).map_err(|source| FileError::Io {
        path: path.to_owned(),
        source,
    })?;
    if is_zmx(path) {
        let import = zmx::parse_zmx_bytes_in(&bytes, path, catalog)?;
        return Ok((import.lens, import.warnings));
    }
    let text = String::from_utf8(bytes).map_err(|_| FileError::parse(path, 0, "not UTF-8 text"))?;
    parse_lens_in(&text, path, catalog).map(|lens| (lens, Vec::new()))
}

fn is_zmx(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("zmx"))
}

/// Parses lens text; the extension of `path` picks the format.
pub fn parse_lens(text: &str, path: &Path) -> Result<Lens, FileError> {
    parse_lens_in(text, path, GlassCatalog::builtin())
}

/// Parses lens text with glasses from `catalog`.
pub fn parse_lens_in(text: &str, path: &Path, catalog: &GlassCatalog) -> Result<Lens, FileError> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("dat") => dat::parse_dat(text, path),
        Some("ron") => ron_lens::parse_ron_lens_in(text, path, catalog),
        Some("zmx") => zmx::parse_zmx_in(text, path, catalog).map(|z| z.lens),
        _ => Err(FileError::UnknownFormat { path: path.to_owned() }),
    }
}
