//! Exit-pupil bounds: for each film radius, the region of a sampling plane
//! through which rays from that film point pass every aperture and the stop.
//!
//! Rays from a film point on +x are parametrised by where their line
//! crosses the sampling plane (the paraxial exit pupil, else the rear
//! vertex). The passing region (the vignetted pupil, a "cat's eye" where
//! several apertures cut it) is convex and symmetric about the radial axis.
//! It is stored as a star polygon around its centre: the boundary distance in
//! `DIRECTIONS` directions, each found by root finding on the ray's
//! clearance (how far it falls outside the tightest aperture), then pushed
//! out so the polygon circumscribes the boundary. Film points at other
//! azimuths rotate the region; radii between table entries interpolate it.
//!
//! Rotating holds for round stops only: blades stay fixed in the lens, so
//! bounds of a blade polygon hold only along the azimuth they were found
//! for (a 5-blade stop on the double Gauss at f/4: 0.90 of the light
//! covered at the worst of 24 azimuths). Bounds are therefore computed for
//! the circle the polygon is inscribed in
//! ([`TraceSystem::with_round_stop`]), which holds the polygon at every
//! rotation; rays are still clipped by the polygon when traced. The cost
//! is survival, the polygon's share of the circle: about 0.76 for 5
//! blades, 0.83 for 6, 0.92 for 9.

use glam::{DVec2, DVec3};

use super::trace::{Apertures, Clearance, Ray, TraceSystem};

/// Boundary directions per region (symmetric about the radial axis).
pub const DIRECTIONS: usize = 24;
/// Film-radius entries in a table, axis to film corner.
pub const DEFAULT_SEGMENTS: usize = 24;
/// Extra outward margin on every boundary distance, as a fraction.
const MARGIN: f64 = 0.004;
/// Root-finding tolerance on the boundary distance, mm.
const BOUNDARY_TOLERANCE_MM: f64 = 2e-5;
/// Points tried along the radial axis when looking for any light at all.
const SEARCH_POINTS: usize = 41;

/// The region of the sampling plane that passes the lens, for a film point
/// at (r, 0): a star polygon around (`center_mm`, 0). It is stored in a
/// frame stretched by `scale_mm` (the region's half-extents along and
/// across the radial axis), where it is roughly round, so even a thin
/// cat's eye gets evenly spread vertices: vertex k lies at
/// centre + scale * radii[k] * (cos, sin)(2 pi k / DIRECTIONS).
#[derive(Clone, Debug, PartialEq)]
pub struct PupilRegion {
    /// Centre on the radial axis, mm (plane coordinates).
    pub center_mm: f64,
    /// Half-extents along (x) and across (y) the radial axis, mm.
    pub scale_mm: DVec2,
    /// Vertex distances in the stretched frame (about 1), already pushed
    /// out to circumscribe the boundary.
    pub radii: [f64; DIRECTIONS],
    /// Polygon area, mm^2.
    pub area_mm2: f64,
    /// Cumulative sector areas divided by the total, for sampling.
    cdf: [f64; DIRECTIONS],
    /// The apertures that bound the region, one bit per surface (index
    /// mod 64): where neighbouring entries differ the boundary changes
    /// shape between them, and the table checks the interpolation there.
    limits: u64,
}

impl PupilRegion {
    fn new(center_mm: f64, scale_mm: DVec2, radii: [f64; DIRECTIONS], limits: u64) -> Self {
        let half_sin = 0.5 * (std::f64::consts::TAU / DIRECTIONS as f64).sin();
        let mut cdf = [0.0; DIRECTIONS];
        let mut total = 0.0;
        for k in 0..DIRECTIONS {
            total += half_sin * radii[k] * radii[(k + 1) % DIRECTIONS];
            cdf[k] = total;
        }
        if total > 0.0 {
            let inv = 1.0 / total;
            cdf.iter_mut().for_each(|c| *c *= inv);
        }
        Self {
            center_mm,
            scale_mm,
            radii,
            area_mm2: total * scale_mm.x * scale_mm.y,
            cdf,
            limits,
        }
    }

    fn center(&self) -> DVec2 {
        DVec2::new(self.center_mm, 0.0)
    }

    /// The polygon vertex k, mm.
    #[must_use]
    pub fn vertex(&self, k: usize) -> DVec2 {
        self.center() + direction(k % DIRECTIONS) * self.radii[k % DIRECTIONS] * self.scale_mm
    }

    /// Maps a point of the unit square to the region, uniformly (pdf =
    /// 1 / area): u.x picks the sector by area and the position across it,
    /// sqrt(u.y) the distance from the centre. Continuous across sectors, so
    /// stratified and low-discrepancy points stay well spread.
    #[must_use]
    pub fn sample(&self, u: DVec2) -> DVec2 {
        // Branch-free sector search: count the sectors that end before u.x.
        let k = self
            .cdf
            .iter()
            .map(|&c| usize::from(c < u.x))
            .sum::<usize>()
            .min(DIRECTIONS - 1);
        let lo = if k == 0 { 0.0 } else { self.cdf[k - 1] };
        let width = self.cdf[k] - lo;
        let t = if width > 0.0 {
            ((u.x - lo) / width).clamp(0.0, 1.0)
        } else {
            0.5
        };
        point_in_sector(self.center(), self.scale_mm, &self.radii, k, t, u.y)
    }

    /// True when `p` lies inside the polygon.
    #[must_use]
    pub fn contains(&self, p: DVec2) -> bool {
        let q = (p - self.center()) / self.scale_mm;
        let angle = q.y.atan2(q.x).rem_euclid(std::f64::consts::TAU);
        let step = std::f64::consts::TAU / DIRECTIONS as f64;
        let k = ((angle / step) as usize).min(DIRECTIONS - 1);
        let a = direction(k) * self.radii[k];
        let b = direction(k + 1) * self.radii[(k + 1) % DIRECTIONS];
        // Inside the triangle (centre, a, b): on the centre's side of ab.
        let edge = b - a;
        edge.perp_dot(q - a) * edge.perp_dot(-a) >= 0.0
    }

    fn lerp(&self, other: &Self, t: f64) -> Self {
        let radii = std::array::from_fn(|k| self.radii[k] + (other.radii[k] - self.radii[k]) * t);
        Self::new(
            self.center_mm + (other.center_mm - self.center_mm) * t,
            self.scale_mm + (other.scale_mm - self.scale_mm) * t,
            radii,
            self.limits | other.limits,
        )
    }
}

/// The point `across` (0..1) of the way from vertex k to vertex k + 1 of
/// the star polygon `radii` (stretched frame), scaled toward the centre by
/// sqrt(`radial_u`) (uniform in area), in plane millimetres.
fn point_in_sector(
    center: DVec2,
    scale: DVec2,
    radii: &[f64; DIRECTIONS],
    k: usize,
    across: f64,
    radial_u: f64,
) -> DVec2 {
    let from = direction(k) * radii[k];
    let to = direction(k + 1) * radii[(k + 1) % DIRECTIONS];
    center + (from * (1.0 - across) + to * across) * radial_u.sqrt() * scale
}

/// Unit vector of direction k (k = DIRECTIONS wraps to 0), from a table:
/// sampling calls this per ray.
#[inline]
fn direction(k: usize) -> DVec2 {
    static TABLE: std::sync::LazyLock<[DVec2; DIRECTIONS + 1]> = std::sync::LazyLock::new(|| {
        std::array::from_fn(|k| {
            let phi = std::f64::consts::TAU * k as f64 / DIRECTIONS as f64;
            DVec2::new(phi.cos(), phi.sin())
        })
    });
    TABLE[k % (DIRECTIONS + 1)]
}

/// A sampled point of the exit pupil for one film point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PupilSample {
    /// The point on the sampling plane, lens frame, mm.
    pub point_mm: DVec3,
    /// Area of the region it was drawn from (the pdf is 1 / area), mm^2.
    pub area_mm2: f64,
}

/// Exit-pupil bounds for every film radius of one lens, focus and
/// wavelength.
#[derive(Clone, Debug, PartialEq)]
pub struct ExitPupil {
    /// The film plane, z in the lens frame, mm.
    pub film_z_mm: f64,
    /// The sampling plane, z in the lens frame, mm.
    pub plane_z_mm: f64,
    /// Film radii of the table entries, mm, increasing from 0.
    pub film_radii_mm: Vec<f64>,
    /// The passing region at each entry; None where no light passes.
    pub regions: Vec<Option<PupilRegion>>,
    /// Root-finding evaluations used (for benchmarks and reports).
    pub clearance_evaluations: usize,
}

impl ExitPupil {
    /// Computes the table from the axis to `max_film_radius_mm` with
    /// `segments` equal steps, for the film at `film_z_mm` and sampling
    /// plane `plane_z_mm` (lens frame). `apertures` chooses what clips.
    #[must_use]
    pub fn compute(
        system: &TraceSystem,
        film_z_mm: f64,
        plane_z_mm: f64,
        max_film_radius_mm: f64,
        segments: usize,
        apertures: Apertures,
    ) -> Self {
        Self::compute_multi(
            &[system],
            film_z_mm,
            plane_z_mm,
            max_film_radius_mm,
            segments,
            apertures,
        )
    }

    /// Like [`Self::compute`], for the union of the light of several
    /// systems (the same lens at several wavelengths): a ray is inside when
    /// it passes at any of them, so one table serves a spectral camera.
    #[must_use]
    pub fn compute_multi(
        systems: &[&TraceSystem],
        film_z_mm: f64,
        plane_z_mm: f64,
        max_film_radius_mm: f64,
        segments: usize,
        apertures: Apertures,
    ) -> Self {
        let segments = segments.max(1);
        let mut finder = Finder {
            systems: systems.to_vec(),
            film_z_mm,
            plane_z_mm,
            apertures,
            evaluations: 0,
            last: None,
        };
        let mut film_radii_mm = Vec::with_capacity(segments + 2);
        let mut regions: Vec<Option<PupilRegion>> = Vec::with_capacity(segments + 2);
        for i in 0..=segments {
            let r = max_film_radius_mm * i as f64 / segments as f64;
            let region = finder.region(r, regions.last().and_then(Option::as_ref));
            if region.is_none()
                && let (Some(&last_r), Some(Some(last))) = (film_radii_mm.last(), regions.last())
            {
                // Light stops between the last entry and this one: add an
                // entry just inside the cut-off so interpolation shrinks
                // the region to (almost) nothing where the light ends.
                let last = last.clone();
                if let Some((edge_r, edge)) = finder.cutoff(last_r, r, last) {
                    film_radii_mm.push(edge_r);
                    regions.push(Some(edge));
                }
            }
            film_radii_mm.push(r);
            regions.push(region);
        }
        refine(&mut finder, &mut film_radii_mm, &mut regions);
        Self {
            film_z_mm,
            plane_z_mm,
            film_radii_mm,
            regions,
            clearance_evaluations: finder.evaluations,
        }
    }

    /// The table for a lens as an analyzer sees it, with the film
    /// `film_distance_mm` behind the last vertex, out to the film corner
    /// `max_film_radius_mm`. The sampling plane is the paraxial exit pupil
    /// when it lies in front of the film, else the rear vertex.
    #[must_use]
    pub fn for_film(
        system: &TraceSystem,
        exit_pupil_position_mm: f64,
        film_distance_mm: f64,
        max_film_radius_mm: f64,
        apertures: Apertures,
    ) -> Self {
        Self::for_film_multi(
            &[system],
            exit_pupil_position_mm,
            film_distance_mm,
            max_film_radius_mm,
            apertures,
        )
    }

    /// [`Self::for_film`] for the union over several systems (wavelengths);
    /// the first one sets the geometry.
    #[must_use]
    pub fn for_film_multi(
        systems: &[&TraceSystem],
        exit_pupil_position_mm: f64,
        film_distance_mm: f64,
        max_film_radius_mm: f64,
        apertures: Apertures,
    ) -> Self {
        let last = systems[0].last_vertex_z_mm();
        let film_z_mm = last + film_distance_mm;
        let xp = last + exit_pupil_position_mm;
        let plane_z_mm = if xp.is_finite() && xp < film_z_mm - 1.0 {
            xp
        } else {
            last
        };
        Self::compute_multi(
            systems,
            film_z_mm,
            plane_z_mm,
            max_film_radius_mm,
            DEFAULT_SEGMENTS,
            apertures,
        )
    }

    /// The disc of the sampling plane holding every ray from film radius
    /// `r` that can pass the rear aperture: (centre on the radial axis,
    /// radius), mm.
    #[must_use]
    pub fn bounding_disc(&self, system: &TraceSystem, r: f64) -> (f64, f64) {
        let finder = Finder {
            systems: vec![system],
            film_z_mm: self.film_z_mm,
            plane_z_mm: self.plane_z_mm,
            apertures: Apertures::All,
            evaluations: 0,
            last: None,
        };
        finder.disc(r)
    }

    /// The region for a film point at radius `r` (on +x), interpolated
    /// between entries; None where no light passes.
    #[must_use]
    pub fn region_at(&self, film_radius_mm: f64) -> Option<PupilRegion> {
        Some(match self.bracket(film_radius_mm)? {
            Bracket::At(a) => a.clone(),
            Bracket::Between(a, b, t) => a.lerp(b, t),
        })
    }

    /// The entries around film radius `r`: one entry, or two and the
    /// fraction of the way between them; None where no light passes.
    fn bracket(&self, film_radius_mm: f64) -> Option<Bracket<'_>> {
        let r = film_radius_mm.max(0.0);
        let i = self.film_radii_mm.partition_point(|&x| x <= r);
        if i == 0 || i >= self.film_radii_mm.len() {
            return if i >= self.film_radii_mm.len() && r <= *self.film_radii_mm.last()? * (1.0 + 1e-12) {
                self.regions.last()?.as_ref().map(Bracket::At)
            } else {
                None
            };
        }
        let (r0, r1) = (self.film_radii_mm[i - 1], self.film_radii_mm[i]);
        let t = if r1 > r0 { (r - r0) / (r1 - r0) } else { 0.0 };
        match (&self.regions[i - 1], &self.regions[i]) {
            (Some(a), Some(b)) => Some(Bracket::Between(a, b, t)),
            // Past a cut-off entry (the last radius with light, found to
            // 0.1 % of a step) no light passes; before a first-light entry
            // likewise.
            (Some(a), None) => (t == 0.0).then_some(Bracket::At(a)),
            (None, Some(b)) => (t == 1.0).then_some(Bracket::At(b)),
            (None, None) => None,
        }
    }

    /// Samples the pupil for the film point `film_mm` (x, y on the film):
    /// the region for its radius, rotated to its azimuth. The same samples
    /// as sampling [`Self::region_at`], without building the interpolated
    /// region (this runs once per camera ray).
    #[must_use]
    pub fn sample(&self, film_mm: DVec2, u: DVec2) -> Option<PupilSample> {
        let r = film_mm.length();
        let (p, area_mm2) = self.sample_at_radius(r, u)?;
        let rot = if r > 0.0 { film_mm / r } else { DVec2::X };
        let q = DVec2::new(p.x * rot.x - p.y * rot.y, p.x * rot.y + p.y * rot.x);
        Some(PupilSample {
            point_mm: DVec3::new(q.x, q.y, self.plane_z_mm),
            area_mm2,
        })
    }

    /// A uniform sample of the region at film radius `r` (on +x) and that
    /// region's area: between two entries the polygon is interpolated on
    /// the fly (radii, centre, scale), its sector areas summed on the stack.
    fn sample_at_radius(&self, r: f64, u: DVec2) -> Option<(DVec2, f64)> {
        let (a, b, t) = match self.bracket(r)? {
            Bracket::At(a) => return Some((a.sample(u), a.area_mm2)),
            Bracket::Between(a, b, t) => (a, b, t),
        };
        let radii: [f64; DIRECTIONS] = std::array::from_fn(|k| a.radii[k] + (b.radii[k] - a.radii[k]) * t);
        let center = DVec2::new(a.center_mm + (b.center_mm - a.center_mm) * t, 0.0);
        let scale = a.scale_mm + (b.scale_mm - a.scale_mm) * t;
        let sectors: [f64; DIRECTIONS] = std::array::from_fn(|k| radii[k] * radii[(k + 1) % DIRECTIONS]);
        let total: f64 = sectors.iter().sum();
        let half_sin = 0.5 * (std::f64::consts::TAU / DIRECTIONS as f64).sin();
        let area_mm2 = half_sin * total * scale.x * scale.y;
        // The sector holding u.x of the area, and the position across it.
        let target = u.x * total;
        let mut below = 0.0;
        let mut k = DIRECTIONS - 1;
        for (j, w) in sectors.iter().enumerate() {
            if below + w >= target {
                k = j;
                break;
            }
            below += w;
        }
        let across = if sectors[k] > 0.0 {
            ((target - below) / sectors[k]).clamp(0.0, 1.0)
        } else {
            0.5
        };
        Some((point_in_sector(center, scale, &radii, k, across, u.y), area_mm2))
    }
}

/// Where a film radius falls among the table's entries.
enum Bracket<'a> {
    /// On one entry.
    At(&'a PupilRegion),
    /// Between two, a fraction of the way.
    Between(&'a PupilRegion, &'a PupilRegion, f64),
}

/// The stretched frame of a region: plane point = c + scale * q.
struct Frame {
    c: DVec2,
    scale: DVec2,
}

impl Frame {
    fn to_plane(&self, q: DVec2) -> DVec2 {
        self.c + q * self.scale
    }

    fn to_frame(&self, p: DVec2) -> DVec2 {
        (p - self.c) / self.scale
    }
}

/// Scales vertices k and k + 1 (and their mirror images) so the edge
/// between them passes outside `q` (stretched frame).
fn push_out(radii: &mut [f64; DIRECTIONS], k: usize, q: DVec2) {
    let (va, vb) = (direction(k) * radii[k], direction(k + 1) * radii[k + 1]);
    let edge = vb - va;
    // The edge through s va and s vb holds the points x with
    // edge x x = -s (va x vb); q needs s = (q x edge) / -(va x vb).
    let scale = (q.perp_dot(edge) / -va.perp_dot(vb)).abs();
    if scale > 1.0 {
        for j in [k, k + 1] {
            radii[j] *= scale;
            radii[(DIRECTIONS - j) % DIRECTIONS] = radii[j];
        }
    }
}

/// Relative area change between neighbouring entries above which the
/// region is changing too fast to interpolate (vignetting onsets, the
/// light's cut-off): such steps are halved.
const REFINE_AREA_CHANGE: f64 = 0.08;
/// How many times a step may be halved.
const REFINE_DEPTH: usize = 4;

/// Inserts midpoint entries where the region changes fast, and where the
/// apertures bounding it change and light passes outside the interpolated
/// region halfway (a boundary that turns a corner between two entries is
/// not the blend of their polygons).
fn refine(finder: &mut Finder<'_>, radii: &mut Vec<f64>, regions: &mut Vec<Option<PupilRegion>>) {
    let mut i = 0;
    let min_step = radii.last().copied().unwrap_or(0.0) / (radii.len().max(2) - 1) as f64 / (1 << REFINE_DEPTH) as f64;
    while i + 1 < radii.len() {
        if radii[i + 1] - radii[i] > 1.5 * min_step
            && let (Some(a), Some(b)) = (&regions[i], &regions[i + 1])
        {
            let fast = (a.area_mm2 - b.area_mm2).abs() > REFINE_AREA_CHANGE * a.area_mm2.max(b.area_mm2);
            let mid = 0.5 * (radii[i] + radii[i + 1]);
            if fast || (a.limits != b.limits && finder.light_outside(mid, &a.lerp(b, 0.5))) {
                let region = finder.region(mid, Some(a));
                radii.insert(i + 1, mid);
                regions.insert(i + 1, region);
                continue; // look at the first half again
            }
        }
        i += 1;
    }
}

/// An aperture in a multi-system search: (system, surface), both 0-based.
type Limit = (usize, usize);
/// No aperture found (the ray missed).
const NO_LIMIT: Limit = (usize::MAX, usize::MAX);

/// Root finding on the clearance of rays from one film point.
struct Finder<'a> {
    systems: Vec<&'a TraceSystem>,
    film_z_mm: f64,
    plane_z_mm: f64,
    apertures: Apertures,
    evaluations: usize,
    /// The last clearance evaluated: after a boundary search, the aperture
    /// that sets the boundary there.
    last: Option<(Clearance, usize)>,
}

impl Finder<'_> {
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
    fn disc(&self, r: f64) -> (f64, f64) {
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
    fn region(&mut self, r: f64, previous: Option<&PupilRegion>) -> Option<PupilRegion> {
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
    fn light_outside(&mut self, r: f64, region: &PupilRegion) -> bool {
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
    fn cutoff(&mut self, r_in: f64, r_out: f64, inner: PupilRegion) -> Option<(f64, PupilRegion)> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::library::default_lens;
    use crate::optics::analysis::Analyzer;
    use crate::optics::focus::focus_with;

    #[test]
    fn sampling_on_the_fly_matches_sampling_the_interpolated_region() {
        let lens = default_lens();
        let an = Analyzer::new(&lens, lens.design_wavelength_um).unwrap();
        let focus = focus_with(&an, Some(2.0)).unwrap();
        let pupil = ExitPupil::for_film_multi(
            &[&an.system],
            an.first.exit_pupil_position_mm,
            focus.film_distance_mm,
            lens.film.half_diagonal_mm(),
            Apertures::All,
        );
        let mut n = 0;
        for k in 0..400 {
            let r = lens.film.half_diagonal_mm() * f64::from(k) / 400.0;
            let u = DVec2::new((f64::from(k) * 0.618_034).fract(), (f64::from(k) * 0.414_214).fract());
            let slow = pupil.region_at(r).map(|g| (g.sample(u), g.area_mm2));
            let fast = pupil.sample_at_radius(r, u);
            match (slow, fast) {
                (Some((p, a)), Some((q, b))) => {
                    assert!((p - q).length() < 1e-9 && (a - b).abs() < 1e-9 * a, "r {r}: {p} vs {q}");
                    n += 1;
                }
                (None, None) => {}
                other => panic!("r {r}: {other:?}"),
            }
        }
        assert!(n > 300, "{n}");
    }
}
