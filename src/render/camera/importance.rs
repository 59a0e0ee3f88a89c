//! Pupil importance sampling: pupil points drawn with density following
//! the ray weight instead of uniformly over the exit-pupil bounds.
//!
//! The bounds' polygon is sampled through its area-preserving map from
//! the unit square (`PupilRegion::sample`), so a density over the square
//! is the same density over the polygon. For each entry of each band's
//! pupil table a 16 x 16 grid over the square is traced once per edit:
//! each node's ray weighs passed x T x cos^4 (the film ray's angle), each
//! cell the mean of its four nodes, mixed with a uniform share
//! ([`DEFENSIVE_SHARE`]) so no point that may pass has zero density. A
//! point is drawn by the marginal (over u.x) then the conditional (u.y)
//! distribution, which keeps the sampler's 2D stratification; between two
//! entries the u.x range is split between their distributions in
//! proportion to the distance, so the density is an exact mixture. The
//! camera divides the weight by that density: the estimate stays
//! unbiased, and fewer samples land where the bounds' margin or a second
//! aperture blocks them.

use glam::{DVec2, DVec3};

use crate::optics::fast_lens::{FastLens, Outcome32, Ray32};
use crate::optics::pupil::ExitPupil;
use crate::optics::trace::{Direction, TraceOptions};

/// Cells across each unit-square coordinate.
pub const CELLS: usize = 16;
const NODES: usize = CELLS + 1;
/// The share of samples spread uniformly over the bounds.
pub const DEFENSIVE_SHARE: f64 = 0.05;

/// A piecewise-constant density over the unit square.
#[derive(Clone, Debug, PartialEq)]
struct Density {
    /// Cumulative marginal over the u.x columns (ends at 1).
    marginal: [f64; CELLS],
    /// Per column, the cumulative conditional over its u.y cells.
    conditional: [[f64; CELLS]; CELLS],
    /// Per cell (column-major), its probability.
    mass: [f64; CELLS * CELLS],
}

impl Density {
    /// From cell weights (column-major), mixed with the uniform share.
    fn new(weights: &[f64; CELLS * CELLS]) -> Self {
        let total: f64 = weights.iter().sum();
        let mass: [f64; CELLS * CELLS] = std::array::from_fn(|c| {
            let uniform = 1.0 / (CELLS * CELLS) as f64;
            if total > 0.0 {
                (1.0 - DEFENSIVE_SHARE) * weights[c] / total + DEFENSIVE_SHARE * uniform
            } else {
                uniform
            }
        });
        let mut marginal = [0.0; CELLS];
        let mut conditional = [[0.0; CELLS]; CELLS];
        let mut running = 0.0;
        for j in 0..CELLS {
            let column: f64 = mass[j * CELLS..(j + 1) * CELLS].iter().sum();
            running += column;
            marginal[j] = running;
            let mut within = 0.0;
            for k in 0..CELLS {
                within += mass[j * CELLS + k] / column;
                conditional[j][k] = within;
            }
            conditional[j][CELLS - 1] = 1.0;
        }
        marginal[CELLS - 1] = 1.0;
        Self {
            marginal,
            conditional,
            mass,
        }
    }

    /// The point for `u` and its cell.
    fn sample(&self, u: DVec2) -> (DVec2, usize) {
        let (j, x) = invert(&self.marginal, u.x);
        let (k, y) = invert(&self.conditional[j], u.y);
        (
            DVec2::new((j as f64 + x) / CELLS as f64, (k as f64 + y) / CELLS as f64),
            j * CELLS + k,
        )
    }

    /// The density at the point of cell `cell` (per unit square area).
    fn at(&self, cell: usize) -> f64 {
        self.mass[cell] * (CELLS * CELLS) as f64
    }
}

/// The bin of cumulative `cdf` holding `u` and the position across it.
fn invert(cdf: &[f64; CELLS], u: f64) -> (usize, f64) {
    let u = u.clamp(0.0, 1.0);
    let i = cdf.partition_point(|&c| c < u).min(CELLS - 1);
    let lo = if i == 0 { 0.0 } else { cdf[i - 1] };
    let across = if cdf[i] > lo { (u - lo) / (cdf[i] - lo) } else { 0.5 };
    (i, across.clamp(0.0, 1.0 - 1e-12))
}

/// The densities of one band: one per entry of its pupil table.
#[derive(Clone, Debug, PartialEq)]
struct BandDensities {
    film_radii_mm: Vec<f64>,
    densities: Vec<Option<Density>>,
}

/// Importance densities for every band of a camera.
#[derive(Clone, Debug, PartialEq)]
pub struct PupilImportance {
    bands: Vec<BandDensities>,
    /// Rays traced to build it.
    pub rays_traced: usize,
}

impl PupilImportance {
    /// Traces the grids over each band's pupil table `pupils`, at the
    /// band's middle wavelength, through `round_lens` (the camera's lens
    /// with a round stop, as the bounds are).
    #[must_use]
    pub fn build(round_lens: &FastLens, pupils: &[ExitPupil], band_edges_um: &[f64], options: TraceOptions) -> Self {
        let mut rays_traced = 0;
        let bands = pupils
            .iter()
            .zip(band_edges_um.windows(2))
            .map(|(pupil, edges)| {
                let wavelength_um = 0.5 * (edges[0] + edges[1]);
                let densities = pupil
                    .film_radii_mm
                    .iter()
                    .zip(&pupil.regions)
                    .map(|(&r, region)| {
                        let region = region.as_ref()?;
                        rays_traced += NODES * NODES;
                        Some(density_at(round_lens, pupil, region, r, wavelength_um, options))
                    })
                    .collect();
                BandDensities {
                    film_radii_mm: pupil.film_radii_mm.clone(),
                    densities,
                }
            })
            .collect();
        Self { bands, rays_traced }
    }

    /// The unit-square point to map through the bounds for the film point
    /// at `film_radius_mm`, drawn from `u`, and its density per unit
    /// square area (1 where the table has no grid there: uniform).
    #[must_use]
    pub fn sample(&self, band: usize, film_radius_mm: f64, u: DVec2) -> (DVec2, f64) {
        let b = &self.bands[band.min(self.bands.len() - 1)];
        let i = b.film_radii_mm.partition_point(|&x| x <= film_radius_mm.max(0.0));
        let (lo, hi, t) = if i == 0 || i >= b.film_radii_mm.len() {
            let k = i.min(b.film_radii_mm.len() - 1);
            (k, k, 0.0)
        } else {
            let (r0, r1) = (b.film_radii_mm[i - 1], b.film_radii_mm[i]);
            (
                i - 1,
                i,
                if r1 > r0 {
                    (film_radius_mm - r0) / (r1 - r0)
                } else {
                    0.0
                },
            )
        };
        let parts = [(b.densities[lo].as_ref(), 1.0 - t), (b.densities[hi].as_ref(), t)];
        let live: f64 = parts.iter().filter(|p| p.0.is_some()).map(|p| p.1).sum();
        if live <= 0.0 {
            return (u, 1.0);
        }
        // Split u.x between the two entries' distributions.
        let (first, w0) = (parts[0].0, if parts[0].0.is_some() { parts[0].1 / live } else { 0.0 });
        let (density, ux) = match (first, parts[1].0) {
            (Some(d), _) if u.x < w0 => (d, u.x / w0),
            (_, Some(d)) => (d, ((u.x - w0) / (1.0 - w0)).clamp(0.0, 1.0)),
            (Some(d), None) => (d, u.x),
            (None, None) => return (u, 1.0),
        };
        let (point, cell) = density.sample(DVec2::new(ux, u.y));
        let pdf = parts
            .iter()
            .filter_map(|&(d, w)| d.map(|d| w / live * d.at(cell)))
            .sum::<f64>();
        (point, pdf)
    }
}

/// The density of one pupil-table entry: its region's unit-square grid
/// traced from the film point (r, 0).
fn density_at(
    lens: &FastLens,
    pupil: &ExitPupil,
    region: &crate::optics::pupil::PupilRegion,
    film_radius_mm: f64,
    wavelength_um: f64,
    options: TraceOptions,
) -> Density {
    let film = DVec3::new(film_radius_mm, 0.0, pupil.film_z_mm);
    let mut rays = Vec::with_capacity(NODES * NODES);
    let mut cosines = Vec::with_capacity(NODES * NODES);
    for j in 0..NODES {
        for k in 0..NODES {
            let u = (DVec2::new(j as f64, k as f64) / CELLS as f64).clamp(DVec2::splat(1e-6), DVec2::splat(1.0 - 1e-6));
            let p = region.sample(u);
            let d = (DVec3::new(p.x, p.y, pupil.plane_z_mm) - film).normalize();
            cosines.push(d.z);
            rays.push(Ray32 {
                origin: film.as_vec3(),
                direction: d.as_vec3(),
                wavelength_um: wavelength_um as f32,
            });
        }
    }
    let mut out = Vec::with_capacity(rays.len());
    lens.trace(&rays, Direction::FilmToObject, options, &mut out);
    let value: Vec<f64> = out
        .iter()
        .zip(&cosines)
        .map(|(o, c)| match o {
            Outcome32::Passed { transmittance, .. } => f64::from(*transmittance) * c.powi(4),
            _ => 0.0,
        })
        .collect();
    let node = |j: usize, k: usize| value[j * NODES + k];
    let weights: [f64; CELLS * CELLS] = std::array::from_fn(|c| {
        let (j, k) = (c / CELLS, c % CELLS);
        0.25 * (node(j, k) + node(j + 1, k) + node(j, k + 1) + node(j + 1, k + 1))
    });
    Density::new(&weights)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_density_integrates_to_one_and_sampling_follows_it() {
        let mut weights = [0.0; CELLS * CELLS];
        weights[3 * CELLS + 5] = 4.0;
        weights[10 * CELLS + 2] = 1.0;
        let d = Density::new(&weights);
        let total: f64 = (0..CELLS * CELLS).map(|c| d.at(c)).sum::<f64>() / (CELLS * CELLS) as f64;
        assert!((total - 1.0).abs() < 1e-12, "{total}");
        // A point in the heavy cell comes back in it, with its density.
        let (p, cell) = d.sample(DVec2::new(d.marginal[2] + 1e-9, 0.5));
        assert_eq!(cell / CELLS, 3);
        assert!((p.x * CELLS as f64).floor() as usize == 3);
        assert!(d.at(3 * CELLS + 5) > d.at(0) * 10.0);
    }
}
