//! Zemax AGF glass catalogs: read (so users can add their vendor's
//! catalog) and write (from the built-in CSV data).
//!
//! Lines used: `NM name formula MIL nd vd ...` starts a glass, `CD c1..c10`
//! its dispersion coefficients, `LD min max` its wavelength range (um).
//! Formulas: 1 Schott, 2 Sellmeier 1, 3 Herzberger, 4 Sellmeier 2,
//! 5 Conrady, 6 Sellmeier 3, 7 Handbook of Optics 1, 8 Handbook of Optics 2,
//! 9 Sellmeier 4, 10 Extended, 11 Sellmeier 5, 12 Extended 2, 13 Extended 3.

use std::fmt::Write as _;
use std::path::Path;

use super::error::FileError;
use crate::optics::{Dispersion, Glass};

/// A glass read from an AGF file with its stated range.
#[derive(Clone, Debug, PartialEq)]
pub struct AgfGlass {
    /// The glass (maker as given to the reader).
    pub glass: Glass,
    /// The formula's stated validity range, um (from LD), if any.
    pub range_um: Option<(f64, f64)>,
}

/// Reads AGF text as the catalog of `maker`; `path` names it in errors.
pub fn parse_agf(text: &str, maker: &str, path: &Path) -> Result<Vec<AgfGlass>, FileError> {
    let mut out: Vec<AgfGlass> = Vec::new();
    // The glass being read: its NM line, name, formula, and the nd and
    // Vd the line states (None where it gives none).
    let mut pending: Option<Pending> = None;
    let finish = |pending: &mut Option<Pending>, coeffs: &[f64], out: &mut Vec<AgfGlass>| -> Result<(), FileError> {
        if let Some((line, name, formula, nd, vd)) = pending.take() {
            let at = |m: String| FileError::parse(path, line, format!("glass {name}: {m}"));
            let dispersion = dispersion(formula, coeffs).map_err(at)?;
            let mut glass = Glass {
                maker: maker.to_owned(),
                name: name.clone(),
                dispersion,
                nd: 0.0,
                vd: 0.0,
                melt: crate::optics::Melt::default(),
            };
            // A catalog line without nd or Vd: the formula's own, never 0.
            glass.nd = nd.unwrap_or_else(|| glass.index_at(crate::optics::medium::D_LINE_UM));
            glass.vd = vd.unwrap_or_else(|| glass.formula_abbe_number());
            if !(glass.nd.is_finite() && glass.nd > 0.0 && glass.vd.is_finite()) {
                return Err(at(format!(
                    "no usable nd and Vd: the NM line gives none and the formula gives nd {} and Vd {}",
                    glass.nd, glass.vd
                )));
            }
            out.push(AgfGlass { glass, range_um: None });
        }
        Ok(())
    };
    let mut coeffs: Vec<f64> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let mut t = raw.split_whitespace();
        match t.next() {
            Some("NM") => {
                finish(&mut pending, &coeffs, &mut out)?;
                coeffs.clear();
                let fields: Vec<&str> = t.collect();
                let name = fields
                    .first()
                    .ok_or_else(|| FileError::parse(path, line, "NM without a glass name"))?
                    .to_string();
                let num = |k: usize| fields.get(k).and_then(|v| v.parse::<f64>().ok());
                let formula =
                    num(1).ok_or_else(|| FileError::parse(path, line, format!("glass {name}: no formula number")))?;
                // Some catalogs write 0 for a value they do not state.
                let stated = |k: usize| num(k).filter(|v| v.is_finite() && *v != 0.0);
                pending = Some((line, name, formula as u32, stated(3), stated(4)));
            }
            Some("CD") => {
                coeffs = t
                    .map(|v| {
                        v.parse::<f64>()
                            .map_err(|_| FileError::parse(path, line, format!("CD: {v:?} is not a number")))
                    })
                    .collect::<Result<_, _>>()?;
            }
            Some("LD") => {
                let v: Vec<f64> = t.filter_map(|v| v.parse().ok()).collect();
                if let ([lo, hi, ..], Some(last)) = (v.as_slice(), out.last_mut())
                    && pending.is_none()
                {
                    last.range_um = Some((*lo, *hi));
                } else if let [lo, hi, ..] = v.as_slice() {
                    // LD follows CD inside the pending glass: finish it now.
                    finish(&mut pending, &coeffs, &mut out)?;
                    coeffs.clear();
                    if let Some(last) = out.last_mut() {
                        last.range_um = Some((*lo, *hi));
                    }
                }
            }
            _ => {}
        }
    }
    finish(&mut pending, &coeffs, &mut out)?;
    Ok(out)
}

/// A glass whose NM line has been read: the line, name, formula, and the
/// stated nd and Vd.
type Pending = (usize, String, u32, Option<f64>, Option<f64>);

/// Coefficients each AGF formula takes (CD lines are often padded to 10
/// with zeros; fewer than these is a cut line, not zeros).
fn coefficient_count(formula: u32) -> Option<usize> {
    Some(match formula {
        1..=3 => 6,
        4 | 9 => 5,
        5 => 3,
        7 | 8 => 4,
        6 | 10 | 12 => 8,
        11 => 10,
        13 => 9,
        _ => return None,
    })
}

fn dispersion(formula: u32, c: &[f64]) -> Result<Dispersion, String> {
    let needed = coefficient_count(formula).ok_or_else(|| format!("dispersion formula {formula} is not supported"))?;
    if c.len() < needed {
        return Err(format!(
            "formula {formula} takes {needed} coefficients, but its CD line gives {} (a missing or cut CD line is not zeros)",
            c.len()
        ));
    }
    let get = |k: usize| c[k];
    let poles = |n: usize| (0..n).map(|i| (get(2 * i), get(2 * i + 1))).collect::<Vec<_>>();
    let powers = |exps: &[i32], from: usize| {
        exps.iter()
            .enumerate()
            .map(|(i, &e)| (e, get(from + i)))
            .collect::<Vec<_>>()
    };
    // B / (λ^2 - C) = (B / C) λ^2 / (λ^2 - C) - B / C.
    let pole_without_numerator = |b: f64, cc: f64| {
        if cc == 0.0 {
            (0.0, (0.0, 0.0))
        } else {
            (-b / cc, (b / cc, cc))
        }
    };
    Ok(match formula {
        1 => Dispersion::Power6([get(0), get(1), get(2), get(3), get(4), get(5)]),
        2 => Dispersion::Sellmeier3 {
            b: [get(0), get(2), get(4)],
            c: [get(1), get(3), get(5)],
        },
        3 => Dispersion::Herzberger([get(0), get(1), get(2), get(3), get(4), get(5)]),
        4 => {
            // n^2 = 1 + A + B1 λ^2 / (λ^2 - λ1^2) + B2 / (λ^2 - λ2^2).
            let (shift, pole) = pole_without_numerator(get(3), get(4) * get(4));
            Dispersion::Terms {
                constant: 1.0 + get(0) + shift,
                powers: Vec::new(),
                poles: vec![(get(1), get(2) * get(2)), pole],
            }
        }
        5 => Dispersion::Conrady {
            n0: get(0),
            a: get(1),
            b: get(2),
        },
        6 => Dispersion::Terms {
            constant: 1.0,
            powers: Vec::new(),
            poles: poles(4),
        },
        7 => {
            // n^2 = A + B / (λ^2 - C) - D λ^2.
            let (shift, pole) = pole_without_numerator(get(1), get(2));
            Dispersion::Terms {
                constant: get(0) + shift,
                powers: vec![(2, -get(3))],
                poles: vec![pole],
            }
        }
        8 => Dispersion::Terms {
            constant: get(0),
            powers: vec![(2, -get(3))],
            poles: vec![(get(1), get(2))],
        },
        9 => Dispersion::Terms {
            constant: get(0),
            powers: Vec::new(),
            poles: vec![(get(1), get(2)), (get(3), get(4))],
        },
        10 => Dispersion::Terms {
            constant: get(0),
            powers: powers(&[2, -2, -4, -6, -8, -10, -12], 1),
            poles: Vec::new(),
        },
        11 => Dispersion::Terms {
            constant: 1.0,
            powers: Vec::new(),
            poles: poles(5),
        },
        12 => Dispersion::Terms {
            constant: get(0),
            powers: powers(&[2, -2, -4, -6, -8, 4, 6], 1),
            poles: Vec::new(),
        },
        13 => Dispersion::Power9([get(0), get(1), get(2), get(3), get(4), get(5), get(6), get(7), get(8)]),
        other => return Err(format!("dispersion formula {other} is not supported")),
    })
}

/// Writes `glasses` as AGF text (formula 2, 1 or 13 for the CSV formulas).
pub fn write_agf(glasses: &[Glass]) -> Result<String, String> {
    let mut out = String::from("CC lensbench AGF export\n");
    for g in glasses {
        let (formula, coeffs): (u32, Vec<f64>) = match &g.dispersion {
            Dispersion::Sellmeier3 { b, c } => (2, vec![b[0], c[0], b[1], c[1], b[2], c[2]]),
            Dispersion::Power6(a) => (1, a.to_vec()),
            Dispersion::Power9(a) => (13, a.to_vec()),
            other => return Err(format!("{} {}: {other:?} has no AGF writer", g.maker, g.name)),
        };
        let name = super::zmx::zemax_token(&g.name);
        let _ = writeln!(out, "NM {name} {formula} 0 {} {} 0 0 0", g.nd, g.vd);
        let mut cd: Vec<String> = coeffs.iter().map(|c| format!("{c:e}")).collect();
        cd.resize(10, "0".into());
        let _ = writeln!(out, "CD {}", cd.join(" "));
        let _ = writeln!(out, "LD 0.36 0.83");
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::catalog::GlassCatalog;

    #[test]
    fn every_builtin_glass_round_trips_through_agf() {
        for maker in GlassCatalog::builtin().makers() {
            let glasses: Vec<Glass> = GlassCatalog::builtin()
                .glasses()
                .iter()
                .filter(|g| g.maker == maker)
                .cloned()
                .collect();
            let text = write_agf(&glasses).unwrap();
            let back = parse_agf(&text, maker, Path::new("x.agf")).unwrap();
            assert_eq!(back.len(), glasses.len());
            for (a, b) in glasses.iter().zip(&back) {
                for l in [0.365, 0.4861327, 0.5875618, 0.6562725, 0.82] {
                    let (na, nb) = (a.dispersion.index_at(l), b.glass.dispersion.index_at(l));
                    assert!((na - nb).abs() < 1e-12, "{maker} {}: {na} vs {nb} at {l}", a.name);
                }
                assert_eq!(b.range_um, Some((0.36, 0.83)));
            }
        }
    }

    #[test]
    fn reads_other_formulas_against_their_definitions() {
        // Sellmeier 2 with B2 = 0 is Sellmeier with one pole plus A.
        let text = "NM G2 4 0 1.5 60\nCD 0.1 1.0 0.1 0 1\nNM G5 5 0 1.5 60\nCD 1.5 0.01 0.001\nNM G7 7 0 1.5 60\nCD 2.2 0.01 0.02 0.01\n";
        let g = parse_agf(text, "TEST", Path::new("t.agf")).unwrap();
        let l: f64 = 0.55;
        let l2 = l * l;
        let n2 = 1.0 + 0.1 + 1.0 * l2 / (l2 - 0.01);
        assert!((g[0].glass.dispersion.index_at(l) - n2.sqrt()).abs() < 1e-12);
        assert!((g[1].glass.dispersion.index_at(l) - (1.5 + 0.01 / l + 0.001 / l.powf(3.5))).abs() < 1e-12);
        let ho1 = 2.2 + 0.01 / (l2 - 0.02) - 0.01 * l2;
        assert!((g[2].glass.dispersion.index_at(l) - ho1.sqrt()).abs() < 1e-12);
        assert!(
            parse_agf("NM X 99 0 1.5 60\nCD 1\n", "T", Path::new("t.agf"))
                .unwrap_err()
                .to_string()
                .contains("t.agf:1: glass X: dispersion formula 99")
        );
        assert!(
            parse_agf("NM X 2 0 1.5 60\nCD 1 q\n", "T", Path::new("t.agf"))
                .unwrap_err()
                .to_string()
                .contains("t.agf:2")
        );
    }

    #[test]
    fn a_cut_cd_line_is_refused_and_a_missing_nd_comes_from_the_formula() {
        // Sellmeier 1 takes six coefficients: four is a cut line, not two
        // zero poles (the index would be wrong by the missing pole).
        let err = parse_agf(
            "NM A 2 0 1.5 60\nCD 1.04 0.006 0.23 0.02 1.01 103.6\nNM CUT 2 0 1.5 60\nCD 1.04 0.006 0.23 0.02\n",
            "T",
            Path::new("t.agf"),
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("t.agf:3: glass CUT: formula 2 takes 6 coefficients, but its CD line gives 4"),
            "{err}"
        );
        let err = parse_agf("NM NONE 2 0 1.5 60\n", "T", Path::new("t.agf"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("t.agf:1: glass NONE") && err.contains("gives 0"), "{err}");
        // N-BK7's Sellmeier terms with no nd or Vd on the NM line (or 0):
        // the formula's own values, not 0.
        let bk7 = "CD 1.03961212 0.00600069867 0.231792344 0.0200179144 1.01046945 103.560653\n";
        for nm in ["NM BK7 2 0\n", "NM BK7 2 0 0 0\n"] {
            let g = &parse_agf(&format!("{nm}{bk7}"), "T", Path::new("t.agf")).unwrap()[0].glass;
            assert!((g.nd - 1.5168).abs() < 1e-4, "{nm:?}: nd {}", g.nd);
            assert!((g.vd - 64.17).abs() < 0.05, "{nm:?}: Vd {}", g.vd);
        }
    }
}
