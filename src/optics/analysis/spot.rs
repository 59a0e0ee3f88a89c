//! Spot diagrams: where rays from one object point land on the image plane,
//! with RMS (centroid reference) and geometric radii.
//!
//! The pupil is sampled on rings at Gauss-Legendre nodes in rho^2 with equal
//! weights in azimuth, so the RMS is an accurate integral over a uniformly
//! filled pupil with few rays.

use glam::{DVec2, DVec3};

use super::Analyzer;
use crate::optics::aim::ObjectPoint;
use crate::optics::quadrature::gauss_legendre_unit;
use crate::optics::trace::{Outcome, Ray, TraceOptions};

/// One landed ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpotPoint {
    /// Position on the image plane (x, y), mm.
    pub position_mm: DVec2,
    /// Quadrature weight (pupil area fraction).
    pub weight: f64,
}

/// A spot diagram.
#[derive(Clone, Debug, PartialEq)]
pub struct SpotDiagram {
    /// The rays that arrived.
    pub points: Vec<SpotPoint>,
    /// Weighted centroid, mm; None when no ray arrived.
    pub centroid_mm: Option<DVec2>,
    /// RMS radius about the centroid, mm; None when no ray arrived.
    pub rms_radius_mm: Option<f64>,
    /// Largest distance from the centroid, mm; None when no ray arrived.
    pub geometric_radius_mm: Option<f64>,
    /// Rays launched.
    pub launched: usize,
}

impl SpotDiagram {
    fn from_points(points: Vec<SpotPoint>, launched: usize) -> Self {
        let total: f64 = points.iter().map(|p| p.weight).sum();
        if total <= 0.0 {
            return Self {
                points,
                centroid_mm: None,
                rms_radius_mm: None,
                geometric_radius_mm: None,
                launched,
            };
        }
        let centroid_mm = points.iter().map(|p| p.position_mm * p.weight).sum::<DVec2>() / total;
        let ms = points
            .iter()
            .map(|p| p.weight * (p.position_mm - centroid_mm).length_squared())
            .sum::<f64>()
            / total;
        let geometric_radius_mm = points
            .iter()
            .map(|p| (p.position_mm - centroid_mm).length())
            .fold(0.0, f64::max);
        Self {
            points,
            centroid_mm: Some(centroid_mm),
            rms_radius_mm: Some(ms.sqrt()),
            geometric_radius_mm: Some(geometric_radius_mm),
            launched,
        }
    }

    /// Why the spot has no size: every launched ray was blocked (None when
    /// some arrived).
    #[must_use]
    pub fn missing_reason(&self) -> Option<String> {
        self.rms_radius_mm.is_none().then(|| {
            format!(
                "none of the {} rays launched through the pupil reaches the image plane (all vignetted)",
                self.launched
            )
        })
    }
}

/// Ring sample positions in the unit disc with their area weights.
fn pupil_rings(rings: usize, spokes: usize) -> impl Iterator<Item = (DVec2, f64)> {
    gauss_legendre_unit(rings).into_iter().flat_map(move |(s, w)| {
        let rho = s.sqrt();
        (0..spokes).map(move |k| {
            let phi = std::f64::consts::TAU * (k as f64 + 0.5) / spokes as f64;
            (DVec2::new(rho * phi.cos(), rho * phi.sin()), w / spokes as f64)
        })
    })
}

/// Spot diagram for a field at infinity, rays aimed at the real stop
/// (uniformly filled), on the plane z = `image_z_mm`.
#[must_use]
pub fn spot_diagram(
    analyzer: &Analyzer,
    field_rad: f64,
    image_z_mm: f64,
    rings: usize,
    options: TraceOptions,
) -> SpotDiagram {
    spot_diagram_of(
        analyzer,
        ObjectPoint::AtInfinity { field_rad },
        image_z_mm,
        rings,
        options,
    )
}

/// Spot diagram of any object point (see [`super::object_point`]), rays
/// aimed at the real stop (uniformly filled), on the plane z = `image_z_mm`.
#[must_use]
pub fn spot_diagram_of(
    analyzer: &Analyzer,
    object: ObjectPoint,
    image_z_mm: f64,
    rings: usize,
    options: TraceOptions,
) -> SpotDiagram {
    let aimer = analyzer.aimer();
    let stop_radius = analyzer.model.stop_semi_aperture_mm;
    let chief = aimer.aim_with_continuation(object, DVec2::ZERO);
    let spokes = 4 * rings.max(1);
    let mut launched = 0;
    let points = pupil_rings(rings, spokes)
        .filter_map(|(p, weight)| {
            launched += 1;
            let entry = aimer.aim(object, p * stop_radius, chief)?;
            land(analyzer, aimer.ray_through(object, entry), options, image_z_mm, weight)
        })
        .collect();
    SpotDiagram::from_points(points, launched)
}

/// The on-axis spot for an object at infinity with the paraxial entrance
/// pupil uniformly filled, no clipping, on the plane z = `image_z_mm`.
#[must_use]
pub fn on_axis_rms_spot(analyzer: &Analyzer, image_z_mm: f64, rings: usize) -> SpotDiagram {
    let epr = 0.5 * analyzer.first.entrance_pupil_diameter_mm;
    let start_z = -(analyzer.system.max_semi_aperture_mm() + 1.0);
    let spokes = 4 * rings.max(1);
    let mut launched = 0;
    let points = pupil_rings(rings, spokes)
        .filter_map(|(p, weight)| {
            launched += 1;
            let ray = Ray {
                origin: DVec3::new(p.x * epr, p.y * epr, start_z),
                direction: DVec3::Z,
            };
            land(analyzer, ray, TraceOptions::GEOMETRIC, image_z_mm, weight)
        })
        .collect();
    SpotDiagram::from_points(points, launched)
}

fn land(analyzer: &Analyzer, ray: Ray, options: TraceOptions, image_z_mm: f64, weight: f64) -> Option<SpotPoint> {
    match analyzer.system.trace(ray, options) {
        Outcome::Passed { ray, .. } => ray.at_z(image_z_mm).map(|p| SpotPoint {
            position_mm: DVec2::new(p.x, p.y),
            weight,
        }),
        Outcome::Blocked { .. } => None,
    }
}
