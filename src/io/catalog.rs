//! Glass catalogs: the built-in vendor catalogs (Schott, Ohara, Hikari,
//! CDGM, Hoya, Sumita, embedded from assets/glass), Schott's legacy glasses
//! (the lead-containing and inquiry-only types the current catalogue
//! dropped, from refractiveindex.info, CC0), the crystals and fused silica
//! Zemax's MISC catalog names (assets/glass/MISC_SOURCES.md), and name
//! lookup.
//!
//! Names match exactly within one maker's catalog, ignoring case and spaces
//! (Ohara writes "S-BSL 7"); never fuzzily, and never across makers unless
//! the name is unique among all of them.

use std::path::Path;
use std::sync::OnceLock;

use super::FileError;
use super::agf::parse_agf;
use super::glass_csv::parse_glass_csv;
use crate::optics::Glass;

/// The embedded vendor CSVs: (maker, file name, text).
const BUILTIN: [(&str, &str); 8] = [
    ("schott.csv", include_str!("../../assets/glass/schott.csv")),
    ("ohara.csv", include_str!("../../assets/glass/ohara.csv")),
    ("hikari.csv", include_str!("../../assets/glass/hikari.csv")),
    ("cdgm.csv", include_str!("../../assets/glass/cdgm.csv")),
    ("hoya.csv", include_str!("../../assets/glass/hoya.csv")),
    ("sumita.csv", include_str!("../../assets/glass/sumita.csv")),
    (
        "schott_legacy.csv",
        include_str!("../../assets/glass/schott_legacy.csv"),
    ),
    ("misc.csv", include_str!("../../assets/glass/misc.csv")),
];

/// Why a glass lookup failed.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum LookupError {
    /// No catalog has that name.
    #[error("glass {name:?} is not in {searched}")]
    NotFound {
        /// The name asked for.
        name: String,
        /// What was searched.
        searched: String,
    },
    /// The name exists at several makers and none was given.
    #[error("glass {name:?} is made by {makers}: name the maker")]
    Ambiguous {
        /// The name asked for.
        name: String,
        /// The makers that have it.
        makers: String,
    },
}

/// A set of glasses from one or more makers.
#[derive(Clone, Debug, Default)]
pub struct GlassCatalog {
    glasses: Vec<Glass>,
}

/// Case- and space-insensitive form of a glass or maker name.
#[must_use]
pub fn normalize_name(name: &str) -> String {
    name.chars()
        .filter(|c| !c.is_whitespace())
        .flat_map(char::to_uppercase)
        .collect()
}

/// The largest AGF file read (the biggest vendor catalogs are a few MiB).
pub const MAX_CATALOG_BYTES: u64 = 64 << 20;

/// Reads one AGF file as `maker`'s glasses: a regular file of at most
/// [`MAX_CATALOG_BYTES`] with at least one glass.
fn read_agf_catalog(path: &Path, maker: &str) -> Result<Vec<Glass>, FileError> {
    let bytes = super::bounded::read_bounded(path, "a glass catalog", MAX_CATALOG_BYTES)?;
    let text = super::zmx::decode_text(&bytes, path)?.0;
    let user = parse_agf(&text, maker, path)?;
    if user.is_empty() {
        return Err(FileError::invalid(path, "no glass (NM line) in the catalog"));
    }
    Ok(user.into_iter().map(|g| g.glass).collect())
}

impl GlassCatalog {
    /// A catalog of `glasses`.
    #[must_use]
    pub fn new(glasses: Vec<Glass>) -> Self {
        Self { glasses }
    }

    /// The built-in catalogs, parsed once.
    ///
    /// # Panics
    /// Never for the shipped data; a test parses every embedded file.
    pub fn builtin() -> &'static Self {
        static CATALOG: OnceLock<GlassCatalog> = OnceLock::new();
        CATALOG.get_or_init(|| {
            let glasses = BUILTIN
                .iter()
                .flat_map(|(file, text)| parse_glass_csv(text, Path::new(file)).expect("embedded glass catalog parses"))
                .collect();
            Self { glasses }
        })
    }

    /// The built-in catalogs with user catalogs added: each AGF file is the
    /// catalog of the maker named by its file stem (`MYVENDOR.agf` is
    /// MYVENDOR, as Zemax names catalogs), and replaces a built-in catalog
    /// of the same maker (a newer SCHOTT.agf shadows the embedded one).
    /// The first file that cannot be read is the error.
    pub fn with_agf_files(paths: &[std::path::PathBuf]) -> Result<Self, FileError> {
        let (catalog, mut failed) = Self::with_agf_files_skipping(paths);
        if failed.is_empty() {
            Ok(catalog)
        } else {
            Err(failed.remove(0))
        }
    }

    /// Like [`Self::with_agf_files`], but a file that cannot be read is
    /// left out (and returned with why) while the others are used: one
    /// broken or missing catalog does not cost the user the rest.
    pub fn with_agf_files_skipping(paths: &[std::path::PathBuf]) -> (Self, Vec<FileError>) {
        let mut glasses = Self::builtin().glasses.clone();
        let mut failed = Vec::new();
        for path in paths {
            let maker = path
                .file_stem()
                .map(|s| s.to_string_lossy().to_uppercase())
                .unwrap_or_default();
            match read_agf_catalog(path, &maker) {
                Ok(user) => {
                    let key = normalize_name(&maker);
                    glasses.retain(|g| normalize_name(&g.maker) != key);
                    glasses.extend(user);
                }
                Err(e) => failed.push(e),
            }
        }
        (Self { glasses }, failed)
    }

    /// Every glass.
    #[must_use]
    pub fn glasses(&self) -> &[Glass] {
        &self.glasses
    }

    /// The makers present, in catalog order.
    #[must_use]
    pub fn makers(&self) -> Vec<&str> {
        let mut makers: Vec<&str> = Vec::new();
        for g in &self.glasses {
            if !makers.contains(&g.maker.as_str()) {
                makers.push(&g.maker);
            }
        }
        makers
    }

    /// Finds `name` at `maker`, or among all makers when `maker` is None
    /// (then the name must be unique).
    pub fn find(&self, maker: Option<&str>, name: &str) -> Result<&Glass, LookupError> {
        let key = normalize_name(name);
        let maker_key = maker.map(normalize_name);
        let hits: Vec<&Glass> = self
            .glasses
            .iter()
            .filter(|g| normalize_name(&g.name) == key)
            .filter(|g| maker_key.as_ref().is_none_or(|m| normalize_name(&g.maker) == *m))
            .collect();
        match hits.as_slice() {
            [one] => Ok(one),
            [] => Err(LookupError::NotFound {
                name: name.to_owned(),
                searched: maker.map_or_else(|| "any loaded catalog".to_owned(), |m| format!("the {m} catalog")),
            }),
            many => Err(LookupError::Ambiguous {
                name: name.to_owned(),
                makers: many.iter().map(|g| g.maker.as_str()).collect::<Vec<_>>().join(", "),
            }),
        }
    }

    /// Glasses ordered by closeness to (nd, vd): distance sqrt((dnd/0.01)^2
    /// + (dvd/1)^2), so 0.01 in index weighs like 1 in Abbe number.
    #[must_use]
    pub fn nearest(&self, nd: f64, vd: f64, count: usize) -> Vec<(&Glass, f64)> {
        let mut all: Vec<(&Glass, f64)> = self
            .glasses
            .iter()
            .map(|g| (g, ((g.nd - nd) / 0.01).hypot(g.vd - vd)))
            .collect();
        all.sort_by(|a, b| a.1.total_cmp(&b.1));
        all.truncate(count);
        all
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optics::medium::{C_LINE_UM, D_LINE_UM, F_LINE_UM};

    #[test]
    fn builtin_has_all_makers_and_the_schott_glasses() {
        let cat = GlassCatalog::builtin();
        assert_eq!(
            cat.makers(),
            ["SCHOTT", "OHARA", "HIKARI", "CDGM", "HOYA", "SUMITA", "MISC"]
        );
        // 1004 vendor rows, 24 legacy Schott glasses, 6 MISC materials.
        assert_eq!(cat.glasses().len(), 1034);
        for name in [
            "N-BK7", "N-SK16", "N-SF5", "F2", "SF10", "N-LAK9", "N-SSK2", "N-SK2", "F5",
        ] {
            cat.find(Some("SCHOTT"), name).unwrap_or_else(|e| panic!("{e}"));
        }
    }

    #[test]
    fn legacy_schott_glasses_and_misc_materials_are_found() {
        let cat = GlassCatalog::builtin();
        // Schott's legacy SF14 (now N-SF14) with its own data, and fused
        // silica at Malitson's (1965) d-line index.
        let sf14 = cat.find(Some("SCHOTT"), "SF14").unwrap();
        assert!((sf14.nd - 1.76182).abs() < 1e-9);
        let silica = cat.find(None, "SILICA").unwrap();
        assert_eq!(silica.maker, "MISC");
        assert!((silica.dispersion.index_at(D_LINE_UM) - 1.45846).abs() < 1e-5);
        let caf2 = cat.find(Some("misc"), "caf2").unwrap();
        assert!((caf2.dispersion.index_at(D_LINE_UM) - 1.43385).abs() < 1e-5);
        // The obsolete glasses from Schott's 2008 Zemax catalog, at their
        // stated nd and Vd.
        for (name, nd, vd) in [
            ("SSK4A", 1.61765, 55.1419),
            ("SK1", 1.61025, 56.7124),
            ("F15", 1.605651, 37.8309),
            ("LAFN21", 1.788309, 47.4704),
            ("SF53", 1.728301, 28.6867),
        ] {
            let g = cat.find(Some("SCHOTT"), name).unwrap();
            assert!((g.dispersion.index_at(D_LINE_UM) - nd).abs() < 1e-6, "{name}");
            assert!((g.formula_abbe_number() - vd).abs() < 1e-3, "{name}");
        }
    }

    #[test]
    fn lookup_is_exact_within_a_maker() {
        let cat = GlassCatalog::builtin();
        assert_eq!(cat.find(Some("ohara"), "s-bsl7").unwrap().name, "S-BSL 7");
        assert!(matches!(cat.find(None, "F2"), Err(LookupError::Ambiguous { .. })));
        assert_eq!(cat.find(Some("CDGM"), "F2").unwrap().maker, "CDGM");
        assert!(matches!(
            cat.find(Some("SCHOTT"), "N-BK8"),
            Err(LookupError::NotFound { .. })
        ));
        assert!(matches!(
            cat.find(Some("HIKARI"), "N-BK7"),
            Err(LookupError::NotFound { .. })
        ));
    }

    #[test]
    fn every_glass_reproduces_its_catalog_nd_and_vd() {
        // The vendors' own fits against their printed nd and vd; the rows
        // the vendors' data itself flags (CDGM, Sumita rounding) get the
        // looser bound the catalog README gives.
        for g in GlassCatalog::builtin().glasses() {
            let n = |l| g.dispersion.index_at(l);
            let vd = (n(D_LINE_UM) - 1.0) / (n(F_LINE_UM) - n(C_LINE_UM));
            let (dn, dv) = ((n(D_LINE_UM) - g.nd).abs(), (vd - g.vd).abs());
            assert!(dn < 2.5e-5 && dv < 0.25, "{} {}: dnd {dn:e} dvd {dv}", g.maker, g.name);
        }
    }

    #[test]
    fn user_agf_catalogs_add_a_maker_and_shadow_a_builtin_one() {
        let dir = std::env::temp_dir().join(format!("lensbench-agf-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bk7 = GlassCatalog::builtin().find(Some("SCHOTT"), "N-BK7").unwrap().clone();
        let mut mine = bk7.clone();
        mine.name = "MY-CROWN".into();
        let agf = super::super::agf::write_agf(&[mine]).unwrap();
        std::fs::write(dir.join("acme.agf"), &agf).unwrap();
        std::fs::write(dir.join("SCHOTT.agf"), &agf).unwrap();
        let cat = GlassCatalog::with_agf_files(&[dir.join("acme.agf")]).unwrap();
        let found = cat.find(Some("ACME"), "my-crown").unwrap();
        assert_eq!(found.maker, "ACME");
        assert!((found.dispersion.index_at(0.5) - bk7.dispersion.index_at(0.5)).abs() < 1e-12);
        assert!(cat.find(Some("SCHOTT"), "N-BK7").is_ok());
        let shadowed = GlassCatalog::with_agf_files(&[dir.join("SCHOTT.agf")]).unwrap();
        assert!(shadowed.find(Some("SCHOTT"), "N-BK7").is_err());
        assert!(shadowed.find(Some("SCHOTT"), "MY-CROWN").is_ok());
        let missing = GlassCatalog::with_agf_files(&[dir.join("none.agf")]).unwrap_err();
        assert!(missing.to_string().contains("none.agf"), "{missing}");
        std::fs::write(dir.join("empty.agf"), "CC nothing\n").unwrap();
        let empty = GlassCatalog::with_agf_files(&[dir.join("empty.agf")]).unwrap_err();
        assert!(empty.to_string().contains("no glass"), "{empty}");
        // Skipping: the good one is used, the bad ones are listed.
        let paths = [
            dir.join("none.agf"),
            dir.join("acme.agf"),
            dir.join("empty.agf"),
            dir.clone(),
        ];
        let (cat, failed) = GlassCatalog::with_agf_files_skipping(&paths);
        assert!(cat.find(Some("ACME"), "MY-CROWN").is_ok());
        let failed: Vec<String> = failed.iter().map(ToString::to_string).collect();
        assert_eq!(failed.len(), 3, "{failed:?}");
        assert!(
            failed[0].contains("none.agf") && failed[1].contains("empty.agf"),
            "{failed:?}"
        );
        assert!(failed[2].contains("only a regular file"), "{failed:?}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn nearest_finds_n_bk7_by_its_numbers() {
        let best = GlassCatalog::builtin().nearest(1.5168, 64.17, 3);
        assert!(best.iter().any(|(g, d)| g.name == "N-BK7" && *d < 1e-9));
    }
}
