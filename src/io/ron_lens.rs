//! lensbench's own lens format: RON, versioned, documented in docs/lens-files.md.
//!
//! A radius of 0 means flat. Glasses are named by maker and name and
//! resolved against the built-in catalogs on load; the file keeps the name,
//! so a lens round-trips exactly.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::catalog::{GlassCatalog, LookupError};
use super::error::FileError;
use crate::optics::departure::{Departure, ODD_TERMS, QForm};
use crate::optics::placement::{ElementPlacement, Placement, PlacementOrder};
use crate::optics::qpoly::MAX_Q_TERMS;
use crate::optics::surface::ASPHERE_TERMS;
use crate::optics::validate::validate;
use crate::optics::{FilmSize, Lens, Medium, StopShape, Surface};

/// The format version this code writes and reads.
pub const LENS_FORMAT_VERSION: u32 = 1;

/// A lens file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LensDoc {
    /// Format version; must be 1.
    pub version: u32,
    /// Display name.
    pub name: String,
    /// Source, patent, changes.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub notes: String,
    /// Design wavelength, um.
    #[serde(default = "default_wavelength")]
    pub design_wavelength_um: f64,
    /// Sensor size.
    #[serde(default)]
    pub film: FilmDoc,
    /// Object plane to film, m; None is infinity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub focus_distance_m: Option<f64>,
    /// Working f-number; None is wide open.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub f_stop: Option<f64>,
    /// Stop opening.
    #[serde(default, skip_serializing_if = "is_circular")]
    pub stop_shape: StopShapeDoc,
    /// The entrance pupil the aperture was defined by (a lens imported
    /// from Zemax): diameter and the stop semi-aperture it gave, mm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub entrance_pupil: Option<EntrancePupilDoc>,
    /// Design field angles, object at infinity, degrees.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fields_deg: Vec<f64>,
    /// Design wavelengths, um (the design wavelength among them).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub wavelengths_um: Vec<f64>,
    /// Surfaces from the object side to the film.
    pub surfaces: Vec<SurfaceDoc>,
    /// Decentred and tilted groups of surfaces.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub placements: Vec<PlacementDoc>,
}

/// A decentred or tilted group in the file: surfaces `first..=last`
/// (numbered from 1, as in the prescription table) moved as one body
/// about the first one's vertex, with Zemax's conventions
/// (`optics::placement`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlacementDoc {
    /// First surface of the group, from 1.
    pub first: usize,
    /// Last surface of the group, from 1.
    pub last: usize,
    /// Decentre along x, mm.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub decentre_x_mm: f64,
    /// Decentre along y, mm.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub decentre_y_mm: f64,
    /// Tilt about x, degrees.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub tilt_x_deg: f64,
    /// Tilt about y, degrees.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub tilt_y_deg: f64,
    /// Tilt about z, degrees.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub tilt_z_deg: f64,
    /// `DecentreThenTilt` (Zemax order 0) or `TiltThenDecentre` (1).
    #[serde(default, skip_serializing_if = "is_default_order")]
    pub order: PlacementOrder,
}

fn is_default_order(o: &PlacementOrder) -> bool {
    *o == PlacementOrder::default()
}

/// An aperture defined by the entrance pupil, in the file.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EntrancePupilDoc {
    /// Paraxial entrance-pupil diameter, mm.
    pub diameter_mm: f64,
    /// The stop semi-aperture that gives it, mm.
    pub stop_semi_aperture_mm: f64,
}

/// Sensor size in the file.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FilmDoc {
    /// Width, mm.
    pub width_mm: f64,
    /// Height, mm.
    pub height_mm: f64,
}

impl Default for FilmDoc {
    fn default() -> Self {
        Self {
            width_mm: FilmSize::FULL_FRAME.width_mm,
            height_mm: FilmSize::FULL_FRAME.height_mm,
        }
    }
}

/// Stop opening in the file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum StopShapeDoc {
    /// Round.
    #[default]
    Circular,
    /// N straight blades.
    Polygon {
        /// Number of blades, at least 3.
        blades: u32,
        /// Rotation, degrees counter-clockwise.
        #[serde(default)]
        rotation_deg: f64,
    },
}

/// A medium in the file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum MaterialDoc {
    /// Air.
    #[default]
    Air,
    /// A constant index.
    Index(f64),
    /// A model glass by nd and Vd (Cauchy fit, see README).
    Model {
        /// Index at the d line.
        nd: f64,
        /// Abbe number.
        vd: f64,
    },
    /// A catalog glass; `maker` may be left out when the name is unique.
    Glass {
        /// Maker, e.g. "SCHOTT".
        #[serde(default, skip_serializing_if = "Option::is_none")]
        maker: Option<String>,
        /// Name, e.g. "N-BK7".
        name: String,
        /// A melt's change of nd from the catalogue (tolerancing copies).
        #[serde(default, skip_serializing_if = "is_zero")]
        delta_nd: f64,
        /// A melt's change of Vd from the catalogue.
        #[serde(default, skip_serializing_if = "is_zero")]
        delta_vd: f64,
    },
}

/// A surface in the file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceDoc {
    /// Signed radius, mm; 0 is flat.
    pub radius_mm: f64,
    /// To the next vertex, mm.
    pub thickness_mm: f64,
    /// The medium after this surface.
    #[serde(default, skip_serializing_if = "is_air")]
    pub material: MaterialDoc,
    /// Clear semi-aperture, mm.
    pub semi_aperture_mm: f64,
    /// Conic constant.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub conic: f64,
    /// Even-asphere coefficients of r^2, r^4, ... (up to r^16).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub asphere: Vec<f64>,
    /// Odd-asphere coefficients of r^1, r^2, ..., r^8 (Zemax's ODDASPHE),
    /// mm^(1-i).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub odd_asphere: Vec<f64>,
    /// A Forbes Q-type asphere on the conic.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q_type: Option<QTypeDoc>,
    /// The aperture stop.
    #[serde(default, skip_serializing_if = "is_false")]
    pub stop: bool,
    /// The clear semi-aperture is sized from the beam, not prescribed.
    #[serde(default, skip_serializing_if = "is_false")]
    pub automatic_aperture: bool,
    /// A mirror: light is reflected back into the medium in front of it,
    /// which `material` must then name too.
    #[serde(default, skip_serializing_if = "is_false")]
    pub mirror: bool,
    /// Radius of a central obscuration, mm (0: none).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub obscuration_radius_mm: f64,
}

/// A Q-type asphere in the file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QTypeDoc {
    /// `Qbfs` or `Qcon`.
    pub form: QForm,
    /// The normalisation radius r_n, mm.
    pub norm_radius_mm: f64,
    /// a_0, a_1, ..., mm.
    pub coefficients: Vec<f64>,
}

fn default_wavelength() -> f64 {
    crate::optics::medium::D_LINE_UM
}
fn is_circular(s: &StopShapeDoc) -> bool {
    *s == StopShapeDoc::Circular
}
fn is_air(m: &MaterialDoc) -> bool {
    *m == MaterialDoc::Air
}
fn is_zero(v: &f64) -> bool {
    *v == 0.0
}
fn is_false(v: &bool) -> bool {
    !*v
}

/// Parses RON lens text with the built-in glass catalogs; `path` names it
/// in errors.
pub fn parse_ron_lens(text: &str, path: &Path) -> Result<Lens, FileError> {
    parse_ron_lens_in(text, path, GlassCatalog::builtin())
}

/// Parses RON lens text, resolving glasses in `catalog`.
pub fn parse_ron_lens_in(text: &str, path: &Path, catalog: &GlassCatalog) -> Result<Lens, FileError> {
    let options = ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
    let doc: LensDoc = options
        .from_str(text)
        .map_err(|e| FileError::parse(path, e.span.start.line, e.code.to_string()))?;
    if doc.version != LENS_FORMAT_VERSION {
        return Err(FileError::parse(
            path,
            0,
            format!(
                "unsupported lens format version {} (this build reads {LENS_FORMAT_VERSION})",
                doc.version
            ),
        ));
    }
    let lens = lens_from_doc(&doc, path, catalog)?;
    validate(&lens).map_err(|source| FileError::InvalidLens {
        path: path.to_owned(),
        source,
    })?;
    Ok(lens)
}

/// Writes `lens` as RON text.
///
/// # Errors
/// The serializer's error, should it fail: never an empty text, which
/// saved over a file would lose it.
pub fn write_ron_lens(lens: &Lens) -> Result<String, ron::Error> {
    let pretty = ron::ser::PrettyConfig::new().depth_limit(3).struct_names(false);
    let options = ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
    options.to_string_pretty(&doc_from_lens(lens), pretty)
}

fn lens_from_doc(doc: &LensDoc, path: &Path, catalog: &GlassCatalog) -> Result<Lens, FileError> {
    let surfaces = doc
        .surfaces
        .iter()
        .enumerate()
        .map(|(i, s)| surface_from_doc(s, i + 1, path, catalog))
        .collect::<Result<Vec<_>, _>>()?;
    let mut lens = Lens::new(doc.name.clone(), surfaces);
    lens.placements = doc
        .placements
        .iter()
        .map(|p| placement_from_doc(p, doc.surfaces.len(), path))
        .collect::<Result<_, _>>()?;
    lens.notes = doc.notes.clone();
    lens.design_wavelength_um = doc.design_wavelength_um;
    lens.film = FilmSize {
        width_mm: doc.film.width_mm,
        height_mm: doc.film.height_mm,
    };
    lens.focus_distance_m = doc.focus_distance_m;
    lens.f_stop = doc.f_stop;
    lens.fields_deg.clone_from(&doc.fields_deg);
    lens.wavelengths_um.clone_from(&doc.wavelengths_um);
    lens.entrance_pupil = doc.entrance_pupil.map(|p| crate::optics::EntrancePupil {
        diameter_mm: p.diameter_mm,
        stop_semi_aperture_mm: p.stop_semi_aperture_mm,
    });
    lens.stop_shape = match doc.stop_shape {
        StopShapeDoc::Circular => StopShape::Circular,
        StopShapeDoc::Polygon { blades, rotation_deg } => {
            if blades < 3 {
                return Err(FileError::parse(
                    path,
                    0,
                    format!("stop_shape: a polygon needs at least 3 blades, not {blades}"),
                ));
            }
            StopShape::Polygon {
                blades,
                rotation_rad: rotation_deg.to_radians(),
            }
        }
    };
    Ok(lens)
}

fn placement_from_doc(p: &PlacementDoc, count: usize, path: &Path) -> Result<ElementPlacement, FileError> {
    if p.first < 1 || p.first > p.last || p.last > count {
        return Err(FileError::parse(
            path,
            0,
            format!(
                "placements: surfaces {}-{} must run from 1 to {count}, first to last",
                p.first, p.last
            ),
        ));
    }
    Ok(ElementPlacement {
        first: p.first - 1,
        last: p.last - 1,
        placement: Placement {
            decentre_x_mm: p.decentre_x_mm,
            decentre_y_mm: p.decentre_y_mm,
            tilt_x_deg: p.tilt_x_deg,
            tilt_y_deg: p.tilt_y_deg,
            tilt_z_deg: p.tilt_z_deg,
            order: p.order,
        },
    })
}

fn surface_from_doc(s: &SurfaceDoc, number: usize, path: &Path, catalog: &GlassCatalog) -> Result<Surface, FileError> {
    if s.asphere.len() > ASPHERE_TERMS {
        return Err(FileError::parse(
            path,
            0,
            format!(
                "surface {number}: at most {ASPHERE_TERMS} asphere coefficients (r^2..r^16), found {}",
                s.asphere.len()
            ),
        ));
    }
    let mut asphere = [0.0; ASPHERE_TERMS];
    asphere[..s.asphere.len()].copy_from_slice(&s.asphere);
    let departure = departure_from_doc(s, number, path)?;
    Ok(Surface {
        radius_mm: if s.radius_mm == 0.0 { f64::INFINITY } else { s.radius_mm },
        conic: s.conic,
        asphere,
        departure,
        thickness_mm: s.thickness_mm,
        medium: medium_from_doc(&s.material, number, path, catalog)?,
        semi_aperture_mm: s.semi_aperture_mm,
        is_stop: s.stop,
        automatic_aperture: s.automatic_aperture,
        mirror: s.mirror,
        obscuration_radius_mm: s.obscuration_radius_mm,
    })
}

fn departure_from_doc(s: &SurfaceDoc, number: usize, path: &Path) -> Result<Departure, FileError> {
    let bad = |what: String| FileError::parse(path, 0, format!("surface {number}: {what}"));
    match (&s.odd_asphere[..], &s.q_type) {
        ([], None) => Ok(Departure::None),
        ([_, ..], Some(_)) => Err(bad("odd_asphere and q_type exclude each other".into())),
        (odd, None) => {
            if odd.len() > ODD_TERMS {
                return Err(bad(format!(
                    "at most {ODD_TERMS} odd_asphere coefficients (r^1..r^8), found {}",
                    odd.len()
                )));
            }
            let mut beta = [0.0; ODD_TERMS];
            beta[..odd.len()].copy_from_slice(odd);
            Ok(Departure::Odd(beta))
        }
        ([], Some(q)) => {
            if q.coefficients.len() > MAX_Q_TERMS {
                return Err(bad(format!(
                    "at most {MAX_Q_TERMS} q_type coefficients, found {}",
                    q.coefficients.len()
                )));
            }
            Ok(Departure::Q {
                form: q.form,
                norm_radius_mm: q.norm_radius_mm,
                coefficients: q.coefficients.clone(),
            })
        }
    }
}

fn medium_from_doc(m: &MaterialDoc, number: usize, path: &Path, catalog: &GlassCatalog) -> Result<Medium, FileError> {
    Ok(match m {
        MaterialDoc::Air => Medium::Air,
        MaterialDoc::Index(index) => Medium::Constant { index: *index },
        MaterialDoc::Model { nd, vd } => Medium::Model { nd: *nd, vd: *vd },
        MaterialDoc::Glass {
            maker,
            name,
            delta_nd,
            delta_vd,
        } => {
            let glass = catalog.find(maker.as_deref(), name).map_err(|e| {
                let where_ = match e {
                    LookupError::NotFound { searched, .. } => searched,
                    LookupError::Ambiguous { makers, .. } => {
                        format!("one catalog only (made by {makers}: name the maker)")
                    }
                };
                FileError::UnknownGlass {
                    path: path.to_owned(),
                    surface: number,
                    glass: name.clone(),
                    where_,
                }
            })?;
            let mut glass = glass.clone();
            glass.melt = crate::optics::Melt {
                delta_nd: *delta_nd,
                delta_vd: *delta_vd,
            };
            Medium::Glass(Box::new(glass))
        }
    })
}

fn doc_from_lens(lens: &Lens) -> LensDoc {
    LensDoc {
        version: LENS_FORMAT_VERSION,
        name: lens.name.clone(),
        notes: lens.notes.clone(),
        design_wavelength_um: lens.design_wavelength_um,
        film: FilmDoc {
            width_mm: lens.film.width_mm,
            height_mm: lens.film.height_mm,
        },
        focus_distance_m: lens.focus_distance_m,
        f_stop: lens.f_stop,
        stop_shape: match lens.stop_shape {
            StopShape::Circular => StopShapeDoc::Circular,
            StopShape::Polygon { blades, rotation_rad } => StopShapeDoc::Polygon {
                blades,
                rotation_deg: rotation_rad.to_degrees(),
            },
        },
        entrance_pupil: lens.entrance_pupil.map(|p| EntrancePupilDoc {
            diameter_mm: p.diameter_mm,
            stop_semi_aperture_mm: p.stop_semi_aperture_mm,
        }),
        fields_deg: lens.fields_deg.clone(),
        wavelengths_um: lens.wavelengths_um.clone(),
        surfaces: lens.surfaces.iter().map(doc_from_surface).collect(),
        placements: lens
            .placements
            .iter()
            .map(|g| PlacementDoc {
                first: g.first + 1,
                last: g.last + 1,
                decentre_x_mm: g.placement.decentre_x_mm,
                decentre_y_mm: g.placement.decentre_y_mm,
                tilt_x_deg: g.placement.tilt_x_deg,
                tilt_y_deg: g.placement.tilt_y_deg,
                tilt_z_deg: g.placement.tilt_z_deg,
                order: g.placement.order,
            })
            .collect(),
    }
}

fn doc_from_surface(s: &Surface) -> SurfaceDoc {
    let used = s.asphere.iter().rposition(|&a| a != 0.0).map_or(0, |i| i + 1);
    SurfaceDoc {
        radius_mm: if s.radius_mm.is_infinite() { 0.0 } else { s.radius_mm },
        thickness_mm: s.thickness_mm,
        material: match &s.medium {
            Medium::Air => MaterialDoc::Air,
            Medium::Constant { index } => MaterialDoc::Index(*index),
            Medium::Model { nd, vd } => MaterialDoc::Model { nd: *nd, vd: *vd },
            Medium::Glass(g) => MaterialDoc::Glass {
                maker: Some(g.maker.clone()),
                name: g.name.clone(),
                delta_nd: g.melt.delta_nd,
                delta_vd: g.melt.delta_vd,
            },
        },
        semi_aperture_mm: s.semi_aperture_mm,
        conic: s.conic,
        asphere: s.asphere[..used].to_vec(),
        odd_asphere: match &s.departure {
            Departure::Odd(beta) => {
                let used = beta.iter().rposition(|&b| b != 0.0).map_or(0, |i| i + 1);
                beta[..used].to_vec()
            }
            _ => Vec::new(),
        },
        q_type: match &s.departure {
            Departure::Q {
                form,
                norm_radius_mm,
                coefficients,
            } => Some(QTypeDoc {
                form: *form,
                norm_radius_mm: *norm_radius_mm,
                coefficients: coefficients.clone(),
            }),
            _ => None,
        },
        stop: s.is_stop,
        automatic_aperture: s.automatic_aperture,
        mirror: s.mirror,
        obscuration_radius_mm: s.obscuration_radius_mm,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SINGLET: &str = r#"(
        version: 1,
        name: "singlet",
        surfaces: [
            (radius_mm: 50.0, thickness_mm: 5.0, material: Glass(maker: "SCHOTT", name: "N-BK7"), semi_aperture_mm: 10.0, stop: true),
            (radius_mm: -50.0, thickness_mm: 0.0, semi_aperture_mm: 10.0, conic: -0.5, asphere: [0.0, 1e-6]),
        ],
    )"#;

    fn check_err(text: &str, expected: &str) {
        let err = parse_ron_lens(text, Path::new("l.ron"))
            .expect_err("should fail")
            .to_string();
        assert!(err.contains(expected), "{err:?} should contain {expected:?}");
    }

    #[test]
    fn parses_defaults_and_glass() {
        let lens = parse_ron_lens(SINGLET, Path::new("l.ron")).unwrap();
        assert_eq!(lens.film, FilmSize::FULL_FRAME);
        assert_eq!(lens.stop_index(), Some(0));
        assert!(matches!(&lens.surfaces[0].medium, Medium::Glass(g) if g.name == "N-BK7"));
        assert_eq!(lens.surfaces[1].asphere[1], 1e-6);
    }

    #[test]
    fn round_trips_exactly() {
        let mut lens = parse_ron_lens(SINGLET, Path::new("l.ron")).unwrap();
        lens.stop_shape = StopShape::Polygon {
            blades: 7,
            rotation_rad: 0.25,
        };
        lens.focus_distance_m = Some(1.3);
        lens.f_stop = Some(4.0);
        lens.surfaces.insert(
            1,
            Surface::spherical(-50.0, 1.0, Medium::Model { nd: 1.7, vd: 30.1 }, 10.0),
        );
        lens.surfaces[2].asphere = [0.0; ASPHERE_TERMS];
        lens.surfaces[0].radius_mm = 29.475;
        let text = write_ron_lens(&lens).unwrap();
        let again = parse_ron_lens(&text, Path::new("l.ron")).unwrap();
        assert_eq!(write_ron_lens(&again).unwrap(), text);
        assert_eq!(again.surfaces, lens.surfaces);
        assert_eq!(again.focus_distance_m, lens.focus_distance_m);
    }

    #[test]
    fn errors_name_file_line_and_surface() {
        check_err(
            "(version: 1, name: \"x\",\n surfaces: [ (radius_mm: 1.0, thickness_mm: oops) ])",
            "l.ron:2:",
        );
        check_err(
            &SINGLET.replace("N-BK7", "N-BK77"),
            "surface 1: glass \"N-BK77\" is not in the SCHOTT catalog",
        );
        check_err(
            &SINGLET.replace("version: 1", "version: 9"),
            "unsupported lens format version 9",
        );
        check_err(&SINGLET.replace("stop: true", "stop: false"), "no surface is marked");
        check_err(
            &SINGLET.replace("maker: \"SCHOTT\", name: \"N-BK7\"", "name: \"F2\""),
            "name the maker",
        );
        check_err(&SINGLET.replace("conic: -0.5", "conic: -0.5, colour: 3"), "colour");
    }
}
