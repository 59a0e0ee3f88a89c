//! Paraxial ghost trace: the y-nu trace of [`crate::optics::paraxial`]
//! along a folded path.
//!
//! A reflection flips the sign of the index (n' = -n), so the same two
//! rules hold on every leg: refraction nu' = nu - y (n' - n) c and
//! transfer y' = y + Δz nu / n, with Δz the signed axial step (negative
//! on a backward leg, where n is negative too). Backward through a
//! surface the power (-n_before + n_after) c equals the forward one; a
//! reflection arriving forward has power -2 n_before c, arriving backward
//! +2 n_after c.

use super::Step;
use crate::optics::paraxial::ParaxialModel;

/// A paraxial ray after the last surface, in image space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParaxialExit {
    /// Height at the last vertex plane, mm.
    pub y_mm: f64,
    /// Reduced angle n u in image space.
    pub nu: f64,
}

/// Traces the paraxial ray (`y0_mm`, `nu0`) given at the first vertex
/// along `steps`; returns it at the last vertex plane.
#[must_use]
pub fn trace(model: &ParaxialModel, vertex_z_mm: &[f64], steps: &[Step], y0_mm: f64, nu0: f64) -> ParaxialExit {
    let (mut y, mut nu, mut n, mut z) = (y0_mm, nu0, model.indices[0], 0.0);
    for step in steps {
        let k = step.surface;
        y += (vertex_z_mm[k] - z) * nu / n;
        z = vertex_z_mm[k];
        let c = model.curvatures[k];
        let (n_before, n_after) = (model.indices[k], model.indices[k + 1]);
        let n_next = match (step.forward, step.reflect) {
            (true, false) => n_after,
            (false, false) => -n_before,
            (true, true) => -n_before,
            (false, true) => n_after,
        };
        nu -= y * (n_next - n) * c;
        n = n_next;
    }
    let last = vertex_z_mm.len() - 1;
    y += (vertex_z_mm[last] - z) * nu / n;
    ParaxialExit { y_mm: y, nu }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optics::ghost::direct_steps;
    use crate::optics::{Lens, Medium, Surface};

    #[test]
    fn the_unfolded_path_is_the_ordinary_paraxial_trace() {
        let lens = Lens::new(
            "doublet",
            vec![
                Surface::spherical(60.0, 6.0, Medium::Constant { index: 1.6 }, 12.0),
                Surface::spherical(-40.0, 3.0, Medium::Constant { index: 1.7 }, 12.0),
                Surface::spherical(-200.0, 5.0, Medium::Air, 12.0),
                Surface::stop(80.0, 10.0),
            ],
        );
        let model = ParaxialModel::new(&lens, 0.55).unwrap();
        let z = lens.vertex_positions_mm();
        let exit = trace(&model, &z, &direct_steps(lens.surfaces.len()), 5.0, 0.01);
        let last = *model.trace(5.0, 0.01).last().unwrap();
        assert!((exit.y_mm - last.y).abs() < 1e-12);
        assert!((exit.nu - last.nu_after).abs() < 1e-15);
    }
}
