//! The analysis worker: first-order data, ray fans, distortion, relative
//! illumination, image quality, ghosts and the traced rays of the cross-section, computed off the
//! UI thread for the newest document revision only.

use crate::optics::analysis::fields::{FIELD_FRACTIONS, full_field_rad};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};

use glam::DVec2;

use crate::optics::analysis::fan::{FanAxis, FanSpec, RayFan, ray_fan};
use crate::optics::analysis::{Analyzer, chief_of, distortion_curve, object_point, spot_diagram_of};
use crate::optics::aperture::{stop_down, working_lens};
use crate::optics::dof::{
    AngleOfView, Breathing, DepthOfField, DofLens, angle_of_view, default_coc_mm, depth_of_field, focus_breathing,
};
use crate::optics::focus::{Focus, focus_with};
use crate::optics::illumination::{IlluminationPoint, illumination_curve};
use crate::optics::medium::{C_LINE_UM, F_LINE_UM};
use crate::optics::seidel::SeidelSums;
use crate::optics::trace::{Outcome, Ray, TraceOptions, TraceSystem};
use crate::optics::{FirstOrder, Lens, LensError};

use super::document::ViewSettings;
use super::faults::{FaultInjector, caught};

/// A request: the newest document state.
#[derive(Clone, Debug)]
pub struct ComputeRequest {
    /// The document revision.
    pub revision: u64,
    /// The lens.
    pub lens: Lens,
    /// The view settings.
    pub view: ViewSettings,
}

/// A traced ray for the cross-section, lens frame (z, y) in mm.
#[derive(Clone, Debug, PartialEq)]
pub struct DrawnRay {
    /// Points along it, from the object side to where it ends.
    pub points: Vec<DVec2>,
    /// Which field (0 axis, 1, 2) it belongs to.
    pub field: usize,
    /// True when it reached the film.
    pub reached_film: bool,
    /// Its wavelength: the design wavelength, or F or C (the same object
    /// ray traced at the ends of the visible, for colour by wavelength).
    pub wavelength_um: f64,
}

/// The tangential and sagittal fans of one field at one wavelength.
#[derive(Clone, Debug)]
pub struct FieldFans {
    /// The field (0, 1, 2: [`Analysis::fields_deg`]'s index).
    pub field: usize,
    /// The wavelength, um.
    pub wavelength_um: f64,
    /// The tangential fan.
    pub tangential: RayFan,
    /// The sagittal fan.
    pub sagittal: RayFan,
}

/// A spot diagram as drawn.
#[derive(Clone, Debug)]
pub struct SpotPlot {
    /// Points relative to the centroid, um.
    pub points_um: Vec<[f64; 2]>,
    /// RMS radius, um, or why there is none (every ray vignetted; the
    /// points are then empty, so the centroid they are drawn about does
    /// not matter).
    pub rms_radius_um: Result<f64, String>,
}

/// Everything the panels draw, for one revision.
#[derive(Clone, Debug)]
pub struct Analysis {
    /// The revision it was computed for.
    pub revision: u64,
    /// First-order data at the design wavelength.
    pub first: FirstOrder,
    /// Focus at the view's distance.
    pub focus: Focus,
    /// Seidel sums at the full field (object at infinity, full pupil).
    pub seidel: Result<SeidelSums, String>,
    /// The three field angles, degrees.
    pub fields_deg: [f64; 3],
    /// Tangential and sagittal fans per field, for F, d, C, of the focused
    /// object plane on the focused film.
    pub fans: Vec<FieldFans>,
    /// (field deg, distortion %).
    pub distortion: Vec<[f64; 2]>,
    /// Spot diagrams on the focused film for the three fields of the
    /// focused object plane (design wavelength).
    pub spots: Vec<SpotPlot>,
    /// Relative illumination and vignetting (empty until `complete`).
    pub illumination: Vec<IlluminationPoint>,
    /// Image quality (None until `complete`; the reason when it failed).
    pub quality: Option<Arc<Result<super::quality::ViewerQuality, String>>>,
    /// The full field of the fans, radians.
    pub half_field_rad: f64,
    /// False for the quick first answer (everything but the illumination
    /// curve, which costs as much as the rest together).
    pub complete: bool,
    /// Rays for the cross-section.
    pub rays: Vec<DrawnRay>,
    /// The film plane, z mm.
    pub film_z_mm: f64,
    /// The circle of confusion the depth of field and the ghost ranking
    /// use: the view's, else the film's diagonal / 1500, mm.
    pub coc_mm: f64,
    /// Depth of field at the view's focus and aperture, or why there is
    /// none.
    pub depth_of_field: Result<DepthOfField, String>,
    /// The angle of view over the film (real chief rays, infinity focus).
    pub angle_of_view: Result<AngleOfView, String>,
    /// The diagonal angle of view at the view's focus against infinity.
    pub breathing: Result<Breathing, String>,
    /// The strongest ghosts for a point source at 0.7 of the field (None
    /// until `complete`).
    pub ghosts: Option<Arc<super::ghosts::ViewerGhosts>>,
}

/// Computes the whole analysis of a request.
pub fn compute(request: &ComputeRequest) -> Result<Analysis, LensError> {
    let prepared = Prepared::new(request)?;
    let quick = prepared.quick(request)?;
    Ok(prepared.complete(quick))
}

/// The working lens of a request (stopped down as asked) and its analyzer,
/// built once for both parts of the analysis.
struct Prepared {
    lens: Lens,
    an: Analyzer,
}

impl Prepared {
    fn new(request: &ComputeRequest) -> Result<Self, LensError> {
        let lens = match request.view.f_stop {
            Some(n) => stop_down(&request.lens, n)?,
            None => working_lens(&request.lens)?,
        };
        let an = Analyzer::new(&lens, lens.design_wavelength_um)?;
        Ok(Self { lens, an })
    }

    /// Adds the illumination curve and the image quality to a quick
    /// analysis (the two side by side).
    fn complete(&self, mut quick: Analysis) -> Analysis {
        let corner = self.lens.film.half_diagonal_mm();
        let fields = quick.fields_deg.map(f64::to_radians);
        let coc_mm = quick.coc_mm;
        let (illumination, (quality, ghosts)) = rayon::join(
            || illumination_curve(&self.an, quick.focus.film_distance_mm, corner, 16, 16),
            || {
                rayon::join(
                    || {
                        super::quality::compute(
                            &self.lens,
                            &self.an,
                            &fields,
                            quick.half_field_rad,
                            quick.focus.object_distance_mm,
                            quick.film_z_mm,
                        )
                    },
                    || {
                        super::ghosts::compute(
                            &self.an,
                            fields[1],
                            quick.focus.object_distance_mm,
                            quick.film_z_mm,
                            coc_mm,
                        )
                    },
                )
            },
        );
        quick.illumination = illumination;
        quick.quality = Some(Arc::new(quality));
        quick.ghosts = Some(Arc::new(ghosts));
        quick.complete = true;
        quick
    }

    /// The quick part of the analysis: first-order data, focus, fans,
    /// spots, distortion and the drawn rays (a few ms), sent before the
    /// rest.
    fn quick(&self, request: &ComputeRequest) -> Result<Analysis, LensError> {
        quick_analysis(&self.lens, &self.an, request)
    }
}

fn quick_analysis(lens: &Lens, an: &Analyzer, request: &ComputeRequest) -> Result<Analysis, LensError> {
    let focus = focus_with(an, Some(request.view.focus_distance_m))?;
    let film_z_mm = an.system.last_vertex_z_mm() + focus.film_distance_mm;
    // Fans, spots and the drawn rays are for the object plane the lens is
    // focused on, on the focused film: what the render shows.
    let object = focus.object_distance_mm;
    let image_z_mm = film_z_mm;
    // The full field reaches the film's corner, or the edge of the lens's
    // coverage when that is nearer (a circular fisheye).
    let half = full_field_rad(an, lens.film.half_diagonal_mm(), object);
    let fields = FIELD_FRACTIONS.map(|f| f * half);
    // The design wavelength's chief ray is every colour's reference; where
    // it fails each fan falls back to its own chief ray.
    let primary: Vec<Option<f64>> = fields
        .iter()
        .map(|&f| chief_of(an, f, object, image_z_mm).ok().map(|(_, h)| h))
        .collect();
    let mut fans = Vec::new();
    for wavelength in [F_LINE_UM, lens.design_wavelength_um, C_LINE_UM] {
        let Ok(at) = Analyzer::new(lens, wavelength) else {
            continue;
        };
        for (k, &field) in fields.iter().enumerate() {
            let spec = |axis| FanSpec {
                field_rad: field,
                object_distance_mm: object,
                axis,
                rays: 31,
                image_z_mm,
                reference_mm: primary[k].map(|h| DVec2::new(0.0, h)),
                clip: true,
            };
            if let (Ok(t), Ok(s)) = (
                ray_fan(&at, spec(FanAxis::Tangential)),
                ray_fan(&at, spec(FanAxis::Sagittal)),
            ) {
                fans.push(FieldFans {
                    field: k,
                    wavelength_um: wavelength,
                    tangential: t,
                    sagittal: s,
                });
            }
        }
    }
    let distortion = distortion_curve(an, half, 24)
        .iter()
        .map(|p| [p.field_deg, p.distortion_percent])
        .collect();
    let spots = fields
        .iter()
        .map(|&f| {
            let spot = spot_diagram_of(
                an,
                object_point(an, f, object),
                image_z_mm,
                8,
                TraceOptions {
                    clip: true,
                    fresnel: false,
                },
            );
            let points = spot.centroid_mm.map_or_else(Vec::new, |centroid| {
                spot.points
                    .iter()
                    .map(|p| ((p.position_mm - centroid) * 1e3).to_array())
                    .collect()
            });
            SpotPlot {
                points_um: points,
                rms_radius_um: spot.rms_radius_mm.map(|r| r * 1e3).ok_or_else(|| {
                    spot.missing_reason()
                        .unwrap_or_else(|| "the spot has no size".to_owned())
                }),
            }
        })
        .collect();
    let rays = drawn_rays(lens, an, &fields, object, film_z_mm);
    let coc_mm = request
        .view
        .coc_mm
        .unwrap_or_else(|| default_coc_mm(lens.film.width_mm, lens.film.height_mm));
    let depth_of_field = depth_of_field(
        &DofLens::from_first_order(&an.first),
        request.view.focus_distance_m,
        coc_mm,
    )
    .map_err(|e| e.to_string());
    let angle_of_view = angle_of_view(an, lens.film.width_mm, lens.film.height_mm);
    let breathing =
        focus_breathing(an, 2.0 * lens.film.half_diagonal_mm(), object, film_z_mm).map_err(|e| e.to_string());
    Ok(Analysis {
        revision: request.revision,
        first: an.first.clone(),
        seidel: SeidelSums::compute(lens, &an.model, &an.first, half),
        focus,
        fields_deg: fields.map(f64::to_degrees),
        fans,
        distortion,
        spots,
        illumination: Vec::new(),
        quality: None,
        half_field_rad: half,
        complete: false,
        rays,
        film_z_mm,
        coc_mm,
        depth_of_field,
        angle_of_view,
        breathing,
        ghosts: None,
    })
}

/// Meridional fans of real rays from the three fields for the drawing:
/// they stop where they are blocked.
fn drawn_rays(lens: &Lens, an: &Analyzer, fields: &[f64; 3], object_mm: Option<f64>, film_z_mm: f64) -> Vec<DrawnRay> {
    let aimer = an.aimer();
    let colours = [F_LINE_UM, C_LINE_UM].map(|l| (l, TraceSystem::new(lens, l)));
    let systems: Vec<(f64, &TraceSystem)> = std::iter::once((lens.design_wavelength_um, &an.system))
        .chain(colours.iter().map(|(l, s)| (*l, s)))
        .collect();
    let stop = an.model.stop_semi_aperture_mm;
    let mut out = Vec::new();
    for (k, &field) in fields.iter().enumerate() {
        let object = object_point(an, field, object_mm);
        // Start from the chief ray: wide fields need the continuation.
        let mut guess = aimer.aim_with_continuation(object, DVec2::ZERO);
        for i in 0..7 {
            let p = -1.0 + 2.0 * f64::from(i) / 6.0;
            let Some(entry) = aimer.aim(object, DVec2::new(0.0, p * stop * 0.999), guess) else {
                continue;
            };
            guess = Some(entry);
            for &(wavelength_um, system) in &systems {
                out.push(drawn_ray(
                    system,
                    aimer.ray_through(object, entry),
                    film_z_mm,
                    k,
                    wavelength_um,
                ));
            }
        }
    }
    out
}

/// One ray traced for the drawing, from in front of the lens to the film
/// or to where it is blocked.
fn drawn_ray(system: &TraceSystem, ray: Ray, film_z_mm: f64, field: usize, wavelength_um: f64) -> DrawnRay {
    let (path, outcome) = system.trace_path(ray, TraceOptions::PHYSICAL);
    let mut points: Vec<DVec2> = path.iter().map(|p| DVec2::new(p.z, p.y)).collect();
    let reached_film = matches!(outcome, Outcome::Passed { .. });
    if let Outcome::Passed { ray, .. } = outcome
        && let Some(end) = ray.at_z(film_z_mm)
    {
        points.push(DVec2::new(end.z, end.y));
    }
    // Start the drawing a little in front of the first surface.
    if let (Some(first), Some(second)) = (points.first().copied(), points.get(1).copied()) {
        let dir = (second - first).normalize_or_zero();
        let start_z = -0.15 * film_z_mm.abs().max(10.0);
        let t = if dir.x.abs() > 1e-9 {
            (start_z - second.x) / dir.x
        } else {
            0.0
        };
        points[0] = second + dir * t;
    }
    DrawnRay {
        points,
        field,
        reached_film,
        wavelength_um,
    }
}

/// The worker thread: takes requests, drops all but the newest, computes,
/// sends results and pokes the UI. A panic while computing is caught and
/// sent as that request's error ("analysis failed: ..."); the thread goes
/// on with the next request.
pub struct AnalysisWorker {
    requests: Sender<ComputeRequest>,
    results: Receiver<(u64, Result<Analysis, String>)>,
    faults: FaultInjector,
}

/// A computation's outcome, a caught panic folded into its error.
fn guarded<T>(faults: &FaultInjector, work: impl FnOnce() -> Result<T, LensError>) -> Result<T, String> {
    match caught(|| {
        faults.check("analysis");
        work()
    }) {
        Ok(result) => result.map_err(|e| e.to_string()),
        Err(panic) => Err(format!("analysis failed: {panic}")),
    }
}

impl AnalysisWorker {
    /// Starts the thread; `wake` is called after each result.
    #[must_use]
    pub fn start(wake: impl Fn() + Send + 'static) -> Self {
        Self::start_with_gate(None, wake)
    }

    /// Like [`Self::start`]; `gate` is set to each revision once its
    /// quick answer is out (or failed), for the render worker to wait on.
    #[must_use]
    pub fn start_with_gate(gate: Option<Arc<AtomicU64>>, wake: impl Fn() + Send + 'static) -> Self {
        let (requests, inbox) = channel::<ComputeRequest>();
        let (outbox, results) = channel();
        let faults = FaultInjector::default();
        let injected = faults.clone();
        std::thread::Builder::new()
            .name("analysis".into())
            .spawn(move || {
                let mut next = inbox.recv().ok();
                while let Some(mut request) = next.take() {
                    // Latest request wins: skip everything older.
                    while let Ok(newer) = inbox.try_recv() {
                        request = newer;
                    }
                    let quick = guarded(&injected, || {
                        Prepared::new(&request).and_then(|p| Ok((p.quick(&request)?, p)))
                    });
                    if let Some(g) = &gate {
                        g.fetch_max(request.revision, Ordering::SeqCst);
                    }
                    let send = |result: Result<Analysis, String>| {
                        let ok = outbox.send((request.revision, result)).is_ok();
                        wake();
                        ok
                    };
                    let (quick, prepared) = match quick {
                        Ok(both) => both,
                        Err(e) => {
                            if !send(Err(e)) {
                                break;
                            }
                            next = inbox.recv().ok();
                            continue;
                        }
                    };
                    if !send(Ok(quick.clone())) {
                        break;
                    }
                    // The rest only if no newer edit is waiting.
                    match inbox.try_recv() {
                        Ok(newer) => next = Some(newer),
                        Err(std::sync::mpsc::TryRecvError::Disconnected) => break,
                        Err(std::sync::mpsc::TryRecvError::Empty) => {
                            let complete = guarded(&injected, || Ok(prepared.complete(quick)));
                            if !send(complete) {
                                break;
                            }
                            next = inbox.recv().ok();
                        }
                    }
                }
            })
            .ok();
        Self {
            requests,
            results,
            faults,
        }
    }

    /// Makes the worker's next `count` computations panic (for tests of
    /// the recovery).
    #[doc(hidden)]
    pub fn inject_panics(&self, count: u32) {
        self.faults.panic_next(count);
    }

    /// Queues a request.
    pub fn request(&self, request: ComputeRequest) {
        self.requests.send(request).ok();
    }

    /// The newest finished result, if any arrived.
    #[must_use]
    pub fn latest(&self) -> Option<(u64, Result<Analysis, String>)> {
        self.results.try_iter().last()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::library::default_lens;

    #[test]
    fn the_worker_answers_the_newest_request_only() {
        let worker = AnalysisWorker::start(|| {});
        for revision in 1..=5 {
            let mut lens = default_lens();
            lens.surfaces[0].radius_mm += revision as f64 * 0.1;
            worker.request(ComputeRequest {
                revision,
                lens,
                view: ViewSettings::default(),
            });
        }
        let mut seen = Vec::new();
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
        while !seen.contains(&5) && std::time::Instant::now() < deadline {
            if let Some((r, result)) = worker.latest() {
                assert!(result.is_ok());
                seen.push(r);
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        assert!(seen.contains(&5), "the newest revision is answered");
        assert!(seen.len() < 5, "older requests were dropped: {seen:?}");
    }
}
