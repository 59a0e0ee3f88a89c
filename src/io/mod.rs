//! File formats at the edge of the library: lens files (our RON, pbrt
//! `.dat`), glass catalogs, and the embedded lens library.

pub mod agf;
pub mod atomic;
pub mod bounded;
pub mod catalog;
pub mod dat;
pub mod error;
pub mod glass_csv;
pub mod image_io;
pub mod library;
pub mod memory;
pub mod merit;
pub mod outputs;
pub mod part;
pub mod ron_lens;
pub mod scene_ron;
pub mod shot;
pub mod tolerance;
pub mod zmx;

use std::path::Path;

pub use catalog::GlassCatalog;
pub use error::FileError;

use crate::optics::Lens;

/// The largest lens file read, bytes: a 256-surface prescription with
/// every Zemax line is well under 1 MiB.
pub const MAX_LENS_BYTES: u64 = 16 << 20;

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
    let bytes = bounded::read_bounded(path, "a lens file", MAX_LENS_BYTES)?;
    if is_zmx(path) {
        let import = zmx::parse_zmx_bytes_in(&bytes, path, catalog)?;
        return Ok((import.lens, import.warnings));
    }
    let text = String::from_utf8(bytes)
        .map(bounded::normalize_text)
        .map_err(|_| FileError::invalid(path, "not UTF-8 text"))?;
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

/// The text of `lens` in the format `path`'s extension names: `.ron`
/// (everything), `.zmx` (Zemax, for other tools; fields and film are not
/// carried), `.dat` (pbrt: constant indices at the design wavelength, no
/// conics or aspheres; refused with the reason when the lens has them).
pub fn lens_text_for(lens: &Lens, path: &Path) -> Result<String, FileError> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("ron") => {
            ron_lens::write_ron_lens(lens).map_err(|e| FileError::encode(path, format!("the lens as RON: {e}")))
        }
        Some("zmx") => Ok(zmx::write_zmx(lens)),
        Some("dat") => dat::write_dat(lens, lens.design_wavelength_um).map_err(|m| FileError::encode(path, m)),
        _ => Err(FileError::UnknownFormat { path: path.to_owned() }),
    }
}

/// What writing `lens` in `path`'s format leaves out, one phrase each
/// ("the focus distance 2 m"), for a warning: a `.zmx` holds no stop-down
/// setting, focus, iris blades or film; a `.dat` holds only radii,
/// thicknesses, indices and apertures. Empty for `.ron`, which holds all.
#[must_use]
pub fn export_losses(lens: &Lens, path: &Path) -> Vec<String> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let (zmx, dat) = (ext.as_deref() == Some("zmx"), ext.as_deref() == Some("dat"));
    if !(zmx || dat) {
        return Vec::new();
    }
    let mut lost = Vec::new();
    if let Some(n) = lens.f_stop {
        lost.push(format!("the working f-number f/{n}"));
    }
    if let Some(d) = lens.focus_distance_m {
        lost.push(format!("the focus distance {d} m"));
    }
    if let crate::optics::StopShape::Polygon { blades, .. } = lens.stop_shape {
        lost.push(format!("the {blades}-blade iris (the stop is written round)"));
    }
    if lens.film != crate::optics::FilmSize::default() {
        lost.push(format!("the {} x {} mm film", lens.film.width_mm, lens.film.height_mm));
    }
    if dat {
        if !lens.notes.trim().is_empty() {
            lost.push("the notes".to_owned());
        }
        if lens
            .surfaces
            .iter()
            .any(|s| matches!(s.medium, crate::optics::Medium::Glass(_)))
        {
            lost.push(format!(
                "the glasses' dispersion (indices at {} um)",
                lens.design_wavelength_um
            ));
        }
        if !lens.fields_deg.is_empty() || !lens.wavelengths_um.is_empty() {
            lost.push("the design fields and wavelengths".to_owned());
        }
    }
    lost
}

/// Writes `lens` to `path` in the format its extension names, atomically:
/// a failed write leaves any old file as it was.
pub fn save_lens(lens: &Lens, path: &Path) -> Result<(), FileError> {
    let text = lens_text_for(lens, path)?;
    atomic::write_atomically(path, text.as_bytes())
}

#[cfg(test)]
mod save_tests {
    use super::*;
    use crate::optics::FirstOrder;

    #[test]
    fn every_format_saves_and_reads_back_to_the_same_first_order_data() {
        let dir = std::env::temp_dir().join(format!("lensbench-save-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let lens = library::find_shipped("wide-22mm").unwrap().load().unwrap();
        let efl = FirstOrder::compute(&lens, lens.design_wavelength_um).unwrap().efl_mm;
        for ext in ["ron", "zmx", "dat"] {
            let path = dir.join(format!("wide.{ext}"));
            save_lens(&lens, &path).unwrap_or_else(|e| panic!("{ext}: {e}"));
            let back = load_lens(&path).unwrap_or_else(|e| panic!("{ext}: {e}"));
            let again = FirstOrder::compute(&back, lens.design_wavelength_um).unwrap().efl_mm;
            assert!((again - efl).abs() < 1e-6 * efl, "{ext}: {again} vs {efl}");
        }
        let err = save_lens(&lens, &dir.join("wide.txt")).unwrap_err();
        assert!(err.to_string().contains("wide.txt"));
        std::fs::remove_dir_all(&dir).ok();
    }
}
