//! The render worker: a progressive render of the newest document state,
//! one sample per pixel per pass, restarted on every new revision. Frames
//! go to the UI as display-ready images; the UI thread never renders.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, Sender, TryRecvError, channel};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use crate::io::image_io::load_texture;
use crate::optics::Lens;
use crate::render::camera::{CameraSettings, LensCamera};
use crate::render::film::{Exposure, LinearImage, srgb_encode, tone_map};
use crate::render::pick::DepthPicker;
use crate::render::renderer::{RenderSettings, Renderer};
use crate::render::scenes::{backdrop, default_scene, flat_field};
use crate::render::texture::ImageTexture;

use super::document::{SceneChoice, ViewSettings};

/// The longest a render waits for the analysis's quick answer.
pub const GATE_WAIT: std::time::Duration = std::time::Duration::from_millis(40);

/// Passes after which the render stops refining.
const MAX_SPP: u32 = 1024;

/// What to render.
#[derive(Clone, Debug)]
pub struct RenderRequest {
    /// Document revision.
    pub revision: u64,
    /// The lens.
    pub lens: Lens,
    /// The view settings.
    pub view: ViewSettings,
    /// When the UI sent it (for the edit-to-preview latency).
    pub sent_at: Instant,
}

/// A display-ready frame.
#[derive(Clone, Debug)]
pub struct Frame {
    /// The revision it shows.
    pub revision: u64,
    /// Samples per pixel so far.
    pub spp: u32,
    /// Samples per second of the last pass.
    pub samples_per_second: f64,
    /// Width, pixels.
    pub width: usize,
    /// Height, pixels.
    pub height: usize,
    /// 8-bit sRGB RGBA pixels.
    pub rgba: Vec<u8>,
    /// The linear image (for export), exposure applied.
    pub linear: LinearImage,
    /// An error setting the camera up, if any.
    pub error: Option<String>,
    /// The camera and scene of this render, for click-to-focus.
    pub picker: Option<Arc<DepthPicker>>,
    /// When the worker took the request this frame answers.
    pub requested_at: Instant,
}

/// The worker handle.
pub struct RenderWorker {
    requests: Sender<RenderRequest>,
    frame: Arc<Mutex<Option<Arc<Frame>>>>,
    /// The newest revision asked for: a pass of an older one stops early.
    newest: Arc<AtomicU64>,
}

impl RenderWorker {
    /// Starts the thread; `wake` is called after each pass.
    #[must_use]
    pub fn start(wake: impl Fn() + Send + 'static) -> Self {
        Self::start_after(None, wake)
    }

    /// Like [`Self::start`], but each new revision's render waits (up to
    /// [`GATE_WAIT`]) until `gate` reaches that revision: the analysis
    /// worker's quick answer goes first, so on a machine with few cores
    /// the ray fans are not slowed by the render's first pass.
    #[must_use]
    pub fn start_after(gate: Option<Arc<AtomicU64>>, wake: impl Fn() + Send + 'static) -> Self {
        let (requests, inbox) = channel::<RenderRequest>();
        let frame = Arc::new(Mutex::new(None));
        let newest = Arc::new(AtomicU64::new(0));
        let (shared, latest) = (Arc::clone(&frame), Arc::clone(&newest));
        std::thread::Builder::new()
            .name("render".into())
            .spawn(move || run(&inbox, &shared, &latest, gate.as_deref(), &wake))
            .ok();
        Self {
            requests,
            frame,
            newest,
        }
    }

    /// Restarts the render for a new state (a pass in flight for an older
    /// one is abandoned).
    pub fn request(&self, request: RenderRequest) {
        self.newest.fetch_max(request.revision, Ordering::SeqCst);
        self.requests.send(request).ok();
    }

    /// The newest frame (shared, so the UI thread copies no pixels).
    #[must_use]
    pub fn frame(&self) -> Option<Arc<Frame>> {
        self.frame.lock().ok().and_then(|f| f.clone())
    }
}

/// The decoded backdrop photo, kept while the path stays the same (edits
/// of the lens should not decode it again).
type TextureCache = Option<(Arc<std::path::Path>, Arc<ImageTexture>)>;

/// The render's own thread pool, one thread a core, each at a lower
/// scheduling priority (nice 10 on Linux): the render takes whatever CPU
/// is free and the UI thread and the analysis get a core the moment they
/// want one, so the UI keeps its frame rate on a machine with two cores.
fn render_pool() -> Option<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .thread_name(|i| format!("render-{i}"))
        .start_handler(|_| lower_this_threads_priority())
        .build()
        .ok()
}

/// Runs `work` (and the rayon jobs it starts) on the render pool, or on
/// the global one when the pool could not be built.
fn on_pool<R: Send>(pool: Option<&rayon::ThreadPool>, work: impl FnOnce() -> R + Send) -> R {
    match pool {
        Some(p) => p.install(work),
        None => work(),
    }
}

#[cfg(target_os = "linux")]
fn lower_this_threads_priority() {
    // SAFETY: setpriority only reads its arguments; on Linux, who = 0 with
    // PRIO_PROCESS names the calling thread. A failure leaves the priority
    // as it was, which is harmless.
    unsafe {
        libc::setpriority(libc::PRIO_PROCESS, 0, 10);
    }
}

#[cfg(not(target_os = "linux"))]
fn lower_this_threads_priority() {}

fn run(
    inbox: &Receiver<RenderRequest>,
    frame: &Mutex<Option<Arc<Frame>>>,
    newest: &AtomicU64,
    gate: Option<&AtomicU64>,
    wake: &dyn Fn(),
) {
    let pool = render_pool();
    let Ok(mut request) = inbox.recv() else { return };
    let mut textures: TextureCache = None;
    loop {
        while let Ok(newer) = inbox.try_recv() {
            request = newer;
        }
        if let Some(gate) = gate {
            let until = Instant::now() + GATE_WAIT;
            while gate.load(Ordering::SeqCst) < request.revision && Instant::now() < until {
                std::thread::sleep(std::time::Duration::from_micros(250));
            }
        }
        match on_pool(pool.as_ref(), || setup(&request, &mut textures)) {
            Ok(mut renderer) => {
                let picker = Arc::new(renderer.depth_picker());
                // Refine until done or a newer request arrives.
                loop {
                    let start = Instant::now();
                    let stale = || newest.load(Ordering::SeqCst) > request.revision;
                    if on_pool(pool.as_ref(), || renderer.render_pass_unless(1, &stale)) {
                        let seconds = start.elapsed().as_secs_f64().max(1e-9);
                        publish(frame, &request, &renderer, seconds, &picker);
                        wake();
                    }
                    match inbox.try_recv() {
                        Ok(newer) => {
                            request = newer;
                            break;
                        }
                        Err(TryRecvError::Disconnected) => return,
                        Err(TryRecvError::Empty) if renderer.samples_per_pixel() >= MAX_SPP => match inbox.recv() {
                            Ok(newer) => {
                                request = newer;
                                break;
                            }
                            Err(_) => return,
                        },
                        Err(TryRecvError::Empty) => {}
                    }
                }
            }
            Err(error) => {
                if let Ok(mut f) = frame.lock() {
                    *f = Some(Arc::new(Frame {
                        revision: request.revision,
                        spp: 0,
                        samples_per_second: 0.0,
                        width: 0,
                        height: 0,
                        rgba: Vec::new(),
                        linear: LinearImage {
                            width: 0,
                            height: 0,
                            pixels: Vec::new(),
                        },
                        error: Some(error),
                        picker: None,
                        requested_at: request.sent_at,
                    }));
                }
                wake();
                match inbox.recv() {
                    Ok(newer) => request = newer,
                    Err(_) => return,
                }
            }
        }
    }
}

fn setup(request: &RenderRequest, textures: &mut TextureCache) -> Result<Renderer, String> {
    let view = &request.view;
    let settings = CameraSettings {
        focus_distance_m: Some(view.focus_m),
        f_stop: view.f_stop,
        ..CameraSettings::default()
    };
    let camera = LensCamera::new(&request.lens, &settings).map_err(|e| e.to_string())?;
    let scene = match &view.scene {
        SceneChoice::Default => default_scene(&camera),
        SceneChoice::FlatField => flat_field(),
        SceneChoice::Backdrop { path, distance_m } => {
            let image = match textures {
                Some((cached, image)) if cached == path => Arc::clone(image),
                _ => {
                    let image = Arc::new(load_texture(path).map_err(|e| e.to_string())?);
                    *textures = Some((Arc::clone(path), Arc::clone(&image)));
                    image
                }
            };
            backdrop(&camera, image, *distance_m)
        }
    };
    let mut render = RenderSettings::for_film(view.render_width.max(16), &camera);
    render.dispersion = view.dispersion;
    Ok(Renderer::new(camera, scene, render))
}

fn publish(
    frame: &Mutex<Option<Arc<Frame>>>,
    request: &RenderRequest,
    renderer: &Renderer,
    seconds: f64,
    picker: &Arc<DepthPicker>,
) {
    let mut next = Frame::of(renderer, request.revision, request.view.exposure_ev, seconds);
    next.picker = Some(Arc::clone(picker));
    next.requested_at = request.sent_at;
    if let Ok(mut f) = frame.lock() {
        *f = Some(Arc::new(next));
    }
}

impl Frame {
    /// The display-ready frame of `renderer`'s current image for
    /// `revision`, exposed with `exposure_ev` (None: auto); `seconds` is
    /// the last pass's time (for samples/s). No picker.
    #[must_use]
    pub fn of(renderer: &Renderer, revision: u64, exposure_ev: Option<f64>, seconds: f64) -> Self {
        let image = renderer.image();
        let exposure = match exposure_ev {
            Some(ev) => Exposure::Manual { ev },
            None => Exposure::Auto,
        };
        let scale = exposure.scale(&image);
        let rgba = image
            .pixels
            .iter()
            .flat_map(|p| {
                let c = |v: f64| (srgb_encode(tone_map(v * scale)) * 255.0).round() as u8;
                [c(p.x), c(p.y), c(p.z), 255]
            })
            .collect();
        let samples = (image.width * image.height) as f64;
        Self {
            revision,
            spp: renderer.samples_per_pixel(),
            samples_per_second: samples / seconds.max(1e-9),
            width: image.width,
            height: image.height,
            rgba,
            linear: image.scaled(scale),
            error: None,
            picker: None,
            requested_at: Instant::now(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::library::default_lens;
    use std::time::Duration;

    fn request(revision: u64, width: usize) -> RenderRequest {
        RenderRequest {
            revision,
            lens: default_lens(),
            view: ViewSettings {
                render_width: width,
                ..ViewSettings::default()
            },
            sent_at: Instant::now(),
        }
    }

    /// Polls until `done` holds for the newest frame.
    fn until(worker: &RenderWorker, done: impl Fn(&Frame) -> bool) -> Arc<Frame> {
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            if let Some(f) = worker.frame().filter(|f| done(f)) {
                return f;
            }
            assert!(Instant::now() < deadline, "timed out");
            std::thread::sleep(Duration::from_millis(2));
        }
    }

    #[test]
    fn a_new_revision_restarts_the_render_and_old_frames_never_return() {
        let worker = RenderWorker::start(|| {});
        worker.request(request(1, 48));
        until(&worker, |f| f.revision == 1 && f.spp >= 3);
        worker.request(request(2, 40));
        let fresh = until(&worker, |f| f.revision == 2);
        assert!(fresh.spp <= 2, "the render restarted: {} spp", fresh.spp);
        assert_eq!(fresh.width, 40);
        for _ in 0..20 {
            std::thread::sleep(Duration::from_millis(5));
            assert_eq!(worker.frame().unwrap().revision, 2, "a stale frame came back");
        }
    }

    #[test]
    fn a_cancelled_pass_adds_nothing() {
        let mut renderer = setup(&request(1, 32), &mut None).unwrap();
        assert!(!renderer.render_pass_unless(1, &|| true));
        assert_eq!(renderer.samples_per_pixel(), 0);
        assert!(renderer.render_pass_unless(1, &|| false));
        assert_eq!(renderer.samples_per_pixel(), 1);
    }
}
