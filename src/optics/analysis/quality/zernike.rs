//! A Zernike fit of the wavefront: the 37 Fringe (University of Arizona)
//! polynomials, unnormalised (Z4 = 2ρ² - 1, Z9 = 6ρ⁴ - 6ρ² + 1, ...),
//! angle θ from +Px toward +Py, coefficients in waves, by least squares
//! over the pupil grid's disc points.

use super::wavefront::Wavefront;

/// Terms in the fit.
pub const TERMS: usize = 37;

/// (n, m, part) of Fringe term j (1-based at index j - 1); part 0 is
/// rotationally symmetric, 1 cos mθ, 2 sin mθ.
const FRINGE: [(u32, u32, u8); TERMS] = [
    (0, 0, 0),
    (1, 1, 1),
    (1, 1, 2),
    (2, 0, 0),
    (2, 2, 1),
    (2, 2, 2),
    (3, 1, 1),
    (3, 1, 2),
    (4, 0, 0),
    (3, 3, 1),
    (3, 3, 2),
    (4, 2, 1),
    (4, 2, 2),
    (5, 1, 1),
    (5, 1, 2),
    (6, 0, 0),
    (4, 4, 1),
    (4, 4, 2),
    (5, 3, 1),
    (5, 3, 2),
    (6, 2, 1),
    (6, 2, 2),
    (7, 1, 1),
    (7, 1, 2),
    (8, 0, 0),
    (5, 5, 1),
    (5, 5, 2),
    (6, 4, 1),
    (6, 4, 2),
    (7, 3, 1),
    (7, 3, 2),
    (8, 2, 1),
    (8, 2, 2),
    (9, 1, 1),
    (9, 1, 2),
    (10, 0, 0),
    (12, 0, 0),
];

/// What a Fringe term is called.
#[must_use]
pub fn term_name(j: usize) -> &'static str {
    match j {
        1 => "piston",
        2 => "tilt x",
        3 => "tilt y",
        4 => "defocus",
        5 => "astigmatism 0°",
        6 => "astigmatism 45°",
        7 => "coma x",
        8 => "coma y",
        9 => "spherical",
        10 => "trefoil x",
        11 => "trefoil y",
        16 => "secondary spherical",
        25 => "tertiary spherical",
        _ => "",
    }
}

fn factorial(n: u32) -> f64 {
    (1..=n).map(f64::from).product()
}

/// The radial polynomial R_n^m(ρ).
fn radial(n: u32, m: u32, rho: f64) -> f64 {
    (0..=(n - m) / 2)
        .map(|k| {
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            sign * factorial(n - k) / (factorial(k) * factorial((n + m) / 2 - k) * factorial((n - m) / 2 - k))
                * rho.powi((n - 2 * k) as i32)
        })
        .sum()
}

/// Fringe term j (1-based) at pupil point (x, y).
#[must_use]
pub fn fringe(j: usize, x: f64, y: f64) -> f64 {
    let (n, m, part) = FRINGE[j - 1];
    let rho = x.hypot(y);
    let theta = y.atan2(x);
    let angular = match part {
        1 => (f64::from(m) * theta).cos(),
        2 => (f64::from(m) * theta).sin(),
        _ => 1.0,
    };
    radial(n, m, rho) * angular
}

/// Every term at one point at once, from shared powers of ρ and angles
/// (the fit evaluates 37 terms at thousands of points).
fn all_terms(x: f64, y: f64, out: &mut [f64; TERMS]) {
    static RADIAL: std::sync::LazyLock<Vec<Vec<(usize, f64)>>> = std::sync::LazyLock::new(|| {
        FRINGE
            .iter()
            .map(|&(n, m, _)| {
                (0..=(n - m) / 2)
                    .map(|k| {
                        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                        let c = sign * factorial(n - k)
                            / (factorial(k) * factorial((n + m) / 2 - k) * factorial((n - m) / 2 - k));
                        ((n - 2 * k) as usize, c)
                    })
                    .collect()
            })
            .collect()
    });
    let rho = x.hypot(y);
    let mut powers = [1.0; 13];
    for k in 1..13 {
        powers[k] = powers[k - 1] * rho;
    }
    let theta = y.atan2(x);
    let (mut cos, mut sin) = ([1.0; 6], [0.0; 6]);
    for m in 1..6 {
        (sin[m], cos[m]) = (m as f64 * theta).sin_cos();
    }
    for (j, &(_, m, part)) in FRINGE.iter().enumerate() {
        let r: f64 = RADIAL[j].iter().map(|&(p, c)| c * powers[p]).sum();
        out[j] = r * match part {
            1 => cos[m as usize],
            2 => sin[m as usize],
            _ => 1.0,
        };
    }
}

/// A Zernike fit.
#[derive(Clone, Debug, PartialEq)]
pub struct ZernikeFit {
    /// Fringe coefficients Z1..Z37, waves.
    pub coefficients: Vec<f64>,
    /// RMS of the wavefront minus the fit, waves.
    pub residual_rms_waves: f64,
}

impl ZernikeFit {
    /// RMS of the wavefront with piston and the listed terms (1-based)
    /// removed, from the fit (the residual counted in).
    #[must_use]
    pub fn rms_without(&self, w: &Wavefront, terms: &[usize]) -> f64 {
        let mut sum = (0.0, 0.0, 0usize);
        for (x, y, v) in disc_points(w) {
            let removed: f64 = terms.iter().map(|&j| self.coefficients[j - 1] * fringe(j, x, y)).sum();
            let r = v - removed;
            sum = (sum.0 + r, sum.1 + r * r, sum.2 + 1);
        }
        let n = sum.2.max(1) as f64;
        let mean = sum.0 / n;
        (sum.1 / n - mean * mean).max(0.0).sqrt()
    }
}

fn disc_points(w: &Wavefront) -> impl Iterator<Item = (f64, f64, f64)> + '_ {
    let n = w.grid;
    let h = w.spacing();
    (0..n * n).filter_map(move |i| {
        let (k, j) = (i % n, i / n);
        let v = w.in_disc(k, j)?;
        Some((-1.0 + k as f64 * h, -1.0 + j as f64 * h, v))
    })
}

/// The least-squares fit of `w` by the 37 Fringe terms; None when the
/// normal equations are singular (too few points).
#[must_use]
pub fn fit(w: &Wavefront) -> Option<ZernikeFit> {
    let mut ata = vec![0.0; TERMS * TERMS];
    let mut atb = vec![0.0; TERMS];
    let mut row = [0.0; TERMS];
    for (x, y, v) in disc_points(w) {
        all_terms(x, y, &mut row);
        for a in 0..TERMS {
            atb[a] += row[a] * v;
            for b in 0..=a {
                ata[a * TERMS + b] += row[a] * row[b];
            }
        }
    }
    let coefficients = cholesky_solve(&mut ata, &mut atb)?;
    let (mut sum, mut count) = (0.0, 0usize);
    for (x, y, v) in disc_points(w) {
        all_terms(x, y, &mut row);
        let f: f64 = coefficients.iter().zip(&row).map(|(c, z)| c * z).sum();
        sum += (v - f).powi(2);
        count += 1;
    }
    Some(ZernikeFit {
        coefficients,
        residual_rms_waves: (sum / count.max(1) as f64).sqrt(),
    })
}

/// Solves the symmetric positive-definite system whose lower triangle is
/// in `a` (row-major, TERMS x TERMS).
fn cholesky_solve(a: &mut [f64], b: &mut [f64]) -> Option<Vec<f64>> {
    let n = TERMS;
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if d <= 1e-12 {
            return None;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i * n + k] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[k * n + i] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    Some(b.to_vec())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optics::analysis::quality::PupilSampling;

    #[test]
    fn fringe_terms_are_the_textbook_polynomials() {
        let (x, y) = (0.3, -0.5);
        let r2 = x * x + y * y;
        assert!((fringe(4, x, y) - (2.0 * r2 - 1.0)).abs() < 1e-12);
        assert!((fringe(8, x, y) - (3.0 * r2 - 2.0) * y).abs() < 1e-12);
        assert!((fringe(9, x, y) - (6.0 * r2 * r2 - 6.0 * r2 + 1.0)).abs() < 1e-12);
        assert!((fringe(5, x, y) - (x * x - y * y)).abs() < 1e-12);
        assert!((fringe(37, 1.0, 0.0) - 1.0).abs() < 1e-9, "every R_n^0 is 1 at the rim");
    }

    #[test]
    fn a_wavefront_made_of_terms_is_fitted_back_exactly() {
        let sampling = PupilSampling {
            grid: 64,
            rim_points: 64,
            mtf_nodes: 96,
        };
        let w = Wavefront::from_fn(sampling, 0.55, [100.0, 100.0], |x, y| {
            0.7 * fringe(4, x, y) - 0.3 * fringe(8, x, y) + 0.12 * fringe(9, x, y) + 2.0 * fringe(3, x, y)
        });
        let f = fit(&w).unwrap();
        for (j, want) in [(3, 2.0), (4, 0.7), (8, -0.3), (9, 0.12), (7, 0.0), (16, 0.0)] {
            assert!(
                (f.coefficients[j - 1] - want).abs() < 1e-9,
                "Z{j}: {}",
                f.coefficients[j - 1]
            );
        }
        assert!(f.residual_rms_waves < 1e-9);
        // Without tilt and defocus what is left is coma and spherical.
        let left = f.rms_without(&w, &[2, 3, 4]);
        let direct = Wavefront::from_fn(sampling, 0.55, [100.0, 100.0], |x, y| {
            -0.3 * fringe(8, x, y) + 0.12 * fringe(9, x, y)
        })
        .rms_waves;
        assert!((left - direct).abs() < 1e-9, "{left} vs {direct}");
    }
}
