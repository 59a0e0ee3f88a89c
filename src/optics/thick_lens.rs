//! The thick-lens approximation as a 4x4 projective transform (Kolb,
//! Mitchell and Hanrahan 1995, section 3): object space maps to image space
//! through the two principal planes and the focal length. It is exact for
//! paraxial rays and is used to focus and as a fast approximation.

use glam::{DMat4, DVec3, DVec4};

use super::paraxial::FirstOrder;

/// A lens reduced to its cardinal points, in the lens frame (first vertex at
/// z = 0, z toward the film, mm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThickLens {
    /// Effective focal length, mm.
    pub efl_mm: f64,
    /// Front principal plane z, mm.
    pub front_principal_z_mm: f64,
    /// Rear principal plane z, mm.
    pub rear_principal_z_mm: f64,
}

impl ThickLens {
    /// The thick lens of a lens's first-order data.
    #[must_use]
    pub fn from_first_order(first: &FirstOrder) -> Self {
        Self {
            efl_mm: first.efl_mm,
            front_principal_z_mm: first.front_principal_plane_mm,
            rear_principal_z_mm: first.lens_length_mm + first.rear_principal_plane_mm,
        }
    }

    /// Distance between the principal planes (the hiatus), mm.
    #[must_use]
    pub fn hiatus_mm(&self) -> f64 {
        self.rear_principal_z_mm - self.front_principal_z_mm
    }

    /// The homogeneous transform from object space to image space:
    /// translate the front principal plane to the origin, apply the thin
    /// lens [f 0 0 0; 0 f 0 0; 0 0 f 0; 0 0 1 f], translate back to the rear
    /// principal plane.
    #[must_use]
    pub fn image_from_object(&self) -> DMat4 {
        let f = self.efl_mm;
        let thin = DMat4::from_cols(
            DVec4::new(f, 0.0, 0.0, 0.0),
            DVec4::new(0.0, f, 0.0, 0.0),
            DVec4::new(0.0, 0.0, f, 1.0),
            DVec4::new(0.0, 0.0, 0.0, f),
        );
        DMat4::from_translation(DVec3::new(0.0, 0.0, self.rear_principal_z_mm))
            * thin
            * DMat4::from_translation(DVec3::new(0.0, 0.0, -self.front_principal_z_mm))
    }

    /// The image of an object point, or None for a point in the front focal
    /// plane (imaged at infinity).
    #[must_use]
    pub fn image_of(&self, object_mm: DVec3) -> Option<DVec3> {
        let h = self.image_from_object() * object_mm.extend(1.0);
        (h.w.abs() > 1e-300).then(|| h.truncate() / h.w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optics::lens::Lens;
    use crate::optics::medium::Medium;
    use crate::optics::paraxial::ParaxialModel;
    use crate::optics::surface::Surface;

    #[test]
    fn matches_a_paraxial_trace_of_a_thick_singlet() {
        let mut front = Surface::spherical(30.0, 8.0, Medium::Constant { index: 1.6 }, 6.0);
        front.is_stop = true;
        let lens = Lens::new("s", vec![front, Surface::spherical(-80.0, 0.0, Medium::Air, 6.0)]);
        let model = ParaxialModel::new(&lens, 0.5875618).unwrap();
        let first = FirstOrder::from_model(&model, lens.length_mm(), 0.5875618).unwrap();
        let thick = ThickLens::from_first_order(&first);
        let object = DVec3::new(0.0, 2.0, -300.0);
        let image = thick.image_of(object).unwrap();
        // Two paraxial rays from the object point cross at its image.
        let trace = |u: f64| {
            let y0 = object.y + u * 300.0;
            let last = *model.trace(y0, u).last().unwrap();
            (last.y, last.nu_after)
        };
        let (y1, u1) = trace(0.0);
        let (y2, u2) = trace(0.01);
        let z = -(y1 - y2) / (u1 - u2);
        let y = y1 + z * u1;
        assert!(
            (lens.length_mm() + z - image.z).abs() < 1e-9,
            "{} vs {}",
            lens.length_mm() + z,
            image.z
        );
        assert!((y - image.y).abs() < 1e-9);
    }

    #[test]
    fn object_at_twice_f_images_at_unit_magnification() {
        let thick = ThickLens {
            efl_mm: 50.0,
            front_principal_z_mm: 10.0,
            rear_principal_z_mm: 5.0,
        };
        let image = thick.image_of(DVec3::new(0.0, 1.0, 10.0 - 100.0)).unwrap();
        assert!(
            (image.z - 105.0).abs() < 1e-12 && (image.y + 1.0).abs() < 1e-12,
            "{image}"
        );
    }
}
