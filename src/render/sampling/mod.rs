//! Sample generation: Owen-scrambled Sobol points (sobol_burley) with each
//! pixel's sequence scrambled by its own seed, the other samplers a render
//! may choose ([`pixel`]), and the Shirley-Chiu concentric square-to-disc
//! map (the thick-lens camera's pupil). Everything is a pure
//! function of (seed, pixel, sample index), so renders are deterministic.

use glam::DVec2;

pub mod pixel;

pub use pixel::{PixelSampler, SamplerKind, strata_side};

/// What a sample dimension is for. Each purpose draws from the first two
/// Sobol dimensions (a (0, 2)-sequence, stratified at every power of two)
/// under its own scramble, so film, pupil and wavelength are decorrelated.
pub mod dims {
    /// Film position within the pixel.
    pub const FILM: u32 = 0;
    /// Pupil position.
    pub const PUPIL: u32 = 1;
    /// Hero wavelength.
    pub const WAVELENGTH: u32 = 2;
}

/// Sobol points supported per sequence by sobol_burley; later samples move
/// to a fresh, independent scramble.
const SEQUENCE_LENGTH: u32 = 1 << 16;

/// An Owen-scrambled Sobol sampler.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SobolSampler {
    /// The render's seed.
    pub seed: u32,
}

impl SobolSampler {
    fn scramble(&self, pixel: u32, index: u32, purpose: u32) -> u32 {
        let block = index / SEQUENCE_LENGTH;
        hash(self.seed ^ hash(pixel.wrapping_mul(0x9E37_79B9) ^ hash(block ^ purpose.wrapping_mul(0x85EB_CA6B))))
    }

    /// A number in [0, 1) of sample `index` for `pixel` and `purpose` (see
    /// [`dims`]).
    #[must_use]
    pub fn get(&self, pixel: u32, index: u32, purpose: u32) -> f64 {
        f64::from(sobol_burley::sample(
            index % SEQUENCE_LENGTH,
            0,
            self.scramble(pixel, index, purpose),
        ))
    }

    /// A point of the unit square of sample `index` for `pixel` and
    /// `purpose`.
    #[must_use]
    pub fn get_2d(&self, pixel: u32, index: u32, purpose: u32) -> DVec2 {
        let seed = self.scramble(pixel, index, purpose);
        let i = index % SEQUENCE_LENGTH;
        DVec2::new(
            f64::from(sobol_burley::sample(i, 0, seed)),
            f64::from(sobol_burley::sample(i, 1, seed)),
        )
    }
}

/// A 32-bit integer hash (Chris Wellons' lowbias32), for seeds.
#[must_use]
pub fn hash(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// Shirley and Chiu's concentric map of the unit square onto the unit disc:
/// area-preserving (uniform in, uniform out) with low distortion, so
/// stratification survives.
#[must_use]
pub fn concentric_disk(u: DVec2) -> DVec2 {
    let p = u * 2.0 - DVec2::ONE;
    if p == DVec2::ZERO {
        return DVec2::ZERO;
    }
    let (r, theta) = if p.x.abs() > p.y.abs() {
        (p.x, std::f64::consts::FRAC_PI_4 * (p.y / p.x))
    } else {
        (
            p.y,
            std::f64::consts::FRAC_PI_2 - std::f64::consts::FRAC_PI_4 * (p.x / p.y),
        )
    };
    DVec2::new(r * theta.cos(), r * theta.sin())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sobol_is_deterministic_and_seeded() {
        let s = SobolSampler { seed: 7 };
        assert_eq!(s.get(3, 10, 2), s.get(3, 10, 2));
        assert_ne!(s.get(3, 10, 2), SobolSampler { seed: 8 }.get(3, 10, 2));
        assert_ne!(s.get(3, 10, 2), s.get(4, 10, 2), "pixels are decorrelated");
        assert_ne!(
            s.get_2d(3, 10, dims::FILM),
            s.get_2d(3, 10, dims::PUPIL),
            "purposes are decorrelated"
        );
        assert!(s.get(0, 70_000, 0) >= 0.0, "past one sequence's length");
    }

    #[test]
    fn sobol_points_stratify_the_square() {
        // 256 points of a (0, 2)-sequence put exactly one in each cell of a
        // 16 x 16 grid: the property that makes 1 spp already even.
        let s = SobolSampler { seed: 1 };
        let mut cells = [0u32; 256];
        for i in 0..256 {
            let p = s.get_2d(5, i, dims::PUPIL);
            cells[(p.x * 16.0) as usize + 16 * (p.y * 16.0) as usize] += 1;
        }
        assert!(cells.iter().all(|&c| c == 1), "{cells:?}");
    }

    #[test]
    fn concentric_map_preserves_area() {
        // Stratified points stay uniform on the disc: each of 8 equal-area
        // rings and sectors gets its share.
        let n = 64;
        let grid = PixelSampler {
            kind: SamplerKind::Stratified,
            seed: 3,
            strata: n,
        };
        let mut rings = [0u32; 8];
        let mut sectors = [0u32; 8];
        for i in 0..n * n {
            let p = concentric_disk(grid.get_2d(0, i, dims::PUPIL));
            assert!(p.length() <= 1.0 + 1e-12);
            rings[((p.length_squared() * 8.0) as usize).min(7)] += 1;
            let a = p.y.atan2(p.x).rem_euclid(std::f64::consts::TAU);
            sectors[((a / std::f64::consts::TAU * 8.0) as usize).min(7)] += 1;
        }
        let share = n * n / 8;
        assert!(
            rings.iter().chain(&sectors).all(|&c| c.abs_diff(share) < share / 20),
            "{rings:?} {sectors:?}"
        );
    }
}

/// A small deterministic random generator (PCG32, O'Neill 2014) for path
/// decisions after the first bounce, seeded per pixel, sample and
/// wavelength.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Pcg32 {
    state: u64,
}

impl Pcg32 {
    /// A generator for a seed.
    #[must_use]
    pub fn new(seed: u64) -> Self {
        let mut rng = Self {
            state: seed.wrapping_add(0x853c_49e6_748f_ea9b),
        };
        rng.next_u32();
        rng
    }

    /// The next 32 random bits.
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        xorshifted.rotate_right((old >> 59) as u32)
    }

    /// A number in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        f64::from(self.next_u32()) / 4_294_967_296.0
    }

    /// A point of the unit square.
    pub fn next_2d(&mut self) -> DVec2 {
        DVec2::new(self.next_f64(), self.next_f64())
    }
}
