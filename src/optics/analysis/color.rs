//! Chromatic aberration: longitudinal (axial focus shift) and lateral
//! (chief-ray height difference) between the F and C lines.

use super::Analyzer;
use super::chief::chief_ray;
use crate::optics::error::LensError;
use crate::optics::lens::Lens;
use crate::optics::medium::{C_LINE_UM, F_LINE_UM};

/// Chromatic aberration of a lens.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChromaticAberration {
    /// Paraxial BFL at F minus BFL at C, mm (negative: blue focuses short,
    /// an undercorrected lens).
    pub longitudinal_mm: f64,
    /// Field angle of the lateral colour, degrees.
    pub field_deg: f64,
    /// Real chief-ray height at F minus at C, on the primary paraxial focal
    /// plane, mm.
    pub lateral_mm: f64,
}

/// Paraxial BFL at F minus BFL at C, mm: the longitudinal colour, which
/// needs no real ray (so it is there even when a chief ray is not).
pub fn longitudinal_color_mm(lens: &Lens) -> Result<f64, LensError> {
    let f = Analyzer::new(lens, F_LINE_UM)?;
    let c = Analyzer::new(lens, C_LINE_UM)?;
    Ok(f.first.bfl_mm - c.first.bfl_mm)
}

/// Real chief-ray height at F minus at C at `field_rad`, on the paraxial
/// focal plane of `primary`, mm.
pub fn lateral_color_mm(lens: &Lens, primary: &Analyzer, field_rad: f64) -> Result<f64, LensError> {
    let f = Analyzer::new(lens, F_LINE_UM)?;
    let c = Analyzer::new(lens, C_LINE_UM)?;
    let z = primary.paraxial_focus_z_mm();
    Ok(chief_ray(&f, field_rad, z)?.image_height_mm - chief_ray(&c, field_rad, z)?.image_height_mm)
}

/// Longitudinal colour and the lateral colour at `field_rad`, with the
/// image plane at the paraxial focus of `primary`.
pub fn chromatic_aberration(lens: &Lens, primary: &Analyzer, field_rad: f64) -> Result<ChromaticAberration, LensError> {
    let f = Analyzer::new(lens, F_LINE_UM)?;
    let c = Analyzer::new(lens, C_LINE_UM)?;
    let z = primary.paraxial_focus_z_mm();
    let lateral_mm = chief_ray(&f, field_rad, z)?.image_height_mm - chief_ray(&c, field_rad, z)?.image_height_mm;
    Ok(ChromaticAberration {
        longitudinal_mm: f.first.bfl_mm - c.first.bfl_mm,
        field_deg: field_rad.to_degrees(),
        lateral_mm,
    })
}

/// Chromatic focal shift: the paraxial back focal distance at each of
/// `wavelengths_um` minus that at `reference_um`, mm (+ farther from the
/// lens). Wavelengths where the lens has no paraxial focus are left out.
#[must_use]
pub fn chromatic_focal_shift(lens: &Lens, reference_um: f64, wavelengths_um: &[f64]) -> Vec<[f64; 2]> {
    let Ok(reference) = Analyzer::new(lens, reference_um) else {
        return Vec::new();
    };
    wavelengths_um
        .iter()
        .filter_map(|&l| {
            let at = Analyzer::new(lens, l).ok()?;
            Some([l, at.first.bfl_mm - reference.first.bfl_mm])
        })
        .collect()
}
