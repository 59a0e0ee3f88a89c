//! The progressive spectral renderer: each pass adds samples per pixel
//! through the real lens; rows are rendered in parallel (rayon) and every
//! random number is a function of (seed, pixel, sample), so the image does
//! not depend on the thread count.
//!
//! Per sample: a film point jittered in the pixel (box filter), four hero
//! wavelengths, a pupil point; each wavelength is its own camera ray
//! through the lens (dispersion) unless dispersion is off, then one ray at
//! the design wavelength serves all four. The film gets
//! sum_j weight_j L(λ_j) cmf(λ_j) / (4 pdf(λ)).

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use super::camera::{CameraRay, CameraSample, LensCamera};
use super::film::{Film, LinearImage};
use super::integrator::{Integrator, PathSettings};
use super::pick::{DepthPicker, film_point_for_uv};
use super::sampling::{Pcg32, PixelSampler, SamplerKind, dims, hash};
use super::scene::Scene;
use super::spectrum::{WAVELENGTHS, Wavelengths, cie_xyz};

/// What a render is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings {
    /// Image width, pixels.
    pub width: usize,
    /// Image height, pixels.
    pub height: usize,
    /// Seed for every sample.
    pub seed: u32,
    /// Trace each wavelength through the lens with its own indices.
    pub dispersion: bool,
    /// Path length.
    pub path: PathSettings,
    /// The index of the first sample this render draws from the frame's
    /// deterministic sequence (0 for a whole frame): a render node given
    /// samples A..B starts at A, so parts of 0..N merge into the frame of
    /// N samples.
    pub first_sample: u32,
    /// Which sample points (film, pupil, wavelength).
    pub sampler: SamplerKind,
    /// Side n of the stratified sampler's n x n blocks (see
    /// [`crate::render::sampling::strata_side`]); other samplers ignore it.
    pub strata: u32,
}

impl RenderSettings {
    /// `width` pixels across, the height from the film's aspect ratio.
    #[must_use]
    pub fn for_film(width: usize, camera: &LensCamera) -> Self {
        let film = camera.film();
        let height = ((width as f64 * film.height_mm / film.width_mm).round() as usize).max(1);
        Self {
            width,
            height,
            seed: 1,
            dispersion: true,
            path: PathSettings::default(),
            first_sample: 0,
            sampler: SamplerKind::Sobol,
            strata: 4,
        }
    }
}

/// A progressive render of a scene through a lens camera.
#[derive(Clone, Debug)]
pub struct Renderer {
    camera: LensCamera,
    integrator: Integrator,
    settings: RenderSettings,
    film: Film,
}

impl Renderer {
    /// A renderer with an empty film.
    #[must_use]
    pub fn new(camera: LensCamera, scene: Scene, settings: RenderSettings) -> Self {
        let film = Film::new(settings.width, settings.height);
        Self {
            integrator: Integrator::new(scene, settings.path),
            camera,
            settings,
            film,
        }
    }

    /// The camera.
    #[must_use]
    pub fn camera(&self) -> &LensCamera {
        &self.camera
    }

    /// Samples per pixel so far.
    #[must_use]
    pub fn samples_per_pixel(&self) -> u32 {
        self.film.samples_per_pixel()
    }

    /// The current estimate.
    #[must_use]
    pub fn image(&self) -> LinearImage {
        self.film.image()
    }

    /// The film point (mm) for pixel (x, y) and a jitter in [0, 1)^2 (see
    /// [`film_point_for_uv`] for the orientation).
    #[must_use]
    pub fn film_point(&self, x: usize, y: usize, jitter: DVec2) -> DVec2 {
        let uv = DVec2::new(
            (x as f64 + jitter.x) / self.settings.width as f64,
            (y as f64 + jitter.y) / self.settings.height as f64,
        );
        film_point_for_uv(self.camera.film(), uv)
    }

    /// A depth picker over this render's camera and scene.
    #[must_use]
    pub fn depth_picker(&self) -> DepthPicker {
        DepthPicker::new(self.camera.clone(), self.integrator.scene.clone())
    }

    /// Adds `spp` samples per pixel.
    pub fn render_pass(&mut self, spp: u32) {
        self.render_pass_unless(spp, &|| false);
    }

    /// Adds `spp` samples per pixel unless `cancel` turns true while the
    /// rows are rendered (it is polled before each row, from the worker
    /// threads); a cancelled pass adds nothing and returns false. This is
    /// how an interactive render drops a pass that an edit made stale
    /// instead of finishing it.
    pub fn render_pass_unless(&mut self, spp: u32, cancel: &(dyn Fn() -> bool + Sync)) -> bool {
        let first = self.settings.first_sample + self.film.samples_per_pixel();
        let rows: Option<Vec<Vec<DVec3>>> = (0..self.settings.height)
            .into_par_iter()
            .map(|y| (!cancel()).then(|| self.render_row(y, first, spp)))
            .collect();
        match rows {
            Some(rows) => {
                self.film.add_pass(&rows, spp);
                true
            }
            None => false,
        }
    }

    /// One row's XYZ sums for samples first..first + spp.
    fn render_row(&self, y: usize, first: u32, spp: u32) -> Vec<DVec3> {
        let s = &self.settings;
        let sampler = PixelSampler {
            kind: s.sampler,
            seed: s.seed,
            strata: s.strata,
        };
        let design = self.camera.lens().design_wavelength_um;
        let per_sample = if s.dispersion { WAVELENGTHS } else { 1 };
        let mut requests = Vec::with_capacity(s.width * spp as usize * per_sample);
        let mut meta = Vec::with_capacity(s.width * spp as usize);
        for x in 0..s.width {
            let pixel = (y * s.width + x) as u32;
            for i in first..first + spp {
                let film_mm = self.film_point(x, y, sampler.get_2d(pixel, i, dims::FILM));
                let pupil = sampler.get_2d(pixel, i, dims::PUPIL);
                let w = Wavelengths::sample(sampler.get(pixel, i, dims::WAVELENGTH));
                if s.dispersion {
                    requests.extend(w.nm.iter().map(|&nm| CameraSample {
                        film_mm,
                        pupil,
                        wavelength_um: nm * 1e-3,
                    }));
                } else {
                    requests.push(CameraSample {
                        film_mm,
                        pupil,
                        wavelength_um: design,
                    });
                }
                meta.push((x, pixel, i, w));
            }
        }
        let mut rays = Vec::with_capacity(requests.len());
        self.camera.generate_rays(&requests, &mut rays);
        let mut row = vec![DVec3::ZERO; s.width];
        let scale = 1.0 / (WAVELENGTHS as f64 * Wavelengths::pdf());
        for (k, &(x, pixel, i, w)) in meta.iter().enumerate() {
            let mut xyz = DVec3::ZERO;
            for (j, &nm) in w.nm.iter().enumerate() {
                let ray = if s.dispersion {
                    rays[k * WAVELENGTHS + j]
                } else {
                    rays[k]
                };
                if let Some(ray) = ray {
                    let mut rng = Pcg32::new(u64::from(hash(pixel ^ hash(i ^ hash(s.seed)))) << 8 | j as u64);
                    xyz += cie_xyz(nm) * (self.radiance(&ray, nm, &mut rng) * ray.weight * scale);
                }
            }
            row[x] += xyz;
        }
        row
    }

    fn radiance(&self, ray: &CameraRay, nm: f64, rng: &mut Pcg32) -> f64 {
        self.integrator.radiance(ray.origin_m, ray.direction, nm, rng)
    }
}
