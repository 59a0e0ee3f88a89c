//! One reading of the physical numbers every command takes, so `--focus-m
//! nan` or `-inf` is an error everywhere instead of meaning infinity in
//! some commands: clap value parsers, each saying what it accepts.

/// A focus distance, metres: a finite number above 0, or `inf` /
/// `infinity` for focus at infinity. NaN, negative and -inf are refused.
pub fn focus_distance_m(text: &str) -> Result<f64, String> {
    let t = text.trim();
    if matches!(
        t.to_ascii_lowercase().as_str(),
        "inf" | "+inf" | "infinity" | "+infinity"
    ) {
        return Ok(f64::INFINITY);
    }
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!(
            "{text:?} is not a distance: a number of metres above 0, or inf for infinity"
        )),
    }
}

/// A finite number above 0 (an f-number, a wavelength, a distance).
pub fn positive(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("{text:?} is not a finite number above 0")),
    }
}

/// The largest exposure change, stops, either way: 2^64 is far past any
/// scene's range, and keeps the scale finite.
pub const MAX_EXPOSURE_EV: f64 = 64.0;

/// An exposure change, stops: finite, within ±[`MAX_EXPOSURE_EV`].
pub fn exposure_ev(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v.abs() <= MAX_EXPOSURE_EV => Ok(v),
        _ => Err(format!(
            "{text:?} is not an exposure: a number of stops from -{MAX_EXPOSURE_EV} to {MAX_EXPOSURE_EV}"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_are_positive_or_infinity_and_nothing_else() {
        assert_eq!(focus_distance_m("2"), Ok(2.0));
        assert_eq!(focus_distance_m("inf"), Ok(f64::INFINITY));
        assert_eq!(focus_distance_m("Infinity"), Ok(f64::INFINITY));
        for bad in ["nan", "NaN", "-inf", "-1", "0", "1e999x", "", "two"] {
            assert!(focus_distance_m(bad).is_err(), "{bad:?}");
        }
        assert!(positive("inf").is_err() && positive("nan").is_err() && positive("-2").is_err());
        assert_eq!(positive("2.8"), Ok(2.8));
        assert!(exposure_ev("nan").is_err() && exposure_ev("1e300").is_err());
        assert_eq!(exposure_ev("-3"), Ok(-3.0));
    }
}
