//! The `optimize` report: the merit and every operand and variable before
//! and after a run, as plain serialisable data.

use serde::Serialize;

use crate::optics::optimize::{GlassChange, Kind, Problem, RunResult};

/// One operand before and after.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OperandRow {
    /// The quantity, as the merit file spells it.
    pub quantity: String,
    /// Equal, AtLeast or AtMost.
    pub kind: &'static str,
    /// Its target.
    pub target: f64,
    /// Its weight.
    pub weight: f64,
    /// The value at the start.
    pub start: f64,
    /// The value at the end.
    #[serde(rename = "final")]
    pub final_value: f64,
    /// Its share of the final merit, 0..1 (null for a zero merit).
    pub share: Option<f64>,
}

/// One variable before and after (a model glass is two rows, nd and Vd).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VariableRow {
    /// The variable, as the merit file spells it (".nd"/".vd" for a glass).
    pub variable: String,
    /// Its value at the start (a radius in mm, infinity written as null).
    pub start: Option<f64>,
    /// Its value at the end.
    #[serde(rename = "final")]
    pub final_value: Option<f64>,
}

/// A glass substitution.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GlassRow {
    /// The surface the glass follows (1-based).
    pub surface: usize,
    /// The optimised model nd and Vd.
    pub model_nd: f64,
    /// Model Vd.
    pub model_vd: f64,
    /// The catalogue glass.
    pub glass: String,
    /// Its nd.
    pub glass_nd: f64,
    /// Its Vd.
    pub glass_vd: f64,
}

/// The whole report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OptimizeReport {
    /// The lens's name.
    pub lens: String,
    /// Merit at the start.
    pub merit_start: f64,
    /// Merit at the end.
    pub merit_final: f64,
    /// Iterations (Jacobians), substitution's re-optimisation included.
    pub iterations: usize,
    /// Merit evaluations, Jacobian columns included.
    pub evaluations: usize,
    /// Wall time of the run(s), s.
    pub seconds: f64,
    /// Why it stopped.
    pub stop: &'static str,
    /// The merit after each iteration (the substitution's re-optimisation
    /// appended).
    pub history: Vec<f64>,
    /// Rays of the spot operands that the lens's fixed apertures stopped,
    /// at the start and at the end.
    pub rays_clipped_start: usize,
    /// At the end.
    pub rays_clipped_final: usize,
    /// The operands.
    pub operands: Vec<OperandRow>,
    /// The variables.
    pub variables: Vec<VariableRow>,
    /// Glass substitutions (empty without).
    pub glass_substitutions: Vec<GlassRow>,
    /// The merit with the catalogue glasses before re-optimising (null
    /// without a substitution).
    pub merit_substituted: Option<f64>,
    /// A global search (`--global N`): the runs' final merits (null for
    /// a start that could not be drawn) and which was best (0: from the
    /// lens's own start); null for one local run.
    pub global: Option<GlobalRow>,
    /// What setting up and finishing the run said.
    pub notes: Vec<String>,
}

/// A global search's runs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GlobalRow {
    /// Runs in all.
    pub starts: usize,
    /// The best run, 0-based (0: the lens's own start).
    pub best_start: usize,
    /// Each run's final merit.
    pub merits: Vec<Option<f64>>,
}

fn kind_name(kind: Kind) -> &'static str {
    match kind {
        Kind::Equal => "Equal",
        Kind::AtLeast => "AtLeast",
        Kind::AtMost => "AtMost",
    }
}

/// The report of a run of `problem` (the start of `first`, the end of
/// `last`: the same run, or a run and its glass substitution's).
#[must_use]
pub fn report(problem: &Problem, first: &RunResult, last_problem: &Problem, last: &RunResult) -> OptimizeReport {
    let merit = problem.merit();
    let total = last.best.merit;
    let operands = merit
        .operands
        .iter()
        .enumerate()
        .map(|(i, op)| OperandRow {
            quantity: op.quantity.label(),
            kind: kind_name(op.kind),
            target: op.target,
            weight: op.weight,
            start: first.start.values[i],
            final_value: last.best.values[i],
            share: (total > 0.0).then(|| last.best.residuals[i].powi(2) / total),
        })
        .collect();
    let variables = (0..problem.dimension())
        .map(|k| {
            let (v, c) = problem.parameter(k);
            let show = |x: f64| {
                let value = if matches!(v, crate::optics::optimize::Variable::Radius(_)) {
                    crate::optics::optimize::variable::radius_from_curvature(x)
                } else {
                    x
                };
                value.is_finite().then_some(value)
            };
            let name = match (v.dimension(), c) {
                (2, 0) => format!("{}.nd", v.label()),
                (2, _) => format!("{}.vd", v.label()),
                _ => v.label(),
            };
            // After a substitution the glass is fixed: its final value is
            // the optimised model's.
            let final_x = (0..last_problem.dimension())
                .find(|&j| last_problem.parameter(j) == (v, c))
                .map_or(first.x[k], |j| last.x[j]);
            VariableRow {
                variable: name,
                start: show(first.start_x[k]),
                final_value: show(final_x),
            }
        })
        .collect();
    OptimizeReport {
        lens: problem.start_lens().name.clone(),
        merit_start: first.start.merit,
        merit_final: total,
        iterations: 0,
        evaluations: 0,
        seconds: 0.0,
        stop: last.stop.describe(),
        history: first.history.clone(),
        rays_clipped_start: first.start.clipped_rays,
        rays_clipped_final: last.best.clipped_rays,
        operands,
        variables,
        glass_substitutions: Vec::new(),
        merit_substituted: None,
        global: None,
        notes: problem.notes().to_vec(),
    }
}

/// The rows of glass substitutions.
#[must_use]
pub fn glass_rows(changes: &[GlassChange]) -> Vec<GlassRow> {
    changes
        .iter()
        .map(|c| GlassRow {
            surface: c.surface,
            model_nd: c.model.0,
            model_vd: c.model.1,
            glass: c.glass.clone(),
            glass_nd: c.glass_nd_vd.0,
            glass_vd: c.glass_nd_vd.1,
        })
        .collect()
}
