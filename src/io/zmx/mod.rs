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
//! represented (coordinate breaks, other surface types) is an error
//! naming the surface: never a silently different lens. Mirrors (`GLAS
//! MIRROR`) reflect back into the medium in front of them, with Zemax's
//! negative thicknesses while light travels toward -z.
//!
//! Here the parser; `text` the decoding of the file's bytes, `write` the
//! export; the floating stop and automatic apertures are
//! `optics::auto_aperture::size_apertures`.

use std::path::Path;

mod breaks;
mod departure;
mod glass;
mod text;
mod write;

pub use text::decode_text;
pub use write::{one_line, write_zmx, zemax_token};

use super::catalog::GlassCatalog;
use super::error::FileError;
use crate::optics::auto_aperture::{ApertureSpec, MaxField, size_apertures};
use crate::optics::medium::D_LINE_UM;
use crate::optics::surface::ASPHERE_TERMS;
use crate::optics::validate::validate;
use crate::optics::{Lens, Medium, Surface};
use glass::resolve_glass;

/// The glass name Zemax writes for a model glass given by its nd/Vd
/// columns (no catalog lookup, no warning).
const MODEL_GLASS: &str = "___BLANK";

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
    /// Extra data, XDAT n value: (n, value), in file order.
    xdat: Vec<(usize, f64)>,
    stop: bool,
    comment: String,
    /// A hard circular aperture, (min, max) radius in file units: CLAP
    /// (annular when min > 0) or FLAP (the floating one, min 0).
    clear: Option<(f64, f64)>,
    /// A circular obscuration, OBSC (min, max) radius in file units.
    obscuration: Option<(f64, f64)>,
    /// The aperture's decentre, OBDC (x, y) in file units.
    aperture_decentre: (f64, f64),
    /// An aperture shape lensbench cannot represent (SQAP, ELAP, ...).
    other_aperture: Option<String>,
    /// A surface's own tilt or decentre (SCBD with non-zero values).
    surface_break: bool,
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
        .ok()
        .filter(|v| !v.is_nan())
        .ok_or_else(|| FileError::parse(path, line, format!("{what}: {t:?} is not a number")))
}

/// Parses `.zmx` text with the built-in glass catalogs; `path` names it in
/// errors.
pub fn parse_zmx(text: &str, path: &Path) -> Result<ZmxImport, FileError> {
    parse_zmx_in(text, path, GlassCatalog::builtin())
}

/// Refuses what a cut-off or damaged file looks like, before it is read as
/// another lens: two STOP surfaces (named at their lines, before the
/// aperture sizing that needs one), and a last surface, the image, that
/// carries a glass other than the one light reaches it in (a file cut
/// inside a surface block takes that surface for the image). A file whose last line has no line break may be cut
/// off: a warning says so.
fn check_complete(
    text: &str,
    surfaces: &[RawSurface],
    path: &Path,
    warnings: &mut Vec<String>,
) -> Result<(), FileError> {
    // (SURF number, its block) of each STOP.
    let stops: Vec<(usize, &RawSurface)> = surfaces.iter().enumerate().filter(|(_, s)| s.stop).collect();
    if let [(a, first), (b, second), ..] = stops.as_slice() {
        return Err(FileError::parse(
            path,
            second.line,
            format!(
                "surfaces {a} (line {}) and {b} are both marked STOP; a lens has one stop",
                first.line
            ),
        ));
    }
    // The image may name the medium it sits in (an underwater lens's sea
    // water), not another: light arrives in the medium after the surface
    // before it.
    let arrives_in = surfaces
        .len()
        .checked_sub(2)
        .and_then(|k| surfaces[k].glass.as_ref())
        .map(|(g, _)| g.as_str());
    if let Some(image) = surfaces.last()
        && let Some((glass, _)) = &image.glass
        && !glass.eq_ignore_ascii_case("MIRROR")
        && !arrives_in.is_some_and(|g| g.eq_ignore_ascii_case(glass))
    {
        return Err(FileError::parse(
            path,
            image.line,
            format!(
                "the last surface, the image, is in glass {glass}: the file looks cut off inside a surface (a whole file ends with the image surface)"
            ),
        ));
    }
    if !text.is_empty() && !text.ends_with('\n') && !text.ends_with('\r') {
        warnings.push(
            "the file's last line has no line break: it may be cut off (check that its last surface is the image)"
                .to_owned(),
        );
    }
    Ok(())
}

/// The design (primary) wavelength, µm: the WAVM/WAVL slot PWAV names
/// (slot 1 without a PWAV). A PWAV naming no listed slot is refused at its
/// line; a file listing no wavelength at all is read at the d line with a
/// warning that says so.
fn design_wavelength_um(
    wavelengths: &[(usize, f64)],
    primary: Option<(usize, usize)>,
    path: &Path,
    warnings: &mut Vec<String>,
) -> Result<f64, FileError> {
    if wavelengths.is_empty() {
        warnings.push(format!(
            "the file lists no wavelength (WAVM or WAVL): the lens is analysed at the d line, {D_LINE_UM} um"
        ));
        return Ok(D_LINE_UM);
    }
    let slot = primary.map_or(1, |(slot, _)| slot);
    if let Some(&(_, w)) = wavelengths.iter().find(|(n, _)| *n == slot) {
        return Ok(w);
    }
    let mut slots: Vec<usize> = wavelengths.iter().map(|(n, _)| *n).collect();
    slots.sort_unstable();
    let listed = slots.iter().map(ToString::to_string).collect::<Vec<_>>().join(", ");
    let (what, line) = match primary {
        Some((_, line)) => (format!("PWAV {slot} names no listed wavelength"), line),
        None => (
            "without a PWAV the primary wavelength is slot 1, which is not listed".to_owned(),
            0,
        ),
    };
    Err(FileError::parse(
        path,
        line,
        format!("{what} (the file lists slots {listed})"),
    ))
}

/// Parses `.zmx` text, resolving glasses in `catalog` (the GCAT names are
/// its makers).
pub fn parse_zmx_in(text: &str, path: &Path, catalog: &GlassCatalog) -> Result<ZmxImport, FileError> {
    let mut unit_mm = 1.0;
    let mut aperture = None;
    let mut wavelengths: Vec<(usize, f64)> = Vec::new();
    // The primary wavelength's slot and the PWAV line naming it.
    let mut primary: Option<(usize, usize)> = None;
    let mut catalogs: Vec<String> = Vec::new();
    let mut fields_y: Vec<f64> = Vec::new();
    let mut fields_x: Vec<f64> = Vec::new();
    let mut field_type = FieldType::Angle;
    let mut field_count: Option<usize> = None;
    let mut wavelength_count: Option<usize> = None;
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
            // In file units: scaled to mm once UNIT is known (below).
            "ENPD" => aperture = Some(ApertureSpec::EntrancePupilDiameterMm(num(t.next(), "ENPD")?)),
            // FNUM value flag: 0 the image-space F/#, 1 the paraxial
            // working F/#, which for an object at infinity (all lensbench
            // images) is the same number.
            "FNUM" => aperture = Some(ApertureSpec::ImageFNumber(num(t.next(), "FNUM")?)),
            "FLOA" => aperture = Some(ApertureSpec::FloatByStop),
            // OBNA value flag: 0 the object-space NA, 1 the object cone angle.
            "OBNA" | "OBSN" => {
                let what = match t.nth(1) {
                    Some("1") => "an object cone angle aperture",
                    _ => "an object-space NA aperture",
                };
                return Err(FileError::parse(
                    path,
                    line,
                    format!(
                        "{what} needs a finite object, and lensbench images objects at infinity; give the aperture as ENPD, FNUM or the stop's DIAM (FLOA)"
                    ),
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
            "PWAV" => primary = Some((num(t.next(), "PWAV")? as usize, line)),
            "GCAT" => catalogs = t.map(str::to_owned).collect(),
            "YFLN" => fields_y = t.map(|v| num(Some(v), "YFLN")).collect::<Result<_, _>>()?,
            "XFLN" => fields_x = t.map(|v| num(Some(v), "XFLN")).collect::<Result<_, _>>()?,
            "FTYP" => {
                field_type = FieldType::from_code(num(t.next(), "FTYP")?, path, line)?;
                // FTYP type, normalisation, field count, wavelength count:
                // Zemax lists every slot of YFLN and WAVM, the used ones first.
                let counts: Vec<usize> = t.skip(1).take(2).filter_map(|v| v.parse().ok()).collect();
                field_count = counts.first().copied();
                wavelength_count = counts.get(1).copied();
            }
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
    let mut warnings = Vec::new();
    check_complete(text, &surfaces, path, &mut warnings)?;
    let design_um = design_wavelength_um(&wavelengths, primary, path, &mut warnings)?;
    let lens_surfaces: Vec<RawSurface> = surfaces[1..surfaces.len() - 1].to_vec();
    let resolved =
        breaks::resolve(&lens_surfaces, unit_mm).map_err(|(line, what)| FileError::parse(path, line, what))?;
    let mut out = Vec::with_capacity(resolved.kept.len());
    for &(k, thickness_mm) in &resolved.kept {
        let before = out.last().map_or(Medium::Air, |s: &Surface| s.medium.clone());
        let mut surface = convert_surface(
            &lens_surfaces[k],
            (k + 1, before),
            unit_mm,
            (catalog, &catalogs),
            path,
            &mut warnings,
        )?;
        surface.thickness_mm = thickness_mm;
        out.push(surface);
    }
    if !out.iter().any(|s| s.is_stop) {
        return Err(FileError::invalid(path, "no surface is marked STOP"));
    }
    let mut lens = Lens::new(if name.is_empty() { stem(path) } else { name }, out);
    lens.placements = resolved.placements;
    lens.notes = notes.join("\n");
    lens.design_wavelength_um = design_um;
    wavelengths.sort_by_key(|&(slot, _)| slot);
    lens.wavelengths_um = wavelengths
        .iter()
        .take(wavelength_count.unwrap_or(usize::MAX))
        .map(|&(_, w)| w)
        .collect();
    if !lens.wavelengths_um.contains(&design_um) && !lens.wavelengths_um.is_empty() {
        lens.wavelengths_um.push(design_um);
    }
    if field_type == FieldType::Angle {
        let used = fields_x
            .len()
            .max(fields_y.len())
            .min(field_count.unwrap_or(usize::MAX));
        lens.fields_deg = (0..used)
            .map(|k| {
                let x = fields_x.get(k).copied().unwrap_or(0.0);
                x.hypot(fields_y.get(k).copied().unwrap_or(0.0))
            })
            .collect();
    }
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
    let field = match field_type {
        FieldType::Angle => MaxField::AngleDeg(max_field),
        FieldType::ParaxialImageHeight => MaxField::ParaxialImageHeightMm(max_field),
        FieldType::RealImageHeight => MaxField::RealImageHeightMm(max_field),
    };
    let aperture = match aperture {
        Some(ApertureSpec::EntrancePupilDiameterMm(d)) => ApertureSpec::EntrancePupilDiameterMm(d * unit_mm),
        other => other.unwrap_or(ApertureSpec::FloatByStop),
    };
    // Paraxial sizing needs a centred lens: a lens with moved groups is
    // sized with them centred, and says so.
    let placements = std::mem::take(&mut lens.placements);
    let sized = size_apertures(&mut lens, aperture, field).map_err(|source| FileError::InvalidLens {
        path: path.to_owned(),
        source,
    })?;
    let moved = placements.iter().any(|g| !g.placement.is_identity());
    if moved
        && (!sized.is_empty()
            || matches!(
                aperture,
                ApertureSpec::EntrancePupilDiameterMm(_) | ApertureSpec::ImageFNumber(_)
            ))
    {
        warnings.push(
            "the stop and the automatic apertures were sized on the lens with its decentred and tilted groups centred (paraxial sizing needs one axis)".to_owned(),
        );
    }
    lens.placements = placements;
    warnings.extend(sized);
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
        "DIAM" => {
            let semi = num(t.next(), "DIAM")?;
            if !(semi.is_finite() && semi >= 0.0) {
                return Err(FileError::parse(
                    path,
                    line,
                    format!("DIAM {semi}: a semi-diameter is a finite number, 0 (automatic) or more"),
                ));
            }
            s.semi_diameter = Some(semi);
        }
        "CONI" => s.conic = num(t.next(), "CONI")?,
        "STOP" => s.stop = true,
        "COMM" => s.comment = t.collect::<Vec<_>>().join(" "),
        // Apertures: CLAP/FLAP/OBSC min max, OBDC x y.
        "CLAP" | "FLAP" | "OBSC" => {
            let (min, max) = (num(t.next(), keyword)?, num(t.next(), keyword)?);
            if keyword == "OBSC" {
                s.obscuration = Some((min, max));
            } else {
                s.clear = Some((min, max));
            }
        }
        "OBDC" => s.aperture_decentre = (num(t.next(), "OBDC x")?, num(t.next(), "OBDC y")?),
        "SQAP" | "ELAP" | "SQOB" | "ELOB" | "UDAP" | "UDOB" | "SPID" => s.other_aperture = Some(keyword.to_owned()),
        // SCBD before/after flags, then decentre x, y and tilts x, y, z.
        "SCBD" => {
            let values: Vec<f64> = t.skip(3).filter_map(|v| v.parse().ok()).collect();
            s.surface_break |= values.iter().any(|&v| v != 0.0);
        }
        "PARM" => {
            let n = num(t.next(), "PARM index")? as usize;
            let v = num(t.next(), "PARM value")?;
            if (1..=ASPHERE_TERMS).contains(&n) {
                s.parms[n - 1] = v;
            }
        }
        "XDAT" => {
            let n = num(t.next(), "XDAT index")? as usize;
            s.xdat.push((n, num(t.next(), "XDAT value")?));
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

/// One surface; `before` is the medium in front of it (a mirror reflects
/// back into it).
fn convert_surface(
    s: &RawSurface,
    (number, before): (usize, Medium),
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
        "ODDASPHE" | "QED_TYPE" => false,
        other => {
            return Err(here(format!(
                "surface type {other} is not supported (STANDARD, EVENASPH, ODDASPHE and QED_TYPE are)"
            )));
        }
    };
    if s.surface_break {
        return Err(here(
            "a surface's own tilt or decentre (SCBD) is not supported; put coordinate breaks (COORDBRK) around the surface instead".into(),
        ));
    }
    let thickness = s.thickness.unwrap_or(0.0);
    if !thickness.is_finite() {
        return Err(here("an infinite thickness inside the lens".into()));
    }
    let mirror = s.glass.as_ref().is_some_and(|(g, _)| g.eq_ignore_ascii_case("MIRROR"));
    let medium = match &s.glass {
        _ if mirror => before,
        None => Medium::Air,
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
    surface.mirror = mirror;
    apply_aperture_lines(&mut surface, s, unit_mm).map_err(here)?;
    surface.automatic_aperture = surface.semi_aperture_mm <= 0.0;
    if asphere {
        for (i, a) in s.parms.iter().enumerate() {
            // A_2i r^2i: r in file units -> mm scales A by unit^(1 - 2i).
            surface.asphere[i] = a * unit_mm.powi(1 - 2 * (i as i32 + 1));
        }
    }
    surface.departure = departure::from_zmx(kind, &s.parms, &s.xdat, unit_mm).map_err(here)?;
    Ok(surface)
}

/// The surface's aperture lines: a hard circular aperture (CLAP, FLAP)
/// sets the clear semi-aperture in place of DIAM (CLAP's inner radius is
/// a central obscuration), OBSC a central obscuration; decentred and
/// non-circular apertures are refused.
fn apply_aperture_lines(surface: &mut Surface, s: &RawSurface, unit_mm: f64) -> Result<(), String> {
    if let Some(kind) = &s.other_aperture {
        return Err(format!(
            "a {kind} aperture (not circular) is not supported; lensbench apertures are circles with an optional central obscuration"
        ));
    }
    if s.aperture_decentre != (0.0, 0.0) {
        let (x, y) = s.aperture_decentre;
        return Err(format!(
            "a decentred aperture (OBDC {x} {y}) is not supported; lensbench apertures are centred on the axis"
        ));
    }
    if let Some((min, max)) = s.clear {
        surface.semi_aperture_mm = max * unit_mm;
        surface.obscuration_radius_mm = min * unit_mm;
    }
    if let Some((min, max)) = s.obscuration {
        if min != 0.0 {
            return Err(format!(
                "an annular obscuration (OBSC {min} {max}, blocking between two radii) is not supported; a central one (OBSC 0 r) is"
            ));
        }
        surface.obscuration_radius_mm = surface.obscuration_radius_mm.max(max * unit_mm);
    }
    Ok(())
}

#[cfg(test)]
mod tests;
