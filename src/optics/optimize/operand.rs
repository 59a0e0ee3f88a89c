//! Operands: the quantities a merit function targets, and their values
//! for one lens.
//!
//! Field angles are of an object at infinity, degrees, in the meridional
//! plane (+y); wavelengths in um; lengths in mm. "The film" is the plane
//! the design's film distance puts behind the last vertex.

use serde::{Deserialize, Serialize};

use super::context::Context;
use crate::optics::aim::ObjectPoint;
use crate::optics::analysis::chief_ray;
use crate::optics::analysis::quality::{PupilSampling, Wavefront, mtf_fixed_rule, pupil_stop_radius};
use crate::optics::analysis::{DistortionMapping, lateral_color_mm, longitudinal_color_mm};
use crate::optics::seidel::SeidelSums;

/// Which of the five Seidel sums.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SeidelTerm {
    /// S I.
    Spherical,
    /// S II.
    Coma,
    /// S III.
    Astigmatism,
    /// S IV.
    Petzval,
    /// S V.
    Distortion,
}

/// Tangential or sagittal.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Orientation {
    /// Frequencies along the meridional direction.
    Tangential,
    /// Frequencies across it.
    Sagittal,
}

/// A quantity of a lens.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Quantity {
    /// Paraxial effective focal length at the primary wavelength, mm.
    Efl,
    /// Paraxial back focal length (last vertex to rear focus), mm.
    Bfl,
    /// Paraxial f-number EFL / EPD.
    FNumber,
    /// Working f-number 1 / (2 sin θ') of the real axial ray through the
    /// entrance pupil's rim, at the primary wavelength.
    WorkingFNumber,
    /// First vertex to the film, mm.
    TotalTrack,
    /// Paraxial entrance pupil, from the first vertex, mm.
    EntrancePupilPosition,
    /// Paraxial exit pupil, from the last vertex, mm.
    ExitPupilPosition,
    /// Paraxial magnification of an axial object this far in front of the
    /// first vertex (image on the paraxial image plane).
    ParaxialMagnification {
        /// Object distance from the first vertex, mm.
        object_distance_mm: f64,
    },
    /// RMS spot radius on the film from the spot's centroid, mm: the rays
    /// of a hexapolar grid over the paraxial entrance pupil (ring i of n has
    /// 6 i points at radius i / n, the first at angle 0, plus the centre).
    RmsSpot {
        /// Field angle, degrees.
        field_deg: f64,
        /// Wavelength, um.
        wavelength_um: f64,
        /// Rings of the grid (8: 217 rays).
        rings: usize,
    },
    /// RMS wavefront error over the real stop, waves, referenced to the
    /// sphere about the chief ray's point on the film.
    RmsWavefront {
        /// Field angle, degrees.
        field_deg: f64,
        /// Wavelength, um.
        wavelength_um: f64,
    },
    /// Distortion of the real chief ray against f tan θ, percent.
    Distortion {
        /// Field angle, degrees.
        field_deg: f64,
    },
    /// Irradiance at the chief ray's image point over the axis's, 0..1.
    RelativeIllumination {
        /// Field angle, degrees.
        field_deg: f64,
    },
    /// Angle of the real chief ray to the axis on the film, degrees
    /// (positive rising toward +y).
    ChiefRayAngle {
        /// Field angle, degrees.
        field_deg: f64,
    },
    /// Diffraction MTF on the film, 0..1.
    Mtf {
        /// Field angle, degrees.
        field_deg: f64,
        /// Wavelength, um.
        wavelength_um: f64,
        /// Frequency, lp/mm.
        frequency_lp_mm: f64,
        /// Tangential or sagittal.
        orientation: Orientation,
    },
    /// A Seidel sum for the full pupil and this field.
    Seidel {
        /// Which sum.
        term: SeidelTerm,
        /// Field angle, degrees.
        field_deg: f64,
    },
    /// Paraxial BFL at F minus at C, mm.
    LongitudinalColor,
    /// Real chief-ray height at F minus at C, mm.
    LateralColor {
        /// Field angle, degrees.
        field_deg: f64,
    },
    /// Axial gap after a surface, mm.
    CenterThickness(usize),
    /// Gap after a surface at the smaller clear semi-aperture of it and the
    /// next, mm.
    EdgeThickness(usize),
}

/// How an operand's value is held to its target.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Kind {
    /// value = target.
    #[default]
    Equal,
    /// value >= target: no contribution while it holds.
    AtLeast,
    /// value <= target.
    AtMost,
}

/// One row of a merit function: residual weight x (value - target).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Operand {
    /// What is measured.
    pub quantity: Quantity,
    /// The value wanted.
    pub target: f64,
    /// The weight.
    pub weight: f64,
    /// Equal (the default), at least or at most the target.
    #[serde(default, skip_serializing_if = "is_equal")]
    pub kind: Kind,
    /// With `AtLeast` or `AtMost`: a step that breaks the bound is refused,
    /// not just penalised (a bound that the start breaks is penalised until
    /// it holds, and then held).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub hard: bool,
}

fn is_equal(k: &Kind) -> bool {
    *k == Kind::Equal
}

impl Operand {
    /// An equality operand.
    #[must_use]
    pub fn new(quantity: Quantity, target: f64, weight: f64) -> Self {
        Self {
            quantity,
            target,
            weight,
            kind: Kind::Equal,
            hard: false,
        }
    }

    /// The residual for `value`: weight x (value - target), zero for an
    /// inequality that holds.
    #[must_use]
    pub fn residual(&self, value: f64) -> f64 {
        let d = value - self.target;
        let d = match self.kind {
            Kind::Equal => d,
            Kind::AtLeast => d.min(0.0),
            Kind::AtMost => d.max(0.0),
        };
        self.weight * d
    }

    /// True when a hard bound is broken by `value`.
    #[must_use]
    pub fn breaks_hard_bound(&self, value: f64) -> bool {
        self.hard && self.kind != Kind::Equal && self.residual(value) != 0.0
    }
}

impl Quantity {
    /// A label in the merit file's spelling.
    #[must_use]
    pub fn label(&self) -> String {
        let text = ron::to_string(self).unwrap_or_else(|_| format!("{self:?}"));
        text.replace(',', ", ").replace(':', ": ")
    }

    /// A short label for tables: "RMS spot 14.00° 0.5500 µm".
    #[must_use]
    pub fn short_label(&self) -> String {
        let at = |f: f64| format!("{f:.2}°");
        let wl = |w: f64| format!("{w:.4} µm");
        match *self {
            Self::Efl => "EFL".into(),
            Self::Bfl => "BFL".into(),
            Self::FNumber => "f-number".into(),
            Self::WorkingFNumber => "working f-number".into(),
            Self::TotalTrack => "total track".into(),
            Self::EntrancePupilPosition => "entrance pupil position".into(),
            Self::ExitPupilPosition => "exit pupil position".into(),
            Self::ParaxialMagnification { object_distance_mm } => {
                format!("magnification at {object_distance_mm} mm")
            }
            Self::RmsSpot {
                field_deg,
                wavelength_um,
                rings,
            } => format!("RMS spot {} {} ({rings} rings)", at(field_deg), wl(wavelength_um)),
            Self::RmsWavefront {
                field_deg,
                wavelength_um,
            } => format!("RMS wavefront {} {}", at(field_deg), wl(wavelength_um)),
            Self::Distortion { field_deg } => format!("distortion {}", at(field_deg)),
            Self::RelativeIllumination { field_deg } => format!("relative illumination {}", at(field_deg)),
            Self::ChiefRayAngle { field_deg } => format!("chief-ray angle {}", at(field_deg)),
            Self::Mtf {
                field_deg,
                wavelength_um,
                frequency_lp_mm,
                orientation,
            } => format!(
                "MTF {} {frequency_lp_mm} lp/mm {} {}",
                if orientation == Orientation::Tangential {
                    "T"
                } else {
                    "S"
                },
                at(field_deg),
                wl(wavelength_um)
            ),
            Self::Seidel { term, field_deg } => format!("Seidel {term:?} {}", at(field_deg)),
            Self::LongitudinalColor => "longitudinal colour".into(),
            Self::LateralColor { field_deg } => format!("lateral colour {}", at(field_deg)),
            Self::CenterThickness(s) => format!("centre thickness {s}"),
            Self::EdgeThickness(s) => format!("edge thickness {s}"),
        }
    }

    /// The field angle, degrees, of an operand that has one.
    #[must_use]
    pub fn field_deg(&self) -> Option<f64> {
        match *self {
            Self::RmsSpot { field_deg, .. }
            | Self::RmsWavefront { field_deg, .. }
            | Self::Distortion { field_deg }
            | Self::RelativeIllumination { field_deg }
            | Self::ChiefRayAngle { field_deg }
            | Self::Mtf { field_deg, .. }
            | Self::Seidel { field_deg, .. }
            | Self::LateralColor { field_deg } => Some(field_deg),
            _ => None,
        }
    }

    /// The wavelength, um, of an operand that names one.
    #[must_use]
    pub fn wavelength_um(&self) -> Option<f64> {
        match *self {
            Self::RmsSpot { wavelength_um, .. }
            | Self::RmsWavefront { wavelength_um, .. }
            | Self::Mtf { wavelength_um, .. } => Some(wavelength_um),
            _ => None,
        }
    }

    /// The surface (1-based) a constraint reads, if any.
    #[must_use]
    pub fn surface(&self) -> Option<usize> {
        match *self {
            Self::CenterThickness(s) | Self::EdgeThickness(s) => Some(s),
            _ => None,
        }
    }

    /// True for quantities that trace real rays per evaluation (and can
    /// lose rays to apertures).
    #[must_use]
    pub fn is_spot(&self) -> bool {
        matches!(self, Self::RmsSpot { .. })
    }
}

/// An operand's value, or why it has none.
pub(crate) fn value_of(quantity: &Quantity, ctx: &Context) -> Result<f64, String> {
    let rad = |deg: f64| deg.to_radians();
    match *quantity {
        Quantity::Efl => Ok(ctx.first()?.efl_mm),
        Quantity::Bfl => Ok(ctx.first()?.bfl_mm),
        Quantity::FNumber => Ok(ctx.first()?.f_number),
        Quantity::WorkingFNumber => ctx.working_f_number(),
        Quantity::TotalTrack => Ok(ctx.film_z_mm()),
        Quantity::EntrancePupilPosition => Ok(ctx.first()?.entrance_pupil_position_mm),
        Quantity::ExitPupilPosition => Ok(ctx.first()?.exit_pupil_position_mm),
        Quantity::ParaxialMagnification { object_distance_mm } => ctx.paraxial_magnification(object_distance_mm),
        Quantity::RmsSpot {
            field_deg,
            wavelength_um,
            rings,
        } => ctx.rms_spot(field_deg, wavelength_um, rings),
        Quantity::RmsWavefront {
            field_deg,
            wavelength_um,
        } => wavefront(ctx, field_deg, wavelength_um).map(|w| w.rms_waves),
        Quantity::Mtf {
            field_deg,
            wavelength_um,
            frequency_lp_mm,
            orientation,
        } => {
            let w = wavefront(ctx, field_deg, wavelength_um)?;
            // The fixed rule: an evaluation is one of thousands, compared
            // with its neighbours (see `mtf_fixed_rule` for its floor).
            let m = mtf_fixed_rule(&w, &[frequency_lp_mm]).ok_or("the MTF could not be integrated over the pupil")?;
            Ok(match orientation {
                Orientation::Tangential => m.tangential[0],
                Orientation::Sagittal => m.sagittal[0],
            })
        }
        Quantity::Distortion { field_deg } => {
            let an = ctx.analyzer(ctx.primary_um())?;
            let chief = chief_ray(an, rad(field_deg), ctx.film_z_mm()).map_err(|e| e.to_string())?;
            if field_deg == 0.0 {
                return Ok(0.0);
            }
            Ok(chief.distortion_percent(ctx.first()?.efl_mm, DistortionMapping::FTanTheta))
        }
        Quantity::ChiefRayAngle { field_deg } => {
            let an = ctx.analyzer(ctx.primary_um())?;
            let chief = chief_ray(an, rad(field_deg), ctx.film_z_mm()).map_err(|e| e.to_string())?;
            let d = chief.exit_ray.direction;
            Ok(d.y.atan2(d.z).to_degrees())
        }
        Quantity::RelativeIllumination { field_deg } => ctx.relative_illumination(rad(field_deg)),
        Quantity::Seidel { term, field_deg } => {
            let an = ctx.analyzer(ctx.primary_um())?;
            let s = SeidelSums::compute(ctx.lens(), &an.model, &an.first, rad(field_deg))?;
            Ok(match term {
                SeidelTerm::Spherical => s.spherical,
                SeidelTerm::Coma => s.coma,
                SeidelTerm::Astigmatism => s.astigmatism,
                SeidelTerm::Petzval => s.petzval,
                SeidelTerm::Distortion => s.distortion,
            })
        }
        Quantity::LongitudinalColor => longitudinal_color_mm(ctx.lens()).map_err(|e| e.to_string()),
        Quantity::LateralColor { field_deg } => {
            let an = ctx.analyzer(ctx.primary_um())?;
            lateral_color_mm(ctx.lens(), an, rad(field_deg)).map_err(|e| e.to_string())
        }
        Quantity::CenterThickness(s) => Ok(ctx.lens().surfaces[s - 1].thickness_mm),
        Quantity::EdgeThickness(s) => ctx.edge_thickness(s - 1),
    }
}

/// The wavefront of a field on the film, the stop filled as `quality`
/// fills it (computed once per evaluation).
fn wavefront(ctx: &Context, field_deg: f64, wavelength_um: f64) -> Result<std::rc::Rc<Wavefront>, String> {
    ctx.wavefront(field_deg, wavelength_um, || {
        let an = ctx.analyzer(wavelength_um)?;
        let (stop_radius_mm, _) = pupil_stop_radius(ctx.lens(), an)?;
        Wavefront::compute(
            an,
            ObjectPoint::AtInfinity {
                field_rad: field_deg.to_radians(),
            },
            ctx.film_z_mm(),
            stop_radius_mm,
            PupilSampling::INTERACTIVE,
        )
    })
}
