//! Glass substitution: each optimised model glass replaced by the nearest
//! catalogue glass, then the other variables optimised again.

use std::sync::atomic::AtomicBool;

use super::dls::{RunResult, Settings, run};
use super::glass_map::{GlassChange, nearest_glass};
use super::problem::Problem;
use super::variable::Variable;
use super::{Merit, OptimizeError};
use crate::optics::{Glass, Medium};

/// What a substitution did.
#[derive(Clone, Debug)]
pub struct Substitution {
    /// The glasses put in.
    pub changes: Vec<GlassChange>,
    /// The merit with the real glasses before re-optimising.
    pub merit_substituted: f64,
    /// The problem re-optimised (model-glass variables gone).
    pub problem: Problem,
    /// The re-optimisation.
    pub result: RunResult,
}

/// Replaces the model glasses of `problem` at `x` by the nearest of
/// `candidates` and re-optimises the remaining variables; None when the
/// merit varies no glass.
pub fn substitute_glasses(
    problem: &Problem,
    x: &[f64],
    candidates: &[Glass],
    settings: &Settings,
    stop: &AtomicBool,
) -> Result<Option<Substitution>, OptimizeError> {
    let glass_surfaces: Vec<usize> = problem
        .merit()
        .variables
        .iter()
        .filter_map(|v| match v {
            Variable::ModelGlass(s) => Some(*s),
            _ => None,
        })
        .collect();
    if glass_surfaces.is_empty() {
        return Ok(None);
    }
    let (mut lens, _) = problem.lens_at(x).map_err(OptimizeError::Start)?;
    let mut changes = Vec::new();
    for s in glass_surfaces {
        let Medium::Model { nd, vd } = lens.surfaces[s - 1].medium else {
            continue;
        };
        let glass =
            nearest_glass(candidates, nd, vd).ok_or(OptimizeError::Empty("no catalogue glass to substitute"))?;
        changes.push(GlassChange {
            surface: s,
            model: (nd, vd),
            glass: format!("{} {}", glass.maker, glass.name),
            glass_nd_vd: (glass.nd, glass.vd),
        });
        lens.surfaces[s - 1].medium = Medium::Glass(Box::new(glass.clone()));
    }
    let old = problem.merit();
    let merit = Merit {
        variables: old
            .variables
            .iter()
            .filter(|v| !matches!(v, Variable::ModelGlass(_)))
            .copied()
            .collect(),
        bounds: old
            .bounds
            .iter()
            .filter(|b| !matches!(b.variable, Variable::ModelGlass(_)))
            .copied()
            .collect(),
        solves: old.solves.clone(),
        operands: old.operands.clone(),
    };
    let next = Problem::new(&lens, merit, None)?;
    let merit_substituted = next.evaluate(&next.start()).map_err(OptimizeError::Start)?.merit;
    let result = run(&next, settings, stop, &mut |_| {})?;
    Ok(Some(Substitution {
        changes,
        merit_substituted,
        problem: next,
        result,
    }))
}
