//! Damped least squares (Levenberg-Marquardt) with bounds.
//!
//! Each iteration builds the local model of the merit ([`super::model`]:
//! the Jacobian of the residuals by central differences and, for up to 40
//! parameters, the residuals' second-order term, every probe in parallel),
//! then solves (H + λ D) δ = -Jᵀr, H = JᵀJ (+ Σ r ∇²r) and D the diagonal
//! of JᵀJ. Parameters at a bound that the step would push out of it are
//! held for that step; the rest is clipped to the bounds and projected
//! into the glass map. A step that raises the merit, breaks a hard bound
//! or makes the design unphysical is refused and λ grows (Nielsen's rule
//! on the ratio of actual to predicted decrease); a good one shrinks it.
//! The result depends only on the inputs: the probes are independent.

use std::sync::atomic::{AtomicBool, Ordering};

use super::OptimizeError;
use super::model::{LocalModel, SECOND_ORDER_MAX, local_model};
use super::problem::{Evaluation, Problem};

/// When to stop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// The most iterations (Jacobians).
    pub max_iterations: usize,
    /// Stop when the merit falls by less than this fraction over
    /// [`Settings::patience`] accepted steps in a row.
    pub relative_tolerance: f64,
    /// Accepted steps in a row below the tolerance before stopping.
    pub patience: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            max_iterations: 200,
            relative_tolerance: 1e-7,
            patience: 3,
        }
    }
}

/// Why a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// The merit stopped falling (relative change below the tolerance).
    Converged,
    /// No step in any damping lowered the merit: a minimum in the bounds.
    NoDescent,
    /// The iteration limit.
    MaxIterations,
    /// The user asked to stop.
    Stopped,
}

impl StopReason {
    /// For reports.
    #[must_use]
    pub fn describe(self) -> &'static str {
        match self {
            Self::Converged => "converged (the merit stopped falling)",
            Self::NoDescent => "no step lowers the merit (a local minimum)",
            Self::MaxIterations => "the iteration limit",
            Self::Stopped => "stopped by the user",
        }
    }
}

/// What each iteration reports.
#[derive(Clone, Debug, PartialEq)]
pub struct Iteration {
    /// 1-based.
    pub iteration: usize,
    /// The best merit so far.
    pub merit: f64,
    /// Evaluations so far.
    pub evaluations: usize,
    /// The damping λ after the iteration.
    pub damping: f64,
    /// The best parameters so far.
    pub x: Vec<f64>,
    /// The best evaluation so far.
    pub evaluation: Evaluation,
}

/// The outcome of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    /// The start parameters and evaluation.
    pub start_x: Vec<f64>,
    /// The start's evaluation.
    pub start: Evaluation,
    /// The best parameters found.
    pub x: Vec<f64>,
    /// Their evaluation.
    pub best: Evaluation,
    /// Iterations done.
    pub iterations: usize,
    /// Merit evaluations done (Jacobian columns included).
    pub evaluations: usize,
    /// Why it stopped.
    pub stop: StopReason,
    /// The merit after each iteration.
    pub history: Vec<f64>,
}

const LAMBDA_START: f64 = 1e-3;
const LAMBDA_MIN: f64 = 1e-12;
const LAMBDA_MAX: f64 = 1e10;

/// Minimises the problem's merit from its start. `stop` is polled between
/// evaluations; `observe` hears each iteration.
pub fn run(
    problem: &Problem,
    settings: &Settings,
    stop: &AtomicBool,
    observe: &mut dyn FnMut(&Iteration),
) -> Result<RunResult, OptimizeError> {
    let start_x = problem.start();
    let start = problem.evaluate(&start_x).map_err(OptimizeError::Start)?;
    // Hard bounds the start breaks are penalised until they hold.
    let mut held: Vec<bool> = start.hard_broken.iter().map(|b| !b).collect();
    let mut x = start_x.clone();
    let mut best = start.clone();
    let mut evaluations = 1;
    let mut lambda = LAMBDA_START;
    let mut nu = 2.0;
    let mut quiet_steps = 0;
    let mut history = Vec::new();
    let mut reason = StopReason::MaxIterations;
    let mut iterations = 0;
    while iterations < settings.max_iterations {
        if stop.load(Ordering::Relaxed) {
            reason = StopReason::Stopped;
            break;
        }
        if best.merit == 0.0 {
            reason = StopReason::Converged;
            break;
        }
        iterations += 1;
        let model = local_model(problem, &x, &best.residuals, problem.dimension() <= SECOND_ORDER_MAX);
        evaluations += model.evaluations;
        let mut accepted = None;
        while lambda <= LAMBDA_MAX {
            if stop.load(Ordering::Relaxed) {
                break;
            }
            let Some((trial_x, predicted)) = step(problem, &x, &best.residuals, &model, lambda) else {
                lambda *= nu;
                nu *= 2.0;
                continue;
            };
            evaluations += 1;
            let acceptable = problem
                .evaluate(&trial_x)
                .ok()
                .filter(|e| e.merit < best.merit && !e.hard_broken.iter().zip(&held).any(|(broken, h)| *broken && *h));
            match acceptable {
                Some(e) => {
                    // Nielsen: shrink λ the more the model was right.
                    let rho = if predicted > 0.0 {
                        (best.merit - e.merit) / predicted
                    } else {
                        0.0
                    };
                    lambda = (lambda * (1.0 / 3.0f64).max(1.0 - (2.0 * rho - 1.0).powi(3))).max(LAMBDA_MIN);
                    nu = 2.0;
                    accepted = Some((trial_x, e));
                    break;
                }
                None => {
                    lambda *= nu;
                    nu *= 2.0;
                }
            }
        }
        let Some((new_x, e)) = accepted else {
            reason = if stop.load(Ordering::Relaxed) {
                StopReason::Stopped
            } else {
                StopReason::NoDescent
            };
            history.push(best.merit);
            break;
        };
        let fall = (best.merit - e.merit) / best.merit;
        for (h, broken) in held.iter_mut().zip(&e.hard_broken) {
            *h |= !broken;
        }
        x = new_x;
        best = e;
        history.push(best.merit);
        observe(&Iteration {
            iteration: iterations,
            merit: best.merit,
            evaluations,
            damping: lambda,
            x: x.clone(),
            evaluation: best.clone(),
        });
        quiet_steps = if fall < settings.relative_tolerance {
            quiet_steps + 1
        } else {
            0
        };
        if quiet_steps >= settings.patience {
            reason = StopReason::Converged;
            break;
        }
    }
    Ok(RunResult {
        start_x,
        start,
        x,
        best,
        iterations,
        evaluations,
        stop: reason,
        history,
    })
}

/// The damped step from `x` and the decrease of the merit the model
/// predicts for it, with parameters held at bounds they would leave,
/// clipped and projected; None when the damped model is not positive
/// definite (λ must grow).
fn step(problem: &Problem, x: &[f64], r: &[f64], model: &LocalModel, lambda: f64) -> Option<(Vec<f64>, f64)> {
    let n = model.columns.len();
    let mut free: Vec<bool> = vec![true; n];
    for _ in 0..=n {
        let idx: Vec<usize> = (0..n).filter(|&k| free[k]).collect();
        if idx.is_empty() {
            return None;
        }
        let delta = solve_damped(&idx, model, r, lambda)?;
        // Hold parameters at a bound the step pushes outward.
        let mut changed = false;
        for (j, &k) in idx.iter().enumerate() {
            let i = problem.interval(k);
            if (x[k] <= i.lo && delta[j] < 0.0) || (x[k] >= i.hi && delta[j] > 0.0) {
                free[k] = false;
                changed = true;
            }
        }
        if changed {
            continue;
        }
        let mut out = x.to_vec();
        for (j, &k) in idx.iter().enumerate() {
            out[k] += delta[j];
        }
        let out = problem.project(&out);
        let taken: Vec<f64> = (0..n).map(|k| out[k] - x[k]).collect();
        return Some((out, predicted_decrease(model, r, &taken)));
    }
    None
}

/// The model's decrease of Σ r² for the step δ: -(2 rᵀJδ + δᵀHδ).
fn predicted_decrease(model: &LocalModel, r: &[f64], delta: &[f64]) -> f64 {
    let m = r.len();
    let jd: Vec<f64> = (0..m)
        .map(|i| model.columns.iter().zip(delta).map(|(c, d)| c[i] * d).sum())
        .collect();
    let linear: f64 = r.iter().zip(&jd).map(|(a, b)| a * b).sum();
    let mut quadratic: f64 = jd.iter().map(|v| v * v).sum();
    if let Some(s) = &model.second_order {
        for (j, dj) in delta.iter().enumerate() {
            for (k, dk) in delta.iter().enumerate() {
                quadratic += dj * s[j][k] * dk;
            }
        }
    }
    -(2.0 * linear + quadratic)
}

/// Solves (H + λ D) δ = -Jᵀr over the parameters `idx`, D the diagonal of
/// JᵀJ (floored, so a parameter without effect does not make it
/// singular), by Cholesky: None when the matrix is not positive definite.
fn solve_damped(idx: &[usize], model: &LocalModel, r: &[f64], lambda: f64) -> Option<Vec<f64>> {
    let columns = &model.columns;
    let m = idx.len();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(p, q)| p * q).sum::<f64>();
    let mut a = vec![vec![0.0; m]; m];
    let mut g = vec![0.0; m];
    for (p, &i) in idx.iter().enumerate() {
        g[p] = -dot(&columns[i], r);
        for (q, &j) in idx.iter().enumerate().skip(p) {
            let v = dot(&columns[i], &columns[j]);
            a[p][q] = v;
            a[q][p] = v;
        }
    }
    let largest = (0..m).map(|p| a[p][p]).fold(0.0, f64::max);
    if largest <= 0.0 {
        return None;
    }
    let diagonal: Vec<f64> = (0..m).map(|p| a[p][p].max(1e-12 * largest)).collect();
    if let Some(s) = &model.second_order {
        for (p, &i) in idx.iter().enumerate() {
            for (q, &j) in idx.iter().enumerate() {
                a[p][q] += s[i][j];
            }
        }
    }
    for (p, row) in a.iter_mut().enumerate() {
        row[p] += lambda * diagonal[p];
    }
    cholesky_solve(a, g)
}

/// Solves the symmetric system by Cholesky; None unless positive definite.
fn cholesky_solve(mut a: Vec<Vec<f64>>, b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    for j in 0..n {
        let d = a[j][j] - (0..j).map(|k| a[j][k] * a[j][k]).sum::<f64>();
        if !(d > 0.0 && d.is_finite()) {
            return None;
        }
        let l = d.sqrt();
        a[j][j] = l;
        for i in j + 1..n {
            a[i][j] = (a[i][j] - (0..j).map(|k| a[i][k] * a[j][k]).sum::<f64>()) / l;
        }
    }
    let mut y = vec![0.0; n];
    for i in 0..n {
        y[i] = (b[i] - (0..i).map(|k| a[i][k] * y[k]).sum::<f64>()) / a[i][i];
    }
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        x[i] = (y[i] - (i + 1..n).map(|k| a[k][i] * x[k]).sum::<f64>()) / a[i][i];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::cholesky_solve;

    #[test]
    fn cholesky_solves_and_refuses_indefinite_systems() {
        let a = vec![vec![4.0, 2.0, 0.0], vec![2.0, 5.0, 1.0], vec![0.0, 1.0, 3.0]];
        let x = cholesky_solve(a.clone(), vec![8.0, 15.0, 11.0]).unwrap();
        for (row, want) in a.iter().zip([8.0, 15.0, 11.0]) {
            let got: f64 = row.iter().zip(&x).map(|(p, q)| p * q).sum();
            assert!((got - want).abs() < 1e-12, "{x:?}");
        }
        assert!(cholesky_solve(vec![vec![1.0, 2.0], vec![2.0, 1.0]], vec![1.0, 1.0]).is_none());
    }
}
