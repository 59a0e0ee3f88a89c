//! optiland's Cooke triplet as a Zemax file (ENPD floating stop, glasses
//! through GCAT with a model fallback) against independent reference numbers.
use crate::common;

#[test]
fn cooke_triplet_zmx_matches_reference() {
    common::assert_matches_reference("tests/data/optiland_cooke_triplet.zmx", "optiland_cooke_triplet");
}
