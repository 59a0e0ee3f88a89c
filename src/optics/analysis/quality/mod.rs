//! Image quality as lens designers read it, per field: the wavefront (OPD)
//! over the real stop, the Strehl ratio, the diffraction MTF (tangential
//! and sagittal, with the diffraction limit), and the tangential and
//! sagittal foci (field curvature and astigmatism). Plain data out; every
//! part that cannot be computed says why instead of giving a number.
//!
//! Conventions (those of the image-quality references the tests check
//! against): the real stop filled and sampled uniformly, unit amplitude;
//! the reference sphere centred on the real chief ray's intersection with
//! the image plane; waves of the analysis wavelength; tangential means
//! spatial frequencies along y (the meridional direction), sagittal along
//! x; foci as axial distances from the image plane, positive beyond it.

mod aiming;
pub mod foci;
pub mod otf;
pub mod psf;
pub mod wavefront;
pub mod zernike;

pub use foci::{FieldFoci, field_foci};
pub use otf::{
    Mtf, MtfSampling, diffraction_limited_mtf, fft_resolves, fft_slope_limit_waves, geometric_mtf, mtf, mtf_fft,
    mtf_fixed_rule, strehl, through_focus,
};
pub use psf::{Psf, psf};
pub use wavefront::{PupilSampling, Wavefront};
pub use zernike::{ZernikeFit, fit as zernike_fit};

use super::{Analyzer, object_point};
use crate::optics::Lens;
use crate::optics::aim::ObjectPoint;
use crate::optics::trace::TraceOptions;

/// What to compute for each field.
#[derive(Clone, Debug, PartialEq)]
pub struct QualitySpec {
    /// Object plane distance in front of the first vertex, mm (None: at
    /// infinity).
    pub object_distance_mm: Option<f64>,
    /// The image plane, z in the lens frame, mm.
    pub image_z_mm: f64,
    /// MTF frequencies, lp/mm.
    pub frequencies_lpmm: Vec<f64>,
    /// The real stop's radius the pupil is filled to, mm (see
    /// [`pupil_stop_radius`]).
    pub stop_radius_mm: f64,
    /// Pupil sampling.
    pub sampling: PupilSampling,
    /// How the MTF's integral is sampled: refined until stable ([`mtf`]),
    /// or the sampling's own rule ([`mtf_fixed_rule`], for interactive
    /// views that must not wait on a strongly aberrated field).
    pub mtf_rule: MtfRule,
}

/// See [`QualitySpec::mtf_rule`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MtfRule {
    /// Refined until no value moves by more than [`otf::MTF_STABLE_TO`].
    Converged,
    /// `PupilSampling::mtf_nodes` across, no refinement.
    Fixed,
}

/// Where the pupil's stop radius comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopRadiusSource {
    /// The stop's clear semi-aperture (the lens gives the stop's size).
    StopSemiAperture,
    /// The height at the stop of the real on-axis ray entering at half the
    /// entrance-pupil diameter the lens file defines its aperture by, so
    /// the on-axis beam is exactly that pupil (Zemax's sizing).
    EntrancePupilRay,
}

impl StopRadiusSource {
    /// For reports.
    #[must_use]
    pub fn describe(self) -> &'static str {
        match self {
            Self::StopSemiAperture => "the stop's clear semi-aperture",
            Self::EntrancePupilRay => {
                "height at the stop of the real on-axis ray at half the file's entrance-pupil diameter"
            }
        }
    }
}

/// The real stop's radius that the pupil is filled to: the stop's
/// semi-aperture, or, for a lens whose aperture is defined by its entrance
/// pupil (and whose stop was not resized since), the stop height of the
/// real axial ray at EPD / 2.
pub fn pupil_stop_radius(lens: &Lens, analyzer: &Analyzer) -> Result<(f64, StopRadiusSource), String> {
    let stop = analyzer.model.stop;
    let semi = analyzer.system.surface_semi_aperture_mm(stop);
    let Some(pupil) = lens.current_entrance_pupil() else {
        return Ok((semi, StopRadiusSource::StopSemiAperture));
    };
    let ray = analyzer.aimer().ray_through(
        ObjectPoint::AtInfinity { field_rad: 0.0 },
        glam::DVec2::new(0.0, 0.5 * pupil.diameter_mm),
    );
    let before = analyzer
        .system
        .trace_range(ray, TraceOptions::GEOMETRIC, 0, stop)
        .ray()
        .ok_or("the real marginal ray at the entrance pupil's rim is blocked before the stop")?;
    let hit = analyzer
        .system
        .point_on_surface(stop, before)
        .ok_or("the real marginal ray at the entrance pupil's rim misses the stop")?;
    Ok((hit.y.abs(), StopRadiusSource::EntrancePupilRay))
}

/// Everything computed for one field; each part on its own, so one that
/// fails does not hide the others.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldQuality {
    /// Field angle, degrees.
    pub field_deg: f64,
    /// Tangential and sagittal foci.
    pub foci: Result<FieldFoci, String>,
    /// The wavefront map with its RMS and PV.
    pub wavefront: Result<Wavefront, String>,
    /// The Strehl ratio (needs the wavefront).
    pub strehl: Result<f64, String>,
    /// The MTF at the spec's frequencies (needs the wavefront).
    pub mtf: Result<Mtf, String>,
}

impl FieldQuality {
    /// Strehl ratio of at least 0.8 (Maréchal's criterion).
    #[must_use]
    pub fn diffraction_limited(&self) -> Option<bool> {
        self.strehl.as_ref().ok().map(|&s| s >= 0.8)
    }
}

/// The image quality of field `field_rad` for `spec`.
#[must_use]
pub fn field_quality(analyzer: &Analyzer, field_rad: f64, spec: &QualitySpec) -> FieldQuality {
    if !crate::optics::aim::in_front(field_rad) {
        let reason = format!(
            "a field of {:.4} deg is not in front of the lens",
            field_rad.to_degrees()
        );
        return FieldQuality {
            field_deg: field_rad.to_degrees(),
            foci: Err(reason.clone()),
            wavefront: Err(reason.clone()),
            strehl: Err(reason.clone()),
            mtf: Err(reason),
        };
    }
    let object = object_point(analyzer, field_rad, spec.object_distance_mm);
    let foci = field_foci(analyzer, object, spec.image_z_mm);
    let wavefront = Wavefront::compute(analyzer, object, spec.image_z_mm, spec.stop_radius_mm, spec.sampling);
    let needs = |what: &str| match &wavefront {
        Ok(_) => format!("the {what} could not be integrated over the pupil"),
        Err(e) => format!("no wavefront: {e}"),
    };
    let strehl = wavefront.as_ref().map(strehl).map_err(|_| needs("PSF"));
    let mtf = match &wavefront {
        Ok(w) => match spec.mtf_rule {
            MtfRule::Converged => mtf(w, &spec.frequencies_lpmm),
            MtfRule::Fixed => mtf_fixed_rule(w, &spec.frequencies_lpmm),
        }
        .ok_or_else(|| needs("MTF")),
        Err(_) => Err(needs("MTF")),
    };
    FieldQuality {
        field_deg: field_rad.to_degrees(),
        foci,
        wavefront,
        strehl,
        mtf,
    }
}
