//! Analyses that return plain data for the app and the CLI to show: chief
//! rays and distortion, ray fans, spot diagrams, chromatic aberration.
//!
//! Image heights and transverse aberrations are in mm on an image plane
//! perpendicular to the axis. A field is an angle θ: for an object at
//! infinity the direction of its rays, for an object plane at a finite
//! distance the point of that plane whose chief ray enters the (paraxial)
//! entrance pupil at θ (see [`object_point`]).

pub mod chief;
pub mod color;
pub mod fan;
pub mod fields;
pub mod quality;
pub mod spot;

use super::aim::Aimer;
use super::error::LensError;
use super::lens::Lens;
use super::paraxial::{FirstOrder, ParaxialModel};
use super::trace::TraceSystem;

pub use chief::{ChiefRay, DistortionMapping, chief_ray, distortion_curve, max_field_rad};
pub use color::{
    ChromaticAberration, chromatic_aberration, chromatic_focal_shift, lateral_color_mm, longitudinal_color_mm,
};
pub use fan::{FanAxis, FanPoint, RayFan, chief_of, ray_fan, widest_unvignetted_field_rad};
pub use spot::{SpotDiagram, on_axis_rms_spot, spot_diagram, spot_diagram_of};

/// The object point of field `field_rad` for an object plane
/// `object_distance_mm` in front of the first vertex (None: at infinity).
/// A finite object point lies at y = -(d + z_EP) tan θ on the plane
/// z = -d, z_EP the entrance pupil's position from the first vertex: its
/// chief ray crosses the axis at the pupil with slope tan θ, as the rays of
/// the infinite field do (a positive θ gives a positive image height in an
/// inverting lens).
#[must_use]
pub fn object_point(analyzer: &Analyzer, field_rad: f64, object_distance_mm: Option<f64>) -> super::aim::ObjectPoint {
    match object_distance_mm {
        None => super::aim::ObjectPoint::AtInfinity { field_rad },
        Some(d) => {
            let to_pupil = d + analyzer.first.entrance_pupil_position_mm;
            super::aim::ObjectPoint::At {
                position_mm: glam::DVec3::new(0.0, -to_pupil * field_rad.tan(), -d),
            }
        }
    }
}

/// Everything an analysis at one wavelength needs, prepared once.
#[derive(Clone, Debug)]
pub struct Analyzer {
    /// The paraxial model at this wavelength.
    pub model: ParaxialModel,
    /// First-order data at this wavelength.
    pub first: FirstOrder,
    /// The prepared exact-trace system.
    pub system: TraceSystem,
}

impl Analyzer {
    /// Prepares `lens` at `wavelength_um`.
    pub fn new(lens: &Lens, wavelength_um: f64) -> Result<Self, LensError> {
        let model = ParaxialModel::new(lens, wavelength_um)?;
        let first = FirstOrder::from_model(&model, lens.length_mm(), wavelength_um)?;
        Ok(Self {
            model,
            first,
            system: TraceSystem::new(lens, wavelength_um),
        })
    }

    /// A ray aimer over this system.
    #[must_use]
    pub fn aimer(&self) -> Aimer<'_> {
        Aimer::new(&self.system, &self.model)
    }

    /// Axial position of the paraxial rear focal plane in the lens frame, mm.
    #[must_use]
    pub fn paraxial_focus_z_mm(&self) -> f64 {
        self.system.last_vertex_z_mm() + self.first.bfl_mm
    }
}
