//! Real Zemax files written by others (tests/data/wild, sources and
//! licences in its SOURCES.md): each opens, and its focal length and
//! f-number agree with an independent reader (optiland, reference.json)
//! to 1e-4, or it is refused with a message that says why, or its glasses
//! are named as the reason it cannot agree.

use std::path::{Path, PathBuf};

use lensbench::io::zmx::parse_zmx_bytes;
use lensbench::optics::FirstOrder;

/// Files refused, and what the message must say.
const REFUSED: &[(&str, &str)] = &[
    ("fold_mirrors_coordbrk_optiland.zmx", "a folded or displaced axis"),
    ("offaxis_4mirror_hoo_ex66.zmx", "a folded or displaced axis"),
    ("toroidal_coordbrk_hoo_ex46.zmx", "a folded or displaced axis"),
    ("offaxis_4mirror_us8011793.zmx", "a folded or displaced axis"),
    (
        "lithography_us5831776_obna.zmx",
        "object-space NA aperture needs a finite object",
    ),
    ("underwater_yu2024_seawater.zmx", "must be air"),
];

/// Files whose aperture lensbench has to infer, and what the warning says.
const INFERRED_APERTURE: &[(&str, &str)] = &[(
    "canon_ef35_f2_deeplens.zmx",
    "the stop, surface 6, has no size (DIAM): it is opened to the widest axial beam",
)];

/// Files that name obsolete Schott glasses (SSK4, SK1, F15; LAFN21,
/// SF53), which lensbench reads from Schott's 2008 Zemax catalog and
/// optiland does not have (it takes nearby names: SF15 for F15, N-SK10 for
/// SK1, or the 1.5/40 placeholder). The focal length expected instead is
/// that of an independent y-nu trace with the catalog's nd (the file's
/// own image distance agrees with it to 0.05 mm, optiland's to 12 mm):
/// (file, EFL mm, glasses that must resolve without a placeholder).
const OBSOLETE_GLASS: &[(&str, f64, &[&str])] = &[
    ("double_gauss_us2532751_floa.zmx", 27.439988, &["SSK4", "SK1", "F15"]),
    ("triplet_smith1998a.zmx", 52.03, &["LAFN21", "SF53"]),
];

fn wild() -> PathBuf {
    crate::common::root().join("tests/data/wild")
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn real_zemax_files_open_and_agree_with_an_independent_reader() {
    let reference: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(wild().join("reference.json")).unwrap()).unwrap();
    let mut files: Vec<PathBuf> = std::fs::read_dir(wild())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "zmx"))
        .collect();
    files.sort();
    assert!(files.len() >= 25, "only {} files", files.len());
    let (mut agreed, mut problems) = (0, Vec::new());
    for path in &files {
        let name = path.file_name().unwrap().to_str().unwrap();
        let opened = parse_zmx_bytes(&std::fs::read(path).unwrap(), Path::new(name));
        if let Some((_, why)) = REFUSED.iter().find(|(f, _)| *f == name) {
            match opened {
                Err(e) if e.to_string().contains(why) => {}
                other => problems.push(format!("{name}: should be refused with {why:?}, got {other:?}")),
            }
            continue;
        }
        let import = match opened {
            Ok(import) => import,
            Err(e) => {
                problems.push(format!("{name}: refused: {e}"));
                continue;
            }
        };
        if let Some((_, efl, glasses)) = OBSOLETE_GLASS.iter().find(|(f, _, _)| *f == name) {
            for g in *glasses {
                if import
                    .warnings
                    .iter()
                    .any(|w| w.contains(&format!("glass {g} ")) && w.contains("placeholder some exporters write"))
                {
                    problems.push(format!(
                        "{name}: glass {g} fell back to the placeholder: {:?}",
                        import.warnings
                    ));
                }
            }
            let first = FirstOrder::compute(&import.lens, import.lens.design_wavelength_um).unwrap();
            // The triplet's trace was quoted to 4 digits.
            if relative(first.image_space_efl_mm, *efl) > 2e-4 {
                problems.push(format!("{name}: EFL {} vs {efl}", first.image_space_efl_mm));
            }
            agreed += 1;
            continue;
        }
        if let Some((_, why)) = INFERRED_APERTURE.iter().find(|(f, _)| *f == name)
            && !import.warnings.iter().any(|w| w.contains(why))
        {
            problems.push(format!("{name}: no warning says {why:?}: {:?}", import.warnings));
        }
        let lens = &import.lens;
        let first = FirstOrder::compute(lens, lens.design_wavelength_um).unwrap();
        let r = &reference["lenses"][name];
        let Some(efl) = r["efl_mm"].as_f64() else {
            // optiland had no value (it used a placeholder glass lensbench
            // resolves): the file must still open, which it did.
            continue;
        };
        let Some(f_number) = r["f_number"].as_f64() else {
            // The file defines no aperture size ("efl only"): the focal
            // length does not depend on it.
            if relative(first.image_space_efl_mm, efl) > 1e-4 {
                problems.push(format!("{name}: EFL {} vs {efl}", first.image_space_efl_mm));
            }
            agreed += 1;
            continue;
        };
        let ours = (
            first.image_space_efl_mm,
            first.image_space_efl_mm / first.entrance_pupil_diameter_mm,
        );
        if relative(ours.0, efl) > 1e-4 || relative(ours.1, f_number) > 1e-4 {
            problems.push(format!("{name}: EFL {} vs {efl}, F/# {} vs {f_number}", ours.0, ours.1));
        }
        agreed += 1;
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    assert!(agreed >= 15, "only {agreed} files compared");
}
