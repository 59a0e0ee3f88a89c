//! The `quality` report: per field, the tangential and sagittal foci, the
//! wavefront's RMS and PV, the Strehl ratio and the MTF, and the lens's
//! longitudinal colour, as plain serialisable data. A value that could not
//! be computed is null with a `<key>_reason` beside it.

use crate::optics::analysis::fields::{FIELD_FRACTIONS, fields_deg};
use rayon::prelude::*;
use serde::Serialize;

use crate::optics::analysis::quality::otf::{MTF_STABLE_TO, MtfSampling};
use crate::optics::analysis::quality::{
    FieldQuality, MtfRule, PupilSampling, QualitySpec, field_quality, pupil_stop_radius,
};
use crate::optics::analysis::{self, Analyzer};
use crate::optics::aperture::{stop_down, working_lens};
use crate::optics::focus::focus_with;
use crate::optics::{Lens, LensError};

/// What to compute.
#[derive(Clone, Debug, PartialEq)]
pub struct QualityOptions {
    /// Wavelength, µm (None: the design wavelength).
    pub wavelength_um: Option<f64>,
    /// Field angles, degrees (None: 0, 0.5, 0.7 and 1.0 of the half field).
    pub fields_deg: Option<Vec<f64>>,
    /// MTF frequencies, lp/mm (None: 10-50 by 10, then 60, 80, 100, 120,
    /// 150, 200, ... up to a third of the on-axis cut-off).
    pub frequencies_lpmm: Option<Vec<f64>>,
    /// Focus distance, object plane to film, m (None: the object at
    /// infinity and the image plane at the paraxial focus).
    pub focus_distance_m: Option<f64>,
    /// Working f-number (None: the lens's own, else wide open).
    pub f_stop: Option<f64>,
    /// Pupil sampling.
    pub sampling: PupilSampling,
}

impl Default for QualityOptions {
    fn default() -> Self {
        Self {
            wavelength_um: None,
            fields_deg: None,
            frequencies_lpmm: None,
            focus_distance_m: None,
            f_stop: None,
            sampling: PupilSampling::FINE,
        }
    }
}

/// The MTF of one field.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MtfReport {
    /// lp/mm on the image plane.
    pub frequencies_lpmm: Vec<f64>,
    /// Frequencies along y (meridional).
    pub tangential: Vec<f64>,
    /// Frequencies along x.
    pub sagittal: Vec<f64>,
    /// The aberration-free MTF at the same cut-off, tangential.
    pub diffraction_limit_tangential: Vec<f64>,
    /// The same, sagittal.
    pub diffraction_limit_sagittal: Vec<f64>,
    /// Cut-off from the real marginal rays, tangential, lp/mm.
    pub cutoff_tangential_lpmm: f64,
    /// The same, sagittal.
    pub cutoff_sagittal_lpmm: f64,
    /// How the pupil was sampled for it.
    pub sampling: MtfSamplingReport,
}

/// How one field's MTF sampled the pupil (the direct integral's rule).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MtfSamplingReport {
    /// "direct" (Gauss-Legendre over the overlap at the exact shift) or
    /// "fft".
    pub method: &'static str,
    /// Gauss-Legendre nodes across the overlap in the final rule (null for
    /// an FFT).
    pub nodes_across: Option<usize>,
    /// FFT grid points across (null for the direct integral).
    pub fft_grid: Option<usize>,
    /// The wavefront's phase slope, tilt removed, waves per pupil radius,
    /// that the first rule was chosen from.
    pub phase_slope_waves: Option<f64>,
    /// The largest change of any value from the rule before the final one
    /// (half as many nodes fewer).
    pub last_change: Option<f64>,
    /// Whether that change is within `stable_to`.
    pub converged: Option<bool>,
    /// The change the rule is refined to.
    pub stable_to: Option<f64>,
}

impl From<MtfSampling> for MtfSamplingReport {
    fn from(s: MtfSampling) -> Self {
        match s {
            MtfSampling::Direct {
                nodes_across,
                phase_slope_waves,
                last_change,
                converged,
            } => Self {
                method: "direct",
                nodes_across: Some(nodes_across),
                fft_grid: None,
                phase_slope_waves: Some(phase_slope_waves),
                last_change,
                converged: Some(converged),
                stable_to: Some(MTF_STABLE_TO),
            },
            MtfSampling::Fft { grid } => Self {
                method: "fft",
                nodes_across: None,
                fft_grid: Some(grid),
                phase_slope_waves: None,
                last_change: None,
                converged: None,
                stable_to: None,
            },
        }
    }
}

/// One field of the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FieldReport {
    /// Field angle, degrees.
    pub field_deg: f64,
    /// Tangential focus, axial mm from the image plane (+ beyond it).
    pub tangential_focus_mm: Option<f64>,
    /// Sagittal focus, likewise.
    pub sagittal_focus_mm: Option<f64>,
    /// Why the foci are null.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub focus_reason: Option<String>,
    /// RMS wavefront error about the mean (piston removed), waves.
    pub wavefront_rms_waves: Option<f64>,
    /// Peak-to-valley wavefront error, waves.
    pub wavefront_pv_waves: Option<f64>,
    /// Why the wavefront numbers are null.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wavefront_reason: Option<String>,
    /// Strehl ratio.
    pub strehl: Option<f64>,
    /// Strehl >= 0.8 (null with the Strehl ratio).
    pub diffraction_limited: Option<bool>,
    /// Why the Strehl ratio is null.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub strehl_reason: Option<String>,
    /// The MTF.
    pub mtf: Option<MtfReport>,
    /// Why the MTF is null.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mtf_reason: Option<String>,
}

/// The whole report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct QualityReport {
    /// Lens name.
    pub name: String,
    /// Wavelength of every number, µm.
    pub wavelength_um: f64,
    /// Where the image plane is ("paraxial focus" or "focused film").
    pub image_plane: String,
    /// Object plane in front of the first vertex, mm; null at infinity.
    pub object_distance_mm: Option<f64>,
    /// Pupil grid points across the diameter.
    pub pupil_grid: usize,
    /// The real stop's radius the pupil is filled to, mm.
    pub stop_radius_mm: f64,
    /// Where that radius comes from.
    pub stop_radius_source: String,
    /// The fields.
    pub fields: Vec<FieldReport>,
    /// Paraxial BFL(F) - BFL(C), mm.
    pub longitudinal_color_mm: Option<f64>,
    /// Why `longitudinal_color_mm` is null.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub longitudinal_color_reason: Option<String>,
}

/// The default frequency list for an f-number: 10-50 lp/mm by 10, then 60,
/// 80, 100, 120, 150, 200, 250, ... up to 0.33 / (λ N).
#[must_use]
pub fn default_frequencies(wavelength_um: f64, f_number: f64) -> Vec<f64> {
    let top = 0.33 / (wavelength_um * 1e-3 * f_number);
    let mut f: Vec<f64> = [10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 80.0, 100.0, 120.0, 150.0].to_vec();
    let mut next = 200.0;
    while next <= top {
        f.push(next);
        next += 50.0;
    }
    f.retain(|&v| v <= top.max(10.0));
    f
}

impl FieldReport {
    fn from(q: &FieldQuality) -> Self {
        let (foci, focus_reason) = split(&q.foci);
        let (w, wavefront_reason) = split(&q.wavefront);
        let (strehl, strehl_reason) = split(&q.strehl);
        let (mtf, mtf_reason) = split(&q.mtf);
        Self {
            field_deg: q.field_deg,
            tangential_focus_mm: foci.map(|f| f.tangential_mm),
            sagittal_focus_mm: foci.map(|f| f.sagittal_mm),
            focus_reason,
            wavefront_rms_waves: w.map(|w| w.rms_waves),
            wavefront_pv_waves: w.map(|w| w.pv_waves),
            wavefront_reason,
            strehl: strehl.copied(),
            diffraction_limited: q.diffraction_limited(),
            strehl_reason,
            mtf: mtf.map(|m| MtfReport {
                frequencies_lpmm: m.frequencies_lpmm.clone(),
                tangential: m.tangential.clone(),
                sagittal: m.sagittal.clone(),
                diffraction_limit_tangential: m.diffraction_limit[0].clone(),
                diffraction_limit_sagittal: m.diffraction_limit[1].clone(),
                cutoff_tangential_lpmm: m.cutoff_lpmm[0],
                cutoff_sagittal_lpmm: m.cutoff_lpmm[1],
                sampling: m.sampling.into(),
            }),
            mtf_reason,
        }
    }
}

fn split<T>(r: &Result<T, String>) -> (Option<&T>, Option<String>) {
    match r {
        Ok(v) => (Some(v), None),
        Err(e) => (None, Some(e.clone())),
    }
}

/// Builds the report for `lens` (fields in parallel).
pub fn quality(lens: &Lens, options: &QualityOptions) -> Result<QualityReport, LensError> {
    let lens = &match options.f_stop {
        Some(n) => stop_down(lens, n)?,
        None => working_lens(lens)?,
    };
    let wavelength_um = options.wavelength_um.unwrap_or(lens.design_wavelength_um);
    let an = Analyzer::new(lens, wavelength_um)?;
    let (object_distance_mm, image_z_mm, image_plane) = match options.focus_distance_m {
        None => (None, an.paraxial_focus_z_mm(), "paraxial focus"),
        Some(d) => {
            let focus = focus_with(&an, Some(d))?;
            let z = an.system.last_vertex_z_mm() + focus.film_distance_mm;
            (focus.object_distance_mm, z, "focused film")
        }
    };
    let fields_deg = options
        .fields_deg
        .clone()
        .unwrap_or_else(|| fields_deg(&an, lens.film.half_diagonal_mm(), object_distance_mm, &FIELD_FRACTIONS));
    let (stop_radius_mm, source) = pupil_stop_radius(lens, &an).map_err(|reason| LensError::NotAnalysable {
        what: "the pupil's stop radius",
        reason,
    })?;
    let spec = QualitySpec {
        stop_radius_mm,
        object_distance_mm,
        image_z_mm,
        frequencies_lpmm: options
            .frequencies_lpmm
            .clone()
            .unwrap_or_else(|| default_frequencies(wavelength_um, an.first.f_number)),
        sampling: options.sampling,
        mtf_rule: MtfRule::Converged,
    };
    let fields: Vec<FieldReport> = fields_deg
        .par_iter()
        .map(|&f| FieldReport {
            // As asked, not through radians and back.
            field_deg: f,
            ..FieldReport::from(&field_quality(&an, f.to_radians(), &spec))
        })
        .collect();
    let longitudinal = analysis::longitudinal_color_mm(lens).map_err(|e| e.to_string());
    Ok(QualityReport {
        name: lens.name.clone(),
        wavelength_um,
        image_plane: image_plane.to_owned(),
        object_distance_mm,
        pupil_grid: options.sampling.grid,
        stop_radius_mm,
        stop_radius_source: source.describe().to_owned(),
        fields,
        longitudinal_color_mm: longitudinal.as_ref().ok().copied(),
        longitudinal_color_reason: longitudinal.err(),
    })
}
