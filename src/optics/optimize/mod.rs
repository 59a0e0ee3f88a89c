//! Lens optimisation: variables, solves and pick-ups, operands, and damped
//! least squares over them.
//!
//! A [`Merit`] says what may change ([`Variable`], with [`Bound`]s), what
//! is set from other numbers before every evaluation ([`Solve`]) and what
//! is wanted ([`Operand`]: a [`Quantity`], a target and a weight). The
//! merit value is the sum of (weight x (value - target))^2 over the
//! operands (an inequality operand counts only while it is broken). A
//! [`Problem`] binds a merit to a start lens; [`run`] minimises it by
//! Levenberg-Marquardt with bounds ([`dls`]), and [`Problem::finish`]
//! turns the best parameters into the lens to keep.
//!
//! Apertures: a surface whose clear aperture is automatic
//! ([`crate::optics::Surface::automatic_aperture`]) and a stop that floats
//! on a fixed entrance pupil clip none of the operands' rays; during the
//! run their sizes follow the paraxial beam (for the geometry checks), and
//! [`Problem::finish`] re-sizes them from real rays. Apertures the lens
//! fixes clip, and every evaluation counts the rays they stop.

pub mod default_merit;
pub mod dls;
pub mod glass_map;
pub mod global;
pub mod model;
pub mod operand;
pub mod solve;
pub mod spot;
pub mod substitute;
pub mod variable;

mod context;
mod problem;

pub use default_merit::default_merit;
pub use dls::{Iteration, RunResult, Settings, StopReason, run};
pub use glass_map::{GlassChange, GlassMap, nearest_glass};
pub use global::{GlobalResult, GlobalSettings, global_search};
pub use operand::{Kind, Operand, Orientation, Quantity, SeidelTerm};
pub use problem::{Evaluation, Problem};
pub use solve::Solve;
pub use substitute::{Substitution, substitute_glasses};
pub use variable::{Bound, Variable};

use serde::{Deserialize, Serialize};

/// A merit function and what it may change: the content of a merit file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Merit {
    /// The variables, in the order the optimiser reports them.
    pub variables: Vec<Variable>,
    /// Ranges of some of the variables.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub bounds: Vec<Bound>,
    /// Solves and pick-ups, applied before every evaluation.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub solves: Vec<Solve>,
    /// The operands.
    pub operands: Vec<Operand>,
}

/// Why a problem cannot be set up or run. Each names the entry at fault.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OptimizeError {
    /// The start lens is not valid.
    #[error("the start lens: {0}")]
    Lens(#[from] crate::optics::LensError),
    /// A variable (or its bound) that cannot be.
    #[error("variable {variable}: {reason}")]
    Variable {
        /// The variable, as the merit file spells it.
        variable: String,
        /// Why.
        reason: String,
    },
    /// A solve that cannot be.
    #[error("solve {solve}: {reason}")]
    Solve {
        /// The solve.
        solve: String,
        /// Why.
        reason: String,
    },
    /// An operand that cannot be.
    #[error("operand {index} ({quantity}): {reason}")]
    Operand {
        /// Its position in the list, 1-based.
        index: usize,
        /// The quantity.
        quantity: String,
        /// Why.
        reason: String,
    },
    /// The merit has no variables or no operands.
    #[error("{0}")]
    Empty(&'static str),
    /// The start lens cannot be evaluated.
    #[error("the start lens cannot be evaluated: {0}")]
    Start(String),
}
