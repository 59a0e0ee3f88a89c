//! The double Gauss 50 mm (pbrt file) against independent reference numbers.
use crate::common;

#[test]
fn dgauss_matches_reference() {
    common::assert_matches_reference("lenses/pbrt/dgauss.50mm.dat", "dgauss.50mm");
}
