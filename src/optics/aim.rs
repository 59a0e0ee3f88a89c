//! Real-ray aiming: find the object-space ray that passes a given point of
//! the real aperture stop (not the paraxial pupil). Chief rays, ray fans and
//! spot diagrams all start here.

use glam::{DVec2, DVec3};

use super::paraxial::{Abcd, ParaxialModel};
use super::trace::{Outcome, Ray, TraceOptions, TraceSystem};

/// Newton stops when the miss at the stop is below this, mm.
const AIM_TOLERANCE_MM: f64 = 1e-11;
/// Newton iterations allowed.
const MAX_AIM_STEPS: usize = 40;
/// Steps of field continuation when a direct solve fails.
const CONTINUATION_STEPS: usize = 16;

/// Where the light comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ObjectPoint {
    /// A point at infinity; rays travel along (0, sin θ, cos θ), so a
    /// positive field angle θ gives a positive image height in an ordinary
    /// (inverting) lens.
    AtInfinity {
        /// Field angle θ in radians.
        field_rad: f64,
    },
    /// A point at a finite position in the lens frame (z < 0, mm).
    At {
        /// The point, mm.
        position_mm: DVec3,
    },
}

/// True when light from infinity at `field_rad` comes from in front of
/// the lens (less than 90 degrees off the axis; false for NaN).
#[must_use]
pub fn in_front(field_rad: f64) -> bool {
    field_rad.cos() > 1e-9
}

/// Aims rays through the real stop of one traced system.
#[derive(Clone, Debug)]
pub struct Aimer<'a> {
    system: &'a TraceSystem,
    stop: usize,
    to_stop: Abcd,
    start_z_mm: f64,
}

impl<'a> Aimer<'a> {
    /// An aimer for `system`, with `model` for the first guesses.
    #[must_use]
    pub fn new(system: &'a TraceSystem, model: &ParaxialModel) -> Self {
        Self {
            system,
            stop: model.stop,
            to_stop: model.matrix_to_stop(),
            start_z_mm: -(system.max_semi_aperture_mm() + 1.0),
        }
    }

    /// The object-space ray from `object` through point `entry` of the
    /// first vertex plane (z = 0).
    #[must_use]
    pub fn ray_through(&self, object: ObjectPoint, entry: DVec2) -> Ray {
        let at_vertex = DVec3::new(entry.x, entry.y, 0.0);
        match object {
            ObjectPoint::AtInfinity { field_rad } => {
                let d = DVec3::new(0.0, field_rad.sin(), field_rad.cos());
                Ray {
                    origin: at_vertex + d * (self.start_z_mm / d.z),
                    direction: d,
                }
            }
            ObjectPoint::At { position_mm } => {
                // Start on the same line just in front of the lens: an
                // origin kilometres away would cost the intersections
                // their precision.
                let ray = Ray::new(position_mm, at_vertex - position_mm);
                if position_mm.z < self.start_z_mm && ray.direction.z > 0.0 {
                    Ray {
                        origin: at_vertex + ray.direction * (self.start_z_mm / ray.direction.z),
                        direction: ray.direction,
                    }
                } else {
                    ray
                }
            }
        }
    }

    /// Where the ray through `entry` meets the stop surface, ignoring
    /// apertures.
    #[must_use]
    pub fn stop_point(&self, object: ObjectPoint, entry: DVec2) -> Option<DVec2> {
        let ray = self.ray_through(object, entry);
        let before = match self.system.trace_range(ray, TraceOptions::GEOMETRIC, 0, self.stop) {
            Outcome::Passed { ray, .. } => ray,
            Outcome::Blocked { .. } => return None,
        };
        self.system
            .point_on_surface(self.stop, before)
            .map(|p| DVec2::new(p.x, p.y))
    }

    /// The paraxial guess for the entry point that reaches `target` on the
    /// stop.
    fn paraxial_guess(&self, object: ObjectPoint, target: DVec2) -> DVec2 {
        let Abcd { a, b, .. } = self.to_stop;
        let a = if a.abs() < 1e-12 { 1.0 } else { a };
        match object {
            ObjectPoint::AtInfinity { field_rad } => {
                let slope = field_rad.tan();
                DVec2::new(target.x / a, (target.y - b * slope) / a)
            }
            ObjectPoint::At { position_mm } => {
                // Ray from the object to (x0, y0): slope (x0 - px) / -pz.
                let dz = -position_mm.z;
                let s = |p: f64, t: f64| (t * dz + b * p) / (a * dz + b);
                DVec2::new(s(position_mm.x, target.x), s(position_mm.y, target.y))
            }
        }
    }

    /// Finds the entry point whose ray meets the stop at `target` (mm in the
    /// stop plane), starting from `guess` or the paraxial estimate.
    #[must_use]
    pub fn aim(&self, object: ObjectPoint, target: DVec2, guess: Option<DVec2>) -> Option<DVec2> {
        // Light from infinity at 90 degrees or more never enters the lens
        // from the front.
        if let ObjectPoint::AtInfinity { field_rad } = object
            && !in_front(field_rad)
        {
            return None;
        }
        let start = guess.unwrap_or_else(|| self.paraxial_guess(object, target));
        newton_2d(|e| self.stop_point(object, e).map(|p| p - target), start)
    }

    /// Like [`Self::aim`], walking the field up from the axis when the
    /// direct solve fails (wide-angle lenses, where the paraxial guess is
    /// far off): the field angle at infinity, the point's height off the
    /// axis for a finite object.
    #[must_use]
    pub fn aim_with_continuation(&self, object: ObjectPoint, target: DVec2) -> Option<DVec2> {
        if let Some(hit) = self.aim(object, target, None) {
            return Some(hit);
        }
        // A finite point in the meridional plane: the same field at
        // infinity (its angle seen from the paraxial entrance pupil) is a
        // close guess, and its own continuation is the robust one.
        let entrance_pupil_z = if self.to_stop.a.abs() > 1e-12 {
            self.to_stop.b / self.to_stop.a
        } else {
            0.0
        };
        if let ObjectPoint::At { position_mm } = object
            && position_mm.x == 0.0
            && position_mm.z < entrance_pupil_z
        {
            let field_rad = (-position_mm.y).atan2(entrance_pupil_z - position_mm.z);
            let at_infinity = self.aim_with_continuation(ObjectPoint::AtInfinity { field_rad }, target);
            if let Some(hit) = at_infinity.and_then(|g| self.aim(object, target, Some(g))) {
                return Some(hit);
            }
        }
        let mut guess = None;
        for k in 1..=CONTINUATION_STEPS {
            let t = k as f64 / CONTINUATION_STEPS as f64;
            let step = match object {
                ObjectPoint::AtInfinity { field_rad } => ObjectPoint::AtInfinity {
                    field_rad: field_rad * t,
                },
                ObjectPoint::At { position_mm } => {
                    // Equal steps in the angle seen from the first vertex,
                    // not in height: wide fields are far off the axis.
                    let r = position_mm.x.hypot(position_mm.y);
                    let depth = -position_mm.z;
                    let scale = if r > 0.0 && depth > 0.0 {
                        depth * (r.atan2(depth) * t).tan() / r
                    } else {
                        t
                    };
                    ObjectPoint::At {
                        position_mm: DVec3::new(position_mm.x * scale, position_mm.y * scale, position_mm.z),
                    }
                }
            };
            guess = Some(self.aim(step, target, guess)?);
        }
        guess
    }

    /// The traced system.
    #[must_use]
    pub fn system(&self) -> &TraceSystem {
        self.system
    }
}

/// Damped Newton on a map R^2 -> R^2 with a finite-difference Jacobian.
fn newton_2d(f: impl Fn(DVec2) -> Option<DVec2>, start: DVec2) -> Option<DVec2> {
    let mut x = start;
    let mut fx = f(x)?;
    for _ in 0..MAX_AIM_STEPS {
        if fx.length() < AIM_TOLERANCE_MM {
            return Some(x);
        }
        let h = 1e-6 * (1.0 + x.length());
        let jx = (f(x + DVec2::new(h, 0.0))? - fx) / h;
        let jy = (f(x + DVec2::new(0.0, h))? - fx) / h;
        let det = jx.x * jy.y - jy.x * jx.y;
        if det.abs() < 1e-18 {
            return None;
        }
        let step = DVec2::new(jy.y * fx.x - jy.x * fx.y, -jx.y * fx.x + jx.x * fx.y) / det;
        // Backtrack while the trial point misses or makes things worse.
        let mut scale = 1.0;
        loop {
            let trial = x - step * scale;
            if let Some(ft) = f(trial)
                && (ft.length() < fx.length() || scale < 1e-3)
            {
                x = trial;
                fx = ft;
                break;
            }
            scale *= 0.5;
            if scale < 1e-6 {
                return None;
            }
        }
    }
    (fx.length() < 1e3 * AIM_TOLERANCE_MM).then_some(x)
}
