//! The thick-lens camera (Kolb, Mitchell and Hanrahan 1995, section 3): the
//! lens replaced by the 4x4 projective transform of its cardinal points,
//! the ideal lens. No aberrations, no distortion, no vignetting beyond the
//! paraxial exit-pupil disc, no colour and no Fresnel losses: what it
//! leaves out is what the exact trace adds.
//!
//! A film point P and a point Q of the exit-pupil disc (sampled with
//! Shirley and Chiu's concentric map, uniform in area) span a ray in image
//! space. The projective transform maps lines to lines, so the scene ray
//! is the line through the conjugates of Q (on the entrance pupil) and of
//! P (on the focused object plane, or at infinity): it starts at Q' and
//! runs toward P'.
//!
//! Weight. Every ray from P gets the same weight, pi F sr, with F the
//! differential form factor from P to the disc (radius R, a distance Z
//! along the axis, P a distance r off it):
//!
//!   F = 1/2 (1 - (Z^2 + r^2 - R^2) / sqrt((Z^2 + r^2 + R^2)^2 - 4 r^2 R^2)),
//!
//! which on the axis is R^2 / (Z^2 + R^2) = sin^2 of the cone's half
//! angle. pi F is the integral of cos^4 theta / Z^2 over the disc, so for
//! a uniform scene the estimate is exact and it is the same cos^4 law the
//! exact camera's per-ray weights integrate.

use glam::{DMat4, DVec2, DVec3, DVec4};

use crate::optics::focus::Focus;
use crate::optics::paraxial::FirstOrder;
use crate::optics::thick_lens::ThickLens;
use crate::render::sampling::concentric_disk;

/// The thick-lens model of one lens at one focus.
#[derive(Clone, Debug, PartialEq)]
pub struct ThickCamera {
    /// The lens's cardinal points.
    pub thick: ThickLens,
    /// Object space from image space: the inverse of the thick lens's
    /// projective transform.
    object_from_image: DMat4,
    /// The film, z in the lens frame, mm: at the paraxial image of the
    /// focused object plane (the ideal lens is sharp there).
    pub film_z_mm: f64,
    /// The paraxial exit pupil's plane, z in the lens frame, mm.
    pub exit_pupil_z_mm: f64,
    /// The paraxial exit pupil's radius, mm.
    pub exit_pupil_radius_mm: f64,
}

/// A ray of the thick lens, lens frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThickRay {
    /// On the entrance pupil, mm.
    pub origin_mm: DVec3,
    /// Unit direction, toward the scene (-z).
    pub direction: DVec3,
    /// pi times the form factor from the film point to the pupil disc, sr.
    pub weight: f64,
}

impl ThickCamera {
    /// The thick lens of `first` (the working lens's first-order data)
    /// focused as `focus` says.
    #[must_use]
    pub fn new(first: &FirstOrder, focus: &Focus) -> Self {
        let thick = ThickLens::from_first_order(first);
        let last = first.lens_length_mm;
        Self {
            object_from_image: thick.image_from_object().inverse(),
            thick,
            film_z_mm: last + focus.paraxial_film_distance_mm,
            exit_pupil_z_mm: last + first.exit_pupil_position_mm,
            exit_pupil_radius_mm: 0.5 * first.exit_pupil_diameter_mm,
        }
    }

    /// The ray from film point `film_mm` (film centre at the origin) for
    /// the unit-square `pupil_sample`; None where the model has no ray (a
    /// film on its own exit pupil).
    #[must_use]
    pub fn generate(&self, film_mm: DVec2, pupil_sample: DVec2) -> Option<ThickRay> {
        let z = self.film_z_mm - self.exit_pupil_z_mm;
        if z.abs() < 1e-9 || self.exit_pupil_radius_mm.is_nan() || self.exit_pupil_radius_mm <= 0.0 {
            return None;
        }
        let disc = concentric_disk(pupil_sample) * self.exit_pupil_radius_mm;
        let q = self.object_from_image * DVec4::new(disc.x, disc.y, self.exit_pupil_z_mm, 1.0);
        if q.w.abs() < 1e-300 {
            return None;
        }
        let origin = q.truncate() / q.w;
        let p = self.object_from_image * DVec4::new(film_mm.x, film_mm.y, self.film_z_mm, 1.0);
        // Toward P' = X / w from Q': (X - w Q') / w; the sign of w only
        // says on which side P' lies, and scene rays run toward -z.
        let mut direction = p.truncate() - p.w * origin;
        if direction.z > 0.0 {
            direction = -direction;
        }
        let direction = direction.try_normalize()?;
        Some(ThickRay {
            origin_mm: origin,
            direction,
            weight: std::f64::consts::PI * form_factor(z.abs(), film_mm.length(), self.exit_pupil_radius_mm),
        })
    }
}

/// The differential form factor from a point to a parallel disc of radius
/// `disc_radius_mm` whose centre lies `distance_mm` along the normal and
/// `offset_mm` sideways (see the module notes).
#[must_use]
pub fn form_factor(distance_mm: f64, offset_mm: f64, disc_radius_mm: f64) -> f64 {
    let (z2, r2, a2) = (
        distance_mm * distance_mm,
        offset_mm * offset_mm,
        disc_radius_mm * disc_radius_mm,
    );
    let root = ((z2 + r2 + a2).powi(2) - 4.0 * r2 * a2).max(0.0).sqrt();
    if root <= 0.0 {
        return 0.0;
    }
    0.5 * (1.0 - (z2 + r2 - a2) / root)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_form_factor_is_the_cos4_integral_over_the_disc() {
        // Midpoint rule on a fine polar grid against the closed form, on
        // and off the axis.
        let (z, radius) = (40.0, 12.0);
        for offset in [0.0, 7.0, 25.0] {
            let (nr, nphi) = (400, 400);
            let mut sum = 0.0;
            for i in 0..nr {
                let rho = (i as f64 + 0.5) / nr as f64 * radius;
                for j in 0..nphi {
                    let phi = (j as f64 + 0.5) / nphi as f64 * std::f64::consts::TAU;
                    let d = DVec3::new(rho * phi.cos() - offset, rho * phi.sin(), z);
                    let cos = z / d.length();
                    sum += cos.powi(4) / (z * z) * rho;
                }
            }
            let integral = sum * (radius / nr as f64) * (std::f64::consts::TAU / nphi as f64);
            let closed = std::f64::consts::PI * form_factor(z, offset, radius);
            assert!(
                (integral / closed - 1.0).abs() < 1e-4,
                "offset {offset}: {integral} vs {closed}"
            );
        }
        let on_axis = form_factor(z, 0.0, radius);
        assert!((on_axis - radius * radius / (z * z + radius * radius)).abs() < 1e-15);
    }
}
