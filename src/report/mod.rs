//! The `analyze` report: first-order data, chief rays and distortion, the
//! on-axis spot, colour, Seidel sums and focus, as plain serialisable data.
//! The CLI prints it; tests compare it with reference numbers.

pub mod ghost;
pub mod optimize;
pub mod quality;
pub mod tolerance;

use crate::optics::analysis::fields::{CHIEF_RAY_FRACTIONS, fields_deg};
use serde::Serialize;

use crate::optics::analysis::{self, Analyzer, DistortionMapping, chief_ray, max_field_rad, on_axis_rms_spot};
use crate::optics::aperture::{stop_down, working_lens};
use crate::optics::dof;
use crate::optics::focus::focus_with;
use crate::optics::illumination::illumination_curve;
use crate::optics::seidel::SeidelSums;
use crate::optics::{Lens, LensError};

/// Pupil rings for the on-axis RMS spot (Gauss-Legendre in rho^2).
const SPOT_RINGS: usize = 32;

/// What to analyse.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AnalyzeOptions {
    /// Wavelength, um (None: the lens's design wavelength).
    pub wavelength_um: Option<f64>,
    /// Field angles for chief rays, degrees (None: 0.7 and 1.0 of the half
    /// field, plus a third at 0.3).
    pub fields_deg: Option<Vec<f64>>,
    /// Focus distance, object plane to film, m (None: the lens's own).
    pub focus_distance_m: Option<f64>,
    /// Working f-number (None: the lens's own, else wide open).
    pub f_stop: Option<f64>,
    /// Circle of confusion for the depth of field, mm (None: the film's
    /// diagonal / 1500).
    pub coc_mm: Option<f64>,
    /// The ghost analysis, when asked for (it traces every pair of
    /// surfaces, so it is not run by default).
    pub ghosts: Option<ghost::GhostRequest>,
}

/// One chief ray in the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChiefRayReport {
    /// Field angle, degrees.
    pub field_deg: f64,
    /// Real chief-ray height on the paraxial focal plane, mm.
    pub image_height_mm: f64,
    /// 100 (y - f tan θ) / (f tan θ).
    pub distortion_percent: f64,
    /// 100 (y - f θ) / (f θ), for fisheyes.
    pub ftheta_distortion_percent: f64,
}

/// Seidel sums in the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SeidelReport {
    /// Field the sums are for, degrees.
    pub field_deg: f64,
    /// S_I..S_V, mm.
    pub spherical: f64,
    /// S_II.
    pub coma: f64,
    /// S_III.
    pub astigmatism: f64,
    /// S_IV.
    pub petzval: f64,
    /// S_V.
    pub distortion: f64,
}

/// Focus data in the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FocusReport {
    /// Object plane to film, m; null for infinity.
    pub distance_m: Option<f64>,
    /// Object plane to first vertex, mm; null for infinity.
    pub object_distance_mm: Option<f64>,
    /// Last vertex to film (real-ray best focus), mm.
    pub film_distance_mm: f64,
    /// Last vertex to paraxial image, mm.
    pub paraxial_film_distance_mm: f64,
    /// Paraxial magnification.
    pub magnification: f64,
    /// Paraxial working f-number.
    pub working_f_number: f64,
}

/// Depth of field at the report's focus and aperture.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DepthOfFieldReport {
    /// The circle of confusion, mm.
    pub coc_mm: f64,
    /// Near limit, object plane to film, m.
    pub near_m: f64,
    /// Far limit, m; null: infinity (then `far_reason` says so).
    pub far_m: Option<f64>,
    /// Why `far_m` is null.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub far_reason: Option<&'static str>,
    /// Hyperfocal distance, object plane to film, m.
    pub hyperfocal_m: f64,
}

/// The angle of view over the film, degrees (real chief rays, infinity
/// focus).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AngleOfViewReport {
    /// Across the film's width; null with `reason` where no real chief
    /// ray off the axis reaches the image plane.
    pub horizontal_deg: Option<f64>,
    /// Across its height.
    pub vertical_deg: Option<f64>,
    /// Across its diagonal.
    pub diagonal_deg: Option<f64>,
    /// Why the three above are null.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// Across the diagonal for objects on the focused plane (focus
    /// breathing); null with `breathing_reason` where it cannot be found.
    pub diagonal_at_focus_deg: Option<f64>,
    /// 100 (diagonal at focus / at infinity - 1).
    pub breathing_percent: Option<f64>,
    /// Why the two above are null.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub breathing_reason: Option<String>,
}

/// One point of the relative-illumination curve.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IlluminationReport {
    /// Film radius, mm.
    pub image_height_mm: f64,
    /// Irradiance relative to the axis (pupil area, cos^4, Fresnel losses);
    /// null when no light reaches the axis.
    pub relative: Option<f64>,
    /// Why `relative` is null.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub relative_reason: Option<&'static str>,
    /// Share of the stop's beam that gets past every other aperture; null
    /// where no light gets through the stop.
    pub unvignetted_fraction: Option<f64>,
    /// Why `unvignetted_fraction` is null.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unvignetted_fraction_reason: Option<&'static str>,
}

/// The whole report. Lengths in mm along the axis, positive toward the film.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// Lens name.
    pub name: String,
    /// Wavelength of every number, um.
    pub wavelength_um: f64,
    /// Effective focal length in image space (Zemax's and optiland's sign: negative
    /// for a concave mirror alone).
    pub efl_mm: f64,
    /// Last vertex to rear focal point.
    pub bfl_mm: f64,
    /// First vertex to front focal point, signed.
    pub ffl_mm: f64,
    /// Entrance pupil from the first vertex.
    pub entrance_pupil_position_mm: f64,
    /// Entrance pupil diameter.
    pub entrance_pupil_diameter_mm: f64,
    /// Exit pupil from the last vertex.
    pub exit_pupil_position_mm: f64,
    /// Exit pupil diameter.
    pub exit_pupil_diameter_mm: f64,
    /// Front principal plane from the first vertex.
    pub front_principal_plane_mm: f64,
    /// Rear principal plane from the last vertex.
    pub rear_principal_plane_mm: f64,
    /// Front nodal point from the first vertex.
    pub front_nodal_point_mm: f64,
    /// Rear nodal point from the last vertex.
    pub rear_nodal_point_mm: f64,
    /// EFL / EPD, with the image-space EFL (negative for a concave mirror
    /// alone, as Zemax and optiland give it).
    pub f_number: f64,
    /// First to last vertex.
    pub lens_length_mm: f64,
    /// First vertex to paraxial focus.
    pub total_track_mm: f64,
    /// Petzval sum, 1/mm.
    pub petzval_sum_per_mm: f64,
    /// Half field that fills the film diagonal (or the widest real chief
    /// ray), degrees.
    pub half_field_deg: f64,
    /// Chief rays at the requested fields.
    pub chief_rays: Vec<ChiefRayReport>,
    /// On-axis RMS spot radius at the paraxial focus, um (paraxial entrance
    /// pupil uniformly filled, centroid reference, no clipping); null when
    /// no ray arrives.
    pub rms_spot_um_on_axis: Option<f64>,
    /// On-axis geometric (largest) spot radius there, um; likewise.
    pub geometric_spot_um_on_axis: Option<f64>,
    /// Why the two spot sizes are null.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spot_reason: Option<String>,
    /// Paraxial BFL(F) - BFL(C), mm; null (with the reason beside it) when
    /// the lens has no paraxial focus at F or C.
    pub longitudinal_color_mm: Option<f64>,
    /// Why `longitudinal_color_mm` is null.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub longitudinal_color_reason: Option<String>,
    /// Chief-ray height at F minus C at the half field, mm; null (with the
    /// reason) when a chief ray cannot be traced there.
    pub lateral_color_mm: Option<f64>,
    /// Why `lateral_color_mm` is null.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lateral_color_reason: Option<String>,
    /// Seidel sums at the half field; null (with the reason) for a lens
    /// whose sag has r^1 or r^3 terms.
    pub seidel: Option<SeidelReport>,
    /// Why `seidel` is null.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seidel_reason: Option<String>,
    /// Focus at the requested distance.
    pub focus: FocusReport,
    /// Relative illumination from the axis to the film corner, at the
    /// focused film, normalised to 1 on axis.
    pub relative_illumination: Vec<IlluminationReport>,
    /// Depth of field at the focus; null with `depth_of_field_reason`
    /// where there is none.
    pub depth_of_field: Option<DepthOfFieldReport>,
    /// Why `depth_of_field` is null.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub depth_of_field_reason: Option<String>,
    /// Angle of view over the lens's film.
    pub angle_of_view: AngleOfViewReport,
    /// Ghosts for a bright point source, when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ghosts: Option<ghost::GhostReport>,
}

/// Builds the report for `lens`.
pub fn analyze(lens: &Lens, options: &AnalyzeOptions) -> Result<Report, LensError> {
    let lens = &match options.f_stop {
        Some(n) => stop_down(lens, n)?,
        None => working_lens(lens)?,
    };
    let wavelength_um = options.wavelength_um.unwrap_or(lens.design_wavelength_um);
    let an = Analyzer::new(lens, wavelength_um)?;
    let fo = &an.first;
    let z_focus = an.paraxial_focus_z_mm();
    let half_field = max_field_rad(&an, lens.film.half_diagonal_mm());
    let fields_deg = options
        .fields_deg
        .clone()
        .unwrap_or_else(|| fields_deg(&an, lens.film.half_diagonal_mm(), None, &CHIEF_RAY_FRACTIONS));
    let chief_rays = fields_deg
        .iter()
        .map(|&field_deg| {
            let c = chief_ray(&an, field_deg.to_radians(), z_focus)?;
            Ok(ChiefRayReport {
                field_deg,
                image_height_mm: c.image_height_mm,
                distortion_percent: c.distortion_percent(fo.efl_mm, DistortionMapping::FTanTheta),
                ftheta_distortion_percent: c.distortion_percent(fo.efl_mm, DistortionMapping::FTheta),
            })
        })
        .collect::<Result<Vec<_>, LensError>>()?;
    let spot = on_axis_rms_spot(&an, z_focus, SPOT_RINGS);
    let longitudinal = analysis::longitudinal_color_mm(lens).map_err(|e| e.to_string());
    let lateral = analysis::lateral_color_mm(lens, &an, half_field).map_err(|e| e.to_string());
    let seidel = SeidelSums::compute(lens, &an.model, fo, half_field);
    let focus = focus_with(&an, options.focus_distance_m.or(lens.focus_distance_m))?;
    let relative_illumination = illumination(&an, focus.film_distance_mm, lens.film.half_diagonal_mm());
    let coc_mm = options
        .coc_mm
        .unwrap_or_else(|| dof::default_coc_mm(lens.film.width_mm, lens.film.height_mm));
    let dof = dof::depth_of_field(
        &dof::DofLens::from_first_order(fo),
        focus.focus_distance_m.unwrap_or(f64::INFINITY),
        coc_mm,
    );
    let aov = dof::angle_of_view(&an, lens.film.width_mm, lens.film.height_mm);
    let film_z_mm = an.system.last_vertex_z_mm() + focus.film_distance_mm;
    let breathing = dof::focus_breathing(
        &an,
        2.0 * lens.film.half_diagonal_mm(),
        focus.object_distance_mm,
        film_z_mm,
    );
    let ghosts = options
        .ghosts
        .as_ref()
        .map(|g| ghost::ghost_report(&an, g, focus.object_distance_mm, film_z_mm, coc_mm));
    Ok(Report {
        name: lens.name.clone(),
        wavelength_um,
        // Focal length and f-number as optical-design programs report them
        // (image space: negative for a concave mirror alone).
        efl_mm: fo.image_space_efl_mm,
        bfl_mm: fo.bfl_mm,
        ffl_mm: fo.ffl_mm,
        entrance_pupil_position_mm: fo.entrance_pupil_position_mm,
        entrance_pupil_diameter_mm: fo.entrance_pupil_diameter_mm,
        exit_pupil_position_mm: fo.exit_pupil_position_mm,
        exit_pupil_diameter_mm: fo.exit_pupil_diameter_mm,
        front_principal_plane_mm: fo.front_principal_plane_mm,
        rear_principal_plane_mm: fo.rear_principal_plane_mm,
        front_nodal_point_mm: fo.front_nodal_point_mm,
        rear_nodal_point_mm: fo.rear_nodal_point_mm,
        f_number: fo.image_space_efl_mm / fo.entrance_pupil_diameter_mm,
        lens_length_mm: fo.lens_length_mm,
        total_track_mm: fo.total_track_mm,
        petzval_sum_per_mm: fo.petzval_sum_per_mm,
        half_field_deg: half_field.to_degrees(),
        chief_rays,
        rms_spot_um_on_axis: spot.rms_radius_mm.map(|r| r * 1000.0),
        geometric_spot_um_on_axis: spot.geometric_radius_mm.map(|r| r * 1000.0),
        spot_reason: spot.missing_reason(),
        longitudinal_color_mm: longitudinal.as_ref().ok().copied(),
        longitudinal_color_reason: longitudinal.err(),
        lateral_color_mm: lateral.as_ref().ok().copied(),
        lateral_color_reason: lateral.err(),
        seidel: seidel.as_ref().ok().map(|seidel| SeidelReport {
            field_deg: half_field.to_degrees(),
            spherical: seidel.spherical,
            coma: seidel.coma,
            astigmatism: seidel.astigmatism,
            petzval: seidel.petzval,
            distortion: seidel.distortion,
        }),
        seidel_reason: seidel.as_ref().err().cloned(),
        focus: FocusReport {
            distance_m: focus.focus_distance_m,
            object_distance_mm: focus.object_distance_mm,
            film_distance_mm: focus.film_distance_mm,
            paraxial_film_distance_mm: focus.paraxial_film_distance_mm,
            magnification: focus.magnification,
            working_f_number: focus.working_f_number,
        },
        relative_illumination,
        depth_of_field: dof.as_ref().ok().map(|d| DepthOfFieldReport {
            coc_mm: d.coc_mm,
            near_m: d.near_m,
            far_m: d.far_m,
            far_reason: d
                .far_m
                .is_none()
                .then_some("infinity: everything beyond the near limit is sharp"),
            hyperfocal_m: d.hyperfocal_m,
        }),
        depth_of_field_reason: dof.err().map(|e| e.to_string()),
        angle_of_view: AngleOfViewReport {
            horizontal_deg: aov.as_ref().ok().map(|a| a.horizontal_deg),
            vertical_deg: aov.as_ref().ok().map(|a| a.vertical_deg),
            diagonal_deg: aov.as_ref().ok().map(|a| a.diagonal_deg),
            reason: aov.err(),
            diagonal_at_focus_deg: breathing.as_ref().ok().map(|b| b.diagonal_at_focus_deg),
            breathing_percent: breathing.as_ref().ok().map(|b| b.change_percent),
            breathing_reason: breathing.err().map(|e| e.to_string()),
        },
        ghosts,
    })
}

/// Steps of the illumination curve, axis to corner.
const ILLUMINATION_STEPS: usize = 12;
/// Integration grid per axis at each step.
const ILLUMINATION_GRID: usize = 24;

fn illumination(an: &Analyzer, film_distance_mm: f64, corner_mm: f64) -> Vec<IlluminationReport> {
    illumination_curve(an, film_distance_mm, corner_mm, ILLUMINATION_STEPS, ILLUMINATION_GRID)
        .into_iter()
        .map(|p| IlluminationReport {
            image_height_mm: p.image_height_mm,
            relative: p.relative,
            relative_reason: p.relative.is_none().then_some("no light reaches the axis"),
            unvignetted_fraction: p.unvignetted_fraction,
            unvignetted_fraction_reason: p
                .unvignetted_fraction
                .is_none()
                .then_some("no light gets through the stop at this height"),
        })
        .collect()
}
