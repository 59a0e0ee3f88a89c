//! Reflectance of one lens surface: bare (Fresnel) or with a single-layer
//! quarter-wave MgF2 anti-reflection coating.
//!
//! Unpolarised light: R = (Rs + Rp) / 2. For the layer (index n_c,
//! physical thickness d = λ0 / (4 n_c), λ0 the design wavelength) between
//! the incident medium n0 and the substrate n2, with the Fresnel amplitude
//! coefficients r01 and r12 of its two faces and the phase
//! δ = 2π n_c d cos θ_c / λ = (π / 2)(λ0 / λ) cos θ_c,
//! |r|^2 = (r01^2 + r12^2 + 2 r01 r12 cos 2δ) / (1 + r01^2 r12^2 + 2 r01 r12 cos 2δ)
//! (Born & Wolf, section 1.6.4). At normal incidence and λ = λ0 this is
//! ((n0 n2 - n_c^2) / (n0 n2 + n_c^2))^2. A lossless layer reflects the
//! same from either side, so the formula serves light leaving the glass
//! too.

/// Index of an evaporated MgF2 film in the visible (its small dispersion
/// is left out).
pub const MGF2_INDEX: f64 = 1.38;

/// Default design wavelength of a quarter-wave coating, um (the middle of
/// the visible, where the eye is most sensitive).
pub const DEFAULT_COATING_WAVELENGTH_UM: f64 = 0.55;

/// The finish of one surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Coating {
    /// Bare glass: Fresnel reflection.
    Uncoated,
    /// A quarter-wave layer of MgF2 (n = 1.38) at `design_wavelength_um`.
    MgF2QuarterWave {
        /// Where the layer is a quarter wave thick at normal incidence, um.
        design_wavelength_um: f64,
    },
}

impl Coating {
    /// The usual single-layer coating, quarter-wave at 0.55 um.
    pub const MGF2: Self = Self::MgF2QuarterWave {
        design_wavelength_um: DEFAULT_COATING_WAVELENGTH_UM,
    };
}

/// Power reflectance of a surface between `n_incident` (where the light
/// arrives) and `n_other`, at incidence cosine `cos_i`, for unpolarised
/// light of `wavelength_um`. 1 past the critical angle.
#[must_use]
pub fn reflectance(coating: Coating, cos_i: f64, n_incident: f64, n_other: f64, wavelength_um: f64) -> f64 {
    let sin2_i = (1.0 - cos_i * cos_i).max(0.0);
    let Some(cos_t) = cos_in(n_incident, n_other, sin2_i) else {
        return 1.0;
    };
    match coating {
        Coating::Uncoated => {
            let (rs, rp) = amplitudes(n_incident, cos_i, n_other, cos_t);
            0.5 * (rs * rs + rp * rp)
        }
        Coating::MgF2QuarterWave { design_wavelength_um } => {
            let Some(cos_c) = cos_in(n_incident, MGF2_INDEX, sin2_i) else {
                // The wave cannot enter the layer; lossless, so all of it
                // comes back (the evanescent coupling to the glass is
                // left out).
                return 1.0;
            };
            let two_delta = std::f64::consts::PI * design_wavelength_um / wavelength_um * cos_c;
            let (s01, p01) = amplitudes(n_incident, cos_i, MGF2_INDEX, cos_c);
            let (s12, p12) = amplitudes(MGF2_INDEX, cos_c, n_other, cos_t);
            0.5 * (layer(s01, s12, two_delta) + layer(p01, p12, two_delta))
        }
    }
}

/// Cosine of the angle in a medium of index `n2` reached from `n1` at
/// sin^2 θ1 = `sin2_1`; None past the critical angle.
fn cos_in(n1: f64, n2: f64, sin2_1: f64) -> Option<f64> {
    let sin2_2 = (n1 / n2).powi(2) * sin2_1;
    (sin2_2 <= 1.0).then(|| (1.0 - sin2_2).sqrt())
}

/// Fresnel amplitude reflection coefficients (s, p) from `n1` to `n2`.
fn amplitudes(n1: f64, cos1: f64, n2: f64, cos2: f64) -> (f64, f64) {
    let s = (n1 * cos1 - n2 * cos2) / (n1 * cos1 + n2 * cos2);
    let p = (n2 * cos1 - n1 * cos2) / (n2 * cos1 + n1 * cos2);
    (s, p)
}

/// |r|^2 of a single layer with face coefficients `r01`, `r12` and round
/// trip phase 2δ.
fn layer(r01: f64, r12: f64, two_delta: f64) -> f64 {
    let cross = 2.0 * r01 * r12 * two_delta.cos();
    (r01 * r01 + r12 * r12 + cross) / (1.0 + r01 * r01 * r12 * r12 + cross)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optics::intersect::fresnel_transmittance;

    #[test]
    fn bare_glass_at_normal_incidence_reflects_the_textbook_four_percent() {
        let r = reflectance(Coating::Uncoated, 1.0, 1.0, 1.5, 0.55);
        assert!((r - 0.04).abs() < 1e-15, "{r}");
        // The same from inside the glass.
        let back = reflectance(Coating::Uncoated, 1.0, 1.5, 1.0, 0.55);
        assert!((back - 0.04).abs() < 1e-15, "{back}");
    }

    #[test]
    fn bare_reflectance_is_one_minus_the_tracers_transmittance_at_any_angle() {
        for deg in [0.0_f64, 20.0, 45.0, 70.0, 85.0] {
            let cos_i = deg.to_radians().cos();
            let (n1, n2) = (1.0, 1.7);
            let cos_t = cos_in(n1, n2, 1.0 - cos_i * cos_i).unwrap();
            let t = fresnel_transmittance(cos_i, cos_t, n1, n2);
            let r = reflectance(Coating::Uncoated, cos_i, n1, n2, 0.55);
            assert!((r + t - 1.0).abs() < 1e-12, "{deg} deg: R {r} T {t}");
        }
    }

    #[test]
    fn past_the_critical_angle_everything_is_reflected() {
        // Critical angle glass 1.5 to air: 41.8 degrees.
        let cos_i = 50.0_f64.to_radians().cos();
        assert_eq!(reflectance(Coating::Uncoated, cos_i, 1.5, 1.0, 0.55), 1.0);
        assert_eq!(reflectance(Coating::MGF2, cos_i, 1.5, 1.0, 0.55), 1.0);
    }

    #[test]
    fn a_quarter_wave_layer_at_its_design_wavelength_gives_the_closed_form() {
        for ns in [1.5, 1.62, 1.9] {
            let nc2 = MGF2_INDEX * MGF2_INDEX;
            let expected = ((ns - nc2) / (ns + nc2)).powi(2);
            let r = reflectance(Coating::MGF2, 1.0, 1.0, ns, 0.55);
            assert!((r - expected).abs() < 1e-14, "n {ns}: {r} vs {expected}");
            let bare = reflectance(Coating::Uncoated, 1.0, 1.0, ns, 0.55);
            assert!(r < bare / 2.0, "the coating cuts the reflection: {r} vs {bare}");
        }
        // On n = 1.9 (close to n_c^2) it nearly vanishes.
        assert!(reflectance(Coating::MGF2, 1.0, 1.0, 1.9, 0.55) < 1e-4);
    }

    #[test]
    fn away_from_its_design_wavelength_the_coating_reflects_more() {
        let at = reflectance(Coating::MGF2, 1.0, 1.0, 1.52, 0.55);
        for w in [0.42, 0.68] {
            let off = reflectance(Coating::MGF2, 1.0, 1.0, 1.52, w);
            assert!(off > at, "{w} um: {off} vs {at}");
            assert!(off < reflectance(Coating::Uncoated, 1.0, 1.0, 1.52, w));
        }
    }

    #[test]
    fn a_layer_of_the_substrates_own_index_changes_nothing() {
        // With r12 = 0 the layer is index-matched: bare Fresnel of 1.0|1.38.
        let r = reflectance(Coating::MGF2, 0.8, 1.0, MGF2_INDEX, 0.5);
        let bare = reflectance(Coating::Uncoated, 0.8, 1.0, MGF2_INDEX, 0.5);
        assert!((r - bare).abs() < 1e-14);
    }
}
