//! Analyses that return plain data for the app and the CLI to show: chief
//! rays and distortion, ray fans, spot diagrams, chromatic aberration.
//!
//! Image heights and transverse aberrations are in mm on an image plane
//! perpendicular to the axis; field angles are for objects at infinity.

pub mod chief;
pub mod color;
pub mod fan;
pub mod spot;

use super::aim::Aimer;
use super::error::LensError;
use super::lens::Lens;
use super::paraxial::{FirstOrder, ParaxialModel};
use super::trace::TraceSystem;

pub use chief::{ChiefRay, DistortionMapping, chief_ray, distortion_curve, max_field_rad};
pub use color::{ChromaticAberration, chromatic_aberration};
pub use fan::{FanAxis, FanPoint, RayFan, ray_fan};
pub use spot::{SpotDiagram, on_axis_rms_spot, spot_diagram};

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
