//! File formats at the edge of the library: lens files (our RON, pbrt
//! `.dat`), glass catalogs, and the embedded lens library.

pub mod catalog;
pub mod dat;
pub mod error;
pub mod glass_csv;
pub mod image_io;
pub mod library;
pub mod ron_lens;
pub mod scene_ron;

use std::path::Path;

pub use error::FileError;

use crate::optics::Lens;

/// Reads a lens file, choosing the format by extension (`.ron`, `.dat`).
pub fn load_lens(path: &Path) -> Result<Lens, FileError> {
    let text = std::fs::read_to_string(path).map_err(|source| FileError::Io {
        path: path.to_owned(),
        source,
    })?;
    parse_lens(&text, path)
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
        _ => Err(FileError::UnknownFormat { path: path.to_owned() }),
    }
}
