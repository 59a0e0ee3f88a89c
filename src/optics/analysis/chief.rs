//! Chief rays (through the centre of the real stop) and distortion.

use glam::DVec2;

use super::Analyzer;
use crate::optics::aim::ObjectPoint;
use crate::optics::error::LensError;
use crate::optics::trace::{Outcome, Ray, TraceOptions};

/// A traced chief ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChiefRay {
    /// Field angle, radians.
    pub field_rad: f64,
    /// Where the ray crosses the first vertex plane (x, y), mm.
    pub entry_mm: DVec2,
    /// The ray leaving the last surface.
    pub exit_ray: Ray,
    /// Image height on the image plane it was evaluated on, mm.
    pub image_height_mm: f64,
}

/// Which ideal mapping distortion is measured against.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DistortionMapping {
    /// Rectilinear, y = f tan θ.
    FTanTheta,
    /// Equidistant (fisheye), y = f θ.
    FTheta,
}

impl DistortionMapping {
    /// The ideal image height for focal length `efl_mm` at `field_rad`.
    #[must_use]
    pub fn ideal_height_mm(self, efl_mm: f64, field_rad: f64) -> f64 {
        match self {
            Self::FTanTheta => efl_mm * field_rad.tan(),
            Self::FTheta => efl_mm * field_rad,
        }
    }
}

impl ChiefRay {
    /// Distortion in percent against `mapping`: 100 (y - y_ideal) / y_ideal.
    #[must_use]
    pub fn distortion_percent(&self, efl_mm: f64, mapping: DistortionMapping) -> f64 {
        let ideal = mapping.ideal_height_mm(efl_mm, self.field_rad);
        if ideal == 0.0 {
            0.0
        } else {
            100.0 * (self.image_height_mm - ideal) / ideal
        }
    }
}

/// Traces the chief ray at `field_rad` (object at infinity) through the
/// centre of the real stop, ignoring clear apertures, and evaluates its
/// height on the plane z = `image_z_mm` (lens frame).
pub fn chief_ray(analyzer: &Analyzer, field_rad: f64, image_z_mm: f64) -> Result<ChiefRay, LensError> {
    let field_deg = field_rad.to_degrees();
    let fail = |reason: &str| LensError::NoChiefRay {
        field_deg,
        reason: reason.to_owned(),
    };
    if field_rad == 0.0 {
        let exit_ray = Ray {
            origin: glam::DVec3::ZERO,
            direction: glam::DVec3::Z,
        };
        return Ok(ChiefRay {
            field_rad,
            entry_mm: DVec2::ZERO,
            exit_ray,
            image_height_mm: 0.0,
        });
    }
    let aimer = analyzer.aimer();
    let object = ObjectPoint::AtInfinity { field_rad };
    let entry_mm = aimer
        .aim_with_continuation(object, DVec2::ZERO)
        .ok_or_else(|| fail("ray aiming did not converge"))?;
    let exit_ray = match analyzer
        .system
        .trace(aimer.ray_through(object, entry_mm), TraceOptions::GEOMETRIC)
    {
        Outcome::Passed { ray, .. } => ray,
        Outcome::Blocked { surface, reason } => {
            return Err(fail(&format!("blocked at surface {surface} ({reason:?})")));
        }
    };
    let image = exit_ray
        .at_z(image_z_mm)
        .ok_or_else(|| fail("the ray leaves parallel to the image plane"))?;
    Ok(ChiefRay {
        field_rad,
        entry_mm,
        exit_ray,
        image_height_mm: image.y,
    })
}

/// One point of a distortion curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DistortionPoint {
    /// Field angle, degrees.
    pub field_deg: f64,
    /// Real chief-ray height on the paraxial focal plane, mm.
    pub image_height_mm: f64,
    /// Distortion against f tan θ, percent.
    pub distortion_percent: f64,
    /// Distortion against f θ, percent.
    pub ftheta_distortion_percent: f64,
}

/// Distortion from the axis to `max_field_rad` in `steps` equal steps, on
/// the paraxial focal plane. Fields whose chief ray fails are left out.
#[must_use]
pub fn distortion_curve(analyzer: &Analyzer, max_field_rad: f64, steps: usize) -> Vec<DistortionPoint> {
    let z = analyzer.paraxial_focus_z_mm();
    let efl = analyzer.first.efl_mm;
    (1..=steps.max(1))
        .filter_map(|k| {
            let field = max_field_rad * k as f64 / steps.max(1) as f64;
            let c = chief_ray(analyzer, field, z).ok()?;
            Some(DistortionPoint {
                field_deg: field.to_degrees(),
                image_height_mm: c.image_height_mm,
                distortion_percent: c.distortion_percent(efl, DistortionMapping::FTanTheta),
                ftheta_distortion_percent: c.distortion_percent(efl, DistortionMapping::FTheta),
            })
        })
        .collect()
}

/// The narrowest half field a lens is said to cover, radians (0.01°): a
/// bisection that ends below it found no real chief ray off the axis, not
/// an angle.
pub const MIN_COVERED_FIELD_RAD: f64 = 1.745e-4;

/// [`max_field_rad`], or why there is no such angle: no real chief ray
/// beyond [`MIN_COVERED_FIELD_RAD`] reaches the image plane (the reason is
/// the chief ray's own at that field).
pub fn covered_field_rad(analyzer: &Analyzer, image_height_mm: f64) -> Result<f64, String> {
    let field = max_field_rad(analyzer, image_height_mm);
    if field >= MIN_COVERED_FIELD_RAD {
        return Ok(field);
    }
    // A small field can be the film's own (a tiny film, a long lens):
    // only a chief ray that fails just past it makes it no angle.
    let z = analyzer.paraxial_focus_z_mm();
    match chief_ray(analyzer, MIN_COVERED_FIELD_RAD, z) {
        Ok(_) => Ok(field),
        Err(e) => Err(format!(
            "no real chief ray off the axis reaches the image plane (at {:.2} deg: {e})",
            MIN_COVERED_FIELD_RAD.to_degrees()
        )),
    }
}

/// The half field angle that fills the film: the smaller of the angle whose
/// real chief ray reaches `image_height_mm` and the largest angle with a
/// real chief ray at all (found by bisection, to 1e-6 rad).
#[must_use]
pub fn max_field_rad(analyzer: &Analyzer, image_height_mm: f64) -> f64 {
    let z = analyzer.paraxial_focus_z_mm();
    let reaches = |field: f64| chief_ray(analyzer, field, z).is_ok_and(|c| c.image_height_mm.abs() < image_height_mm);
    let (mut lo, mut hi) = (0.0, 89.9f64.to_radians());
    if reaches(hi) {
        return hi;
    }
    while hi - lo > 1e-6 {
        let mid = 0.5 * (lo + hi);
        if reaches(mid) { lo = mid } else { hi = mid }
    }
    lo
}
