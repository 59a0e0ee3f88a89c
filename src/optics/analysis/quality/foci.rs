//! Field curvature and astigmatism: the tangential and sagittal foci of the
//! infinitesimal pencil around the real chief ray, by Coddington's
//! equations along it:
//!
//! - n'/s' = n/s + (n' cos I' - n cos I) c_s
//! - n' cos²I' / t' = n cos²I / t + (n' cos I' - n cos I) c_t
//!
//! s and t measured along the chief ray (positive after the surface), c_s
//! and c_t the surface's sagittal and meridional curvatures at the hit
//! point, transfer by the distance between hits along the ray. Each focus
//! is reported as its axial distance from the image plane, (distance along
//! the chief ray from the ray's image-plane intercept) x (its z direction
//! cosine), positive beyond the plane. The chief ray lies in the
//! meridional (y-z) plane, so its plane of incidence is the meridional one.

use glam::DVec3;

use crate::optics::aim::ObjectPoint;
use crate::optics::analysis::Analyzer;
use crate::optics::trace::TraceOptions;

/// The foci of one field, axial mm from the image plane (+ beyond it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldFoci {
    /// Tangential (meridional) focus.
    pub tangential_mm: f64,
    /// Sagittal focus.
    pub sagittal_mm: f64,
}

/// The foci of the chief ray of `object`, image plane at z = `image_z_mm`.
pub fn field_foci(analyzer: &Analyzer, object: ObjectPoint, image_z_mm: f64) -> Result<FieldFoci, String> {
    let aimer = analyzer.aimer();
    let entry = aimer
        .aim_with_continuation(object, glam::DVec2::ZERO)
        .ok_or("the chief ray could not be aimed at the stop centre")?;
    let ray = aimer.ray_through(object, entry);
    let count = analyzer.system.len();
    // The chief ray after each surface (its origin the hit point): the
    // directions come from the trace, since a sequential trace can step
    // backwards where extended surfaces cross.
    let segments: Vec<_> = (1..=count)
        .map(|i| analyzer.system.trace_range(ray, TraceOptions::GEOMETRIC, 0, i).ray())
        .collect::<Option<_>>()
        .ok_or("the chief ray is blocked")?;
    // Vergences n/s and n cos²I / t of the incoming pencil; an object at
    // infinity sends a flat wavefront.
    let (mut s, mut t) = match object {
        ObjectPoint::AtInfinity { .. } => (f64::INFINITY, f64::INFINITY),
        ObjectPoint::At { position_mm } => {
            let d = -(segments[0].origin - position_mm).dot(ray.direction);
            (d, d)
        }
    };
    for i in 0..count {
        let surface = analyzer.system.surface_at(i);
        let hit = segments[i].origin;
        let d_in = if i == 0 {
            ray.direction
        } else {
            segments[i - 1].direction
        };
        let d_out = segments[i].direction;
        let local = hit - DVec3::new(0.0, 0.0, surface.vertex_z_mm);
        let r2 = local.x * local.x + local.y * local.y;
        // The normal faced along the light (+z).
        let normal = -surface.shape.normal(local);
        let (c_t, c_s) = surface
            .shape
            .principal_curvatures(r2)
            .ok_or_else(|| format!("the chief ray meets surface {} off its real sheet", i + 1))?;
        let (n, n2) = (surface.n_before, surface.n_after);
        let (cos_i, cos_o) = (d_in.dot(normal), d_out.dot(normal));
        let power = n2 * cos_o - n * cos_i;
        let s_out = n2 / (n / s + power * c_s);
        let t_out = n2 * cos_o * cos_o / (n * cos_i * cos_i / t + power * c_t);
        // Transfer to the next surface along the chief ray (signed).
        let gap = if i + 1 < count {
            (segments[i + 1].origin - hit).dot(d_out)
        } else {
            0.0
        };
        (s, t) = (s_out - gap, t_out - gap);
    }
    let exit = segments[count - 1];
    let last = exit.origin;
    if exit.direction.z.abs() < 1e-12 {
        return Err("the chief ray leaves parallel to the image plane".into());
    }
    let to_image = (image_z_mm - last.z) / exit.direction.z;
    let axial = |focus: f64| (focus - to_image) * exit.direction.z;
    let foci = FieldFoci {
        tangential_mm: axial(t),
        sagittal_mm: axial(s),
    };
    if foci.tangential_mm.is_finite() && foci.sagittal_mm.is_finite() {
        Ok(foci)
    } else {
        Err("the pencil leaves collimated (a focus at infinity)".into())
    }
}
