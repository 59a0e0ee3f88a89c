//! The shipped lens library, embedded in the binary so the default lens and
//! every menu entry need no files.

use std::path::Path;

use super::error::FileError;
use super::ron_lens::parse_ron_lens;
use crate::optics::Lens;

/// A shipped lens: a short id (its file stem) and its RON text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShippedLens {
    /// Identifier, e.g. "dgauss-50mm".
    pub id: &'static str,
    /// The RON text of lenses/<id>.ron.
    pub text: &'static str,
}

macro_rules! shipped {
    ($($id:literal),* $(,)?) => {
        [$(ShippedLens { id: $id, text: include_str!(concat!("../../lenses/", $id, ".ron")) }),*]
    };
}

/// Every shipped lens, the default first.
pub const SHIPPED: [ShippedLens; 7] = shipped![
    "dgauss-50mm",
    "wide-22mm",
    "fisheye-10mm",
    "telephoto-250mm",
    "cooke-triplet-50mm",
    "tessar-100mm",
    "petzval-85mm",
];

/// The id of the lens the app and CLI use when none is given.
pub const DEFAULT_LENS_ID: &str = "dgauss-50mm";

impl ShippedLens {
    /// Parses this lens.
    pub fn load(&self) -> Result<Lens, FileError> {
        parse_ron_lens(self.text, Path::new(&format!("lenses/{}.ron", self.id)))
    }
}

/// Finds a shipped lens by id (case-insensitive).
#[must_use]
pub fn find_shipped(id: &str) -> Option<&'static ShippedLens> {
    SHIPPED.iter().find(|l| l.id.eq_ignore_ascii_case(id))
}

/// The default lens.
///
/// # Panics
/// Never for the shipped data; a test loads every shipped lens.
#[must_use]
pub fn default_lens() -> Lens {
    find_shipped(DEFAULT_LENS_ID)
        .and_then(|l| l.load().ok())
        .expect("the default lens is shipped and valid")
}
