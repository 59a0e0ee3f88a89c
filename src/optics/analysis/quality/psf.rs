//! The point spread function by FFT of the pupil function (the Fraunhofer,
//! small-angle form; each axis scaled by its own cut-off), a window of it
//! around its peak, and the encircled energy.
//!
//! Sampling: the N x N pupil grid zero-padded to 4N, so a PSF pixel is a
//! quarter of λ/(2 NA) and the Airy core (radius 1.22 λ N) spans about ten
//! pixels.

use rustfft::num_complex::Complex64;

use super::otf::fft_2d;
use super::wavefront::Wavefront;

/// Zero padding of the pupil grid.
const PAD: usize = 4;

/// A PSF image around its peak.
#[derive(Clone, Debug, PartialEq)]
pub struct Psf {
    /// Pixels a side (odd, the peak in the middle).
    pub size: usize,
    /// Intensity per pixel relative to the aberration-free peak of the same
    /// pupil (so the middle pixel is about the Strehl ratio), row-major,
    /// rows along +y.
    pub values: Vec<f64>,
    /// Pixel pitch on the image plane (x, y), µm.
    pub pixel_um: [f64; 2],
    /// Radius of the aberration-free pupil's first dark ring, 0.61 λ / NA
    /// (1.22 λ N), µm (from the tangential cut-off).
    pub airy_radius_um: f64,
    /// Where the peak lies relative to the chief ray's image point, µm.
    pub peak_offset_um: [f64; 2],
    /// Encircled energy about the peak: (radius µm, fraction of the energy).
    pub encircled_energy: Vec<[f64; 2]>,
}

/// The PSF of `w`, a window of `size` pixels (made odd) around its peak.
#[must_use]
pub fn psf(w: &Wavefront, size: usize) -> Psf {
    let n = w.grid;
    let m = PAD * n;
    let mut grid = vec![Complex64::new(0.0, 0.0); m * m];
    let mut count = 0usize;
    for j in 0..n {
        for k in 0..n {
            if let Some(v) = w.in_disc(k, j) {
                grid[j * m + k] = Complex64::from_polar(1.0, -std::f64::consts::TAU * v);
                count += 1;
            }
        }
    }
    fft_2d(&mut grid, m, false);
    let norm = 1.0 / (count * count).max(1) as f64;
    let intensity: Vec<f64> = grid.iter().map(|c| c.norm_sqr() * norm).collect();
    let peak = (0..m * m)
        .max_by(|&a, &b| intensity[a].total_cmp(&intensity[b]))
        .unwrap_or(0);
    let (pk, pj) = ((peak % m) as isize, (peak / m) as isize);
    // One FFT bin is 1 / (M h) in u = x NA / λ; x = u λ / NA = 2 u / f_c.
    let du = 1.0 / (m as f64 * w.spacing());
    let pixel_um = [2.0 * du / w.cutoff_lpmm[1] * 1e3, 2.0 * du / w.cutoff_lpmm[0] * 1e3];
    let signed = |v: isize| if v >= (m / 2) as isize { v - m as isize } else { v };
    let size = size | 1;
    let half = (size / 2) as isize;
    let at = |dk: isize, dj: isize| {
        let k = (pk + dk).rem_euclid(m as isize) as usize;
        let j = (pj + dj).rem_euclid(m as isize) as usize;
        intensity[j * m + k]
    };
    let values = (0..size * size)
        .map(|i| at((i % size) as isize - half, (i / size) as isize - half))
        .collect();
    let airy_radius_um = 0.61 * 2.0 / w.cutoff_lpmm[0] * 1e3;
    Psf {
        size,
        values,
        pixel_um,
        airy_radius_um,
        peak_offset_um: [signed(pk) as f64 * pixel_um[0], signed(pj) as f64 * pixel_um[1]],
        encircled_energy: encircled(&intensity, m, (pk, pj), pixel_um, 6.0 * airy_radius_um),
    }
}

/// The share of the energy within each radius about `centre`, out to
/// `max_um`, in 48 steps.
fn encircled(intensity: &[f64], m: usize, centre: (isize, isize), pixel_um: [f64; 2], max_um: f64) -> Vec<[f64; 2]> {
    let total: f64 = intensity.iter().sum();
    let steps = 48;
    let mut bins = vec![0.0; steps + 1];
    let reach_k = (max_um / pixel_um[0]).ceil() as isize + 1;
    let reach_j = (max_um / pixel_um[1]).ceil() as isize + 1;
    for dj in -reach_j..=reach_j {
        for dk in -reach_k..=reach_k {
            let r = (dk as f64 * pixel_um[0]).hypot(dj as f64 * pixel_um[1]);
            if r > max_um {
                continue;
            }
            let k = (centre.0 + dk).rem_euclid(m as isize) as usize;
            let j = (centre.1 + dj).rem_euclid(m as isize) as usize;
            let b = ((r / max_um * steps as f64).ceil() as usize).min(steps);
            bins[b] += intensity[j * m + k];
        }
    }
    let mut sum = 0.0;
    bins.iter()
        .enumerate()
        .map(|(b, v)| {
            sum += v;
            [max_um * b as f64 / steps as f64, sum / total.max(f64::MIN_POSITIVE)]
        })
        .collect()
}
