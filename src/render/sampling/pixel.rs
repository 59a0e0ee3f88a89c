//! The choice of sample points per pixel: Owen-scrambled Sobol (the
//! default), jittered stratification, or independent random points. Each
//! is a pure function of (seed, pixel, sample index, purpose), so a frame
//! does not depend on thread count or pass sizes.
//!
//! Stratified: samples come in blocks of n x n. Within a block each
//! purpose (film, pupil, wavelength) visits every one of its n x n strata
//! (n^2 intervals for the one-dimensional wavelength) once, in its own
//! random order, with a jitter inside the stratum. The orders differ per
//! purpose and pixel (Kensler's hashed permutation), so film and pupil are
//! stratified independently and decorrelated: pairing film stratum k with
//! pupil stratum k in every pixel would alias.

use glam::DVec2;
use serde::{Deserialize, Serialize};

use super::{SobolSampler, hash};

/// Which sample points a render draws.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum SamplerKind {
    /// Owen-scrambled Sobol points: stratified at every power of two.
    #[default]
    Sobol,
    /// Jittered strata, film and pupil stratified independently.
    Stratified,
    /// Independent uniform points.
    Random,
}

impl SamplerKind {
    /// Every kind, in menu order.
    pub const ALL: [Self; 3] = [Self::Sobol, Self::Stratified, Self::Random];

    /// The name the CLI and files use.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Sobol => "sobol",
            Self::Stratified => "stratified",
            Self::Random => "random",
        }
    }
}

impl std::str::FromStr for SamplerKind {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|k| k.name().eq_ignore_ascii_case(text.trim()))
            .ok_or_else(|| format!("unknown sampler {text:?} (sobol, stratified or random)"))
    }
}

/// The side of a stratified block for a render of `spp` samples per pixel:
/// the largest n with n^2 <= spp (at least 1), so a frame is whole blocks
/// when spp is a square.
#[must_use]
pub fn strata_side(spp: u32) -> u32 {
    (f64::from(spp.max(1)).sqrt().floor() as u32).max(1)
}

/// The sample points of one render.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PixelSampler {
    /// Which points.
    pub kind: SamplerKind,
    /// The render's seed.
    pub seed: u32,
    /// Side n of a stratified block of n x n samples.
    pub strata: u32,
}

impl PixelSampler {
    /// A number in [0, 1) of sample `index` for `pixel` and `purpose`.
    #[must_use]
    pub fn get(&self, pixel: u32, index: u32, purpose: u32) -> f64 {
        match self.kind {
            SamplerKind::Sobol => SobolSampler { seed: self.seed }.get(pixel, index, purpose),
            SamplerKind::Random => unit(self.key(pixel, index, purpose)),
            SamplerKind::Stratified => {
                let (stratum, count, key) = self.stratum(pixel, index, purpose);
                (f64::from(stratum) + unit(key)) / f64::from(count)
            }
        }
    }

    /// A point of the unit square of sample `index` for `pixel` and
    /// `purpose`.
    #[must_use]
    pub fn get_2d(&self, pixel: u32, index: u32, purpose: u32) -> DVec2 {
        match self.kind {
            SamplerKind::Sobol => SobolSampler { seed: self.seed }.get_2d(pixel, index, purpose),
            SamplerKind::Random => {
                let key = self.key(pixel, index, purpose);
                DVec2::new(unit(key), unit(hash(key ^ 0x68e3_1da4)))
            }
            SamplerKind::Stratified => {
                let n = self.strata.max(1);
                let (stratum, _, key) = self.stratum(pixel, index, purpose);
                let cell = DVec2::new(f64::from(stratum % n), f64::from(stratum / n));
                (cell + DVec2::new(unit(key), unit(hash(key ^ 0x68e3_1da4)))) / f64::from(n)
            }
        }
    }

    /// A hash of everything that names one number.
    fn key(&self, pixel: u32, index: u32, purpose: u32) -> u32 {
        hash(self.seed ^ hash(pixel.wrapping_mul(0x9E37_79B9) ^ hash(index ^ hash(purpose.wrapping_add(0x632b_e5ab)))))
    }

    /// The stratum (of n^2) that sample `index` falls in for `purpose`,
    /// the count, and a key for its jitter.
    fn stratum(&self, pixel: u32, index: u32, purpose: u32) -> (u32, u32, u32) {
        let n = self.strata.max(1);
        let count = n.saturating_mul(n);
        let (block, k) = (index / count, index % count);
        let order =
            hash(self.seed ^ hash(pixel.wrapping_mul(0x2c1b_3c6d) ^ hash(block ^ purpose.wrapping_mul(0x297a_2d39))));
        (permute(k, count, order), count, self.key(pixel, index, purpose))
    }
}

/// A number in [0, 1) from 32 bits (24 of them, exactly representable).
fn unit(bits: u32) -> f64 {
    f64::from(bits >> 8) / f64::from(1u32 << 24)
}

/// Kensler's hashed permutation ("Correlated Multi-Jittered Sampling",
/// 2013): element `i` of a pseudo-random permutation of 0..len chosen by
/// `seed`, without storing it (cycle-walking over the next power of two).
#[must_use]
pub fn permute(mut i: u32, len: u32, seed: u32) -> u32 {
    if len <= 1 {
        return 0;
    }
    let mut w = len - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    let p = seed;
    loop {
        i ^= p;
        i = i.wrapping_mul(0xe170_893d);
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i = i.wrapping_mul(0x0929_eb3f);
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i = i.wrapping_mul(1 | p >> 27);
        i = i.wrapping_mul(0x6935_fa69);
        i ^= (i & w) >> 11;
        i = i.wrapping_mul(0x74dc_b303);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0x9e50_1cc3);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0xc860_a3df);
        i &= w;
        i ^= i >> 5;
        if i < len {
            break;
        }
    }
    (i.wrapping_add(p)) % len
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::sampling::dims;

    #[test]
    fn permute_is_a_permutation() {
        for len in [1, 2, 7, 16, 100] {
            let mut seen = vec![false; len as usize];
            for i in 0..len {
                let j = permute(i, len, 0xdead_beef) as usize;
                assert!(!seen[j], "{len}: {j} twice");
                seen[j] = true;
            }
        }
    }

    #[test]
    fn a_stratified_block_visits_every_stratum_once_per_purpose() {
        let s = PixelSampler {
            kind: SamplerKind::Stratified,
            seed: 3,
            strata: 4,
        };
        for purpose in [dims::FILM, dims::PUPIL] {
            let mut cells = [0u32; 16];
            for i in 16..32 {
                let p = s.get_2d(9, i, purpose);
                cells[(p.x * 4.0) as usize + 4 * (p.y * 4.0) as usize] += 1;
            }
            assert!(cells.iter().all(|&c| c == 1), "{cells:?}");
        }
        let mut slots = [0u32; 16];
        for i in 0..16 {
            slots[(s.get(9, i, dims::WAVELENGTH) * 16.0) as usize] += 1;
        }
        assert!(slots.iter().all(|&c| c == 1), "{slots:?}");
    }

    #[test]
    fn film_and_pupil_strata_are_paired_differently() {
        // Independent stratification: the film stratum does not fix the
        // pupil stratum (a shared order would pair them identically).
        let s = PixelSampler {
            kind: SamplerKind::Stratified,
            seed: 1,
            strata: 4,
        };
        let stratum = |p: DVec2| (p.x * 4.0) as usize + 4 * (p.y * 4.0) as usize;
        let same = (0..16)
            .filter(|&i| stratum(s.get_2d(5, i, dims::FILM)) == stratum(s.get_2d(5, i, dims::PUPIL)))
            .count();
        assert!(same < 8, "{same} of 16 samples share their film and pupil strata");
    }

    #[test]
    fn random_points_are_uniform_and_seeded() {
        let s = PixelSampler {
            kind: SamplerKind::Random,
            seed: 2,
            strata: 1,
        };
        let mean: f64 = (0..10_000).map(|i| s.get(1, i, dims::PUPIL)).sum::<f64>() / 10_000.0;
        assert!((mean - 0.5).abs() < 0.01, "{mean}");
        let other = PixelSampler { seed: 3, ..s };
        assert_ne!(s.get_2d(1, 0, dims::FILM), other.get_2d(1, 0, dims::FILM));
    }

    #[test]
    fn sobol_kind_is_the_sobol_sampler() {
        let s = PixelSampler {
            kind: SamplerKind::Sobol,
            seed: 4,
            strata: 1,
        };
        assert_eq!(
            s.get_2d(2, 7, dims::FILM),
            SobolSampler { seed: 4 }.get_2d(2, 7, dims::FILM)
        );
        assert_eq!("Stratified".parse::<SamplerKind>(), Ok(SamplerKind::Stratified));
        assert!("halton".parse::<SamplerKind>().is_err());
    }
}
