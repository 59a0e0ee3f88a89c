//! The film: per-pixel sums of CIE XYZ estimates (box pixel filter: each
//! sample lands in the pixel it was jittered in), and the linear-RGB image
//! they average to. Also the exposure that maps film irradiance to display
//! values.

use glam::DVec3;

use super::spectrum::xyz_to_rgb;

/// A linear Rec.709 image, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearImage {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Linear RGB per pixel, row-major.
    pub pixels: Vec<DVec3>,
}

impl LinearImage {
    /// The pixel at (x, y).
    #[must_use]
    pub fn at(&self, x: usize, y: usize) -> DVec3 {
        self.pixels[y * self.width + x]
    }

    /// Rec.709 luminance of a pixel.
    #[must_use]
    pub fn luminance(&self, x: usize, y: usize) -> f64 {
        luminance(self.at(x, y))
    }

    /// This image with `right` to its right (None when their heights
    /// differ).
    #[must_use]
    pub fn beside(&self, right: &Self) -> Option<Self> {
        if self.height != right.height {
            return None;
        }
        let width = self.width + right.width;
        let mut pixels = Vec::with_capacity(width * self.height);
        for y in 0..self.height {
            pixels.extend_from_slice(&self.pixels[y * self.width..(y + 1) * self.width]);
            pixels.extend_from_slice(&right.pixels[y * right.width..(y + 1) * right.width]);
        }
        Some(Self {
            width,
            height: self.height,
            pixels,
        })
    }

    /// Every pixel scaled by `k`.
    #[must_use]
    pub fn scaled(&self, k: f64) -> Self {
        Self {
            width: self.width,
            height: self.height,
            pixels: self.pixels.iter().map(|p| *p * k).collect(),
        }
    }
}

/// Rec.709 luminance of linear RGB.
#[must_use]
pub fn luminance(rgb: DVec3) -> f64 {
    0.2126 * rgb.x + 0.7152 * rgb.y + 0.0722 * rgb.z
}

/// Accumulated XYZ per pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    width: usize,
    height: usize,
    sums: Vec<DVec3>,
    samples: u32,
}

impl Film {
    /// An empty film of `width` x `height` pixels.
    #[must_use]
    pub fn new(width: usize, height: usize) -> Self {
        Self {
            width,
            height,
            sums: vec![DVec3::ZERO; width * height],
            samples: 0,
        }
    }

    /// Width in pixels.
    #[must_use]
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    #[must_use]
    pub fn height(&self) -> usize {
        self.height
    }

    /// Samples per pixel accumulated so far.
    #[must_use]
    pub fn samples_per_pixel(&self) -> u32 {
        self.samples
    }

    /// Adds one pass of `spp` samples per pixel: `rows` holds each row's
    /// XYZ sums, in order.
    pub fn add_pass(&mut self, rows: &[Vec<DVec3>], spp: u32) {
        for (y, row) in rows.iter().enumerate() {
            for (x, v) in row.iter().enumerate() {
                self.sums[y * self.width + x] += *v;
            }
        }
        self.samples += spp;
    }

    /// A film holding `sums` (row-major XYZ sums of `samples` samples per
    /// pixel), as a render elsewhere (the GPU) accumulated them.
    ///
    /// # Panics
    /// When `sums` does not hold `width` x `height` pixels.
    #[must_use]
    pub fn from_sums(width: usize, height: usize, sums: Vec<DVec3>, samples: u32) -> Self {
        assert_eq!(sums.len(), width * height, "one sum per pixel");
        Self {
            width,
            height,
            sums,
            samples,
        }
    }

    /// Forgets everything (a new lens, focus, scene...).
    pub fn reset(&mut self) {
        self.sums.iter_mut().for_each(|s| *s = DVec3::ZERO);
        self.samples = 0;
    }

    /// The mean irradiance per pixel as linear RGB (film units: radiance x
    /// sr).
    #[must_use]
    pub fn image(&self) -> LinearImage {
        let n = f64::from(self.samples.max(1));
        LinearImage {
            width: self.width,
            height: self.height,
            pixels: self.sums.iter().map(|s| xyz_to_rgb(*s / n)).collect(),
        }
    }
}

/// How film irradiance becomes display brightness.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Exposure {
    /// Scale so the image's log-average luminance is middle grey (0.18).
    Auto,
    /// A fixed exposure: EV 0 maps the irradiance of an f/2 lens looking at
    /// radiance 1 to 1, each +1 EV doubles. Stopping down darkens.
    Manual {
        /// Exposure compensation in stops.
        ev: f64,
    },
}

impl Exposure {
    /// The factor of a manual exposure (it needs no image); None for auto.
    #[must_use]
    pub fn manual_scale(&self) -> Option<f64> {
        match *self {
            Self::Manual { ev } => Some(ev_scale(ev)),
            Self::Auto => None,
        }
    }

    /// The factor from film irradiance to display-linear values for `image`.
    #[must_use]
    pub fn scale(&self, image: &LinearImage) -> f64 {
        match *self {
            Self::Manual { ev } => ev_scale(ev),
            Self::Auto => {
                let (mut sum, mut count) = (0.0, 0usize);
                for p in &image.pixels {
                    let y = luminance(*p);
                    if y > 0.0 && y.is_finite() {
                        sum += y.ln();
                        count += 1;
                    }
                }
                if count == 0 {
                    1.0
                } else {
                    0.18 / (sum / count as f64).exp()
                }
            }
        }
    }
}

/// EV 0 maps the irradiance of an f/2 lens looking at radiance 1
/// (π / (4 N²) = π / 16) to 1; each EV doubles.
fn ev_scale(ev: f64) -> f64 {
    2f64.powf(ev) * 4.0 * 2.0 * 2.0 / std::f64::consts::PI
}

/// The display tone curve: a soft shoulder (extended Reinhard with white at
/// 4) that keeps mid-tones linear-ish and rolls highlights off.
#[must_use]
pub fn tone_map(v: f64) -> f64 {
    let v = v.max(0.0);
    v * (1.0 + v / 16.0) / (1.0 + v)
}

/// The sRGB transfer function (linear to encoded, 0..1).
#[must_use]
pub fn srgb_encode(v: f64) -> f64 {
    let v = v.clamp(0.0, 1.0);
    if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn film_averages_passes_and_resets() {
        let mut film = Film::new(2, 1);
        let white = crate::render::spectrum::flat_xyz();
        film.add_pass(&[vec![white * 2.0, DVec3::ZERO]], 2);
        film.add_pass(&[vec![white * 2.0, DVec3::ZERO]], 2);
        let img = film.image();
        assert!((img.at(0, 0) - DVec3::ONE).abs().max_element() < 1e-9);
        assert_eq!(film.samples_per_pixel(), 4);
        film.reset();
        assert_eq!(film.samples_per_pixel(), 0);
    }

    #[test]
    fn exposure_and_tone_curve() {
        let img = LinearImage {
            width: 1,
            height: 1,
            pixels: vec![DVec3::splat(0.5)],
        };
        assert!((Exposure::Auto.scale(&img) * 0.5 - 0.18).abs() < 1e-12);
        let ev0 = Exposure::Manual { ev: 0.0 }.scale(&img);
        assert!((Exposure::Manual { ev: 1.0 }.scale(&img) / ev0 - 2.0).abs() < 1e-12);
        assert!(tone_map(0.0) == 0.0 && tone_map(4.0) > 0.99 && tone_map(4.0) < 1.01);
        assert!((srgb_encode(1.0) - 1.0).abs() < 1e-12 && srgb_encode(0.18) > 0.45);
    }
}
