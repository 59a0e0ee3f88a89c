//! Zemax `.zmx` lens files: import (sequential lenses of STANDARD and
//! EVENASPH surfaces) and export.
//!
//! Text in UTF-8 or UTF-16 (with its byte-order mark), either line ending.
//! Units (UNIT: mm, cm, in, m) become mm. The aperture comes from ENPD
//! (entrance-pupil diameter) or FNUM (image-space f-number), which size
//! the stop from the paraxial trace ("floating stop"), or from the stop's
//! DIAM (FLOA). Glasses resolve by name in the GCAT catalogs in their
//! order, qualified by maker; a glass no catalog has falls back to the
//! model nd/Vd of its GLAS line, with a warning. Anything that cannot be
//! represented (coordinate breaks, mirrors, other surface types) is an
//! error naming the surface: never a silently different lens.

use std::path::Path;

use super::catalog::{GlassCatalog, normalize_name};
use super::error::FileError;
use crate::optics::medium::D_LINE_UM;
use crate::optics::paraxial::ParaxialModel;
use crate::optics::surface::ASPHERE_TERMS;
use crate::optics::validate::validate;
use crate::optics::{FirstOrder, Lens, Medium, Surface};

/// The glass name Zemax writes for a model glass given by its nd/Vd
/// columns (no catalog lookup, no warning).
const MODEL_GLASS: &str = "___BLANK";

/// Margin on automatic clear apertures over the paraxial beam.
const AUTO_APERTURE_MARGIN: f64 = 1.08;

/// An imported lens and what the import had to say about it.
#[derive(Clone, Debug, PartialEq)]
pub struct ZmxImport {
    /// The lens.
    pub lens: Lens,
    /// Warnings (glass fallbacks, automatic apertures), each naming the
    /// surface.
    pub warnings: Vec<String>,
}

/// What the field values (XFLN/YFLN) mean (FTYP's first number).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum FieldType {
    /// Field angles, degrees (0; also theodolite angles, 4).
    Angle,
    /// Paraxial image heights, file units (2).
    ParaxialImageHeight,
    /// Real image heights, file units (3).
    RealImageHeight,
}

impl FieldType {
    fn from_code(code: f64, path: &Path, line: usize) -> Result<Self, FileError> {
        match code as i64 {
            0 | 4 => Ok(Self::Angle),
            2 => Ok(Self::ParaxialImageHeight),
            3 => Ok(Self::RealImageHeight),
            1 => Err(FileError::parse(
                path,
                line,
                "FTYP 1 (object heights) needs a finite object; lensbench lenses image objects at infinity",
            )),
            other => Err(FileError::parse(
                path,
                line,
                format!("FTYP {other} is not a known field type"),
            )),
        }
    }
}

/// How the file sets the aperture.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Aperture {
    EntrancePupilDiameter(f64),
    ImageFNumber(f64),
    FloatByStop,
}

#[derive(Clone, Debug, Default)]
struct RawSurface {
    line: usize,
    kind: Option<String>,
    curvature: f64,
    thickness: Option<f64>,
    glass: Option<(String, Option<(f64, f64)>)>,
    semi_diameter: Option<f64>,
    conic: f64,
    parms: [f64; ASPHERE_TERMS],
    stop: bool,
    comment: String,
}

/// Decodes the bytes of a `.zmx` (or AGF) file to text: UTF-16 (LE or BE)
/// with its byte-order mark, else UTF-8 (with or without one), else the
/// Windows-1252 ("ANSI") text that older Zemax versions and many vendors'
/// files use (a name such as "Ø18 mm" in Latin-1). The flag is true for
/// that last fallback. Bytes with NULs or other control characters are not
/// text and are refused.
pub fn decode_text(bytes: &[u8], path: &Path) -> Result<(String, bool), FileError> {
    let utf16 = |pairs: &mut dyn Iterator<Item = u16>| {
        char::decode_utf16(pairs)
            .collect::<Result<String, _>>()
            .map_err(|_| FileError::parse(path, 0, "invalid UTF-16 text"))
    };
    let text = match bytes {
        [0xFF, 0xFE, rest @ ..] => utf16(&mut rest.chunks_exact(2).map(|c| u16::from_le_bytes([c[0], c[1]])))?,
        [0xFE, 0xFF, rest @ ..] => utf16(&mut rest.chunks_exact(2).map(|c| u16::from_be_bytes([c[0], c[1]])))?,
        [0xEF, 0xBB, 0xBF, rest @ ..] => {
            String::from_utf8(rest.to_vec()).map_err(|_| FileError::parse(path, 0, "invalid UTF-8 text"))?
        }
        _ => match String::from_utf8(bytes.to_vec()) {
            Ok(text) => text,
            Err(_) => {
                let text: String = bytes.iter().map(|&b| windows_1252(b)).collect();
                refuse_binary(&text, path)?;
                return Ok((text, true));
            }
        },
    };
    refuse_binary(&text, path)?;
    Ok((text, false))
}

/// Refuses text with control characters other than tab, CR, LF and form
/// feed: such bytes are a binary file, not a lens.
fn refuse_binary(text: &str, path: &Path) -> Result<(), FileError> {
    match text
        .char_indices()
        .find(|(_, c)| c.is_control() && !matches!(c, '\t' | '\n' | '\r' | '\x0c'))
    {
        Some((at, c)) => Err(FileError::parse(
            path,
            text[..at].lines().count().max(1),
            format!("not a text file (control character U+{:04X})", u32::from(c)),
        )),
        None => Ok(()),
    }
}

/// One Windows-1252 byte as a char (0x80..0x9F are its typographic
/// characters; the five unassigned bytes map to U+FFFD).
fn windows_1252(b: u8) -> char {
    const HIGH: [char; 32] = [
        '€', '\u{FFFD}', '‚', 'ƒ', '„', '…', '†', '‡', 'ˆ', '‰', 'Š', '‹', 'Œ', '\u{FFFD}', 'Ž', '\u{FFFD}',
        '\u{FFFD}', '‘', '’', '“', '”', '•', '–', '—', '˜', '™', 'š', '›', 'œ', '\u{FFFD}', 'ž', 'Ÿ',
    ];
    match b {
        0x80..=0x9F => HIGH[usize::from(b - 0x80)],
        _ => char::from(b),
    }
}

/// Parses `.zmx` bytes with the built-in glass catalogs.
pub fn parse_zmx_bytes(bytes: &[u8], path: &Path) -> Result<ZmxImport, FileError> {
    parse_zmx_bytes_in(bytes, path, GlassCatalog::builtin())
}

/// Parses `.zmx` bytes, resolving glasses in `catalog`.
pub fn parse_zmx_bytes_in(bytes: &[u8], path: &Path, catalog: &GlassCatalog) -> Result<ZmxImport, FileError> {
    let (text, legacy) = decode_text(bytes, path)?;
    let mut import = parse_zmx_in(&text, path, catalog)?;
    if legacy {
        import.warnings.insert(
            0,
            "the file is not UTF-8; read it as Windows-1252 (ANSI) text".to_owned(),
        );
    }
    Ok(import)
}

fn number(token: Option<&str>, what: &str, path: &Path, line: usize) -> Result<f64, FileError> {
    let t = token.ok_or_else(|| FileError::parse(path, line, format!("{what}: a number is missing")))?;
    if t.eq_ignore_ascii_case("INFINITY") {
        return Ok(f64::INFINITY);
    }
    t.parse::<f64>()
        .map_err(|_| FileError::parse(path, line, format!("{what}: {t:?} is not a number")))
}

/// Parses `.zmx` text with the built-in glass catalogs; `path` names it in
/// errors.
pub fn parse_zmx(text: &str, path: &Path) -> Result<ZmxImport, FileError> {
    parse_zmx_in(text, path, GlassCatalog::builtin())
}

/// Parses `.zmx` text, resolving glasses in `catalog` (the GCAT names are
/// its makers).
pub fn parse_zmx_in(text: &str, path: &Path, catalog: &GlassCatalog) -> Result<ZmxImport, FileError> {
    let mut unit_mm = 1.0;
    let mut aperture = None;
    let mut wavelengths: Vec<(usize, f64)> = Vec::new();
    let mut primary = 1usize;
    let mut catalogs: Vec<String> = Vec::new();
    let mut fields_y: Vec<f64> = Vec::new();
    let mut fields_x: Vec<f64> = Vec::new();
    let mut field_type = FieldType::Angle;
    let mut name = String::new();
    let mut notes = Vec::new();
    let mut surfaces: Vec<RawSurface> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let mut t = raw.split_whitespace();
        let Some(keyword) = t.next() else { continue };
        let num = |tok: Option<&str>, what: &str| number(tok, what, path, line);
        match keyword {
            "UNIT" => {
                unit_mm = match t.next().map(str::to_ascii_uppercase).as_deref() {
                    Some("MM") => 1.0,
                    Some("CM") => 10.0,
                    Some("IN") => 25.4,
                    Some("METER" | "M") => 1000.0,
                    Some(other) => {
                        return Err(FileError::parse(
                            path,
                            line,
                            format!("UNIT {other} is not mm, cm, in or m"),
                        ));
                    }
                    None => return Err(FileError::parse(path, line, "UNIT without a unit (mm, cm, in or m)")),
                }
            }
            "NAME" => name = t.collect::<Vec<_>>().join(" "),
            "NOTE" => {
                let text: Vec<&str> = t.skip(1).collect();
                if !text.is_empty() {
                    notes.push(text.join(" "));
                }
            }
            "ENPD" => aperture = Some(Aperture::EntrancePupilDiameter(num(t.next(), "ENPD")?)),
            "FNUM" => aperture = Some(Aperture::ImageFNumber(num(t.next(), "FNUM")?)),
            "FLOA" => aperture = Some(Aperture::FloatByStop),
            "OBNA" | "OBSN" => {
                return Err(FileError::parse(
                    path,
                    line,
                    "object-space NA apertures need a finite object; not supported",
                ));
            }
            "WAVM" => {
                let n = num(t.next(), "WAVM index")? as usize;
                wavelengths.push((n, num(t.next(), "WAVM wavelength")?));
            }
            "WAVL" => {
                for (k, w) in t.enumerate() {
                    wavelengths.push((k + 1, num(Some(w), "WAVL")?));
                }
            }
            "PWAV" => primary = num(t.next(), "PWAV")? as usize,
            "GCAT" => catalogs = t.map(str::to_owned).collect(),
            "YFLN" => fields_y = t.map(|v| num(Some(v), "YFLN")).collect::<Result<_, _>>()?,
            "XFLN" => fields_x = t.map(|v| num(Some(v), "XFLN")).collect::<Result<_, _>>()?,
            "FTYP" => field_type = FieldType::from_code(num(t.next(), "FTYP")?, path, line)?,
            "SURF" => surfaces.push(RawSurface {
                line,
                ..RawSurface::default()
            }),
            _ => {
                let Some(s) = surfaces.last_mut() else { continue };
                surface_line(s, keyword, t, path, line)?;
            }
        }
    }
    if surfaces.len() < 3 {
        return Err(FileError::parse(
            path,
            0,
            "a lens needs an object surface, at least one surface and an image surface",
        ));
    }
    let design_um = wavelengths
        .iter()
        .find(|(n, _)| *n == primary)
        .map_or(D_LINE_UM, |(_, w)| *w);
    let mut warnings = Vec::new();
    let lens_surfaces: Vec<RawSurface> = surfaces[1..surfaces.len() - 1].to_vec();
    let mut out = Vec::with_capacity(lens_surfaces.len());
    for (k, s) in lens_surfaces.iter().enumerate() {
        out.push(convert_surface(
            s,
            k + 1,
            unit_mm,
            (catalog, &catalogs),
            path,
            &mut warnings,
        )?);
    }
    if !out.iter().any(|s| s.is_stop) {
        return Err(FileError::parse(path, 0, "no surface is marked STOP"));
    }
    let mut lens = Lens::new(if name.is_empty() { stem(path) } else { name }, out);
    lens.notes = notes.join("\n");
    lens.design_wavelength_um = design_um;
    // The largest radial field, in file units (degrees or lengths).
    let max_field = (0..fields_x.len().max(fields_y.len()))
        .map(|k| {
            fields_x
                .get(k)
                .copied()
                .unwrap_or(0.0)
                .hypot(fields_y.get(k).copied().unwrap_or(0.0))
        })
        .fold(0.0, f64::max);
    let max_field = match field_type {
        FieldType::Angle => max_field,
        _ => max_field * unit_mm,
    };
    size_apertures(
        &mut lens,
        aperture.unwrap_or(Aperture::FloatByStop),
        (field_type, max_field),
        path,
        &mut warnings,
    )?;
    validate(&lens).map_err(|source| FileError::InvalidLens {
        path: path.to_owned(),
        source,
    })?;
    Ok(ZmxImport { lens, warnings })
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .map_or_else(|| "zemax lens".to_owned(), |s| s.to_string_lossy().into_owned())
}

fn surface_line<'a>(
    s: &mut RawSurface,
    keyword: &str,
    mut t: impl Iterator<Item = &'a str>,
    path: &Path,
    line: usize,
) -> Result<(), FileError> {
    let num = |tok: Option<&str>, what: &str| number(tok, what, path, line);
    match keyword {
        "TYPE" => s.kind = t.next().map(str::to_owned),
        "CURV" => s.curvature = num(t.next(), "CURV")?,
        "DISZ" => s.thickness = Some(num(t.next(), "DISZ")?),
        "DIAM" => s.semi_diameter = Some(num(t.next(), "DIAM")?),
        "CONI" => s.conic = num(t.next(), "CONI")?,
        "STOP" => s.stop = true,
        "COMM" => s.comment = t.collect::<Vec<_>>().join(" "),
        "PARM" => {
            let n = num(t.next(), "PARM index")? as usize;
            let v = num(t.next(), "PARM value")?;
            if (1..=ASPHERE_TERMS).contains(&n) {
                s.parms[n - 1] = v;
            }
        }
        "GLAS" => {
            let name = t
                .next()
                .ok_or_else(|| FileError::parse(path, line, "GLAS without a glass name"))?
                .to_owned();
            let fields: Vec<&str> = t.collect();
            // GLAS name a b nd vd ...: the model columns when present.
            let model = match (
                fields.get(2).and_then(|v| v.parse::<f64>().ok()),
                fields.get(3).and_then(|v| v.parse::<f64>().ok()),
            ) {
                (Some(nd), Some(vd)) if nd > 1.0 => Some((nd, vd)),
                _ => None,
            };
            s.glass = Some((name, model));
        }
        _ => {}
    }
    Ok(())
}

fn convert_surface(
    s: &RawSurface,
    number: usize,
    unit_mm: f64,
    (catalog, catalogs): (&GlassCatalog, &[String]),
    path: &Path,
    warnings: &mut Vec<String>,
) -> Result<Surface, FileError> {
    let here = |what: String| FileError::parse(path, s.line, format!("surface {number}: {what}"));
    let kind = s.kind.as_deref().unwrap_or("STANDARD");
    let asphere = match kind {
        "STANDARD" => false,
        "EVENASPH" => true,
        "COORDBRK" => return Err(here("coordinate breaks (tilts, decenters) are not supported".into())),
        other => {
            return Err(here(format!(
                "surface type {other} is not supported (STANDARD and EVENASPH are)"
            )));
        }
    };
    let thickness = s.thickness.unwrap_or(0.0);
    if !thickness.is_finite() {
        return Err(here("an infinite thickness inside the lens".into()));
    }
    let medium = match &s.glass {
        None => Medium::Air,
        Some((g, _)) if g.eq_ignore_ascii_case("MIRROR") => return Err(here("mirrors are not supported".into())),
        Some((g, model)) => resolve_glass(g, *model, catalog, catalogs)
            .map_err(here)?
            .inspect_warning(number, warnings),
    };
    let mut surface = Surface::spherical(
        0.0,
        thickness * unit_mm,
        medium,
        s.semi_diameter.unwrap_or(0.0) * unit_mm,
    );
    surface.radius_mm = if s.curvature == 0.0 {
        f64::INFINITY
    } else {
        unit_mm / s.curvature
    };
    surface.conic = s.conic;
    surface.is_stop = s.stop;
    if asphere {
        for (i, a) in s.parms.iter().enumerate() {
            // A_2i r^2i: r in file units -> mm scales A by unit^(1 - 2i).
            surface.asphere[i] = a * unit_mm.powi(1 - 2 * (i as i32 + 1));
        }
    }
    Ok(surface)
}

/// A resolved medium, maybe with a warning about how.
struct Resolved(Medium, Option<String>);

impl Resolved {
    fn inspect_warning(self, number: usize, warnings: &mut Vec<String>) -> Medium {
        if let Some(w) = self.1 {
            warnings.push(format!("surface {number}: {w}"));
        }
        self.0
    }
}

fn resolve_glass(
    name: &str,
    model: Option<(f64, f64)>,
    catalog: &GlassCatalog,
    catalogs: &[String],
) -> Result<Resolved, String> {
    if name == MODEL_GLASS {
        return match model {
            Some((nd, vd)) => Ok(Resolved(Medium::Model { nd, vd }, None)),
            None => Err(format!("model glass {MODEL_GLASS} without its nd and Vd columns")),
        };
    }
    for maker in catalogs {
        if let Ok(glass) = catalog.find(Some(maker), name) {
            return Ok(Resolved(Medium::Glass(Box::new(glass.clone())), None));
        }
    }
    let searched = if catalogs.is_empty() {
        "the catalogs the file names (it names none: no GCAT)".to_owned()
    } else {
        catalogs.join(", ")
    };
    match model {
        Some((nd, vd)) => Ok(Resolved(
            Medium::Model { nd, vd },
            Some(format!(
                "glass {name} is in none of {searched}; using its model nd {nd:.6}, Vd {vd:.3}"
            )),
        )),
        None => Err(format!(
            "glass {name} is in none of {searched}, and the file gives no model nd/Vd for it"
        )),
    }
}

/// Sets the stop from the aperture definition and fills clear apertures
/// the file leaves out from the paraxial beam (axial marginal ray plus the
/// chief ray at the largest field).
fn size_apertures(
    lens: &mut Lens,
    aperture: Aperture,
    (field_type, max_field): (FieldType, f64),
    path: &Path,
    warnings: &mut Vec<String>,
) -> Result<(), FileError> {
    let invalid = |source| FileError::InvalidLens {
        path: path.to_owned(),
        source,
    };
    let stop = lens
        .stop_index()
        .ok_or(FileError::parse(path, 0, "no surface is marked STOP"))?;
    // Given apertures that cross are limited before the model is built.
    limit_crossings(lens, warnings);
    // A provisional stop size so the paraxial model can be built.
    if lens.surfaces[stop].semi_aperture_mm <= 0.0 {
        lens.surfaces[stop].semi_aperture_mm = 1.0;
    }
    let provisional = |lens: &Lens| {
        let mut l = lens.clone();
        for s in l.surfaces.iter_mut().filter(|s| s.semi_aperture_mm <= 0.0) {
            s.semi_aperture_mm = 1e-3;
        }
        l
    };
    let model = ParaxialModel::new(&provisional(lens), lens.design_wavelength_um).map_err(invalid)?;
    let a = model.matrix_to_stop().a.abs();
    let target_epd = match aperture {
        Aperture::EntrancePupilDiameter(d) => Some(d),
        Aperture::ImageFNumber(n) => {
            let first = FirstOrder::from_model(&model, lens.length_mm(), lens.design_wavelength_um).map_err(invalid)?;
            Some(first.efl_mm / n)
        }
        Aperture::FloatByStop => None,
    };
    if let Some(epd) = target_epd {
        if !(epd.is_finite() && epd > 0.0) {
            return Err(FileError::parse(
                path,
                0,
                format!("the entrance pupil diameter {epd} is not positive"),
            ));
        }
        lens.surfaces[stop].semi_aperture_mm = 0.5 * epd * a;
        lens.entrance_pupil = Some(crate::optics::EntrancePupil {
            diameter_mm: epd,
            stop_semi_aperture_mm: lens.surfaces[stop].semi_aperture_mm,
        });
    }
    // Automatic clear apertures: first from the paraxial beam, then, where
    // real rays can be aimed, from them.
    let automatic: Vec<usize> = (0..lens.surfaces.len())
        .filter(|&i| lens.surfaces[i].semi_aperture_mm <= 0.0)
        .collect();
    let epr = 0.5 * lens.surfaces[stop].semi_aperture_mm / a * 2.0;
    let model = ParaxialModel::new(&provisional(lens), lens.design_wavelength_um).map_err(invalid)?;
    let to_stop = model.matrix_to_stop();
    let u = max_field_slope(&provisional(lens), &model, field_type, max_field);
    let marginal = model.trace(epr, 0.0);
    let chief = model.trace(-to_stop.b / to_stop.a * u, u);
    for (i, s) in lens.surfaces.iter_mut().enumerate() {
        if s.semi_aperture_mm > 0.0 {
            continue;
        }
        let beam = (marginal[i].y.abs() + chief[i].y.abs()) * AUTO_APERTURE_MARGIN;
        let limit = if s.radius_mm.is_finite() {
            0.98 * s.radius_mm.abs()
        } else {
            f64::INFINITY
        };
        s.semi_aperture_mm = beam.min(limit).max(1e-3);
    }
    let real = if automatic.is_empty() {
        None
    } else {
        // Apertures do not bound the rays traced; tiny ones keep the
        // paraxial sizes (which may cross) out of the validation.
        let mut unsized_lens = lens.clone();
        for &i in &automatic {
            unsized_lens.surfaces[i].semi_aperture_mm = 1e-3;
        }
        crate::optics::auto_aperture::beam_heights_mm(&unsized_lens, u.atan()).ok()
    };
    for &i in &automatic {
        let s = &mut lens.surfaces[i];
        let limit = if s.radius_mm.is_finite() {
            0.98 * s.radius_mm.abs()
        } else {
            f64::INFINITY
        };
        match real.as_ref().and_then(|h| h[i]) {
            Some(h) => {
                // Just past the rim rays, so they pass.
                s.semi_aperture_mm = (h * (1.0 + 1e-9)).min(limit).max(1e-3);
                warnings.push(format!(
                    "surface {}: no DIAM; clear semi-aperture {:.4} mm from real rays",
                    i + 1,
                    s.semi_aperture_mm
                ));
            }
            None => warnings.push(format!(
                "surface {}: no DIAM; clear semi-aperture {:.4} mm from the paraxial beam (no real ray could be aimed)",
                i + 1,
                s.semi_aperture_mm
            )),
        }
    }
    limit_crossings(lens, warnings);
    Ok(())
}

/// Where neighbouring surfaces cross inside their clear apertures (the
/// file's design does not fit its own beam), limits both apertures to the
/// height where they meet and says so, instead of refusing the file.
fn limit_crossings(lens: &mut Lens, warnings: &mut Vec<String>) {
    for i in 0..lens.surfaces.len().saturating_sub(1) {
        let (a, b) = (&lens.surfaces[i], &lens.surfaces[i + 1]);
        let Some(height) = crate::optics::auto_aperture::crossing_height_mm(a, b) else {
            continue;
        };
        if height <= 1e-3 {
            // Crossing on the axis: nothing to limit; validation says so.
            continue;
        }
        for s in &mut lens.surfaces[i..=i + 1] {
            s.semi_aperture_mm = s.semi_aperture_mm.min(height);
        }
        warnings.push(format!(
            "surfaces {} and {} cross {height:.4} mm from the axis; both clear semi-apertures are limited to that height",
            i + 1,
            i + 2
        ));
    }
}

/// The paraxial chief-ray slope of the largest field: angles directly,
/// paraxial image heights over the focal length, real image heights by
/// solving the real chief ray for that height (so a distorting wide angle
/// gets its true field).
fn max_field_slope(lens: &Lens, model: &ParaxialModel, field_type: FieldType, max_field: f64) -> f64 {
    if max_field <= 0.0 {
        return 0.0;
    }
    let efl =
        FirstOrder::from_model(model, lens.length_mm(), lens.design_wavelength_um).map_or(f64::NAN, |f| f.efl_mm.abs());
    match field_type {
        FieldType::Angle => max_field.to_radians().tan(),
        FieldType::ParaxialImageHeight => max_field / efl,
        // The chief ray is traced unclipped, so the provisional apertures
        // do not matter.
        FieldType::RealImageHeight => crate::optics::analysis::Analyzer::new(lens, lens.design_wavelength_um)
            .map_or(max_field / efl, |an| {
                crate::optics::analysis::max_field_rad(&an, max_field).tan()
            }),
    }
}

/// `text` on one line: each run of line breaks, tabs and other control
/// characters (with the spaces around it) becomes one space, so a name
/// cannot add lines to a file it is written into.
#[must_use]
pub fn one_line(text: &str) -> String {
    text.split(char::is_control)
        .map(str::trim)
        .filter(|part| !part.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}

/// A name as one Zemax token: Zemax splits its lines at white space, and
/// the vendors' Zemax catalogs spell glass and catalog names without it
/// (OHARA's "S-BSL 7" is `S-BSL7` in OHARA.AGF), which is also how the
/// import matches them.
#[must_use]
pub fn zemax_token(name: &str) -> String {
    name.chars().filter(|c| !c.is_whitespace() && !c.is_control()).collect()
}

/// Writes `lens` as `.zmx` text (mm; the aperture as ENPD when the lens is
/// defined by its entrance pupil, else the stop sized by its DIAM, FLOA).
#[must_use]
pub fn write_zmx(lens: &Lens) -> String {
    let mut out = String::new();
    let mut line = |s: String| {
        out.push_str(&s);
        out.push('\n');
    };
    line("VERS 240000 3 0".into());
    line("MODE SEQ".into());
    line(format!("NAME {}", one_line(&lens.name)));
    line("UNIT MM X W X CM MR CPMM".into());
    // The aperture as the lens defines it: its entrance pupil while that
    // definition holds, else the stop's own size.
    match lens.current_entrance_pupil() {
        Some(pupil) => line(format!("ENPD {:.17E}", pupil.diameter_mm)),
        None => line("FLOA".into()),
    }
    line(format!("WAVM 1 {:.10E} 1", lens.design_wavelength_um));
    line("PWAV 1".into());
    let mut makers: Vec<String> = Vec::new();
    for s in &lens.surfaces {
        if let Medium::Glass(g) = &s.medium
            && !makers.iter().any(|m| normalize_name(m) == normalize_name(&g.maker))
        {
            makers.push(g.maker.clone());
        }
    }
    if !makers.is_empty() {
        let tokens: Vec<String> = makers.iter().map(|m| zemax_token(m)).collect();
        line(format!("GCAT {}", tokens.join(" ")));
    }
    line("SURF 0".into());
    line("  TYPE STANDARD".into());
    line("  CURV 0.0".into());
    line("  DISZ INFINITY".into());
    for (i, s) in lens.surfaces.iter().enumerate() {
        line(format!("SURF {}", i + 1));
        line(format!(
            "  TYPE {}",
            if s.has_asphere() { "EVENASPH" } else { "STANDARD" }
        ));
        if s.is_stop {
            line("  STOP".into());
        }
        line(format!("  CURV {:.17E}", s.curvature_per_mm()));
        line(format!("  DISZ {:.17E}", s.thickness_mm));
        match &s.medium {
            Medium::Air => {}
            Medium::Glass(g) => line(format!(
                "  GLAS {} 0 0 {:.10} {:.6} 0 0 0 0 0 0",
                zemax_token(&g.name),
                g.nd,
                g.vd
            )),
            // Zemax's own spelling of a model glass (nd, Vd columns).
            Medium::Model { nd, vd } => line(format!("  GLAS {MODEL_GLASS} 1 0 {nd:.10} {vd:.6} 0 0 0 0 0 0")),
            Medium::Constant { index } => line(format!("  GLAS {MODEL_GLASS} 1 0 {index:.10} 0 0 0 0 0 0 0")),
        }
        line(format!("  DIAM {:.17E}", s.semi_aperture_mm));
        if s.conic != 0.0 {
            line(format!("  CONI {:.17E}", s.conic));
        }
        if s.has_asphere() {
            for (k, a) in s.asphere.iter().enumerate() {
                line(format!("  PARM {} {:.17E}", k + 1, a));
            }
        }
    }
    line(format!("SURF {}", lens.surfaces.len() + 1));
    line("  TYPE STANDARD".into());
    line("  CURV 0.0".into());
    line("  DISZ 0".into());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const ZMX: &str = "VERS 240000\nUNIT MM X W X CM MR CPMM\nENPD 10\nWAVM 1 0.5875618 1\nPWAV 1\nGCAT SCHOTT\nYFLN 0 10\n\
        SURF 0\n  DISZ INFINITY\nSURF 1\n  STOP\n  CURV 0.02\n  DISZ 5\n  GLAS N-BK7 0 0 1.5168 64.17\nSURF 2\n  CURV -0.02\n  DISZ 90\nSURF 3\n";

    fn check_err(text: &str, expected: &str) {
        let err = parse_zmx(text, Path::new("l.zmx"))
            .expect_err("should fail")
            .to_string();
        assert!(err.contains(expected), "{err:?} should contain {expected:?}");
    }

    #[test]
    fn reads_a_minimal_lens_with_floating_stop() {
        let z = parse_zmx(ZMX, Path::new("l.zmx")).unwrap();
        assert_eq!(z.lens.surfaces.len(), 2);
        assert_eq!(z.lens.surfaces[0].radius_mm, 50.0);
        assert!(matches!(&z.lens.surfaces[0].medium, Medium::Glass(g) if g.maker == "SCHOTT"));
        let fo = FirstOrder::compute(&z.lens, 0.5875618).unwrap();
        assert!((fo.entrance_pupil_diameter_mm - 10.0).abs() < 1e-12);
        assert!(z.warnings.iter().any(|w| w.contains("no DIAM")));
    }

    #[test]
    fn units_utf16_and_crlf() {
        let cm = ZMX.replace("UNIT MM", "UNIT CM").replace("ENPD 10", "ENPD 1");
        let z = parse_zmx(&cm.replace('\n', "\r\n"), Path::new("l.zmx")).unwrap();
        assert_eq!(z.lens.surfaces[0].radius_mm, 500.0);
        let mut bytes = vec![0xFF, 0xFE];
        bytes.extend(ZMX.encode_utf16().flat_map(u16::to_le_bytes));
        assert_eq!(
            parse_zmx_bytes(&bytes, Path::new("l.zmx")).unwrap().lens,
            parse_zmx(ZMX, Path::new("l.zmx")).unwrap().lens
        );
    }

    #[test]
    fn glass_fallback_and_errors_name_the_surface() {
        let z = parse_zmx(&ZMX.replace("N-BK7", "SK16"), Path::new("l.zmx")).unwrap();
        assert!(matches!(z.lens.surfaces[0].medium, Medium::Model { nd, .. } if nd == 1.5168));
        assert!(
            z.warnings
                .iter()
                .any(|w| w.contains("surface 1: glass SK16 is in none of SCHOTT"))
        );
        check_err(
            &ZMX.replace("GLAS N-BK7 0 0 1.5168 64.17", "GLAS UNOBTAINIUM"),
            "surface 1: glass UNOBTAINIUM",
        );
        check_err(
            &ZMX.replace("SURF 2\n", "SURF 2\n  TYPE COORDBRK\n"),
            "surface 2: coordinate breaks",
        );
        check_err(
            &ZMX.replace("SURF 2\n", "SURF 2\n  TYPE TOROIDAL\n"),
            "surface type TOROIDAL",
        );
        check_err(
            &ZMX.replace("GLAS N-BK7 0 0 1.5168 64.17", "GLAS MIRROR"),
            "mirrors are not supported",
        );
        check_err(&ZMX.replace("  STOP\n", ""), "no surface is marked STOP");
        check_err(&ZMX.replace("CURV 0.02", "CURV abc"), "l.zmx:12: CURV");
        check_err("SURF 0\n", "at least one surface");
        assert!(decode_text(&[b'V', 0, b'E', 0x01], Path::new("l.zmx")).is_err());
        check_err(
            &ZMX.replace("YFLN 0 10", "FTYP 1 0 2\nYFLN 0 10"),
            "FTYP 1 (object heights)",
        );
        check_err(
            &ZMX.replace("YFLN 0 10", "FTYP 7\nYFLN 0 10"),
            "FTYP 7 is not a known field type",
        );
    }

    #[test]
    fn a_truncated_file_is_a_clean_error_or_a_valid_lens() {
        let image_surface = ZMX.find("SURF 3").unwrap();
        for n in 0..ZMX.len() {
            match parse_zmx(&ZMX[..n], Path::new("cut.zmx")) {
                Ok(z) => assert!(validate(&z.lens).is_ok(), "cut at {n}"),
                Err(e) => {
                    let text = e.to_string();
                    assert!(text.contains("cut.zmx"), "cut at {n}: {text}");
                    assert!(!text.contains("None"), "cut at {n}: {text}");
                }
            }
        }
        // Cut before the image surface: its last surface becomes the image,
        // which leaves glass behind the lens, and the error says so.
        check_err(
            &ZMX[..image_surface],
            "surface 1: the medium after the last surface must be air",
        );
    }

    #[test]
    fn windows_1252_files_are_read_with_a_warning() {
        let mut bytes = b"NAME AL-X \xD8 18 mm \x96 test\n".to_vec();
        bytes.extend_from_slice(ZMX.as_bytes());
        let z = parse_zmx_bytes(&bytes, Path::new("l.zmx")).unwrap();
        assert_eq!(z.lens.name, "AL-X Ø 18 mm – test");
        assert!(z.warnings[0].contains("Windows-1252"));
        let (text, legacy) = decode_text(ZMX.as_bytes(), Path::new("l.zmx")).unwrap();
        assert!(!legacy && text == ZMX);
    }

    /// The automatic clear aperture of the last surface, which the chief
    /// ray of the largest field widens.
    fn auto_aperture(text: &str) -> f64 {
        parse_zmx(text, Path::new("l.zmx")).unwrap().lens.surfaces[1].semi_aperture_mm
    }

    #[test]
    fn field_types_and_xfln_size_the_automatic_apertures() {
        let by_angle = auto_aperture(ZMX);
        // The same field as an X field, and as a radial (X, Y) pair.
        assert!((auto_aperture(&ZMX.replace("YFLN 0 10", "XFLN 0 10")) - by_angle).abs() < 1e-12);
        let diagonal = ZMX.replace("YFLN 0 10", "XFLN 0 6\nYFLN 0 8");
        assert!((auto_aperture(&diagonal) - by_angle).abs() < 1e-9);
        // Field as a paraxial image height f tan(10 deg), in cm too.
        let efl = FirstOrder::compute(&parse_zmx(ZMX, Path::new("l.zmx")).unwrap().lens, 0.5875618)
            .unwrap()
            .efl_mm;
        let h = efl * 10f64.to_radians().tan();
        let paraxial = ZMX.replace("YFLN 0 10", &format!("FTYP 2 0 2\nYFLN 0 {h}"));
        assert!((auto_aperture(&paraxial) - by_angle).abs() < 1e-9);
        // A real image height: the singlet's real chief ray lands at a
        // different height than the paraxial one, so the field differs
        // a little from the paraxial reading, in the right direction.
        let real = auto_aperture(&ZMX.replace("YFLN 0 10", &format!("FTYP 3 0 2\nYFLN 0 {h}")));
        assert!(
            (real - by_angle).abs() > 1e-6 && (real - by_angle).abs() < 0.05 * by_angle,
            "{real} vs {by_angle}"
        );
    }

    #[test]
    fn evenasph_parm_one_adds_paraxial_power() {
        let asph = ZMX.replace("SURF 2\n", "SURF 2\n  TYPE EVENASPH\n  PARM 1 0.001\n  PARM 2 1e-6\n");
        let z = parse_zmx(&asph, Path::new("l.zmx")).unwrap();
        assert_eq!(z.lens.surfaces[1].asphere[0], 0.001);
        let plain = FirstOrder::compute(&parse_zmx(ZMX, Path::new("l.zmx")).unwrap().lens, 0.55).unwrap();
        let with = FirstOrder::compute(&z.lens, 0.55).unwrap();
        assert!((with.efl_mm - plain.efl_mm).abs() > 0.1);
    }

    #[test]
    fn export_reads_back_to_the_same_first_order_data() {
        for shipped in &crate::io::library::SHIPPED {
            let lens = shipped.load().unwrap();
            let back = parse_zmx(&write_zmx(&lens), Path::new("x.zmx")).unwrap().lens;
            let (a, b) = (
                FirstOrder::compute(&lens, 0.55).unwrap(),
                FirstOrder::compute(&back, 0.55).unwrap(),
            );
            for (x, y) in [
                (a.efl_mm, b.efl_mm),
                (a.bfl_mm, b.bfl_mm),
                (a.entrance_pupil_diameter_mm, b.entrance_pupil_diameter_mm),
                (a.exit_pupil_position_mm, b.exit_pupil_position_mm),
            ] {
                assert!((x - y).abs() < 1e-9 * x.abs().max(1.0), "{}: {x} vs {y}", shipped.id);
            }
        }
    }

    #[test]
    fn every_builtin_glass_exports_and_reads_back_as_itself() {
        let mut lens = crate::io::library::default_lens();
        let mut checked = 0;
        for glass in GlassCatalog::builtin().glasses() {
            lens.surfaces[0].medium = Medium::Glass(Box::new(glass.clone()));
            let text = write_zmx(&lens);
            let back =
                parse_zmx(&text, Path::new("x.zmx")).unwrap_or_else(|e| panic!("{} {}: {e}", glass.maker, glass.name));
            assert!(
                back.warnings.is_empty(),
                "{} {}: {:?}",
                glass.maker,
                glass.name,
                back.warnings
            );
            match &back.lens.surfaces[0].medium {
                Medium::Glass(g) => assert_eq!(
                    (g.maker.as_str(), g.name.as_str()),
                    (glass.maker.as_str(), glass.name.as_str())
                ),
                other => panic!("{} {} came back as {other:?}", glass.maker, glass.name),
            }
            checked += 1;
        }
        assert!(checked > 900, "{checked} glasses");
        let mut glas = |name: &str| {
            let g = GlassCatalog::builtin().find(Some("OHARA"), name).unwrap().clone();
            lens.surfaces[0].medium = Medium::Glass(Box::new(g));
            write_zmx(&lens)
        };
        assert!(
            glas("S-BSL 7").contains("  GLAS S-BSL7 0 0 "),
            "the vendor's Zemax spelling"
        );
    }

    #[test]
    fn a_name_with_line_breaks_cannot_add_lines_to_an_export() {
        let mut lens = crate::io::library::default_lens();
        lens.name = "Evil\nSURF 99\r\n  DISZ 1\tx".into();
        let text = write_zmx(&lens);
        assert!(text.contains("NAME Evil SURF 99 DISZ 1 x\n"), "{text}");
        assert!(!text.contains("SURF 99\n"));
        let back = parse_zmx(&text, Path::new("x.zmx")).unwrap().lens;
        assert_eq!(back.surfaces.len(), lens.surfaces.len());
        let dat = crate::io::dat::write_dat(&lens, 0.5876).unwrap();
        assert_eq!(dat.lines().next(), Some("# Evil SURF 99 DISZ 1 x"));
        assert_eq!(dat.lines().filter(|l| !l.starts_with('#')).count(), lens.surfaces.len());
    }

    /// Muller's 16 mm f/4 fisheye (MLD p164, scaled to 10 mm, as pbrt
    /// ships it) with no DIAM lines and a 155.8-degree field.
    fn fisheye_without_diam() -> String {
        let rows: [(f64, f64, f64); 12] = [
            (30.2249, 0.8335, 1.62),
            (11.3931, 7.4136, 1.0),
            (75.2019, 1.0654, 1.639),
            (8.3349, 11.1549, 1.0),
            (9.5882, 2.0054, 1.654),
            (43.8677, 5.3895, 1.0),
            (0.0, 1.4163, 1.0),
            (29.4541, 2.1934, 1.517),
            (-5.2265, 0.9714, 1.805),
            (-14.2884, 0.0627, 1.0),
            (-22.3726, 0.94, 1.673),
            (-15.0404, 20.0, 1.0),
        ];
        let mut text = "UNIT MM\nENPD 2.5\nYFLN 0 50 77.9\nSURF 0\n  DISZ INFINITY\n".to_owned();
        for (k, (r, t, n)) in rows.iter().enumerate() {
            text += &format!("SURF {}\n", k + 1);
            if *r == 0.0 {
                text += "  STOP\n  CURV 0\n";
            } else {
                text += &format!("  CURV {}\n", 1.0 / r);
            }
            text += &format!("  DISZ {t}\n");
            if *n > 1.0 {
                text += &format!("  GLAS ___BLANK 1 0 {n} 50 0 0 0 0 0 0\n");
            }
        }
        text + "SURF 13\n"
    }

    #[test]
    fn a_wide_angle_without_diam_gets_apertures_from_real_rays() {
        let z = parse_zmx(&fisheye_without_diam(), Path::new("fisheye.zmx")).expect("the file opens");
        assert!(z.warnings.iter().all(|w| !w.contains("cross")), "{:?}", z.warnings);
        assert_eq!(z.warnings.iter().filter(|w| w.contains("from real rays")).count(), 11);
        // Every ray of the 77.9-degree beam that fills the stop passes
        // the apertures sized from it.
        let lens = &z.lens;
        let heights = crate::optics::auto_aperture::beam_heights_mm(lens, 77.9f64.to_radians()).unwrap();
        for (i, (s, h)) in lens.surfaces.iter().zip(&heights).enumerate() {
            let h = h.expect("every surface is reached");
            assert!(
                h <= s.semi_aperture_mm * (1.0 + 1e-8),
                "surface {}: {h} > {}",
                i + 1,
                s.semi_aperture_mm
            );
        }
        // The paraxial beam would have made the front element twice as big.
        assert!(
            lens.surfaces[0].semi_aperture_mm < 20.0,
            "{}",
            lens.surfaces[0].semi_aperture_mm
        );
        assert!(
            lens.surfaces[0].semi_aperture_mm > 15.0,
            "{}",
            lens.surfaces[0].semi_aperture_mm
        );
    }

    #[test]
    fn surfaces_that_cross_inside_their_apertures_open_limited_with_a_warning() {
        // A meniscus whose given DIAMs are wider than where its faces meet.
        let text = "UNIT MM\nFLOA\nYFLN 0 5\nSURF 0\n  DISZ INFINITY\nSURF 1\n  STOP\n  CURV 0.05\n  DISZ 1\n  \
            GLAS ___BLANK 1 0 1.5 60 0 0 0 0 0 0\n  DIAM 6\nSURF 2\n  CURV -0.05\n  DISZ 30\n  DIAM 6\nSURF 3\n";
        let z = parse_zmx(text, Path::new("meniscus.zmx")).expect("opens with a warning");
        let warning = z
            .warnings
            .iter()
            .find(|w| w.contains("cross"))
            .expect("a crossing warning");
        let expected = (400.0f64 - 19.5 * 19.5).sqrt();
        assert!(warning.starts_with("surfaces 1 and 2 cross "), "{warning}");
        assert!(warning.contains(&format!("{expected:.4} mm")), "{warning}");
        for s in &z.lens.surfaces {
            assert!((s.semi_aperture_mm - expected).abs() < 1e-6, "{}", s.semi_aperture_mm);
        }
        crate::optics::validate::validate(&z.lens).expect("the limited lens is valid");
    }

    #[test]
    fn an_entrance_pupil_aperture_exports_as_enpd_and_reads_back() {
        let z = parse_zmx(ZMX, Path::new("l.zmx")).unwrap().lens;
        let pupil = z.current_entrance_pupil().expect("ENPD 10 defines the aperture");
        let text = write_zmx(&z);
        assert!(text.contains("\nENPD 1.00000000000000000E1\n"), "{text}");
        assert!(!text.contains("\nFLOA\n"));
        let back = parse_zmx(&text, Path::new("x.zmx")).unwrap().lens;
        let again = back.current_entrance_pupil().unwrap();
        assert!((again.diameter_mm - pupil.diameter_mm).abs() < 1e-12);
        assert!((again.stop_semi_aperture_mm - pupil.stop_semi_aperture_mm).abs() < 1e-9);
        // A stop edited away from it exports its own size.
        let mut edited = back.clone();
        let stop = edited.stop_index().unwrap();
        edited.surfaces[stop].semi_aperture_mm *= 0.5;
        assert!(write_zmx(&edited).contains("\nFLOA\n"));
    }
}
