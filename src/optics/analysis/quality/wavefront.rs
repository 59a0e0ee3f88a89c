//! The wavefront (optical path difference) over the real stop.
//!
//! Pupil coordinates (Px, Py) are the unit disc of the real aperture stop:
//! the ray (Px, Py) of a field is the object-space ray of that field that
//! crosses the stop at r_s (Px, Py), r_s the stop's clear semi-aperture,
//! aimed by Newton's method. The OPD is W = [OPL(chief) - OPL(ray)] / λ in
//! waves, the optical path running from a common incident wavefront (a
//! plane normal to the field's direction for an object at infinity, a
//! sphere about the object point otherwise) to the reference sphere
//! centred on P, the real chief ray's intersection with the image plane,
//! of radius |P - E|, E the on-axis point of the paraxial exit pupil. W is
//! positive where a ray's path is shorter than the chief ray's. Nothing is
//! removed but piston (for RMS and PV); no tilt, no defocus.
//!
//! The rays are traced without clear apertures: only the stop bounds the
//! beam. A central obscuration (a reflex lens's secondary mirror) masks
//! the pupil: the points whose rays pass inside one carry no light, so the
//! disc is an annulus for every statistic, the PSF, Strehl ratio and MTF
//! (each ray tested on its unclipped path; the mask is the grid's). The map is sampled on an N x N grid over [-1, 1]^2 (linspace, as
//! an FFT sees it) plus a margin of points just outside the disc, so that
//! W can be interpolated anywhere inside it (bicubic), and on rim points
//! for the peak-to-valley.

use glam::{DVec2, DVec3};

use super::aiming::{EntryGrid, from_map};
use crate::optics::aim::{Aimer, ObjectPoint};
use crate::optics::analysis::Analyzer;
use crate::optics::trace::{Ray, TraceOptions};

/// Grid points outside [-1, 1] on each side, for interpolation at the rim.
const MARGIN: usize = 3;

/// How densely the pupil is sampled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PupilSampling {
    /// Grid points across the pupil diameter (N).
    pub grid: usize,
    /// Points on the rim, for the peak-to-valley.
    pub rim_points: usize,
    /// Gauss-Legendre nodes across the MTF's overlap region (half as many
    /// along each half of it).
    pub mtf_nodes: usize,
}

impl PupilSampling {
    /// The CLI's default: the reference's finer grids agree with it to well
    /// inside the checked tolerances.
    pub const FINE: Self = Self {
        grid: 256,
        rim_points: 2048,
        mtf_nodes: 96,
    };
    /// The viewer's, to follow edits.
    pub const INTERACTIVE: Self = Self {
        grid: 64,
        rim_points: 256,
        mtf_nodes: 40,
    };
}

/// The OPD map of one field at one wavelength.
#[derive(Clone, Debug, PartialEq)]
pub struct Wavefront {
    /// Wavelength, µm (the waves are of this).
    pub wavelength_um: f64,
    /// Grid points across the pupil diameter.
    pub grid: usize,
    /// Gauss-Legendre nodes across for the MTF integral.
    pub mtf_nodes: usize,
    /// OPD in waves on the extended grid (MARGIN points beyond [-1, 1] on
    /// every side), row-major, y rows; None where no ray was traced.
    values: Vec<Option<f64>>,
    /// Per grid point: where the ray meets the image plane relative to the
    /// chief ray (mm), and its image-space z direction cosine.
    rays: Vec<Option<ImageRay>>,
    /// The chief ray's image-space direction.
    chief_dir: DVec3,
    /// Image-space index.
    image_index: f64,
    /// OPD on the rim, waves, evenly in angle.
    pub rim_waves: Vec<f64>,
    /// Mean OPD over the disc (the piston), waves.
    pub mean_waves: f64,
    /// RMS about the mean over the disc, waves (uniform weight).
    pub rms_waves: f64,
    /// Largest minus smallest OPD over the disc and its rim, waves.
    pub pv_waves: f64,
    /// How fast the pupil phase turns, tilt removed: the largest |∇W - the
    /// mean ∇W| over the disc's grid points (central differences), waves
    /// per pupil radius. A tilt leaves the MTF's modulus alone; the rest
    /// sets how finely its integral must sample the pupil.
    pub phase_slope_waves: f64,
    /// The real stop's radius, mm.
    pub stop_radius_mm: f64,
    /// The reference sphere's centre (the chief ray on the image plane),
    /// lens frame, mm.
    pub reference_center_mm: DVec3,
    /// Its radius, mm.
    pub reference_radius_mm: f64,
    /// Diffraction cut-offs from the real marginal rays, (tangential,
    /// sagittal), lp/mm: n' |ΔM| / λ and n' |ΔL| / λ.
    pub cutoff_lpmm: [f64; 2],
    /// Which extended-grid points transmit (false: inside a central
    /// obscuration's shadow); None when nothing is obscured.
    mask: Option<Vec<bool>>,
}

/// Where a pupil ray lands: on the image plane relative to the chief ray
/// (mm), and its image-space z direction cosine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageRay {
    /// Image-plane intercept minus the chief ray's, mm.
    pub offset_mm: DVec2,
    /// Unit direction in image space.
    pub direction: DVec3,
}

/// Traces aimed pupil rays to the reference sphere.
struct PupilTracer<'a> {
    analyzer: &'a Analyzer,
    aimer: Aimer<'a>,
    object: ObjectPoint,
    stop_radius_mm: f64,
    wavelength_mm: f64,
    center: DVec3,
    radius: f64,
    chief_opl: f64,
}

impl PupilTracer<'_> {
    /// The ray's optical path from the common incident wavefront to the
    /// reference sphere, and its image-space direction.
    fn path(&self, entry: DVec2) -> Option<(f64, DVec3)> {
        let ray = self.aimer.ray_through(self.object, entry);
        let (out, opl) = self.analyzer.system.trace_optical_path(ray, TraceOptions::GEOMETRIC)?;
        let (n_object, n_image) = self.analyzer.system.end_indices();
        let start = match self.object {
            // The aimer starts every ray on one plane z = z0: measure from
            // the wavefront through (0, 0, z0).
            ObjectPoint::AtInfinity { .. } => (ray.origin - DVec3::new(0.0, 0.0, ray.origin.z)).dot(ray.direction),
            ObjectPoint::At { position_mm } => (ray.origin - position_mm).length(),
        };
        let tau = sphere_crossing(&out, self.center, self.radius)?;
        Some((n_object * start + opl + n_image * tau, out.direction))
    }

    /// True when the object point lies in the meridional (y-z) plane, so
    /// the beam is symmetric about it.
    fn meridional(&self) -> bool {
        match self.object {
            ObjectPoint::AtInfinity { .. } => true,
            ObjectPoint::At { position_mm } => position_mm.x == 0.0,
        }
    }

    /// The pupil point (unit disc) the ray through `entry` reaches at the
    /// stop.
    fn stop_point(&self, entry: DVec2) -> Option<DVec2> {
        self.aimer
            .stop_point(self.object, entry)
            .map(|q| q / self.stop_radius_mm)
    }

    /// The entry point of pupil point `p` (unit disc), from `guess`.
    fn aim(&self, p: DVec2, guess: Option<DVec2>) -> Option<DVec2> {
        let target = p * self.stop_radius_mm;
        self.aimer
            .aim(self.object, target, guess)
            .or_else(|| self.aimer.aim_with_continuation(self.object, target))
    }

    /// OPD in waves and image-space direction of the ray through `entry`.
    fn opd(&self, entry: DVec2) -> Option<(f64, DVec3)> {
        let (opl, dir) = self.path(entry)?;
        Some(((self.chief_opl - opl) / self.wavelength_mm, dir))
    }

    /// OPD and where the ray meets the image plane.
    fn opd_and_image(&self, entry: DVec2) -> Option<(f64, ImageRay)> {
        let ray = self.aimer.ray_through(self.object, entry);
        let (out, opl) = self.analyzer.system.trace_optical_path(ray, TraceOptions::GEOMETRIC)?;
        let (n_object, n_image) = self.analyzer.system.end_indices();
        let start = match self.object {
            ObjectPoint::AtInfinity { .. } => (ray.origin - DVec3::new(0.0, 0.0, ray.origin.z)).dot(ray.direction),
            ObjectPoint::At { position_mm } => (ray.origin - position_mm).length(),
        };
        let tau = sphere_crossing(&out, self.center, self.radius)?;
        let w = (self.chief_opl - (n_object * start + opl + n_image * tau)) / self.wavelength_mm;
        let hit = out.at_z(self.center.z)?;
        Some((
            w,
            ImageRay {
                offset_mm: DVec2::new(hit.x - self.center.x, hit.y - self.center.y),
                direction: out.direction,
            },
        ))
    }
}

/// Where the ray, followed back from the image side, meets the sphere
/// (centre, radius): the distance along it from its origin (negative
/// behind), the root on the exit pupil's side.
fn sphere_crossing(ray: &Ray, center: DVec3, radius: f64) -> Option<f64> {
    let oc = ray.origin - center;
    let b = oc.dot(ray.direction);
    let c = oc.length_squared() - radius * radius;
    let disc = b * b - c;
    (disc >= 0.0).then(|| -b - disc.sqrt())
}

impl Wavefront {
    /// The OPD map of `object` (its chief ray must be traceable) over the
    /// stop filled to `stop_radius_mm`, with the image plane at z =
    /// `image_z_mm` (lens frame), or the reason why it cannot be had.
    pub fn compute(
        analyzer: &Analyzer,
        object: ObjectPoint,
        image_z_mm: f64,
        stop_radius_mm: f64,
        sampling: PupilSampling,
    ) -> Result<Self, String> {
        let aimer = analyzer.aimer();
        let chief_entry = aimer
            .aim_with_continuation(object, DVec2::ZERO)
            .ok_or("the chief ray could not be aimed at the stop centre")?;
        let chief = analyzer
            .system
            .trace(aimer.ray_through(object, chief_entry), TraceOptions::GEOMETRIC)
            .ray()
            .ok_or("the chief ray is blocked")?;
        let center = chief
            .at_z(image_z_mm)
            .ok_or("the chief ray never reaches the image plane")?;
        let pupil = DVec3::new(
            0.0,
            0.0,
            analyzer.system.last_vertex_z_mm() + analyzer.first.exit_pupil_position_mm,
        );
        if !pupil.z.is_finite() {
            return Err("the paraxial exit pupil is at infinity (telecentric): no reference sphere".into());
        }
        let mut tracer = PupilTracer {
            analyzer,
            aimer,
            object,
            stop_radius_mm,
            wavelength_mm: analyzer.system.wavelength_um() * 1e-3,
            center,
            radius: (center - pupil).length(),
            chief_opl: 0.0,
        };
        tracer.chief_opl = tracer
            .path(chief_entry)
            .ok_or("the chief ray misses the reference sphere")?
            .0;
        let n = sampling.grid.max(8);
        let (values, rays, entries) = trace_grid(&tracer, n, chief_entry)?;
        let rim_waves = trace_rim(&tracer, n, &entries, sampling.rim_points)?;
        let cutoff_lpmm = cutoffs(&tracer, &entries, n)?;
        let mask = obscuration_mask(&tracer, &entries);
        let mut w = Self {
            wavelength_um: analyzer.system.wavelength_um(),
            grid: n,
            mtf_nodes: sampling.mtf_nodes.max(8),
            values,
            rays,
            chief_dir: chief.direction,
            image_index: analyzer.system.end_indices().1,
            rim_waves,
            mean_waves: 0.0,
            rms_waves: 0.0,
            pv_waves: 0.0,
            phase_slope_waves: 0.0,
            stop_radius_mm,
            reference_center_mm: center,
            reference_radius_mm: tracer.radius,
            cutoff_lpmm,
            mask,
        };
        w.statistics()?;
        Ok(w)
    }

    /// A wavefront given by a function W(Px, Py) in waves (closed-form
    /// checks, synthetic aberrations), with the cut-offs `cutoff_lpmm`.
    #[must_use]
    pub fn from_fn(
        sampling: PupilSampling,
        wavelength_um: f64,
        cutoff_lpmm: [f64; 2],
        w: impl Fn(f64, f64) -> f64,
    ) -> Self {
        let n = sampling.grid.max(8);
        let side = n + 2 * MARGIN;
        let values = (0..side * side)
            .map(|i| Some(w(coordinate(n, i % side), coordinate(n, i / side))))
            .collect();
        let rim_waves = (0..sampling.rim_points)
            .map(|k| {
                let phi = std::f64::consts::TAU * k as f64 / sampling.rim_points as f64;
                w(phi.cos(), phi.sin())
            })
            .collect();
        let mut out = Self {
            wavelength_um,
            grid: n,
            mtf_nodes: sampling.mtf_nodes.max(8),
            values,
            rays: vec![None; side * side],
            chief_dir: DVec3::Z,
            image_index: 1.0,
            rim_waves,
            mean_waves: 0.0,
            rms_waves: 0.0,
            pv_waves: 0.0,
            phase_slope_waves: 0.0,
            stop_radius_mm: 1.0,
            reference_center_mm: DVec3::ZERO,
            reference_radius_mm: f64::INFINITY,
            cutoff_lpmm,
            mask: None,
        };
        // Every point has a value, so the statistics cannot fail.
        out.statistics().ok();
        out
    }

    /// The same wavefront with the pupil points where `transmits` is false
    /// dark (a synthetic obscuration, for closed-form checks).
    #[must_use]
    pub fn masked(mut self, transmits: impl Fn(f64, f64) -> bool) -> Self {
        let side = self.side();
        let n = self.grid;
        self.mask = Some(
            (0..side * side)
                .map(|i| transmits(coordinate(n, i % side), coordinate(n, i / side)))
                .collect(),
        );
        self.statistics().ok();
        self
    }

    /// True when part of the disc is dark (a central obscuration).
    #[must_use]
    pub fn is_annular(&self) -> bool {
        self.mask.as_ref().is_some_and(|m| m.iter().any(|t| !t))
    }

    /// Whether pupil point (x, y) transmits: the nearest grid point's
    /// mask (always, without an obscuration).
    #[must_use]
    pub fn transmits(&self, x: f64, y: f64) -> bool {
        let Some(mask) = &self.mask else { return true };
        let h = self.spacing();
        let side = self.side() as isize;
        let idx = |v: f64| (((v + 1.0) / h).round() as isize + MARGIN as isize).clamp(0, side - 1) as usize;
        mask[idx(y) * self.side() + idx(x)]
    }

    /// Whether grid point (k, j) of the N x N grid transmits.
    fn transmits_grid(&self, k: usize, j: usize) -> bool {
        self.mask
            .as_ref()
            .is_none_or(|m| m[(j + MARGIN) * self.side() + k + MARGIN])
    }

    /// Where the ray of grid point (k, j) (N x N grid) meets the image
    /// plane, when it lies inside the disc.
    #[must_use]
    pub fn image_ray(&self, k: usize, j: usize) -> Option<ImageRay> {
        let (x, y) = (self.coordinate(k + MARGIN), self.coordinate(j + MARGIN));
        (x * x + y * y <= 1.0 && self.transmits_grid(k, j))
            .then(|| self.rays[(j + MARGIN) * self.side() + k + MARGIN])
            .flatten()
    }

    /// The same wavefront referred to an image plane `shift_mm` further
    /// along the axis (+ away from the lens): the reference point moves
    /// along the chief ray by s = shift / u_z,chief, and each ray's OPD
    /// changes by n' s (1 - u · u_chief) / λ to first order in the shift.
    /// None for a synthetic wavefront (no rays).
    #[must_use]
    pub fn refocused(&self, shift_mm: f64) -> Option<Self> {
        if self.rays.iter().all(Option::is_none) {
            return None;
        }
        let along = shift_mm / self.chief_dir.z;
        let k = self.image_index * along / (self.wavelength_um * 1e-3);
        let mut out = self.clone();
        for (v, r) in out.values.iter_mut().zip(&self.rays) {
            *v = match (*v, r) {
                (Some(w), Some(r)) => Some(w + k * (1.0 - r.direction.dot(self.chief_dir))),
                _ => None,
            };
        }
        // The rim keeps its values: RMS and PV of a refocused map are not
        // what it is for (the MTF is).
        out.statistics().ok()?;
        Some(out)
    }

    /// The same wavefront integrated for the MTF with `nodes` across.
    #[must_use]
    pub fn with_mtf_nodes(mut self, nodes: usize) -> Self {
        self.mtf_nodes = nodes.max(8);
        self
    }

    /// Points per side of the extended grid.
    fn side(&self) -> usize {
        self.grid + 2 * MARGIN
    }

    /// Grid spacing in pupil units.
    #[must_use]
    pub fn spacing(&self) -> f64 {
        2.0 / (self.grid - 1) as f64
    }

    /// The pupil coordinate of extended-grid index i.
    fn coordinate(&self, i: usize) -> f64 {
        coordinate(self.grid, i)
    }

    /// The OPD at grid point (column k, row j) of the N x N grid (0-based,
    /// from (-1, -1)), waves; None outside the traced points.
    #[must_use]
    pub fn at_grid(&self, k: usize, j: usize) -> Option<f64> {
        self.values[(j + MARGIN) * self.side() + k + MARGIN]
    }

    /// The OPD at grid point (k, j) of the N x N grid when it lies inside
    /// the disc and transmits, waves.
    #[must_use]
    pub fn in_disc(&self, k: usize, j: usize) -> Option<f64> {
        let (x, y) = (self.coordinate(k + MARGIN), self.coordinate(j + MARGIN));
        (x * x + y * y <= 1.0 && self.transmits_grid(k, j))
            .then(|| self.at_grid(k, j))
            .flatten()
    }

    /// Mean, RMS and PV over the disc; an error when a disc point has no
    /// ray (the beam does not fill the stop).
    fn statistics(&mut self) -> Result<(), String> {
        let n = self.grid;
        let mut disc = Vec::with_capacity(n * n);
        for j in 0..n {
            for k in 0..n {
                let (x, y) = (self.coordinate(k + MARGIN), self.coordinate(j + MARGIN));
                if x * x + y * y <= 1.0 && self.transmits_grid(k, j) {
                    disc.push(self.at_grid(k, j).ok_or_else(|| {
                        format!("no ray of this field reaches the stop at pupil point ({x:.3}, {y:.3})")
                    })?);
                }
            }
        }
        let count = disc.len() as f64;
        self.mean_waves = disc.iter().sum::<f64>() / count;
        self.rms_waves = (disc.iter().map(|w| (w - self.mean_waves).powi(2)).sum::<f64>() / count).sqrt();
        let all = disc.iter().chain(&self.rim_waves);
        let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &w| {
            (lo.min(w), hi.max(w))
        });
        self.pv_waves = hi - lo;
        self.phase_slope_waves = self.detilted_slope();
        Ok(())
    }

    /// [`Self::phase_slope_waves`] from the grid: the gradient by central
    /// differences wherever both neighbours along x and y lie in the lit
    /// disc, less its mean (the tilt); 0 for a grid too coarse to have any.
    fn detilted_slope(&self) -> f64 {
        let n = self.grid;
        let h2 = 2.0 * self.spacing();
        let mut gradients = Vec::with_capacity(n * n);
        for j in 1..n - 1 {
            for k in 1..n - 1 {
                let (Some(l), Some(r), Some(d), Some(u)) = (
                    self.in_disc(k - 1, j),
                    self.in_disc(k + 1, j),
                    self.in_disc(k, j - 1),
                    self.in_disc(k, j + 1),
                ) else {
                    continue;
                };
                gradients.push(DVec2::new(r - l, u - d) / h2);
            }
        }
        if gradients.is_empty() {
            return 0.0;
        }
        let tilt = gradients.iter().sum::<DVec2>() / gradients.len() as f64;
        gradients.iter().map(|g| (*g - tilt).length()).fold(0.0, f64::max)
    }

    /// The OPD at pupil point (x, y) (unit disc), waves: bicubic
    /// (Catmull-Rom) interpolation of the grid, bilinear where a neighbour
    /// is missing.
    #[must_use]
    pub fn at(&self, x: f64, y: f64) -> Option<f64> {
        let h = self.spacing();
        let fx = (x + 1.0) / h + MARGIN as f64;
        let fy = (y + 1.0) / h + MARGIN as f64;
        let (i, j) = (fx.floor() as isize, fy.floor() as isize);
        let (tx, ty) = (fx - i as f64, fy - j as f64);
        let side = self.side() as isize;
        let get = |a: isize, b: isize| -> Option<f64> {
            (a >= 0 && b >= 0 && a < side && b < side)
                .then(|| self.values[(b * side + a) as usize])
                .flatten()
        };
        let row = |b: isize| -> Option<f64> {
            let p = [get(i - 1, b)?, get(i, b)?, get(i + 1, b)?, get(i + 2, b)?];
            Some(catmull_rom(p, tx))
        };
        let cubic = (|| Some(catmull_rom([row(j - 1)?, row(j)?, row(j + 1)?, row(j + 2)?], ty)))();
        cubic.or_else(|| {
            let (a, b, c, d) = (get(i, j)?, get(i + 1, j)?, get(i, j + 1)?, get(i + 1, j + 1)?);
            Some((a * (1.0 - tx) + b * tx) * (1.0 - ty) + (c * (1.0 - tx) + d * tx) * ty)
        })
    }
}

fn catmull_rom(p: [f64; 4], t: f64) -> f64 {
    let (a, b, c, d) = (p[0], p[1], p[2], p[3]);
    b + 0.5 * t * (c - a + t * (2.0 * a - 5.0 * b + 4.0 * c - d + t * (3.0 * (b - c) + d - a)))
}

/// Which traced grid points transmit: None when the lens has no central
/// obscuration, else false where the point's ray passes inside one.
fn obscuration_mask(tracer: &PupilTracer<'_>, entries: &[Option<DVec2>]) -> Option<Vec<bool>> {
    let system = &tracer.analyzer.system;
    if !system.has_obscurations() {
        return None;
    }
    Some(
        entries
            .iter()
            .map(|e| e.is_none_or(|e| !system.obscured(tracer.aimer.ray_through(tracer.object, e))))
            .collect(),
    )
}

/// The pupil coordinate of extended-grid index i for an N-point grid.
fn coordinate(n: usize, i: usize) -> f64 {
    -1.0 + (i as f64 - MARGIN as f64) * 2.0 / (n - 1) as f64
}

type Grid = (Vec<Option<f64>>, Vec<Option<ImageRay>>, Vec<Option<DVec2>>);

/// Coarse aiming grid points across for an N-point pupil grid (see
/// [`super::aiming`]): denser maps need fewer corrections per fine ray,
/// but each of their points costs a full Newton solve.
fn coarse_points(n: usize) -> usize {
    (n / 5 + 3).clamp(9, 25)
}
/// How close a map-aimed ray must come to its pupil point (pupil units):
/// W moves by dW/dP times the miss, under 1e-4 waves even at a 40-wave
/// tilt.
const MAP_TOLERANCE: f64 = 1e-7;

/// Aims and traces every extended-grid point within reach of the disc:
/// a coarse map of entries solved by Newton, then each point from the map
/// (full Newton where the map cannot serve).
fn trace_grid(tracer: &PupilTracer<'_>, n: usize, chief_entry: DVec2) -> Result<Grid, String> {
    let side = n + 2 * MARGIN;
    let reach = 1.0 + (MARGIN as f64 + 0.5) * 2.0 / (n - 1) as f64;
    let aim = |p: DVec2, guess: Option<DVec2>| tracer.aim(p, guess);
    // The map reaches two of its cells past the fine grid, so every fine
    // point has its 4 x 4 neighbours.
    let coarse = coarse_points(n);
    let h = 2.0 * reach / (coarse - 5) as f64;
    let lo = -reach - 2.0 * h;
    // A field in the meridional plane: the ray of (-x, y) is the mirror
    // image of the ray of (x, y), so half the pupil is aimed and traced.
    let mirror = tracer.meridional();
    let map = EntryGrid::solve(coarse, lo, h, reach + 2.9 * h, chief_entry, mirror, &aim);
    let stop = |e: DVec2| tracer.stop_point(e);
    let step = 2.0 / (n - 1) as f64;
    let fine = EntryGrid::solve(side, coordinate(n, 0), step, reach, chief_entry, mirror, &|p, guess| {
        from_map(&map, p, &stop, MAP_TOLERANCE).or_else(|| aim(p, guess))
    });
    let mut values = vec![None; side * side];
    let mut rays = vec![None; side * side];
    let mut entries = vec![None; side * side];
    for j in 0..side {
        for k in 0..side {
            let Some(entry) = fine.get(k, j) else { continue };
            if mirror && coordinate(n, k) < -1e-12 {
                continue;
            }
            if let Some((w, image)) = tracer.opd_and_image(entry) {
                entries[j * side + k] = Some(entry);
                values[j * side + k] = Some(w);
                rays[j * side + k] = Some(image);
                // The grid is symmetric about x = 0: index side - 1 - k.
                let m = j * side + side - 1 - k;
                if mirror && coordinate(n, k) > 1e-12 {
                    entries[m] = Some(DVec2::new(-entry.x, entry.y));
                    values[m] = Some(w);
                    rays[m] = Some(ImageRay {
                        offset_mm: DVec2::new(-image.offset_mm.x, image.offset_mm.y),
                        direction: DVec3::new(-image.direction.x, image.direction.y, image.direction.z),
                    });
                }
            }
        }
    }
    Ok((values, rays, entries))
}

/// The nearest solved grid entry to pupil point p, for a first guess.
fn nearest_entry(entries: &[Option<DVec2>], n: usize, p: DVec2) -> Option<DVec2> {
    let side = n + 2 * MARGIN;
    let h = 2.0 / (n - 1) as f64;
    let idx = |v: f64| (((v + 1.0) / h).round() as isize + MARGIN as isize).clamp(0, side as isize - 1) as usize;
    entries[idx(p.y) * side + idx(p.x)]
}

/// The OPD at `count` points on the rim.
fn trace_rim(tracer: &PupilTracer<'_>, n: usize, entries: &[Option<DVec2>], count: usize) -> Result<Vec<f64>, String> {
    (0..count)
        .map(|k| {
            let phi = std::f64::consts::TAU * k as f64 / count as f64;
            let p = DVec2::new(phi.cos(), phi.sin());
            tracer
                .aim(p, nearest_entry(entries, n, p))
                .and_then(|e| tracer.opd(e))
                .map(|(w, _)| w)
                .ok_or_else(|| {
                    format!(
                        "the rim ray at {:.1} deg of the pupil cannot be traced",
                        phi.to_degrees()
                    )
                })
        })
        .collect()
}

/// The diffraction cut-offs from the real marginal rays.
fn cutoffs(tracer: &PupilTracer<'_>, entries: &[Option<DVec2>], n: usize) -> Result<[f64; 2], String> {
    let dir = |p: DVec2| {
        tracer
            .aim(p, nearest_entry(entries, n, p))
            .and_then(|e| tracer.opd(e))
            .map(|(_, d)| d)
            .ok_or_else(|| format!("the marginal ray at pupil point ({}, {}) cannot be traced", p.x, p.y))
    };
    let n_image = tracer.analyzer.system.end_indices().1;
    let t = (dir(DVec2::Y)?.y - dir(-DVec2::Y)?.y).abs();
    let s = (dir(DVec2::X)?.x - dir(-DVec2::X)?.x).abs();
    Ok([n_image * t / tracer.wavelength_mm, n_image * s / tracer.wavelength_mm])
}
