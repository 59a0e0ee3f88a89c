//! Root finding on the clearance of rays from one film point: the
//! boundary in each direction (secant from the last entry's answer, else
//! Illinois), corners where the limiting aperture changes, and the checks
//! the table's refinement asks for.

use glam::{DVec2, DVec3};

use super::DIRECTIONS;
use super::region::{Frame, PupilRegion, direction, push_out};
use crate::optics::trace::{Apertures, Clearance, Ray, TraceSystem};

/// Extra outward margin on every boundary distance, as a fraction.
pub(super) const MARGIN: f64 = 0.004;
/// Root-finding tolerance on the boundary distance, mm.
const BOUNDARY_TOLERANCE_MM: f64 = 2e-5;
/// Points tried along the radial axis when looking for any light at all.
const SEARCH_POINTS: usize = 41;

/// An aperture in a multi-system search: (system, surface), both 0-based.
type Limit = (usize, usize);
/// No aperture found (the ray missed).
const NO_LIMIT: Limit = (usize::MAX, usize::MAX);

/// Root finding on the clearance of rays from one film point.
pub(super) struct Finder<'a> {
    systems: Vec<&'a TraceSystem>,
    film_z_mm: f64,
    plane_z_mm: f64,
    apertures: Apertures,
    evaluations: usize,
    /// The last clearance evaluated: after a boundary search, the aperture
    /// that sets the boundary there.
    last: Option<(Clearance, usize)>,
}

impl<'a> Finder<'a> {
    /// A finder over the union of `systems`' light, for the film at
    /// `film_z_mm` and the sampling plane at `plane_z_mm` (lens frame).
    pub(super) fn new(systems: Vec<&'a TraceSystem>, film_z_mm: f64, plane_z_mm: f64, apertures: Apertures) -> Self {
        Self {
            systems,
            film_z_mm,
            plane_z_mm,
            apertures,
            evaluations: 0,
            last: None,
        }
    }

    /// Clearance evaluations so far (each system's trace counts).
    pub(super) fn evaluations(&self) -> usize {
        self.evaluations
    }

    /// Clearance of the ray from film radius `r` through plane point `p`;
    /// None (outside) when it misses a surface.
    fn clearance(&mut self, r: f64, p: DVec2) -> Option<f64> {
        self.limiting(r, p).map(|(c, _)| c.excess_mm)
    }

    /// The clearance over the union of the systems (the smallest: a ray
    /// is in when it passes at any wavelength) and, as (system, surface),
    /// the aperture that sets it.
    fn limiting(&mut self, r: f64, p: DVec2) -> Option<(Clearance, usize)> {
        self.evaluations += self.systems.len();
        let ray = self.ray(r, p);
        self.last = self
            .systems
            .iter()
            .enumerate()
            .filter_map(|(i, s)| s.clearance_reverse(ray, self.apertures).map(|c| (c, i)))
            .min_by(|a, b| a.0.excess_mm.total_cmp(&b.0.excess_mm));
        self.last
    }

    fn ray(&self, r: f64, p: DVec2) -> Ray {
        let film = DVec3::new(r, 0.0, self.film_z_mm);
        Ray::new(film, DVec3::new(p.x, p.y, self.plane_z_mm) - film)
    }

    /// Where the boundaries of apertures `a` and `b`, each (system,
    /// surface), cross (a corner of the cat's eye), by Newton's method from
    /// `start`.
    fn corner(&mut self, r: f64, a: Limit, b: Limit, start: DVec2) -> Option<DVec2> {
        let f = |this: &mut Self, p: DVec2| -> Option<DVec2> {
            this.evaluations += 2;
            let ray = this.ray(r, p);
            Some(DVec2::new(
                this.systems[a.0].excess_reverse_mm(ray, a.1)?,
                this.systems[b.0].excess_reverse_mm(ray, b.1)?,
            ))
        };
        let mut p = start;
        for _ in 0..12 {
            let fp = f(self, p)?;
            if fp.length() < 1e-9 {
                return Some(p);
            }
            let h = 1e-6 * (1.0 + p.length());
            let jx = (f(self, p + DVec2::new(h, 0.0))? - fp) / h;
            let jy = (f(self, p + DVec2::new(0.0, h))? - fp) / h;
            let det = jx.x * jy.y - jy.x * jx.y;
            if det.abs() < 1e-15 {
                return None;
            }
            p -= DVec2::new(jy.y * fp.x - jy.x * fp.y, -jx.y * fp.x + jx.x * fp.y) / det;
        }
        None
    }

    /// The disc of the sampling plane that holds every ray from film
    /// radius `r` that passes the rear aperture: rays run straight from the
    /// film to the last surface, so it is that aperture (widened for its
    /// sag) projected from the film point. Returns (centre on the radial
    /// axis, radius), mm. For stop-only regions the disc is widened further,
    /// since the rear aperture does not bound them.
    pub(super) fn disc(&self, r: f64) -> (f64, f64) {
        let rear = self.systems[0].surfaces.last().map_or(1.0, |s| s.semi_aperture_mm);
        let last_z = self.systems[0].last_vertex_z_mm();
        let scale = (self.plane_z_mm - self.film_z_mm) / (last_z - self.film_z_mm);
        let widen = if self.apertures == Apertures::All { 1.3 } else { 4.0 };
        (r * (1.0 - scale), widen * rear * scale.abs())
    }

    /// Distance from `from` (inside the disc) along unit `dir` to the
    /// disc's edge.
    fn reach(&self, r: f64, from: DVec2, dir: DVec2) -> f64 {
        let (c, radius) = self.disc(r);
        let q = from - DVec2::new(c, 0.0);
        let b = q.dot(dir);
        let disc = b * b - (q.length_squared() - radius * radius);
        (-b + disc.max(0.0).sqrt()).max(0.0)
    }

    /// The passing region at film radius `r`, continuing from `previous`.
    pub(super) fn region(&mut self, r: f64, previous: Option<&PupilRegion>) -> Option<PupilRegion> {
        let seed = previous
            .map(|p| p.center_mm)
            .filter(|&c| self.clearance(r, DVec2::new(c, 0.0)).is_some_and(|g| g < 0.0));
        let inside = match seed {
            Some(c) => c,
            None => self.find_light(r)?,
        };
        let start = DVec2::new(inside, 0.0);
        let g_start = self.clearance(r, start)?;
        let lo_hint = previous
            .map(|p| inside - (p.center_mm - p.scale_mm.x))
            .filter(|h| *h > 0.0);
        let hi_hint = previous
            .map(|p| p.center_mm + p.scale_mm.x - inside)
            .filter(|h| *h > 0.0);
        let lo = inside - self.boundary(r, start, DVec2::NEG_X, lo_hint, g_start);
        let hi = inside + self.boundary(r, start, DVec2::X, hi_hint, g_start);
        let center = 0.5 * (lo + hi);
        let c = DVec2::new(center, 0.0);
        let g_center = self.clearance(r, c).filter(|g| *g < 0.0)?;
        let across = self.boundary(r, c, DVec2::Y, previous.map(|p| p.scale_mm.y), g_center);
        let frame = Frame {
            c,
            scale: DVec2::new(0.5 * (hi - lo), across).max(DVec2::splat(1e-9)),
        };
        let grow = (1.0 + MARGIN) / (std::f64::consts::PI / DIRECTIONS as f64).cos();
        let mut radii = [0.0; DIRECTIONS];
        let mut limits = [NO_LIMIT; DIRECTIONS];
        for k in 0..=DIRECTIONS / 2 {
            let hint = previous.map(|p| p.radii[k] / grow);
            radii[k] = self.boundary_in(r, &frame, direction(k), hint, g_center);
            // The search's last evaluation sat at the boundary.
            limits[k] = self.last.map_or(NO_LIMIT, |(c, i)| (i, c.surface));
            radii[(DIRECTIONS - k) % DIRECTIONS] = radii[k];
        }
        // Circumscribe: the true boundary bulges up to 1/cos(pi/K) beyond
        // the chord between two boundary points of a round region.
        radii.iter_mut().for_each(|x| *x *= grow);
        self.cover_corners(r, &frame, &mut radii, &limits);
        self.cover_midpoints(r, &frame, g_center, &mut radii, &limits);
        let mask = limits
            .iter()
            .filter(|l| **l != NO_LIMIT)
            .fold(0u64, |m, l| m | 1u64 << (l.1 % 64));
        Some(PupilRegion::new(center, frame.scale, radii, mask))
    }

    /// The boundary distance along `dir` of the stretched frame, in that
    /// frame's units.
    fn boundary_in(&mut self, r: f64, frame: &Frame, dir: DVec2, hint: Option<f64>, g0: f64) -> f64 {
        let real = dir * frame.scale;
        let len = real.length();
        self.boundary(r, frame.c, real / len, hint.map(|h| h * len), g0) / len
    }

    /// Where the limiting aperture changes between two neighbouring
    /// directions, the boundary has a corner that the chord cuts off: find
    /// it and push both vertices out until the chord passes it.
    fn cover_corners(&mut self, r: f64, frame: &Frame, radii: &mut [f64; DIRECTIONS], limits: &[Limit; DIRECTIONS]) {
        let grow = (1.0 + MARGIN) / (std::f64::consts::PI / DIRECTIONS as f64).cos();
        for k in 0..DIRECTIONS / 2 {
            let (a, b) = (limits[k], limits[k + 1]);
            if a == b || a == NO_LIMIT || b == NO_LIMIT {
                continue;
            }
            let pa = frame.to_plane(direction(k) * (radii[k] / grow));
            let pb = frame.to_plane(direction(k + 1) * (radii[k + 1] / grow));
            let Some(corner) = self.corner(r, a, b, 0.5 * (pa + pb)) else {
                continue;
            };
            push_out(radii, k, frame.to_frame(corner) * (1.0 + MARGIN));
        }
    }

    /// Near corners and where the boundary turns fast (a cat's-eye tip),
    /// arcs can bulge past an edge even with both ends covered: check the
    /// boundary halfway between the two directions and push the pair out
    /// until the edge holds it.
    fn cover_midpoints(
        &mut self,
        r: f64,
        frame: &Frame,
        g_center: f64,
        radii: &mut [f64; DIRECTIONS],
        limits: &[Limit; DIRECTIONS],
    ) {
        let near_corner =
            |k: usize| (k.saturating_sub(1)..=(k + 2).min(DIRECTIONS / 2)).any(|j| j > 0 && limits[j] != limits[j - 1]);
        for k in 0..DIRECTIONS / 2 {
            let ratio = radii[k].max(radii[k + 1]) / radii[k].min(radii[k + 1]).max(1e-12);
            if !near_corner(k) && ratio < 1.1 {
                continue;
            }
            let (va, vb) = (direction(k) * radii[k], direction(k + 1) * radii[k + 1]);
            let mid = (direction(k) + direction(k + 1)).normalize();
            // Where the edge crosses the mid direction: the hint.
            let edge = vb - va;
            let along = edge.perp_dot(va) / edge.perp_dot(mid);
            let q = mid * (self.boundary_in(r, frame, mid, Some(along), g_center) * (1.0 + MARGIN));
            push_out(radii, k, q);
        }
    }

    /// True when light from film radius `r` passes just outside `region`:
    /// at any vertex or edge midpoint, pushed out by the margin.
    pub(super) fn light_outside(&mut self, r: f64, region: &PupilRegion) -> bool {
        let c = region.center();
        (0..=DIRECTIONS / 2).any(|k| {
            let (v, w) = (region.vertex(k), region.vertex(k + 1));
            [v, 0.5 * (v + w)].into_iter().any(|p| {
                let out = c + (p - c) * (1.0 + MARGIN);
                self.clearance(r, out).is_some_and(|g| g < 0.0)
            })
        })
    }

    /// A point on the radial axis where light passes, or None.
    fn find_light(&mut self, r: f64) -> Option<f64> {
        let (center, w) = self.disc(r);
        (0..SEARCH_POINTS)
            .map(|i| center - w + 2.0 * w * i as f64 / (SEARCH_POINTS - 1) as f64)
            .filter_map(|u| self.clearance(r, DVec2::new(u, 0.0)).map(|g| (u, g)))
            .filter(|&(_, g)| g < 0.0)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(u, _)| u)
    }

    /// Distance from `from` along unit `dir` to the boundary. With a
    /// `hint` (the last entry's answer) a few secant steps usually suffice;
    /// otherwise, or when they stray, a safeguarded regula falsi (Illinois)
    /// on the clearance, bracketed by the disc. `g0` is the clearance at
    /// `from` (negative).
    fn boundary(&mut self, r: f64, from: DVec2, dir: DVec2, hint: Option<f64>, g0: f64) -> f64 {
        let reach = self.reach(r, from, dir);
        if let Some(s) = hint
            .filter(|h| *h > 0.0 && *h < reach)
            .and_then(|h| self.secant(r, from, dir, h, reach))
        {
            return s;
        }
        self.illinois(r, from, dir, (0.0, g0.min(-1e-12)), reach)
    }

    /// Secant iteration from `h`; None when it leaves (0, reach), meets a
    /// ray that misses, or does not settle.
    fn secant(&mut self, r: f64, from: DVec2, dir: DVec2, h: f64, reach: f64) -> Option<f64> {
        let (mut s0, mut s1) = (h, h * 1.01);
        let mut g0 = self.clearance(r, from + dir * s0)?;
        let mut g1 = self.clearance(r, from + dir * s1)?;
        for _ in 0..8 {
            if g1 == g0 {
                return None;
            }
            let s2 = s1 - g1 * (s1 - s0) / (g1 - g0);
            if !(s2 > 0.0 && s2 < reach) {
                return None;
            }
            if (s2 - s1).abs() < BOUNDARY_TOLERANCE_MM {
                return Some(s2 + BOUNDARY_TOLERANCE_MM);
            }
            (s0, g0) = (s1, g1);
            s1 = s2;
            g1 = self.clearance(r, from + dir * s1)?;
        }
        None
    }

    /// Illinois regula falsi on [a, reach] with g(a) = fa < 0.
    fn illinois(&mut self, r: f64, from: DVec2, dir: DVec2, (mut a, mut fa): (f64, f64), reach: f64) -> f64 {
        let mut b = reach;
        let mut fb = match self.clearance(r, from + dir * b) {
            Some(v) if v < 0.0 => return reach, // no boundary within reach: clamp
            other => other.unwrap_or(f64::NAN),
        };
        let mut side = 0;
        for _ in 0..60 {
            if b - a < BOUNDARY_TOLERANCE_MM {
                break;
            }
            let mut s = if fb.is_finite() && fb > fa {
                (a * fb - b * fa) / (fb - fa)
            } else {
                0.5 * (a + b)
            };
            if !(s > a && s < b) {
                s = 0.5 * (a + b);
            }
            match self.clearance(r, from + dir * s) {
                Some(v) if v < 0.0 => {
                    (a, fa) = (s, v);
                    if side == -1 {
                        fb *= 0.5;
                    }
                    side = -1;
                }
                other => {
                    (b, fb) = (s, other.unwrap_or(f64::NAN));
                    if side == 1 {
                        fa *= 0.5;
                    }
                    side = 1;
                }
            }
        }
        b
    }

    /// The largest radius in (`r_in`, `r_out`) with light, to 0.1 % of the
    /// step, and its region.
    pub(super) fn cutoff(&mut self, r_in: f64, r_out: f64, inner: PupilRegion) -> Option<(f64, PupilRegion)> {
        let (mut lo, mut hi) = (r_in, r_out);
        let mut best: Option<(f64, PupilRegion)> = None;
        let mut previous = inner;
        while hi - lo > 1e-3 * (r_out - r_in) {
            let mid = 0.5 * (lo + hi);
            match self.region(mid, Some(&previous)) {
                Some(region) => {
                    previous = region.clone();
                    best = Some((mid, region));
                    lo = mid;
                }
                None => hi = mid,
            }
        }
        best
    }
}
