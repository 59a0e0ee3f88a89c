//! The ghost part of the `analyze` report (`analyze --ghosts`): every
//! two-bounce ghost for a bright point source, strongest first. Surfaces
//! are numbered from 1 as in the lens table.

use serde::Serialize;

use crate::optics::analysis::Analyzer;
use crate::optics::ghost::{Coating, Ghost, GhostOptions, coatings_where, ghost_analysis, ghost_pairs, is_air_face};

/// Real rays across the beam unless asked otherwise.
pub const DEFAULT_GHOST_RAYS: usize = 48;

/// Which surfaces carry the single-layer MgF2 coating.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum Coated {
    /// Every surface is bare glass.
    #[default]
    None,
    /// Every glass-air surface is coated (cemented faces stay bare).
    AllAirFaces,
    /// These surfaces (1-based).
    Surfaces(Vec<usize>),
}

/// What the ghost analysis is asked for.
#[derive(Clone, Debug, PartialEq)]
pub struct GhostRequest {
    /// Field of the point source, degrees.
    pub field_deg: f64,
    /// Coated surfaces.
    pub coated: Coated,
    /// Real rays across the entrance beam.
    pub rays_across: usize,
}

impl Default for GhostRequest {
    fn default() -> Self {
        Self {
            field_deg: 0.0,
            coated: Coated::None,
            rays_across: DEFAULT_GHOST_RAYS,
        }
    }
}

/// One ghost in the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GhostRow {
    /// The surfaces it reflects at, first the later one, then the earlier
    /// (1-based).
    pub surfaces: [usize; 2],
    /// Paraxial ghost focus relative to the film, mm (positive: behind
    /// it); null when the ghost leaves collimated.
    pub paraxial_focus_from_film_mm: Option<f64>,
    /// Why `paraxial_focus_from_film_mm` is null.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub paraxial_focus_reason: Option<&'static str>,
    /// Paraxial disk radius on the film, mm.
    pub paraxial_spot_radius_mm: f64,
    /// Paraxial height of the ghost's centre on the film, mm.
    pub paraxial_center_height_mm: f64,
    /// Product of the two reflectances at normal incidence.
    pub reflectance_product: f64,
    /// Paraxial estimate of the irradiance ratio.
    pub paraxial_irradiance_ratio: f64,
    /// Real rays that reach the film along this path; null when too few.
    pub rays: Option<usize>,
    /// Ghost power over the direct image's (real rays).
    pub energy_fraction: Option<f64>,
    /// Ghost centroid on the film, mm.
    pub centroid_x_mm: Option<f64>,
    /// Ghost centroid on the film, mm.
    pub centroid_y_mm: Option<f64>,
    /// RMS radius about the centroid, mm.
    pub rms_radius_mm: Option<f64>,
    /// Mean ghost irradiance over the source's image irradiance with that
    /// image spread over the circle of confusion (real rays).
    pub irradiance_ratio: Option<f64>,
    /// Why the real-ray values are null.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub real_reason: Option<&'static str>,
}

/// The ghost analysis in the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GhostReport {
    /// Field of the point source, degrees.
    pub field_deg: f64,
    /// The surfaces with the MgF2 layer (1-based).
    pub coated_surfaces: Vec<usize>,
    /// Circle of confusion the direct image is taken to fill, mm.
    pub coc_mm: f64,
    /// Real rays traced over the entrance beam; null when there was no
    /// analysis.
    pub rays_traced: Option<usize>,
    /// Of them, rays forming the direct image.
    pub direct_rays: Option<usize>,
    /// Smallest disk radius a ghost is given (diffraction), mm.
    pub diffraction_radius_mm: Option<f64>,
    /// Every ghost, strongest first.
    pub ghosts: Vec<GhostRow>,
    /// Why there are no ghosts, when there was no analysis.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// Runs the ghost analysis with the film at `film_z_mm` (lens frame).
#[must_use]
pub fn ghost_report(
    analyzer: &Analyzer,
    request: &GhostRequest,
    object_distance_mm: Option<f64>,
    film_z_mm: f64,
    coc_mm: f64,
) -> GhostReport {
    let coatings = coatings(analyzer, &request.coated);
    let coated_surfaces = coatings
        .iter()
        .enumerate()
        .filter(|(_, c)| **c != Coating::Uncoated)
        .map(|(k, _)| k + 1)
        .collect();
    let options = GhostOptions {
        field_rad: request.field_deg.to_radians(),
        object_distance_mm,
        film_z_mm,
        coatings,
        rays_across: request.rays_across,
        coc_mm,
    };
    let mut report = GhostReport {
        field_deg: request.field_deg,
        coated_surfaces,
        coc_mm,
        rays_traced: None,
        direct_rays: None,
        diffraction_radius_mm: None,
        ghosts: Vec::new(),
        reason: None,
    };
    match ghost_analysis(analyzer, &options) {
        Ok(a) => {
            report.rays_traced = Some(a.rays_traced);
            report.direct_rays = Some(a.direct_rays);
            report.diffraction_radius_mm = Some(a.diffraction_radius_mm);
            report.ghosts = a.ghosts.iter().map(row).collect();
        }
        Err(e) => report.reason = Some(e.to_string()),
    }
    report
}

/// The finish of every surface (0-based) for `coated`; numbers that name
/// no surface are ignored here (the CLI checks them first).
#[must_use]
pub fn coatings(analyzer: &Analyzer, coated: &Coated) -> Vec<Coating> {
    coatings_where(analyzer, |k| match coated {
        Coated::None => false,
        Coated::AllAirFaces => is_air_face(analyzer, k),
        Coated::Surfaces(list) => list.contains(&(k + 1)),
    })
}

/// How many ghosts the lens has (pairs of reflecting surfaces).
#[must_use]
pub fn ghost_count(analyzer: &Analyzer) -> usize {
    ghost_pairs(analyzer).count()
}

fn row(g: &Ghost) -> GhostRow {
    let real = g.real.as_ref().ok();
    GhostRow {
        surfaces: [g.later_surface + 1, g.earlier_surface + 1],
        paraxial_focus_from_film_mm: g.paraxial.focus_from_film_mm,
        paraxial_focus_reason: g
            .paraxial
            .focus_from_film_mm
            .is_none()
            .then_some("the ghost leaves the lens collimated (focus at infinity)"),
        paraxial_spot_radius_mm: g.paraxial.spot_radius_mm,
        paraxial_center_height_mm: g.paraxial.center_height_mm,
        reflectance_product: g.paraxial.reflectance_product,
        paraxial_irradiance_ratio: g.paraxial.irradiance_ratio,
        rays: real.map(|r| r.rays),
        energy_fraction: real.map(|r| r.energy_fraction),
        centroid_x_mm: real.map(|r| r.centroid_mm.x),
        centroid_y_mm: real.map(|r| r.centroid_mm.y),
        rms_radius_mm: real.map(|r| r.rms_radius_mm),
        irradiance_ratio: real.map(|r| r.irradiance_ratio),
        real_reason: g.real.err(),
    }
}
