//! The merit a user gets from one click: small spots over the lens's
//! fields and wavelengths, the focal length held, glass and air kept
//! buildable.

use super::Merit;
use super::context::edge_thickness_mm;
use super::operand::{Kind, Operand, Quantity};
use super::variable::Variable;
use crate::optics::analysis::{Analyzer, fields};
use crate::optics::medium::{C_LINE_UM, D_LINE_UM, F_LINE_UM};
use crate::optics::{FirstOrder, Lens};

/// Rings of the default spot grids (127 rays each).
pub const DEFAULT_RINGS: usize = 6;
/// Weight of each spot operand (a 10 um spot counts as 0.1 mm of EFL).
pub const SPOT_WEIGHT: f64 = 10.0;
/// Thinnest glass centre and edge the default merit allows, mm.
pub const MIN_GLASS_MM: f64 = 1.0;
/// Thinnest air gap at the edge, mm.
pub const MIN_AIR_EDGE_MM: f64 = 0.1;

/// The default merit of `lens`: every curved surface's radius and the
/// film distance vary; operands are the EFL held at its value (weight 1),
/// the RMS spot (6 rings) at the lens's design fields (else 0, 0.7 and 1
/// of the film's full field) and wavelengths (else F, d and C), and
/// centre and edge thicknesses of at least 1 mm in glass and 0.1 mm of
/// air at the edge (a lens already thinner keeps its own as the floor).
#[must_use]
pub fn default_merit(lens: &Lens) -> Merit {
    let mut variables: Vec<Variable> = lens
        .surfaces
        .iter()
        .enumerate()
        .filter(|(_, s)| s.radius_mm.is_finite())
        .map(|(i, _)| Variable::Radius(i + 1))
        .collect();
    variables.push(Variable::FilmDistance);
    let efl = FirstOrder::compute(lens, lens.design_wavelength_um).map_or(f64::NAN, |f| f.efl_mm);
    let mut operands = Vec::new();
    if efl.is_finite() {
        operands.push(Operand::new(Quantity::Efl, efl, 1.0));
    }
    let fields_deg = if lens.fields_deg.is_empty() {
        Analyzer::new(lens, lens.design_wavelength_um)
            .map(|an| fields::fields_deg(&an, lens.film.half_diagonal_mm(), None, &fields::FIELD_FRACTIONS))
            .unwrap_or_else(|_| vec![0.0])
    } else {
        lens.fields_deg.clone()
    };
    let wavelengths = if lens.wavelengths_um.is_empty() {
        vec![F_LINE_UM, D_LINE_UM, C_LINE_UM]
    } else {
        lens.wavelengths_um.clone()
    };
    for &field_deg in &fields_deg {
        for &wavelength_um in &wavelengths {
            operands.push(Operand::new(
                Quantity::RmsSpot {
                    field_deg,
                    wavelength_um,
                    rings: DEFAULT_RINGS,
                },
                0.0,
                SPOT_WEIGHT,
            ));
        }
    }
    let n = lens.surfaces.len();
    for (i, s) in lens.surfaces.iter().enumerate().take(n - 1) {
        let floor = |min: f64, now: Option<f64>| now.filter(|n| n.is_finite()).map_or(min, |n| min.min(n));
        let at_least = |quantity, target| Operand {
            kind: Kind::AtLeast,
            ..Operand::new(quantity, target, 1.0)
        };
        if s.medium.is_air() {
            operands.push(at_least(
                Quantity::EdgeThickness(i + 1),
                floor(MIN_AIR_EDGE_MM, edge_thickness_mm(lens, i).ok()),
            ));
        } else {
            operands.push(at_least(
                Quantity::CenterThickness(i + 1),
                floor(MIN_GLASS_MM, Some(s.thickness_mm)),
            ));
            operands.push(at_least(
                Quantity::EdgeThickness(i + 1),
                floor(MIN_GLASS_MM, edge_thickness_mm(lens, i).ok()),
            ));
        }
    }
    Merit {
        variables,
        bounds: Vec::new(),
        solves: Vec::new(),
        operands,
    }
}
