//! The wide-angle 22 mm (pbrt file) against independent reference numbers.
use crate::common;

#[test]
fn wide_matches_reference() {
    common::assert_matches_reference("lenses/pbrt/wide.22mm.dat", "wide.22mm");
}
