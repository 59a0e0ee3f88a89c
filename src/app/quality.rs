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
    FieldFoci, FieldQuality, Psf, PupilSampling, QualitySpec, ZernikeFit, field_foci, field_quality, psf,
    pupil_stop_radius, through_focus, zernike_fit,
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
const MTF_FIELD_STEPS: usize = 6;
/// PSF window, pixels a side.
const PSF_SIZE: usize = 63;

/// One field's image quality with its plots' data.
#[derive(Clone, Debug)]
pub struct FieldPlots {
    /// Wavefront, Strehl, MTF (curves to the cut-off).
    pub quality: FieldQuality,
    /// The PSF window.
    pub psf: Result<Psf, String>,
    /// The Zernike fit of the wavefront.
    pub zernike: Result<ZernikeFit, String>,
    /// (shift mm, T, S) at [`THROUGH_FOCUS_LPMM`].
    pub through_focus: Result<Vec<[f64; 3]>, String>,
}

/// The whole set.
#[derive(Clone, Debug)]
pub struct ViewerQuality {
    /// The three fields.
    pub fields: Vec<FieldPlots>,
    /// (field deg, foci) from the axis to the full field.
    pub field_curves: Vec<(f64, Result<FieldFoci, String>)>,
    /// (field deg, T and S MTF at each of [`FIELD_FREQUENCIES_LPMM`]).
    pub mtf_against_field: Vec<(f64, Vec<[f64; 2]>)>,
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
    };
    // The curves run to the largest cut-off (the axis's, about 2 NA / λ).
    let top = 1.02 / (an.system.wavelength_um() * 1e-3 * an.first.f_number.max(0.1));
    spec.frequencies_lpmm = (0..=MTF_POINTS).map(|i| top * i as f64 / MTF_POINTS as f64).collect();
    let fields = fields_rad.par_iter().map(|&f| field_plots(an, f, &spec)).collect();
    let field_curves = (0..=FIELD_STEPS)
        .into_par_iter()
        .map(|i| {
            let f = half_rad * i as f64 / FIELD_STEPS as f64;
            (
                f.to_degrees(),
                field_foci(an, object_point(an, f, object_distance_mm), image_z_mm),
            )
        })
        .collect();
    let coarse = QualitySpec {
        sampling: PupilSampling {
            grid: 32,
            rim_points: 64,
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
            Some((
                f.to_degrees(),
                m.tangential.iter().zip(&m.sagittal).map(|(t, s)| [*t, *s]).collect(),
            ))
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

fn field_plots(an: &Analyzer, field_rad: f64, spec: &QualitySpec) -> FieldPlots {
    let quality = field_quality(an, field_rad, spec);
    let (psf, zernike, through) = match &quality.wavefront {
        Ok(w) => {
            // Through focus over ±4 λ N², four depths of focus.
            // The image-space f-number from the cut-off: f_c = 1 / (λ N).
            let n = 1.0 / (w.cutoff_lpmm[0].max(1.0) * w.wavelength_um * 1e-3);
            let depth = 4.0 * w.wavelength_um * 1e-3 * n * n;
            let shifts: Vec<f64> = (-20..=20).map(|i| depth * f64::from(i) / 20.0).collect();
            (
                Ok(psf(w, PSF_SIZE)),
                zernike_fit(w).ok_or_else(|| "too few pupil points for a 37-term fit".to_owned()),
                through_focus(w, THROUGH_FOCUS_LPMM, &shifts)
                    .ok_or_else(|| "the refocused pupil could not be integrated".to_owned()),
            )
        }
        Err(e) => (Err(e.clone()), Err(e.clone()), Err(e.clone())),
    };
    FieldPlots {
        quality,
        psf,
        zernike,
        through_focus: through,
    }
}
