//! Real rays along a ghost path: exact intersections, reflections and
//! refractions, clipped by every clear aperture and the stop on every
//! crossing, each step weighted by its reflectance R or transmittance
//! 1 - R (with the surface's coating).

use glam::{DVec2, DVec3};

use super::Step;
use super::coating::{Coating, reflectance};
use crate::optics::trace::{Ray, TraceSystem};

/// Follows rays along folded paths to the film.
#[derive(Clone, Copy, Debug)]
pub struct Follower<'a> {
    /// The lens at the analysis wavelength.
    pub system: &'a TraceSystem,
    /// Finish per surface (0-based; missing entries are bare).
    pub coatings: &'a [Coating],
    /// Wavelength, um.
    pub wavelength_um: f64,
    /// The film plane, lens frame, mm.
    pub film_z_mm: f64,
}

/// Where a ray lands on the film and the share of its power that gets
/// there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Landing {
    /// Film point, mm.
    pub film_mm: DVec2,
    /// Product of the R and T of every step.
    pub weight: f64,
}

impl Follower<'_> {
    /// The finish of surface `k`.
    fn coating(&self, k: usize) -> Coating {
        self.coatings.get(k).copied().unwrap_or(Coating::Uncoated)
    }

    /// Follows `ray` along `steps`, then to the film; None when an aperture
    /// blocks it, it misses a surface, or it never reaches the film. With
    /// `path`, every hit point (and the film point) is pushed to it.
    pub fn follow(&self, ray: Ray, steps: &[Step], mut path: Option<&mut Vec<DVec3>>) -> Option<Landing> {
        let mut current = ray;
        let mut weight = 1.0;
        for step in steps {
            let hit = self
                .system
                .interact(current, step.surface, step.forward, step.reflect, true)
                .ok()?;
            let r = reflectance(
                self.coating(step.surface),
                hit.cos_i,
                hit.n_incident,
                hit.n_other,
                self.wavelength_um,
            );
            weight *= if step.reflect { r } else { 1.0 - r };
            current = hit.ray;
            if let Some(p) = path.as_deref_mut() {
                p.push(current.origin);
            }
        }
        if current.direction.z <= 0.0 {
            return None;
        }
        let t = (self.film_z_mm - current.origin.z) / current.direction.z;
        let on_film = current.origin + current.direction * t;
        if let Some(p) = path {
            p.push(on_film);
        }
        Some(Landing {
            film_mm: on_film.truncate(),
            weight,
        })
    }
}

/// Power-weighted moments of the rays that land, for a spot's centroid and
/// RMS radius.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Moments {
    /// Rays that landed.
    pub rays: usize,
    /// Sum of weights.
    pub power: f64,
    sum: DVec2,
    sum_r2: f64,
}

impl Moments {
    /// Adds a landing.
    pub fn add(&mut self, landing: Landing) {
        self.rays += 1;
        self.power += landing.weight;
        self.sum += landing.film_mm * landing.weight;
        self.sum_r2 += landing.film_mm.length_squared() * landing.weight;
    }

    /// Power-weighted centroid, mm (None without power).
    #[must_use]
    pub fn centroid_mm(&self) -> Option<DVec2> {
        (self.power > 0.0).then(|| self.sum / self.power)
    }

    /// Power-weighted RMS distance from the centroid, mm.
    #[must_use]
    pub fn rms_radius_mm(&self) -> Option<f64> {
        let c = self.centroid_mm()?;
        Some((self.sum_r2 / self.power - c.length_squared()).max(0.0).sqrt())
    }
}

/// Points of the first vertex plane on a square grid of `across` cells
/// over a disk of `radius_mm`, at the cell centres inside it: equal areas,
/// so equal shares of a uniform beam.
#[must_use]
pub fn entry_grid(radius_mm: f64, across: usize) -> Vec<DVec2> {
    let n = across.max(2);
    let cell = 2.0 * radius_mm / n as f64;
    let mut points = Vec::with_capacity(n * n);
    for iy in 0..n {
        for ix in 0..n {
            let p = DVec2::new(
                -radius_mm + (ix as f64 + 0.5) * cell,
                -radius_mm + (iy as f64 + 0.5) * cell,
            );
            if p.length_squared() <= radius_mm * radius_mm {
                points.push(p);
            }
        }
    }
    points
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_fills_the_disk_with_equal_cells() {
        let g = entry_grid(10.0, 100);
        let cell_area = (20.0_f64 / 100.0).powi(2);
        let area = g.len() as f64 * cell_area;
        assert!((area - std::f64::consts::PI * 100.0).abs() < 0.01 * area, "{area}");
        assert!(g.iter().all(|p| p.length() <= 10.0));
    }

    #[test]
    fn moments_give_centroid_and_rms_radius() {
        let mut m = Moments::default();
        for p in [DVec2::new(1.0, 0.0), DVec2::new(3.0, 0.0)] {
            m.add(Landing {
                film_mm: p,
                weight: 0.5,
            });
        }
        assert_eq!(m.centroid_mm(), Some(DVec2::new(2.0, 0.0)));
        assert!((m.rms_radius_mm().unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(Moments::default().centroid_mm(), None);
    }
}
