//! The local model of the merit around a point: the residuals' Jacobian
//! and, for problems of up to [`SECOND_ORDER_MAX`] parameters, the
//! residuals' own curvature Σ r_i ∇²r_i, all by finite differences.
//!
//! A lens-design merit has large residuals at its minimum (spots cannot
//! shrink to nothing), where Gauss-Newton (JᵀJ alone) converges only
//! linearly, crawling along curved valleys for thousands of steps; with
//! the second-order term the step is Newton's and converges in tens.
//! Every probe is independent, so they run in parallel.

use rayon::prelude::*;

use super::problem::Problem;

/// The most parameters for which the second-order term is built (it costs
/// n (n - 1) / 2 evaluations besides the 2 n of the central differences).
pub const SECOND_ORDER_MAX: usize = 40;

/// Relative finite-difference step over the parameter's typical size
/// (see [`super::Variable::step`], which is 1e-6 of it: scaled here).
const STEP_SCALE: f64 = 0.3;

/// The merit's local model at a point.
#[derive(Clone, Debug)]
pub struct LocalModel {
    /// Jacobian columns ∂r/∂x_k.
    pub columns: Vec<Vec<f64>>,
    /// Σ r_i ∂²r_i/∂x_j∂x_k (n x n), when built.
    pub second_order: Option<Vec<Vec<f64>>>,
    /// Evaluations spent.
    pub evaluations: usize,
}

/// The model of `problem` at `x` with residuals `r`.
#[must_use]
pub fn local_model(problem: &Problem, x: &[f64], r: &[f64], second_order: bool) -> LocalModel {
    let n = x.len();
    let h: Vec<f64> = (0..n).map(|k| STEP_SCALE * problem.step(k, x[k])).collect();
    let inside = |k: usize, v: f64| {
        let i = problem.interval(k);
        v >= i.lo && v <= i.hi
    };
    // Per parameter: the two probes of a central difference, or two on one
    // side where a bound is in the way.
    let mut probes: Vec<Vec<f64>> = Vec::new();
    let mut sides = Vec::with_capacity(n);
    for k in 0..n {
        let (a, b) = if inside(k, x[k] - h[k]) && inside(k, x[k] + h[k]) {
            (-h[k], h[k])
        } else if inside(k, x[k] + 2.0 * h[k]) {
            (h[k], 2.0 * h[k])
        } else {
            (-h[k], -2.0 * h[k])
        };
        sides.push((a, b));
        for d in [a, b] {
            let mut p = x.to_vec();
            p[k] += d;
            probes.push(p);
        }
    }
    let pairs: Vec<(usize, usize)> = if second_order {
        (0..n).flat_map(|j| (j + 1..n).map(move |k| (j, k))).collect()
    } else {
        Vec::new()
    };
    // The cross probes step each parameter by its first probe's offset.
    for &(j, k) in &pairs {
        let mut p = x.to_vec();
        p[j] += sides[j].0;
        p[k] += sides[k].0;
        probes.push(p);
    }
    let values: Vec<Option<Vec<f64>>> = probes
        .par_iter()
        .map(|p| problem.evaluate(&problem.project(p)).ok().map(|e| e.residuals))
        .collect();
    let m = r.len();
    let mut columns = Vec::with_capacity(n);
    let mut curvature = vec![vec![0.0; m]; n];
    for k in 0..n {
        let (a, b) = sides[k];
        let (ra, rb) = (&values[2 * k], &values[2 * k + 1]);
        // Quadratic through (0, r), (a, ra), (b, rb): slope at 0 and
        // second derivative.
        let column = match (ra, rb) {
            (Some(ra), Some(rb)) => {
                let mut col = vec![0.0; m];
                for i in 0..m {
                    let (fa, fb) = (ra[i] - r[i], rb[i] - r[i]);
                    col[i] = (fa * b * b - fb * a * a) / (a * b * (b - a));
                    curvature[k][i] = 2.0 * (fb * a - fa * b) / (a * b * (b - a));
                }
                col
            }
            (Some(ra), None) => (0..m).map(|i| (ra[i] - r[i]) / a).collect(),
            (None, Some(rb)) => (0..m).map(|i| (rb[i] - r[i]) / b).collect(),
            (None, None) => vec![0.0; m],
        };
        columns.push(column);
    }
    let second_order = second_order.then(|| {
        let mut s = vec![vec![0.0; n]; n];
        for k in 0..n {
            s[k][k] = (0..m).map(|i| r[i] * curvature[k][i]).sum();
        }
        for (p, &(j, k)) in pairs.iter().enumerate() {
            let (hj, hk) = (sides[j].0, sides[k].0);
            let (Some(rjk), Some(rj), Some(rk)) = (&values[2 * n + p], &values[2 * j], &values[2 * k]) else {
                continue;
            };
            // r(x + hj + hk) - r(x + hj) - r(x + hk) + r(x), over hj hk.
            let v: f64 = (0..m).map(|i| r[i] * (rjk[i] - rj[i] - rk[i] + r[i]) / (hj * hk)).sum();
            s[j][k] = v;
            s[k][j] = v;
        }
        s
    });
    LocalModel {
        columns,
        second_order,
        evaluations: probes.len(),
    }
}
