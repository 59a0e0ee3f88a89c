//! The ray-table camera: the method's "trace a first set of rays exactly,
//! compute the rest from them". Per wavelength band two grids of rays (at
//! the band's edges, blended in 1/λ^2 for wavelengths between) are traced
//! through the real lens once per edit: film radius (on +x) by two
//! pupil coordinates spanning the box around that radius's exit-pupil
//! bounds. Each node keeps where its ray leaves the front element, its
//! direction, its transmittance and whether it passed. A camera ray is then
//! computed from the nodes around it instead of being traced:
//!
//! - `Linear`: trilinear interpolation (film radius x pupil x pupil) of the
//!   passing nodes' positions, directions and transmittances;
//! - `Cubic`: Catmull-Rom interpolation across the pupil where all 16
//!   nodes around the sample passed, linear in film radius (falls back to
//!   `Linear` next to the pupil's edge).
//!
//! Vignetting is interpolated too, not clipped against every aperture: the
//! pass indicator is interpolated trilinearly and a sample passes where it
//! is at least 1/2 (an interpolated boundary inside each cell). A passing
//! sample next to blocked nodes takes their rays extrapolated from the
//! passing nodes beyond them. Both film radii around a sample are read at
//! the same place relative to their pupil boxes. Film
//! points off +x use the table rotated to their azimuth, so the stop is
//! taken as round (a blade polygon would need an azimuth axis).

use glam::{DVec2, DVec3, Vec3};

use crate::optics::fast_lens::{FastLens, Outcome32, Ray32};
use crate::optics::pupil::ExitPupil;
use crate::optics::trace::{Direction, TraceOptions};

/// Radial steps from the axis to the film corner.
pub const FILM_STEPS: usize = 24;
/// Pupil cells across each pupil coordinate.
pub const PUPIL_CELLS: usize = 16;
const NODES: usize = PUPIL_CELLS + 1;

/// How a camera ray is computed from the table's nodes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum TableInterpolation {
    /// Trilinear in film radius and the two pupil coordinates.
    #[default]
    Linear,
    /// Catmull-Rom across the pupil, linear in film radius.
    Cubic,
}

/// One traced ray of the grid.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Node {
    origin_mm: Vec3,
    direction: Vec3,
    transmittance: f32,
    passed: bool,
}

/// The box of the sampling plane a film radius's grid spans: centre on
/// the radial axis and half-extents, mm.
#[derive(Clone, Copy, Debug, PartialEq)]
struct PupilBox {
    center_x_mm: f64,
    half_mm: DVec2,
}

/// The grids of one wavelength band: one at each of its edge
/// wavelengths, over the same pupil boxes (the band's pupil table holds
/// the light of both edges).
#[derive(Clone, Debug, PartialEq)]
struct BandTable {
    /// One box per film radius node; None where no light passes.
    boxes: Vec<Option<PupilBox>>,
    /// 1 / λ^2 of the two edges, um^-2.
    inverse_square_um: [f64; 2],
    /// Per edge, (FILM_STEPS + 1) x NODES x NODES nodes, film radius
    /// outermost.
    grids: [Vec<Node>; 2],
}

/// A ray computed from the table, lens frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TableRay {
    /// Where it leaves the front element, mm.
    pub origin_mm: DVec3,
    /// Unit direction toward the scene.
    pub direction: DVec3,
    /// Interpolated transmittance.
    pub transmittance: f64,
}

/// Ray tables for every wavelength band of a camera.
#[derive(Clone, Debug, PartialEq)]
pub struct RayTable {
    bands: Vec<BandTable>,
    film_step_mm: f64,
    film_z_mm: f64,
    plane_z_mm: f64,
    /// Rays traced to build it.
    pub rays_traced: usize,
}

impl RayTable {
    /// Traces the grids: per band of `pupils` (their film and sampling
    /// planes) one at each of its edges `band_edges_um` (one more than
    /// the bands), out to `max_film_radius_mm`, through `round_lens` (the
    /// camera's lens with a round stop).
    #[must_use]
    pub fn build(
        round_lens: &FastLens,
        pupils: &[ExitPupil],
        band_edges_um: &[f64],
        max_film_radius_mm: f64,
        options: TraceOptions,
    ) -> Self {
        let film_step_mm = max_film_radius_mm.max(1e-9) / FILM_STEPS as f64;
        let (film_z_mm, plane_z_mm) = (pupils[0].film_z_mm, pupils[0].plane_z_mm);
        let mut rays_traced = 0;
        let bands = pupils
            .iter()
            .zip(band_edges_um.windows(2))
            .map(|(pupil, edges)| {
                let boxes: Vec<Option<PupilBox>> = (0..=FILM_STEPS)
                    .map(|i| pupil.region_at(i as f64 * film_step_mm).map(|r| box_of(&r)))
                    .collect();
                let grid = |wavelength_um: f64| {
                    let geometry = Geometry {
                        film_step_mm,
                        film_z_mm,
                        plane_z_mm,
                    };
                    trace_grid(round_lens, &boxes, geometry, wavelength_um, options)
                };
                rays_traced += 2 * boxes.len() * NODES * NODES;
                BandTable {
                    inverse_square_um: [edges[0].powi(-2), edges[1].powi(-2)],
                    grids: [grid(edges[0]), grid(edges[1])],
                    boxes,
                }
            })
            .collect();
        Self {
            bands,
            film_step_mm,
            film_z_mm,
            plane_z_mm,
            rays_traced,
        }
    }

    /// The ray from the film point at `film_radius_mm` on +x through the
    /// sampling-plane point `plane_mm` (same frame), in band `band` at
    /// `wavelength_um` (its two grids blended linearly in 1/λ^2, as the
    /// indices nearly are) by `interpolation`; None where the interpolated
    /// pass indicator is below 1/2.
    #[must_use]
    pub fn lookup(
        &self,
        interpolation: TableInterpolation,
        band: usize,
        wavelength_um: f64,
        film_radius_mm: f64,
        plane_mm: DVec2,
    ) -> Option<TableRay> {
        let table = &self.bands[band.min(self.bands.len() - 1)];
        let s = (film_radius_mm / self.film_step_mm).clamp(0.0, FILM_STEPS as f64);
        let i = (s.floor() as usize).min(FILM_STEPS - 1);
        let t = s - i as f64;
        // Both rows are read at the same place relative to their boxes:
        // the sample's place in the box interpolated to its radius. A
        // ray from film r_i through box_i(g) and one from r_i+1 through
        // box_i+1(g) blend into the ray from r through the sample (the
        // boxes are affine in g), and the pupil's shape, much the same
        // in box units from one radius to the next, keeps the two rows'
        // passing nodes in step (blending rows at one absolute point would
        // mix in another film point's ray where one row is dark there).
        let g = match (table.boxes[i], table.boxes[i + 1]) {
            (Some(a), Some(b)) => a.lerp(&b, t).grid(plane_mm),
            (Some(a), None) | (None, Some(a)) => a.grid(plane_mm),
            (None, None) => return None,
        };
        let [lo, hi] = table.inverse_square_um;
        let w_hi = ((wavelength_um.powi(-2) - lo) / (hi - lo)).clamp(0.0, 1.0);
        let mut acc = Accumulator::default();
        for (grid, w_wave) in table.grids.iter().zip([1.0 - w_hi, w_hi]) {
            for (row, w_film) in [(i, 1.0 - t), (i + 1, t)] {
                let w = w_film * w_wave;
                if w <= 0.0 || table.boxes[row].is_none() {
                    continue;
                }
                let slab = &grid[row * NODES * NODES..(row + 1) * NODES * NODES];
                let cubic = interpolation == TableInterpolation::Cubic && cubic_into(slab, g, w, &mut acc);
                if !cubic {
                    bilinear_into(slab, g, w, &mut acc);
                }
            }
        }
        acc.ray()
    }

    /// The film plane and the sampling plane, z in the lens frame, mm.
    #[must_use]
    pub fn planes_z_mm(&self) -> (f64, f64) {
        (self.film_z_mm, self.plane_z_mm)
    }
}

/// Where a table's grid lies.
#[derive(Clone, Copy)]
struct Geometry {
    film_step_mm: f64,
    film_z_mm: f64,
    plane_z_mm: f64,
}

/// Traces one grid at `wavelength_um`: for each film radius node, the
/// rays from (r, 0) on the film through every node of its pupil box.
fn trace_grid(
    lens: &FastLens,
    boxes: &[Option<PupilBox>],
    at: Geometry,
    wavelength_um: f64,
    options: TraceOptions,
) -> Vec<Node> {
    let mut rays = Vec::with_capacity(boxes.len() * NODES * NODES);
    for (i, b) in boxes.iter().enumerate() {
        let film = DVec3::new(i as f64 * at.film_step_mm, 0.0, at.film_z_mm);
        for j in 0..NODES {
            for k in 0..NODES {
                let p = b.map_or(DVec2::new(film.x, 0.0), |b| b.point(j, k));
                let direction = DVec3::new(p.x, p.y, at.plane_z_mm) - film;
                rays.push(Ray32 {
                    origin: film.as_vec3(),
                    direction: direction.normalize().as_vec3(),
                    wavelength_um: wavelength_um as f32,
                });
            }
        }
    }
    let mut out = Vec::with_capacity(rays.len());
    lens.trace(&rays, Direction::FilmToObject, options, &mut out);
    out.iter()
        .enumerate()
        .map(|(n, o)| match (o, boxes[n / (NODES * NODES)]) {
            (Outcome32::Passed { ray, transmittance }, Some(_)) => Node {
                origin_mm: ray.origin,
                direction: ray.direction.normalize(),
                transmittance: *transmittance,
                passed: true,
            },
            _ => Node::default(),
        })
        .collect()
}

/// The axis-aligned box around a pupil region's polygon.
fn box_of(region: &crate::optics::pupil::PupilRegion) -> PupilBox {
    let c = region.center_mm;
    let mut half = DVec2::splat(1e-9);
    for k in 0..crate::optics::pupil::DIRECTIONS {
        let v = region.vertex(k);
        half = half.max(DVec2::new((v.x - c).abs(), v.y.abs()));
    }
    PupilBox {
        center_x_mm: c,
        half_mm: half,
    }
}

impl PupilBox {
    /// Node (j, k)'s point of the sampling plane.
    fn point(&self, j: usize, k: usize) -> DVec2 {
        let g = DVec2::new(j as f64, k as f64) / PUPIL_CELLS as f64 * 2.0 - DVec2::ONE;
        DVec2::new(self.center_x_mm, 0.0) + g * self.half_mm
    }

    /// The box a fraction `t` of the way to `other`.
    fn lerp(&self, other: &Self, t: f64) -> Self {
        Self {
            center_x_mm: self.center_x_mm + (other.center_x_mm - self.center_x_mm) * t,
            half_mm: self.half_mm + (other.half_mm - self.half_mm) * t,
        }
    }

    /// A sampling-plane point in grid units (0..PUPIL_CELLS inside).
    fn grid(&self, p: DVec2) -> DVec2 {
        ((p - DVec2::new(self.center_x_mm, 0.0)) / self.half_mm + DVec2::ONE) * (0.5 * PUPIL_CELLS as f64)
    }
}

/// Weighted sums of the passing nodes and of the pass indicator.
#[derive(Default)]
struct Accumulator {
    pass: f64,
    weight: f64,
    origin: DVec3,
    direction: DVec3,
    transmittance: f64,
}

impl Accumulator {
    fn add(&mut self, node: &Node, w: f64, counts_for_pass: bool) {
        if counts_for_pass && node.passed {
            self.pass += w;
        }
        if node.passed {
            self.weight += w;
            self.origin += node.origin_mm.as_dvec3() * w;
            self.direction += node.direction.as_dvec3() * w;
            self.transmittance += f64::from(node.transmittance) * w;
        }
    }

    fn ray(&self) -> Option<TableRay> {
        if self.pass < 0.5 || self.weight.abs() < 1e-12 {
            return None;
        }
        Some(TableRay {
            origin_mm: self.origin / self.weight,
            direction: self.direction.try_normalize()?,
            transmittance: (self.transmittance / self.weight).clamp(0.0, 1.0),
        })
    }
}

/// Adds the bilinear interpolation of `slab` at grid point `g`, scaled by
/// `w_film`; a point outside the grid adds nothing (blocked). A blocked
/// corner counts as dark for the pass indicator, but its ray is
/// extrapolated linearly from the two passing nodes beyond it (along the
/// pupil's x, else y), so rays beside the pupil's edge follow the
/// aberrations' slope instead of copying an inner node's ray.
fn bilinear_into(slab: &[Node], g: DVec2, w_film: f64, acc: &mut Accumulator) {
    let cells = PUPIL_CELLS as f64;
    if !(0.0..=cells).contains(&g.x) || !(0.0..=cells).contains(&g.y) {
        return;
    }
    let (j, k) = (
        (g.x.floor() as usize).min(PUPIL_CELLS - 1),
        (g.y.floor() as usize).min(PUPIL_CELLS - 1),
    );
    let (u, v) = (g.x - j as f64, g.y - k as f64);
    for (dj, wu) in [(0, 1.0 - u), (1, u)] {
        for (dk, wv) in [(0, 1.0 - v), (1, v)] {
            let (a, b) = (j + dj, k + dk);
            let node = &slab[a * NODES + b];
            if node.passed {
                acc.add(node, w_film * wu * wv, true);
            } else if let Some(guess) = extrapolated(slab, a, b, 1 - 2 * dj as isize, 1 - 2 * dk as isize) {
                acc.add(&guess, w_film * wu * wv, false);
            }
        }
    }
}

/// Node (a, b)'s ray extrapolated from the passing nodes one and two
/// steps away along x (step `sx`), else along y (`sy`).
fn extrapolated(slab: &[Node], a: usize, b: usize, sx: isize, sy: isize) -> Option<Node> {
    let at = |x: isize, y: isize| {
        let inside = (0..NODES as isize).contains(&x) && (0..NODES as isize).contains(&y);
        inside
            .then(|| &slab[x as usize * NODES + y as usize])
            .filter(|n| n.passed)
    };
    let (a, b) = (a as isize, b as isize);
    [(sx, 0), (0, sy)].into_iter().find_map(|(dx, dy)| {
        let (n1, n2) = (at(a + dx, b + dy)?, at(a + 2 * dx, b + 2 * dy)?);
        Some(Node {
            origin_mm: n1.origin_mm * 2.0 - n2.origin_mm,
            direction: n1.direction * 2.0 - n2.direction,
            transmittance: (2.0 * n1.transmittance - n2.transmittance).clamp(0.0, 1.0),
            passed: true,
        })
    })
}

/// Catmull-Rom weights for a position `t` in [0, 1) between the middle two
/// of four nodes.
fn catmull_rom(t: f64) -> [f64; 4] {
    let (t2, t3) = (t * t, t * t * t);
    [
        0.5 * (-t3 + 2.0 * t2 - t),
        0.5 * (3.0 * t3 - 5.0 * t2 + 2.0),
        0.5 * (-3.0 * t3 + 4.0 * t2 + t),
        0.5 * (t3 - t2),
    ]
}

/// Adds the bicubic interpolation of `slab` at `g` when all 16 nodes
/// around it passed (else adds nothing and returns false).
fn cubic_into(slab: &[Node], g: DVec2, w_film: f64, acc: &mut Accumulator) -> bool {
    let (j, k) = (g.x.floor() as isize, g.y.floor() as isize);
    if j < 1 || k < 1 || j + 2 > PUPIL_CELLS as isize || k + 2 > PUPIL_CELLS as isize {
        return false;
    }
    let node = |a: isize, b: isize| &slab[a as usize * NODES + b as usize];
    if (j - 1..=j + 2).any(|a| (k - 1..=k + 2).any(|b| !node(a, b).passed)) {
        return false;
    }
    let (wu, wv) = (catmull_rom(g.x - j as f64), catmull_rom(g.y - k as f64));
    for (a, wa) in (j - 1..=j + 2).zip(wu) {
        for (b, wb) in (k - 1..=k + 2).zip(wv) {
            acc.add(node(a, b), w_film * wa * wb, false);
        }
    }
    // The pass indicator stays the bilinear one (all passed: w_film).
    acc.pass += w_film;
    true
}
