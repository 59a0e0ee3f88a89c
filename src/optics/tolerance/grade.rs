//! Shop grades: the tolerances an optical shop quotes as "commercial",
//! "precision" and "high precision".
//!
//! Sources (docs/tolerancing.md): glass nd and Vd from the Optimax
//! manufacturing tolerance chart and Burge's glass table (Schwertz and
//! Burge, *Field Guide to Optomechanical Design and Analysis*, SPIE 2012):
//! ±0.001 / ±0.0005 / ±0.0002 and ±0.8 / ±0.5 / ±0.2 %; centre thickness
//! and radius from Edmund Optics' "Understanding Optical Specifications":
//! ±0.20 / ±0.050 / ±0.010 mm and ±0.5 / ±0.1 / ±0.01 %; power (for flat
//! surfaces) and irregularity from Edmund's "Precision Tolerances for
//! Spherical Lenses": 3 / 1.5 / 0.5 fringes of power and 1 λ / λ/4 / λ/20
//! of irregularity (2 / 0.5 / 0.1 fringes at 632.8 nm). No shop table
//! gives air spaces or element decentres and tilts (they are the barrel's,
//! not the lens's): air spaces take the centre-thickness tolerance, and
//! decentres and tilts are left to the tolerance file.

use serde::{Deserialize, Serialize};

/// A shop's quality grade.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Grade {
    /// Commercial (typical) quality.
    Commercial,
    /// Precision quality.
    Precision,
    /// High-precision quality.
    High,
}

/// The limits (±) a grade gives each kind of tolerance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GradeLimits {
    /// Radius, fraction of itself.
    pub radius_fraction: f64,
    /// Power of a flat surface, fringes.
    pub power_fringes: f64,
    /// Centre thickness and air space, mm.
    pub thickness_mm: f64,
    /// nd, absolute.
    pub index: f64,
    /// Vd, percent.
    pub abbe_percent: f64,
    /// Irregularity, fringes at 632.8 nm.
    pub irregularity_fringes: f64,
}

impl Grade {
    /// The grade's limits.
    #[must_use]
    pub fn limits(self) -> GradeLimits {
        match self {
            Self::Commercial => GradeLimits {
                radius_fraction: 0.005,
                power_fringes: 3.0,
                thickness_mm: 0.20,
                index: 0.001,
                abbe_percent: 0.8,
                irregularity_fringes: 2.0,
            },
            Self::Precision => GradeLimits {
                radius_fraction: 0.001,
                power_fringes: 1.5,
                thickness_mm: 0.050,
                index: 0.0005,
                abbe_percent: 0.5,
                irregularity_fringes: 0.5,
            },
            Self::High => GradeLimits {
                radius_fraction: 0.0001,
                power_fringes: 0.5,
                thickness_mm: 0.010,
                index: 0.0002,
                abbe_percent: 0.2,
                irregularity_fringes: 0.1,
            },
        }
    }

    /// The command line's spelling.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Commercial => "commercial",
            Self::Precision => "precision",
            Self::High => "high",
        }
    }

    /// Parses the command line's spelling.
    #[must_use]
    pub fn parse(text: &str) -> Option<Self> {
        match text {
            "commercial" => Some(Self::Commercial),
            "precision" => Some(Self::Precision),
            "high" | "high-precision" => Some(Self::High),
            _ => None,
        }
    }
}
