//! The working aperture: setting the stop's semi-aperture from an f-number.
//!
//! The stop surface's clear semi-aperture in the prescription is the lens
//! wide open. Stopping down scales it so the paraxial entrance pupil gives
//! EFL / EPD = N at the design wavelength (the pupil scales linearly with
//! the stop).

use super::error::LensError;
use super::lens::Lens;
use super::paraxial::FirstOrder;

/// `lens` with its stop closed to `f_number`; an f-number faster than wide
/// open (or not positive) is an error.
pub fn stop_down(lens: &Lens, f_number: f64) -> Result<Lens, LensError> {
    let first = FirstOrder::compute(lens, lens.design_wavelength_um)?;
    let wide_open = first.f_number;
    // A hair of tolerance so "f/2.03 on an f/2.03 lens" is not refused.
    if !(f_number.is_finite() && f_number > 0.0 && f_number >= wide_open * (1.0 - 1e-9)) {
        return Err(LensError::FStopTooFast {
            requested: f_number,
            wide_open,
        });
    }
    let stop = lens.stop_index().ok_or(LensError::NoStop)?;
    let mut out = lens.clone();
    out.surfaces[stop].semi_aperture_mm *= (wide_open / f_number).min(1.0);
    out.f_stop = Some(f_number);
    Ok(out)
}

/// The lens as it is used: stopped down to its `f_stop` when one is set.
pub fn working_lens(lens: &Lens) -> Result<Lens, LensError> {
    match lens.f_stop {
        Some(n) => stop_down(lens, n),
        None => Ok(lens.clone()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optics::medium::Medium;
    use crate::optics::surface::Surface;

    fn lens() -> Lens {
        let mut front = Surface::spherical(50.0, 5.0, Medium::Constant { index: 1.5 }, 10.0);
        front.is_stop = true;
        Lens::new("s", vec![front, Surface::spherical(-50.0, 0.0, Medium::Air, 10.0)])
    }

    #[test]
    fn stopping_down_gives_the_f_number_asked_for() {
        let l = lens();
        let open = FirstOrder::compute(&l, l.design_wavelength_um).unwrap().f_number;
        let closed = stop_down(&l, 2.0 * open).unwrap();
        let n = FirstOrder::compute(&closed, closed.design_wavelength_um)
            .unwrap()
            .f_number;
        assert!((n - 2.0 * open).abs() < 1e-12, "{n}");
        assert_eq!(closed.surfaces[0].semi_aperture_mm, 5.0);
    }

    #[test]
    fn faster_than_wide_open_is_refused() {
        let l = lens();
        assert!(matches!(stop_down(&l, 0.5), Err(LensError::FStopTooFast { .. })));
        assert!(matches!(stop_down(&l, f64::NAN), Err(LensError::FStopTooFast { .. })));
        assert_eq!(working_lens(&l).unwrap(), l);
    }
}
