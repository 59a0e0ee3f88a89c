//! Spectral rendering support: hero-wavelength sampling, CIE 1931 colour
//! matching, RGB to spectrum uplift and the film's XYZ to linear Rec.709.
//!
//! - Colour matching: Wyman, Sloan and Shirley's multi-lobe Gaussian fit of
//!   the CIE 1931 2° observer ("Simple Analytic Approximations to the CIE
//!   XYZ Color Matching Functions", JCGT 2013), within about 1 % of the
//!   tables.
//! - RGB to spectrum: Smits' method ("An RGB-to-Spectrum Conversion for
//!   Reflectances", JGT 1999): white, cyan, magenta, yellow, red, green and
//!   blue basis spectra in ten bins over 380-720 nm, combined so that
//!   (1, 1, 1) is the flat spectrum 1.
//! - Output: XYZ to linear Rec.709 (sRGB primaries), white-balanced so the
//!   flat (equal-energy) spectrum is neutral.

use glam::DVec3;

/// The rendered spectrum, nm.
pub const SPECTRUM_NM: (f64, f64) = (380.0, 780.0);
/// Wavelengths per sample (one hero plus rotations).
pub const WAVELENGTHS: usize = 4;

/// A sample's wavelengths, nm, and the pdf of each (uniform).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wavelengths {
    /// The wavelengths, nm.
    pub nm: [f64; WAVELENGTHS],
}

impl Wavelengths {
    /// Hero-wavelength sampling: `u` picks the hero uniformly over the
    /// spectrum; the others are it rotated by equal steps, so each is
    /// uniform too and together they stratify the spectrum.
    #[must_use]
    pub fn sample(u: f64) -> Self {
        let (lo, hi) = SPECTRUM_NM;
        let span = hi - lo;
        let hero = u * span;
        Self {
            nm: std::array::from_fn(|j| lo + (hero + span * j as f64 / WAVELENGTHS as f64) % span),
        }
    }

    /// A single wavelength repeated (dispersion off uses the spectrum still;
    /// this is for tests and monochrome renders).
    #[must_use]
    pub fn single(nm: f64) -> Self {
        Self { nm: [nm; WAVELENGTHS] }
    }

    /// The pdf of each wavelength, 1/nm.
    #[must_use]
    pub fn pdf() -> f64 {
        1.0 / (SPECTRUM_NM.1 - SPECTRUM_NM.0)
    }
}

fn lobe(l: f64, mu: f64, s1: f64, s2: f64) -> f64 {
    let s = if l < mu { s1 } else { s2 };
    let t = (l - mu) / s;
    (-0.5 * t * t).exp()
}

/// CIE 1931 colour matching functions at `nm` (analytic fit).
#[must_use]
pub fn cie_xyz(nm: f64) -> DVec3 {
    DVec3::new(
        1.056 * lobe(nm, 599.8, 37.9, 31.0) + 0.362 * lobe(nm, 442.0, 16.0, 26.7) - 0.065 * lobe(nm, 501.1, 20.4, 26.2),
        0.821 * lobe(nm, 568.8, 46.9, 40.5) + 0.286 * lobe(nm, 530.9, 16.3, 31.1),
        1.217 * lobe(nm, 437.0, 11.8, 36.0) + 0.681 * lobe(nm, 459.0, 26.0, 13.8),
    )
}

/// Linear Rec.709 (sRGB primaries) from XYZ, unbalanced.
#[must_use]
pub fn xyz_to_linear_srgb(xyz: DVec3) -> DVec3 {
    DVec3::new(
        3.2404542 * xyz.x - 1.5371385 * xyz.y - 0.4985314 * xyz.z,
        -0.9692660 * xyz.x + 1.8760108 * xyz.y + 0.0415560 * xyz.z,
        0.0556434 * xyz.x - 0.2040259 * xyz.y + 1.0572252 * xyz.z,
    )
}

/// XYZ of the flat spectrum 1 over the rendered range (∫ cmf dλ), nm.
#[must_use]
pub fn flat_xyz() -> DVec3 {
    static FLAT: std::sync::LazyLock<DVec3> = std::sync::LazyLock::new(|| {
        let (lo, hi) = SPECTRUM_NM;
        let n = 4000;
        let step = (hi - lo) / n as f64;
        (0..n).map(|i| cie_xyz(lo + (i as f64 + 0.5) * step) * step).sum()
    });
    *FLAT
}

/// Linear Rec.709 from XYZ, white-balanced so the flat spectrum of value v
/// gives (v, v, v): the film's output colour.
#[must_use]
pub fn xyz_to_rgb(xyz: DVec3) -> DVec3 {
    let white = xyz_to_linear_srgb(flat_xyz());
    xyz_to_linear_srgb(xyz) / white
}

/// Smits' basis spectra, ten bins over 380-720 nm (white, cyan, magenta,
/// yellow, red, green, blue); the GPU gets them from here too.
pub(crate) const SMITS: [[f64; 10]; 7] = [
    [
        1.0000, 1.0000, 0.9999, 0.9993, 0.9992, 0.9998, 1.0000, 1.0000, 1.0000, 1.0000,
    ], // white
    [
        0.9710, 0.9426, 1.0007, 1.0007, 1.0007, 1.0007, 0.1564, 0.0000, 0.0000, 0.0000,
    ], // cyan
    [
        1.0000, 1.0000, 0.9685, 0.2229, 0.0000, 0.0458, 0.8369, 1.0000, 1.0000, 0.9959,
    ], // magenta
    [
        0.0001, 0.0000, 0.1088, 0.6651, 1.0000, 1.0000, 0.9996, 0.9586, 0.9685, 0.9840,
    ], // yellow
    [
        0.1012, 0.0515, 0.0000, 0.0000, 0.0000, 0.0000, 0.8325, 1.0149, 1.0149, 1.0149,
    ], // red
    [
        0.0000, 0.0000, 0.0273, 0.7937, 1.0000, 0.9418, 0.1719, 0.0000, 0.0000, 0.0025,
    ], // green
    [
        1.0000, 1.0000, 0.8916, 0.3323, 0.0000, 0.0000, 0.0003, 0.0369, 0.0483, 0.0496,
    ], // blue
];
const WHITE: usize = 0;
const CYAN: usize = 1;
const MAGENTA: usize = 2;
const YELLOW: usize = 3;
const RED: usize = 4;
const GREEN: usize = 5;
const BLUE: usize = 6;

/// Smits' bin of a wavelength (clamped to the ten bins over 380-720 nm).
fn smits_bin(nm: f64) -> usize {
    (((nm - 380.0) / 34.0).floor().max(0.0) as usize).min(9)
}

/// The spectral value at `nm` of the RGB colour `rgb` (linear, >= 0),
/// uplifted with Smits' method.
#[must_use]
pub fn rgb_to_spectrum(rgb: DVec3, nm: f64) -> f64 {
    let b = smits_bin(nm);
    let s = |basis: usize| SMITS[basis][b];
    let (r, g, bl) = (rgb.x.max(0.0), rgb.y.max(0.0), rgb.z.max(0.0));
    if r <= g && r <= bl {
        // Red is smallest: white, then cyan, then green or blue.
        let mut v = r * s(WHITE);
        if g <= bl {
            v += (g - r) * s(CYAN) + (bl - g) * s(BLUE);
        } else {
            v += (bl - r) * s(CYAN) + (g - bl) * s(GREEN);
        }
        v
    } else if g <= r && g <= bl {
        let mut v = g * s(WHITE);
        if r <= bl {
            v += (r - g) * s(MAGENTA) + (bl - r) * s(BLUE);
        } else {
            v += (bl - g) * s(MAGENTA) + (r - bl) * s(RED);
        }
        v
    } else {
        let mut v = bl * s(WHITE);
        if r <= g {
            v += (r - bl) * s(YELLOW) + (g - r) * s(GREEN);
        } else {
            v += (g - bl) * s(YELLOW) + (r - g) * s(RED);
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The colour the film records for the spectrum `f`, by integration.
    fn render(f: impl Fn(f64) -> f64) -> DVec3 {
        let (lo, hi) = SPECTRUM_NM;
        let n = 2000;
        let step = (hi - lo) / n as f64;
        xyz_to_rgb(
            (0..n)
                .map(|i| lo + (i as f64 + 0.5) * step)
                .map(|l| cie_xyz(l) * f(l) * step)
                .sum(),
        )
    }

    #[test]
    fn cmf_fit_peaks_where_the_tables_do() {
        // CIE 1931: y peaks at 555 nm with 1.0; x at 600 nm with 1.062; z at
        // 445 nm with 1.78.
        let y = cie_xyz(555.0).y;
        assert!((y - 1.0).abs() < 0.02, "{y}");
        assert!((cie_xyz(600.0).x - 1.062).abs() < 0.03);
        assert!((cie_xyz(445.0).z - 1.78).abs() < 0.06);
        // ∫ y dλ = 106.86 nm over the visible.
        assert!((flat_xyz().y - 106.86).abs() < 1.5, "{}", flat_xyz().y);
    }

    #[test]
    fn flat_spectrum_is_neutral_and_uplift_round_trips() {
        let grey = render(|_| 0.5);
        assert!((grey - DVec3::splat(0.5)).abs().max_element() < 1e-5, "{grey}");
        for rgb in [
            DVec3::new(0.8, 0.2, 0.1),
            DVec3::new(0.1, 0.6, 0.3),
            DVec3::new(0.2, 0.3, 0.9),
            DVec3::splat(0.7),
        ] {
            let back = render(|l| rgb_to_spectrum(rgb, l));
            assert!((back - rgb).abs().max_element() < 0.08, "{rgb} -> {back}");
        }
    }

    #[test]
    fn hero_wavelengths_cover_the_spectrum() {
        let w = Wavelengths::sample(0.9);
        let mut sorted = w.nm;
        sorted.sort_by(f64::total_cmp);
        for pair in sorted.windows(2) {
            assert!((pair[1] - pair[0] - 100.0).abs() < 1e-9);
        }
        assert!(w.nm.iter().all(|&l| (380.0..780.0).contains(&l)));
    }
}
