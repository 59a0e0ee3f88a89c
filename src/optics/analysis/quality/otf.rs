//! Diffraction from the wavefront: the MTF (the modulus of the pupil
//! function's normalised autocorrelation) and the Strehl ratio (the PSF's
//! peak over the aberration-free peak of the same pupil).
//!
//! The pupil function is P = exp(-2πi W) on the unit disc, unit amplitude
//! (no transmission or obliquity weighting), zero where a central
//! obscuration darkens it; the MTF is then normalised by the lit area and
//! its diffraction limit is the same masked pupil's without aberration
//! (for a centred round obscuration, O'Neill's annular MTF). The MTF at spatial frequency f
//! is |∬ P(Px, Py + s/2) P*(Px, Py - s/2)| / π with s = 2 f / f_c, f_c the
//! field's cut-off from its real marginal rays (tangential: the shift along
//! Py, frequencies along y; sagittal: along Px). It is integrated directly
//! at the exact shift, by Gauss-Legendre over the overlap of the two discs
//! (`PupilSampling::mtf_nodes` across) with W interpolated from the traced
//! grid, so it holds where an FFT's
//! lags would have to be interpolated. The Strehl ratio is the grid's: the
//! largest |Σ P exp(-2πi (u Px + v Py))|^2 over the image plane divided by
//! the number of disc points squared, found on a zero-padded FFT and
//! refined by a local search for the true peak (the largest FFT pixel can
//! sit 30 % below it).

use rustfft::FftPlanner;
use rustfft::num_complex::Complex64;

use super::wavefront::Wavefront;
use crate::optics::quadrature::gauss_legendre_unit;

/// An MTF at listed frequencies.
#[derive(Clone, Debug, PartialEq)]
pub struct Mtf {
    /// Spatial frequencies, lp/mm on the image plane.
    pub frequencies_lpmm: Vec<f64>,
    /// Frequencies along y (bars along x), 0..1.
    pub tangential: Vec<f64>,
    /// Frequencies along x, 0..1.
    pub sagittal: Vec<f64>,
    /// The aberration-free MTF of the same cut-offs (tangential,
    /// sagittal): the diffraction limit.
    pub diffraction_limit: [Vec<f64>; 2],
    /// The cut-offs, lp/mm (tangential, sagittal).
    pub cutoff_lpmm: [f64; 2],
    /// How the pupil was sampled for it.
    pub sampling: MtfSampling,
}

/// How an MTF's pupil was sampled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MtfSampling {
    /// The direct integral ([`mtf`]).
    Direct {
        /// Gauss-Legendre nodes across the overlap in the final rule.
        nodes_across: usize,
        /// The wavefront's [`Wavefront::phase_slope_waves`] the first rule
        /// was chosen from.
        phase_slope_waves: f64,
        /// The largest change of any value, tangential or sagittal, from
        /// the rule before the final one (None: no refinement was made,
        /// [`mtf_fixed_rule`]).
        last_change: Option<f64>,
        /// Whether that change is within [`MTF_STABLE_TO`] (false: the
        /// rule reached [`MAX_MTF_NODES`] first, or was not refined).
        converged: bool,
    },
    /// The FFT of the wavefront's N x N grid ([`mtf_fft`]).
    Fft {
        /// N.
        grid: usize,
    },
}

/// What the direct integral is refined to: no value changes by more when
/// the rule gets half as many nodes again.
pub const MTF_STABLE_TO: f64 = 1e-3;

/// Nodes across per wave per pupil radius of the phase slope for the first
/// rule: the phase difference of two pupil points then turns by well under
/// a wave between neighbouring nodes. (On a synthetic 80ρ⁴ - 60ρ² wavefront,
/// slope 200, 96 nodes give 0.024 where the exact value is 0.003; 200 hold it.)
const NODES_PER_SLOPE: f64 = 1.5;

/// The finest rule: about 4 M integrand points a frequency.
pub const MAX_MTF_NODES: usize = 2048;

/// The diffraction-limited MTF of a round pupil at normalised frequency
/// ν = f / f_c: (2/π)(acos ν - ν sqrt(1 - ν²)).
#[must_use]
pub fn diffraction_limited_mtf(nu: f64) -> f64 {
    if nu >= 1.0 {
        return 0.0;
    }
    let nu = nu.max(0.0);
    2.0 / std::f64::consts::PI * (nu.acos() - nu * (1.0 - nu * nu).sqrt())
}

/// The lit pupil in the overlap integral's measure, what the OTF is
/// normalised by: π for the unit disc, the masked disc integrated by the
/// same rule otherwise. Once per curve, not per frequency.
fn lit_area(w: &Wavefront, rule: &Rule, along_y: bool) -> f64 {
    if w.is_annular() {
        aperture_overlap(w, rule, 0.0, along_y).max(f64::MIN_POSITIVE)
    } else {
        std::f64::consts::PI
    }
}

/// |OTF| for the shift `s` (pupil units, 0..2) along y (`along_y`) or x,
/// with the pupil's [`lit_area`] `lit`.
fn otf_modulus(w: &Wavefront, rule: &Rule, s: f64, along_y: bool, lit: f64) -> Option<f64> {
    Some(overlap(w, rule, s, along_y, true)? / lit)
}

/// |the aberration-free OTF| of `w`'s pupil for the shift `s`: the
/// closed form of a round pupil, or the masked pupil integrated.
fn limit_modulus(w: &Wavefront, rule: &Rule, s: f64, along_y: bool, lit: f64) -> f64 {
    if w.is_annular() {
        aperture_overlap(w, rule, s, along_y) / lit
    } else {
        diffraction_limited_mtf(0.5 * s)
    }
}

/// [`overlap`] without the phase, which needs no interpolated W and so
/// always has a value.
fn aperture_overlap(w: &Wavefront, rule: &Rule, s: f64, along_y: bool) -> f64 {
    overlap(w, rule, s, along_y, false).unwrap_or(0.0)
}

/// Gauss-Legendre nodes and weights on [0, 1]: `across` the overlap, and
/// half as many `along` each half of it.
struct Rule {
    across: Vec<(f64, f64)>,
    along: Vec<(f64, f64)>,
}

impl Rule {
    fn new(nodes_across: usize) -> Self {
        Self {
            across: gauss_legendre_unit(nodes_across),
            along: gauss_legendre_unit(nodes_across.div_ceil(2)),
        }
    }
}

/// |∬ P(x1) P*(x2)| over the overlap of the pupil and its copy shifted by
/// `s` (the phase left out without `with_phase`), dark points skipped.
fn overlap(w: &Wavefront, rule: &Rule, s: f64, along_y: bool, with_phase: bool) -> Option<f64> {
    if s >= 2.0 {
        return Some(0.0);
    }
    let Rule { across, along } = rule;
    let half = 1.0 - 0.5 * s;
    let root = half.sqrt();
    // The phase difference between the two points, None where either is
    // dark (Some(None): a point W cannot be interpolated at).
    let phase = |a: f64, b: f64| -> Option<Option<f64>> {
        // (a, b): position across and along the shift.
        let (x1, y1, x2, y2) = if along_y {
            (a, b + 0.5 * s, a, b - 0.5 * s)
        } else {
            (b + 0.5 * s, a, b - 0.5 * s, a)
        };
        if !(w.transmits(x1, y1) && w.transmits(x2, y2)) {
            return None;
        }
        if !with_phase {
            return Some(Some(0.0));
        }
        Some((|| Some(w.at(x1, y1)? - w.at(x2, y2)?))())
    };
    let (mut re, mut im) = (0.0, 0.0);
    for sign in [1.0, -1.0] {
        // b = ±(half - u²): the overlap's half-width is then u sqrt(2 - u²),
        // smooth in u, so the rule converges fast up to the tips.
        for &(tu, wu) in along {
            let u = tu * root;
            let b = sign * (half - u * u);
            let width = u * (2.0 - u * u).max(0.0).sqrt();
            let jac = 2.0 * u * root * wu * 2.0 * width;
            for &(ta, wa) in across {
                let a = width * (2.0 * ta - 1.0);
                let Some(difference) = phase(a, b) else { continue };
                let p = -std::f64::consts::TAU * difference?;
                re += jac * wa * p.cos();
                im += jac * wa * p.sin();
            }
        }
    }
    Some(re.hypot(im))
}

/// The MTF of `w` at `frequencies_lpmm`; None where W cannot be
/// interpolated over the pupil. The rule starts at the wavefront's own
/// `mtf_nodes`, or more where its phase turns fast
/// ([`Wavefront::phase_slope_waves`]), and grows by half until no value
/// moves by more than [`MTF_STABLE_TO`]: a coarse rule over a pupil whose
/// phase it does not resolve sums to a floor of a few hundredths, not to
/// the near-zero MTF of a strongly aberrated field.
#[must_use]
pub fn mtf(w: &Wavefront, frequencies_lpmm: &[f64]) -> Option<Mtf> {
    let start = start_nodes(w);
    let mut nodes = start;
    let mut curves = curves_at(w, frequencies_lpmm, nodes)?;
    let (mut last_change, mut converged) = (None, false);
    while nodes < MAX_MTF_NODES {
        let finer = (nodes + nodes / 2).min(MAX_MTF_NODES);
        // A finer rule can put a node where W cannot be interpolated (by
        // the rim): the last rule's curves stand, unconverged.
        let Some(next) = curves_at(w, frequencies_lpmm, finer) else {
            break;
        };
        let change = largest_change(&curves, &next);
        (nodes, curves, last_change) = (finer, next, Some(change));
        if change <= MTF_STABLE_TO {
            converged = true;
            break;
        }
    }
    Some(direct_mtf(w, frequencies_lpmm, curves, nodes, last_change, converged))
}

/// [`mtf`] with the wavefront's own rule (`mtf_nodes` across) and no
/// refinement: for loops that evaluate many nearby MTFs (the optimiser,
/// tolerancing, the viewer's through-focus curve) and compare them with
/// each other. Where the phase turns faster than the rule resolves
/// (`MtfSampling::Direct` says `converged` false, `last_change` None) the
/// values carry a floor of a few hundredths.
#[must_use]
pub fn mtf_fixed_rule(w: &Wavefront, frequencies_lpmm: &[f64]) -> Option<Mtf> {
    let nodes = w.mtf_nodes.max(8);
    let curves = curves_at(w, frequencies_lpmm, nodes)?;
    Some(direct_mtf(w, frequencies_lpmm, curves, nodes, None, false))
}

/// The [`Mtf`] of direct-integral curves with how they were sampled.
fn direct_mtf(
    w: &Wavefront,
    frequencies_lpmm: &[f64],
    [tangential, sagittal]: [Vec<f64>; 2],
    nodes_across: usize,
    last_change: Option<f64>,
    converged: bool,
) -> Mtf {
    Mtf {
        frequencies_lpmm: frequencies_lpmm.to_vec(),
        tangential,
        sagittal,
        diffraction_limit: diffraction_limit(w, frequencies_lpmm),
        cutoff_lpmm: w.cutoff_lpmm,
        sampling: MtfSampling::Direct {
            nodes_across,
            phase_slope_waves: w.phase_slope_waves,
            last_change,
            converged,
        },
    }
}

/// The first rule's nodes across: the wavefront's own, or
/// [`NODES_PER_SLOPE`] per wave of phase slope, whichever is more.
fn start_nodes(w: &Wavefront) -> usize {
    let from_slope = (NODES_PER_SLOPE * w.phase_slope_waves).ceil();
    let from_slope = if from_slope.is_finite() {
        from_slope.min(MAX_MTF_NODES as f64) as usize
    } else {
        MAX_MTF_NODES
    };
    w.mtf_nodes.max(from_slope).max(8)
}

/// The tangential and sagittal curves with `nodes` across.
fn curves_at(w: &Wavefront, frequencies_lpmm: &[f64], nodes: usize) -> Option<[Vec<f64>; 2]> {
    let rule = Rule::new(nodes);
    let [ft, fs] = w.cutoff_lpmm;
    let curve = |cutoff: f64, along_y: bool| -> Option<Vec<f64>> {
        let lit = lit_area(w, &rule, along_y);
        frequencies_lpmm
            .iter()
            .map(|&f| otf_modulus(w, &rule, 2.0 * f / cutoff, along_y, lit))
            .collect()
    };
    Some([curve(ft, true)?, curve(fs, false)?])
}

/// The aberration-free MTF of `w`'s pupil (tangential, sagittal) at its
/// cut-offs: it has no phase, so the wavefront's own rule holds.
fn diffraction_limit(w: &Wavefront, frequencies_lpmm: &[f64]) -> [Vec<f64>; 2] {
    let rule = Rule::new(w.mtf_nodes);
    let [ft, fs] = w.cutoff_lpmm;
    let limit = |cutoff: f64, along_y: bool| {
        let lit = lit_area(w, &rule, along_y);
        frequencies_lpmm
            .iter()
            .map(|&f| limit_modulus(w, &rule, 2.0 * f / cutoff, along_y, lit))
            .collect()
    };
    [limit(ft, true), limit(fs, false)]
}

/// The largest |a - b| over both curves.
fn largest_change(a: &[Vec<f64>; 2], b: &[Vec<f64>; 2]) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).abs()))
        .fold(0.0, f64::max)
}

/// The largest phase slope (tilt removed, waves per pupil radius) the FFT
/// of an N-point grid resolves: half the grid's Nyquist rate, (N - 1) / 4
/// cycles a radius, so the sampled pupil function does not alias. (On a
/// 64-point grid the FFT and the direct integral then agree to 0.008; at
/// twice the slope, to 0.02.)
#[must_use]
pub fn fft_slope_limit_waves(grid: usize) -> f64 {
    0.5 * grid.saturating_sub(1) as f64 / 4.0
}

/// Whether [`mtf_fft`] resolves `w`'s phase (see [`fft_slope_limit_waves`]).
#[must_use]
pub fn fft_resolves(w: &Wavefront) -> bool {
    w.phase_slope_waves <= fft_slope_limit_waves(w.grid)
}

/// The MTF by FFT, as the common tools compute it: the pupil function on
/// the N x N grid zero-padded to 2N, |FFT|², the inverse FFT (the
/// autocorrelation at whole-grid lags), lag k at f = k f_c / (N - 1),
/// linearly interpolated to `frequencies_lpmm`. Faster than [`mtf`] and
/// as good where the PSF fits the FFT's field of view ((N - 1) λ / 2NA);
/// [`mtf`] integrates at the exact shift instead.
#[must_use]
pub fn mtf_fft(w: &Wavefront, frequencies_lpmm: &[f64]) -> Mtf {
    let n = w.grid;
    let m = 2 * n;
    let (p, count) = pupil_function(w);
    let mut grid = vec![Complex64::new(0.0, 0.0); m * m];
    for j in 0..n {
        grid[j * m..j * m + n].copy_from_slice(&p[j * n..(j + 1) * n]);
    }
    fft_2d(&mut grid, m, false);
    for c in &mut grid {
        *c = Complex64::new(c.norm_sqr(), 0.0);
    }
    fft_2d(&mut grid, m, true);
    // A(0) = the number of disc points squared times the FFT's M² (the
    // unnormalised inverse): dividing by it normalises MTF(0) to 1.
    let zero = grid[0].norm().max(f64::MIN_POSITIVE);
    debug_assert!(count > 0 || zero <= f64::MIN_POSITIVE);
    // Lags along y are rows (j), along x columns (k).
    let lag = |k: usize, along_y: bool| -> f64 {
        if k >= n {
            return 0.0;
        }
        let i = if along_y { k * m } else { k };
        grid[i].norm() / zero
    };
    let curve = |cutoff: f64, along_y: bool| -> Vec<f64> {
        frequencies_lpmm
            .iter()
            .map(|&f| {
                let x = f / cutoff * (n - 1) as f64;
                let k = x.floor() as usize;
                let t = x - k as f64;
                lag(k, along_y) * (1.0 - t) + lag(k + 1, along_y) * t
            })
            .collect()
    };
    let [ft, fs] = w.cutoff_lpmm;
    Mtf {
        frequencies_lpmm: frequencies_lpmm.to_vec(),
        tangential: curve(ft, true),
        sagittal: curve(fs, false),
        diffraction_limit: diffraction_limit(w, frequencies_lpmm),
        cutoff_lpmm: w.cutoff_lpmm,
        sampling: MtfSampling::Fft { grid: n },
    }
}

/// The geometric MTF from the spot: |mean of exp(2πi f y)| over the grid's
/// rays (uniform in the pupil), y their image-plane intercepts
/// (tangential: along y; sagittal: along x), at `frequencies_lpmm`: the
/// ray-optics approximation, fast and valid when aberrations dominate
/// diffraction. None for a synthetic wavefront.
#[must_use]
pub fn geometric_mtf(w: &Wavefront, frequencies_lpmm: &[f64]) -> Option<[Vec<f64>; 2]> {
    let n = w.grid;
    let points: Vec<[f64; 2]> = (0..n * n)
        .filter_map(|i| w.image_ray(i % n, i / n))
        .map(|r| r.offset_mm.to_array())
        .collect();
    if points.is_empty() {
        return None;
    }
    let curve = |axis: usize| {
        frequencies_lpmm
            .iter()
            .map(|&f| {
                let (re, im) = points.iter().fold((0.0, 0.0), |(re, im), p| {
                    let a = std::f64::consts::TAU * f * p[axis];
                    (re + a.cos(), im + a.sin())
                });
                re.hypot(im) / points.len() as f64
            })
            .collect()
    };
    Some([curve(1), curve(0)])
}

/// The MTF at one frequency through focus: (image-plane shift mm, +
/// beyond; tangential; sagittal) for each shift. None for a synthetic
/// wavefront or where the pupil cannot be integrated. The wavefront's own
/// rule ([`mtf_fixed_rule`]): the curve is for seeing where focus is best.
#[must_use]
pub fn through_focus(w: &Wavefront, frequency_lpmm: f64, shifts_mm: &[f64]) -> Option<Vec<[f64; 3]>> {
    shifts_mm
        .iter()
        .map(|&dz| {
            let moved = w.refocused(dz)?;
            let m = mtf_fixed_rule(&moved, &[frequency_lpmm])?;
            Some([dz, m.tangential[0], m.sagittal[0]])
        })
        .collect()
}

/// The pupil function on the N x N grid (zero outside the disc) and the
/// number of disc points.
fn pupil_function(w: &Wavefront) -> (Vec<Complex64>, usize) {
    let n = w.grid;
    let mut p = vec![Complex64::new(0.0, 0.0); n * n];
    let mut count = 0;
    for j in 0..n {
        for k in 0..n {
            if let Some(v) = w.in_disc(k, j) {
                p[j * n + k] = Complex64::from_polar(1.0, -std::f64::consts::TAU * v);
                count += 1;
            }
        }
    }
    (p, count)
}

/// The Strehl ratio of `w` (grid definition, true peak).
#[must_use]
pub fn strehl(w: &Wavefront) -> f64 {
    let n = w.grid;
    let (p, count) = pupil_function(w);
    let m = 2 * n;
    let psf = padded_psf(&p, n, m);
    // Start the search from the brightest few pixels.
    let mut order: Vec<usize> = (0..m * m).collect();
    order.sort_unstable_by(|&a, &b| psf[b].total_cmp(&psf[a]));
    let h = w.spacing();
    let to_uv = |i: usize| {
        let signed = |v: usize| if v >= m / 2 { v as f64 - m as f64 } else { v as f64 };
        (signed(i % m) / (m as f64 * h), signed(i / m) / (m as f64 * h))
    };
    let coords: Vec<f64> = (0..n).map(|k| -1.0 + k as f64 * h).collect();
    let best = order
        .iter()
        .take(3)
        .map(|&i| refine_peak(&p, n, &coords, to_uv(i), 1.0 / (m as f64 * h)))
        .fold(0.0, f64::max);
    best / (count * count) as f64
}

/// |P|-weighted intensity |Σ P exp(-2πi (u x + v y))|^2 at (u, v).
fn intensity(p: &[Complex64], n: usize, coords: &[f64], (u, v): (f64, f64)) -> f64 {
    let ex: Vec<Complex64> = coords
        .iter()
        .map(|&x| Complex64::from_polar(1.0, -std::f64::consts::TAU * u * x))
        .collect();
    let mut total = Complex64::new(0.0, 0.0);
    for (j, &y) in coords.iter().enumerate() {
        let row = &p[j * n..(j + 1) * n];
        let s: Complex64 = row.iter().zip(&ex).map(|(a, b)| a * b).sum();
        total += s * Complex64::from_polar(1.0, -std::f64::consts::TAU * v * y);
    }
    total.norm_sqr()
}

/// A compass search for the local maximum of the intensity from `start`,
/// steps from `step` down to 1/128 of it (near the peak the intensity is
/// quadratic, so the peak value is then good to about 1e-4).
fn refine_peak(p: &[Complex64], n: usize, coords: &[f64], start: (f64, f64), step: f64) -> f64 {
    let mut at = start;
    let mut best = intensity(p, n, coords, at);
    let mut h = step;
    while h > step / 128.0 {
        let mut moved = false;
        for (du, dv) in [(h, 0.0), (-h, 0.0), (0.0, h), (0.0, -h)] {
            let trial = (at.0 + du, at.1 + dv);
            let value = intensity(p, n, coords, trial);
            if value > best {
                (at, best, moved) = (trial, value, true);
            }
        }
        if !moved {
            h *= 0.5;
        }
    }
    best
}

/// |FFT|^2 of the N x N pupil zero-padded to M x M, row-major.
fn padded_psf(p: &[Complex64], n: usize, m: usize) -> Vec<f64> {
    let mut grid = vec![Complex64::new(0.0, 0.0); m * m];
    for j in 0..n {
        grid[j * m..j * m + n].copy_from_slice(&p[j * n..(j + 1) * n]);
    }
    fft_2d(&mut grid, m, false);
    grid.iter().map(Complex64::norm_sqr).collect()
}

/// In-place 2-D FFT of an M x M row-major grid (inverse without scaling).
pub(crate) fn fft_2d(grid: &mut [Complex64], m: usize, inverse: bool) {
    let mut planner = FftPlanner::new();
    let fft = if inverse {
        planner.plan_fft_inverse(m)
    } else {
        planner.plan_fft_forward(m)
    };
    for row in grid.chunks_mut(m) {
        fft.process(row);
    }
    let mut column = vec![Complex64::new(0.0, 0.0); m];
    for k in 0..m {
        for j in 0..m {
            column[j] = grid[j * m + k];
        }
        fft.process(&mut column);
        for j in 0..m {
            grid[j * m + k] = column[j];
        }
    }
}
