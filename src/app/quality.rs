//! The image-quality set the viewer shows, computed on the analysis
//! worker for the focused object plane on the focused film (what the render
//! shows): per field of the fans (axis, 0.7 and 1.0 of the full field) the
//! MTF curves with the diffraction limit, the PSF, the wavefront with its
//! Zernike fit, and the MTF through focus; the tangential and sagittal
//! field curves; the MTF at 10, 30 and 50 lp/mm against field; and the
//! chromatic focal shift. Every number comes from `optics`.

use rayon::prelude::*;

use crate::optics::Lens;
use crate::optics::analysis::quality::{
    FieldFoci, FieldQuality, MtfRule, Psf, PupilSampling, QualitySpec, ZernikeFit, fft_resolves, field_foci,
    field_quality, mtf_fft, psf, pupil_stop_radius, through_focus, zernike_fit,
};
use crate::optics::analysis::{Analyzer, chromatic_focal_shift, object_point};

/// Frequencies of the MTF-against-field curves, lp/mm.
pub const FIELD_FREQUENCIES_LPMM: [f64; 3] = [10.0, 30.0, 50.0];
/// The through-focus MTF's frequency, lp/mm.
pub const THROUGH_FOCUS_LPMM: f64 = 30.0;
/// Points on the MTF curves, zero to the largest cut-off.
const MTF_POINTS: usize = 32;
/// Fields of the field curves and of the MTF against field.
const FIELD_STEPS: usize = 12;
const MTF_FIELD_STEPS: usize = 4;
/// The MTF curves' top frequency, lp/mm, when the cut-off is higher.
const MTF_TOP_LPMM: f64 = 250.0;
/// PSF window, pixels a side: at least this, and wide enough for the spot.
const PSF_MIN_SIZE: usize = 63;

/// One field's image quality with its plots' data.
#[derive(Clone, Debug)]
pub struct FieldPlots {
    /// Wavefront, Strehl, MTF (curves to the cut-off).
    pub quality: FieldQuality,
    /// The PSF window.
    pub psf: Result<Psf, String>,
    /// True when the geometric spot is wider than the FFT's field at this
    /// sampling, so the PSF shown is aliased (the numbers of the MTF and
    /// Strehl tabs are not).
    pub psf_aliased: bool,
    /// The wavefront's phase slope (waves a pupil radius, tilt removed)
    /// when the FFT's grid does not resolve it, so the MTF curves shown
    /// are approximate (`quality` integrates such fields directly).
    pub mtf_unresolved_slope: Option<f64>,
    /// The Zernike fit of the wavefront.
    pub zernike: Result<ZernikeFit, String>,
    /// (shift mm, T, S) at [`THROUGH_FOCUS_LPMM`].
    pub through_focus: Result<Vec<[f64; 3]>, String>,
}

/// The Coddington foci at one field angle (the reason where they could
/// not be had).
#[derive(Clone, Debug)]
pub struct FociAtField {
    /// The field, degrees.
    pub field_deg: f64,
    /// The foci.
    pub foci: Result<FieldFoci, String>,
}

/// The MTF at one field angle.
#[derive(Clone, Debug)]
pub struct MtfAtField {
    /// The field, degrees.
    pub field_deg: f64,
    /// Tangential and sagittal MTF at each of [`FIELD_FREQUENCIES_LPMM`].
    pub tangential_sagittal: Vec<[f64; 2]>,
}

/// The whole set.
#[derive(Clone, Debug)]
pub struct ViewerQuality {
    /// The three fields.
    pub fields: Vec<FieldPlots>,
    /// The foci from the axis to the full field.
    pub field_curves: Vec<FociAtField>,
    /// The MTF from the axis to the full field.
    pub mtf_against_field: Vec<MtfAtField>,
    /// (wavelength um, focal shift mm) over 0.40-0.70 um, against the
    /// design wavelength.
    pub chromatic_shift: Vec<[f64; 2]>,
    /// The stop radius the pupil is filled to, mm.
    pub stop_radius_mm: f64,
}

/// Computes the set for fields `fields_rad` (the fans'), the full field
/// `half_rad`, the object `object_distance_mm` in front (None: infinity)
/// and the image plane at z = `image_z_mm`.
pub fn compute(
    lens: &Lens,
    an: &Analyzer,
    fields_rad: &[f64; 3],
    half_rad: f64,
    object_distance_mm: Option<f64>,
    image_z_mm: f64,
) -> Result<ViewerQuality, String> {
    let (stop_radius_mm, _) = pupil_stop_radius(lens, an)?;
    let mut spec = QualitySpec {
        object_distance_mm,
        image_z_mm,
        frequencies_lpmm: Vec::new(),
        stop_radius_mm,
        sampling: PupilSampling::INTERACTIVE,
        // The viewer follows edits: its curves are the FFT's, and its
        // few direct integrals (MTF against field) keep the coarse rule;
        // a note says where that does not resolve the phase.
        mtf_rule: MtfRule::Fixed,
    };
    // The curves run to the cut-off (about 1 / (λ N)) or to 250 lp/mm,
    // what photographs are judged by, whichever is lower.
    let cutoff = 1.0 / (an.system.wavelength_um() * 1e-3 * an.first.f_number.max(0.1));
    let top = cutoff.min(MTF_TOP_LPMM);
    spec.frequencies_lpmm = (0..=MTF_POINTS).map(|i| top * i as f64 / MTF_POINTS as f64).collect();
    // Through focus over a common range: four diffraction depths of focus
    // (4 λ N²) or half again the farthest field focus, the larger.
    let foci: Vec<f64> = fields_rad
        .iter()
        .filter_map(|&f| field_foci(an, object_point(an, f, object_distance_mm), image_z_mm).ok())
        .flat_map(|f| [f.tangential_mm.abs(), f.sagittal_mm.abs()])
        .collect();
    let n = an.first.f_number.max(0.1);
    let range = (4.0 * an.system.wavelength_um() * 1e-3 * n * n).max(1.5 * foci.iter().copied().fold(0.0, f64::max));
    let shifts: Vec<f64> = (-12..=12).map(|i| range * f64::from(i) / 12.0).collect();
    let fields = fields_rad
        .par_iter()
        .map(|&f| field_plots(an, f, &spec, &shifts))
        .collect();
    let field_curves = (0..=FIELD_STEPS)
        .into_par_iter()
        .map(|i| {
            let f = half_rad * i as f64 / FIELD_STEPS as f64;
            FociAtField {
                field_deg: f.to_degrees(),
                foci: field_foci(an, object_point(an, f, object_distance_mm), image_z_mm),
            }
        })
        .collect();
    let coarse = QualitySpec {
        sampling: PupilSampling {
            grid: 24,
            rim_points: 48,
            mtf_nodes: 24,
        },
        frequencies_lpmm: FIELD_FREQUENCIES_LPMM.to_vec(),
        ..spec.clone()
    };
    let mtf_against_field = (0..=MTF_FIELD_STEPS)
        .into_par_iter()
        .filter_map(|i| {
            let f = half_rad * i as f64 / MTF_FIELD_STEPS as f64;
            let q = field_quality(an, f, &coarse);
            let m = q.mtf.ok()?;
            Some(MtfAtField {
                field_deg: f.to_degrees(),
                tangential_sagittal: m.tangential.iter().zip(&m.sagittal).map(|(t, s)| [*t, *s]).collect(),
            })
        })
        .collect();
    let wavelengths: Vec<f64> = (0..=30).map(|i| 0.40 + 0.01 * f64::from(i)).collect();
    Ok(ViewerQuality {
        fields,
        field_curves,
        mtf_against_field,
        chromatic_shift: chromatic_focal_shift(lens, lens.design_wavelength_um, &wavelengths),
        stop_radius_mm,
    })
}

fn field_plots(an: &Analyzer, field_rad: f64, spec: &QualitySpec, shifts: &[f64]) -> FieldPlots {
    // The curves by FFT (every frequency at once); the direct integral
    // serves the few frequencies of the through-focus curve.
    let mut quality = field_quality(
        an,
        field_rad,
        &QualitySpec {
            frequencies_lpmm: Vec::new(),
            ..spec.clone()
        },
    );
    if let Ok(w) = &quality.wavefront {
        quality.mtf = Ok(mtf_fft(w, &spec.frequencies_lpmm));
    }
    let aliased = quality.wavefront.as_ref().is_ok_and(|w| psf_window(w).1);
    let unresolved = quality
        .wavefront
        .as_ref()
        .ok()
        .filter(|w| !fft_resolves(w))
        .map(|w| w.phase_slope_waves);
    let (psf, zernike, through) = match &quality.wavefront {
        Ok(w) => (
            Ok(psf(w, psf_window(w).0)),
            zernike_fit(w).ok_or_else(|| "too few pupil points for a 37-term fit".to_owned()),
            // One low frequency: a coarser integration rule holds.
            through_focus(&w.clone().with_mtf_nodes(24), THROUGH_FOCUS_LPMM, shifts)
                .ok_or_else(|| "the refocused pupil could not be integrated".to_owned()),
        ),
        Err(e) => (Err(e.clone()), Err(e.clone()), Err(e.clone())),
    };
    FieldPlots {
        quality,
        psf,
        psf_aliased: aliased,
        mtf_unresolved_slope: unresolved,
        zernike,
        through_focus: through,
    }
}

/// A PSF window wide enough for the geometric spot (five RMS radii a side)
/// and for three Airy rings, in FFT pixels; true when that is wider than
/// the FFT's whole field.
fn psf_window(w: &crate::optics::analysis::quality::Wavefront) -> (usize, bool) {
    let n = w.grid;
    let offsets: Vec<f64> = (0..n * n)
        .filter_map(|i| w.image_ray(i % n, i / n))
        .map(|r| r.offset_mm.length_squared())
        .collect();
    let rms_mm = (offsets.iter().sum::<f64>() / offsets.len().max(1) as f64).sqrt();
    // One FFT pixel is 2 / (M h f_c) mm with M = 4N (see optics::psf).
    let pixel_mm = 2.0 / (4.0 * n as f64 * w.spacing() * w.cutoff_lpmm[0].max(1.0));
    let size = (10.0 * rms_mm / pixel_mm).ceil() as usize;
    (size.clamp(PSF_MIN_SIZE, 4 * n - 1), size > 4 * n - 1)
}
