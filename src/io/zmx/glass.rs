//! A `.zmx` file's glass names resolved against the catalogs: the ones
//! its GCAT line names first, then every catalog lensbench has. A name no
//! catalog has takes the file's own model columns when they are real
//! numbers (the glass it was designed in), else its nearest relative in
//! the catalogs: the annealed glass of a Zemax molded variant, or the
//! maker's successor of a legacy name. The nd 1.5, Vd 40 placeholder some
//! exporters write is never used silently. Each decision other than
//! "found where the file said" comes back as a warning that names what was
//! asked for and what was used.

use super::MODEL_GLASS;
use crate::io::catalog::{GlassCatalog, normalize_name};
use crate::optics::{Glass, Medium};

/// Zemax's suffix for a glass as molded (pressed) rather than annealed.
const MOLD_SUFFIX: &str = "_MOLD";

/// The prefixes makers gave the successors of their legacy glasses:
/// Schott's lead- and arsenic-free "N-" glasses (BK7 became N-BK7), Ohara's
/// eco "S-" glasses, CDGM's "H-", Hoya's "E-".
const SUCCESSORS: [(&str, &str); 4] = [("SCHOTT", "N-"), ("OHARA", "S-"), ("CDGM", "H-"), ("HOYA", "E-")];

/// Prefixes makers renamed a whole series by: Hikari's lead-free "E-"
/// glasses are its "J-" glasses today (E-LAFH3 is J-LAFH3).
const RENAMED: [(&str, &str, &str); 1] = [("HIKARI", "E-", "J-")];

/// One material under another name: (name in files, maker, name in
/// lensbench's catalogs). Corning's HPFS 7980 (CORNING.AGF's C79-80) and
/// INFRARED.AGF's F_SILICA are fused silica, MISC's SILICA (Malitson
/// 1965) to about 1e-5 in index; SSK4 is Schott's SSK4A before the
/// suffix (code 618551 both; Sumita's old SSK4 fit and Robb and Mercado's
/// 1983 fit of the 1980 catalogue's SSK4 agree with SSK4A to 3e-5).
const EQUIVALENTS: [(&str, &str, &str); 3] = [
    ("C79-80", "MISC", "SILICA"),
    ("F_SILICA", "MISC", "SILICA"),
    ("SSK4", "SCHOTT", "SSK4A"),
];

/// The nd and Vd some exporters write for a glass they do not know.
const PLACEHOLDER: (f64, f64) = (1.5, 40.0);

/// A resolved medium, maybe with a warning about how.
pub(super) struct Resolved(pub Medium, pub Option<String>);

impl Resolved {
    /// The medium, its warning (if any) pushed onto `warnings` with the
    /// surface's number.
    pub fn inspect_warning(self, number: usize, warnings: &mut Vec<String>) -> Medium {
        if let Some(w) = self.1 {
            warnings.push(format!("surface {number}: {w}"));
        }
        self.0
    }
}

fn found(glass: &Glass, warning: Option<String>) -> Resolved {
    Resolved(Medium::Glass(Box::new(glass.clone())), warning)
}

/// The catalogs the file names, as one phrase.
fn named(catalogs: &[String]) -> String {
    if catalogs.is_empty() {
        "the catalogs the file names (it names none: no GCAT)".to_owned()
    } else {
        catalogs.join(", ")
    }
}

/// Every glass of `catalog` called `name` (any maker), the makers the file
/// names first, then in the catalog's order.
fn everywhere<'a>(catalog: &'a GlassCatalog, name: &str, catalogs: &[String]) -> Vec<&'a Glass> {
    let key = normalize_name(name);
    let mut hits: Vec<&Glass> = catalog
        .glasses()
        .iter()
        .filter(|g| normalize_name(&g.name) == key)
        .collect();
    let rank = |g: &Glass| {
        catalogs
            .iter()
            .position(|c| normalize_name(c) == normalize_name(&g.maker))
            .unwrap_or(usize::MAX)
    };
    hits.sort_by_key(|g| rank(g));
    hits
}

/// Resolves `name` (with the model columns `model`, if the GLAS line has
/// them) in `catalog`, the file's GCAT makers `catalogs` first.
pub(super) fn resolve_glass(
    name: &str,
    model: Option<(f64, f64)>,
    catalog: &GlassCatalog,
    catalogs: &[String],
) -> Result<Resolved, String> {
    if name == MODEL_GLASS {
        return match model {
            Some((nd, vd)) => Ok(Resolved(Medium::Model { nd, vd }, None)),
            None => Err(format!("model glass {MODEL_GLASS} without its nd and Vd columns")),
        };
    }
    // 1. Where the file says.
    for maker in catalogs {
        if let Ok(glass) = catalog.find(Some(maker), name) {
            return Ok(found(glass, None));
        }
    }
    // 2. Any catalog lensbench has.
    let hits = everywhere(catalog, name, catalogs);
    if let Some(glass) = hits.first() {
        let also: Vec<&str> = hits[1..].iter().map(|g| g.maker.as_str()).collect();
        let choice = if also.is_empty() {
            String::new()
        } else {
            format!(" (also made by {}; the first is used)", also.join(", "))
        };
        return Ok(found(
            glass,
            Some(format!(
                "glass {name} is in none of {}; found in the {} catalog{choice}",
                named(catalogs),
                glass.maker
            )),
        ));
    }
    // No catalog has the name. A molded variant's annealed glass or a
    // legacy name's successor is a near relative; the file's own model
    // numbers, when it gives real ones, are the glass it was designed in.
    let related = relative(name, catalog, catalogs);
    match (model, related) {
        (Some((nd, vd)), Some((glass, how))) if (nd, vd) != PLACEHOLDER => Ok(Resolved(
            Medium::Model { nd, vd },
            Some(format!(
                "glass {name} is in no catalog lensbench has; using the file's model nd {nd:.6}, Vd {vd:.3} ({how} {} {}, nd {:.5}, Vd {:.2}, is in the catalogs)",
                glass.maker, glass.name, glass.nd, glass.vd
            )),
        )),
        (_, Some((glass, how))) => Ok(found(
            glass,
            Some(format!(
                "glass {name} is in no catalog lensbench has{}; using {how} {} {}",
                if model.is_some() {
                    " (its model columns are the nd 1.5, Vd 40 placeholder)"
                } else {
                    ""
                },
                glass.maker,
                glass.name
            )),
        )),
        _ => from_model(name, model, catalogs),
    }
}

/// The catalog glass a name not in any catalog stands for: the annealed
/// glass of a Zemax molded variant, or the maker's successor of a legacy
/// name (the file's GCAT makers first); with how it is related.
fn relative<'a>(name: &str, catalog: &'a GlassCatalog, catalogs: &[String]) -> Option<(&'a Glass, &'static str)> {
    let upper = name.to_ascii_uppercase();
    let base = upper.strip_suffix(MOLD_SUFFIX).map(|b| name[..b.len()].to_owned());
    if let Some(base) = &base
        && let Some(glass) = everywhere(catalog, base, catalogs).first()
    {
        return Some((glass, "the annealed glass of this molded variant,"));
    }
    let lookup = base.as_deref().unwrap_or(name);
    let in_gcat = |m: &str| catalogs.iter().any(|c| normalize_name(c) == m);
    let makers = SUCCESSORS
        .iter()
        .filter(|(m, _)| in_gcat(m))
        .chain(SUCCESSORS.iter().filter(|(m, _)| !in_gcat(m)));
    for (maker, prefix) in makers {
        if let Ok(glass) = catalog.find(Some(maker), &format!("{prefix}{lookup}")) {
            return Some((glass, "the successor of this legacy name,"));
        }
    }
    let upper_lookup = lookup.to_ascii_uppercase();
    for (maker, old, new) in RENAMED {
        if let Some(rest) = upper_lookup.strip_prefix(old)
            && let Ok(glass) = catalog.find(Some(maker), &format!("{new}{rest}"))
        {
            return Some((glass, "the maker's present name of this renamed glass,"));
        }
    }
    EQUIVALENTS
        .iter()
        .filter(|(alias, _, _)| normalize_name(alias) == normalize_name(lookup))
        .find_map(|(_, maker, name)| catalog.find(Some(maker), name).ok())
        .map(|glass| (glass, "the same material,"))
}

/// The file's own model numbers, said aloud; an error without them.
fn from_model(name: &str, model: Option<(f64, f64)>, catalogs: &[String]) -> Result<Resolved, String> {
    match model {
        Some((nd, vd)) if (nd, vd) == PLACEHOLDER => Ok(Resolved(
            Medium::Model { nd, vd },
            Some(format!(
                "glass {name} is in no catalog lensbench has (searched {} first); the file's model columns nd {nd}, Vd {vd} are the placeholder some exporters write, not the glass: the lens's numbers will be off",
                named(catalogs)
            )),
        )),
        Some((nd, vd)) => Ok(Resolved(
            Medium::Model { nd, vd },
            Some(format!(
                "glass {name} is in none of {} nor any other catalog lensbench has; using its model nd {nd:.6}, Vd {vd:.3}",
                named(catalogs)
            )),
        )),
        None => Err(format!(
            "glass {name} is in none of {} nor any other catalog lensbench has, and the file gives no model nd/Vd for it",
            named(catalogs)
        )),
    }
}
