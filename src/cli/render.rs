//! `lensbench render`: a frame of a scene through the real lens, written as
//! PNG or EXR, with a progress bar on a terminal and a final stats line.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use lensbench::io::image_io::{FrameFormat, load_texture, write_frame};
use lensbench::io::part::{PART_FORMAT, PartInfo, Shot, fingerprint, scene_fingerprint, write_part};
use lensbench::io::scene_ron::load_scene;
use lensbench::render::camera::{CameraSettings, LensCamera, LensModel};
use lensbench::render::film::{Exposure, LinearImage};
use lensbench::render::gpu::renderer::{FrameTimings, render_frame};
use lensbench::render::gpu::{DeviceChoice, GpuContext, GpuError};
use lensbench::render::limits;
use lensbench::render::renderer::{RenderSettings, Renderer};
use lensbench::render::sampling::{SamplerKind, strata_side};
use lensbench::render::scene::Scene;
use lensbench::render::scenes::{backdrop, default_scene, flat_field};

use super::resolve_lens;

/// Arguments of `render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// A lens file or shipped lens id (default: the default lens).
    #[arg(long)]
    pub lens: Option<String>,
    /// A scene file (.ron) or a built-in scene: `default` or `flat-field`.
    #[arg(long, default_value = "default")]
    pub scene: String,
    /// A photo (PNG, JPEG or EXR) to put on a backdrop instead of a scene.
    #[arg(long)]
    pub backdrop: Option<PathBuf>,
    /// Backdrop distance in front of the lens's first vertex, metres
    /// (default: the focused object plane's, so it is sharp).
    #[arg(long)]
    pub backdrop_distance_m: Option<f64>,
    /// Image width, pixels.
    #[arg(long, default_value_t = 960)]
    pub width: usize,
    /// Image height, pixels (default: from the film's aspect ratio).
    #[arg(long)]
    pub height: Option<usize>,
    /// Samples per pixel.
    #[arg(long, default_value_t = 16)]
    pub spp: u32,
    /// Render only samples A..B of the frame's deterministic sequence (a
    /// render node's share) into a part file (.exr) for `lensbench merge`;
    /// replaces --spp.
    #[arg(long, value_name = "A..B", value_parser = parse_sample_range, conflicts_with = "spp")]
    pub samples: Option<(u32, u32)>,
    /// Focus distance, object plane to film, metres (default: the lens
    /// file's, else 2 m).
    #[arg(long)]
    pub focus_m: Option<f64>,
    /// Working f-number (default: the lens file's, else wide open).
    #[arg(long)]
    pub f_stop: Option<f64>,
    /// Seed of every sample.
    #[arg(long, default_value_t = 1)]
    pub seed: u32,
    /// Trace one wavelength through the lens (no chromatic aberration).
    #[arg(long)]
    pub no_dispersion: bool,
    /// Sample points: `sobol` (Owen-scrambled Sobol), `stratified`
    /// (jittered n x n strata with n^2 <= spp, film and pupil stratified
    /// independently; a part of --samples uses 4 x 4 blocks, so every
    /// node's blocks line up) or `random`. The GPU draws Sobol points only:
    /// another sampler renders on the CPU.
    #[arg(long, default_value = "sobol", value_parser = clap::value_parser!(SamplerKind))]
    pub sampler: SamplerKind,
    /// The model of the lens: `exact` (every ray traced), `table` or
    /// `table-cubic` (rays interpolated from a traced grid) or `thick`
    /// (the ideal thick lens: no aberrations, no vignetting). The GPU
    /// traces the exact lens only: another model renders on the CPU.
    #[arg(long, default_value = "exact", value_parser = clap::value_parser!(LensModel))]
    pub lens_model: LensModel,
    /// Draw pupil points with density following the ray weight (cos^4,
    /// transmission, vignetting) instead of uniformly over the pupil
    /// bounds; unbiased, quieter with `--sampler random`, not with
    /// stratified or Sobol points (README). Renders on the CPU.
    #[arg(long)]
    pub pupil_importance: bool,
    /// Manual exposure compensation in stops (default: auto exposure).
    #[arg(long, allow_hyphen_values = true)]
    pub exposure_ev: Option<f64>,
    /// Where to render: `auto` (a hardware GPU if there is one, else the
    /// CPU), `gpu` (any GPU adapter, software ones too) or `cpu`. A GPU
    /// that fails falls back to the CPU with a message.
    #[arg(long, default_value = "auto", value_parser = clap::value_parser!(DeviceChoice))]
    pub device: DeviceChoice,
    /// Print a line of timings: set-up, first 1-spp pass, samples/s, and
    /// camera rays/s through the lens alone.
    #[arg(long)]
    pub stats: bool,
    /// A second lens to render beside the first through the same scene,
    /// focus distance, f-number, film and exposure: the output holds A on
    /// the left, B on the right (each --width wide).
    #[arg(long, conflicts_with = "samples")]
    pub compare: Option<String>,
    /// With --compare: crop the wider lens's film to the narrower one's
    /// diagonal angle of view (each lens otherwise frames the scene by its
    /// own focal length, as on a real camera).
    #[arg(long, requires = "compare")]
    pub match_fov: bool,
    /// Output file, .png or .exr.
    #[arg(long)]
    pub out: PathBuf,
}

/// Parses `A..B` (B > A) as a sample range.
fn parse_sample_range(text: &str) -> Result<(u32, u32), String> {
    let (a, b) = text
        .split_once("..")
        .ok_or_else(|| format!("{text:?}: a sample range is A..B, e.g. 0..256"))?;
    let number = |s: &str| {
        s.trim()
            .parse::<u32>()
            .map_err(|e| format!("{text:?}: {s:?} is not a sample index ({e})"))
    };
    let (a, b) = (number(a)?, number(b)?);
    if b <= a {
        return Err(format!("{text:?}: the range must hold samples (B above A)"));
    }
    Ok((a, b))
}

/// Runs `render`.
pub fn run(args: &RenderArgs) -> anyhow::Result<()> {
    let format = FrameFormat::from_path(&args.out)?;
    anyhow::ensure!(
        args.samples.is_none() || format == FrameFormat::Exr,
        "{}: a part (--samples) is written as .exr, the linear means `lensbench merge` combines",
        args.out.display()
    );
    let (first_sample, spp) = match args.samples {
        Some((a, b)) => (a, b - a),
        None => (0, args.spp),
    };
    // What can be refused is refused before anything is loaded or drawn.
    check_output_folder(&args.out)?;
    limits::check_side("width", args.width)?;
    if let Some(height) = args.height {
        limits::check_side("height", height)?;
    }
    limits::check_spp(spp)?;
    let (source, lens) = resolve_lens(args.lens.as_deref())?;
    if args.compare.is_some() {
        return super::compare::render(args, &source, &lens);
    }
    let camera = camera_for(args, &source, &lens, None)?;
    let scene = scene_for(args, &camera)?;
    let mut render = RenderSettings::for_film(args.width, &camera);
    render.height = args.height.unwrap_or(render.height);
    limits::check(render.width, render.height, spp, available_memory_bytes())?;
    args.apply_sampling(&mut render, spp);
    render.first_sample = first_sample;
    let bar = progress_bar(spp);
    let job = Job {
        camera: &camera,
        scene: &scene,
        settings: render,
        spp,
        bar: bar.as_ref(),
    };
    let done = render_on(args.device, &job);
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    let exposure = match args.exposure_ev {
        Some(ev) => Exposure::Manual { ev },
        None => Exposure::Auto,
    };
    if args.samples.is_some() {
        let info = PartInfo {
            format: PART_FORMAT,
            shot: shot_of(&camera, &scene, args.scene_label(), &render)?,
            first_sample,
            samples: spp,
        };
        write_part(&args.out, &done.image, &info).with_context(|| "the part was not written")?;
    } else {
        write_frame(&args.out, &done.image, exposure.scale(&done.image))
            .with_context(|| "the frame was not written")?;
    }
    let samples = (render.width * render.height) as f64 * f64::from(spp);
    let seconds = done.timings.total_s.max(1e-9);
    eprintln!(
        "{}: {}x{} at {spp} spp in {seconds:.2} s on {}: {:.3} M samples/s ({} wavelengths a sample{})",
        args.out.display(),
        render.width,
        render.height,
        done.device,
        samples / seconds / 1e6,
        4,
        if render.dispersion {
            ", each its own lens ray"
        } else {
            ", one lens ray"
        }
    );
    if args.stats {
        print_stats(&done, &camera, samples / seconds);
    }
    Ok(())
}

/// The camera of `lens` (from `source`) at the arguments' focus and
/// f-number, on `film` (None: the lens's own).
pub(super) fn camera_for(
    args: &RenderArgs,
    source: &str,
    lens: &lensbench::optics::Lens,
    film: Option<lensbench::optics::FilmSize>,
) -> anyhow::Result<LensCamera> {
    let focus = args.focus_m.or(lens.focus_distance_m).or(Some(2.0));
    let settings = CameraSettings {
        focus_distance_m: focus,
        f_stop: args.f_stop,
        film,
        model: args.lens_model,
        pupil_importance: args.pupil_importance,
        ..CameraSettings::default()
    };
    LensCamera::new(lens, &settings).map_err(|e| anyhow::anyhow!("{source}: {e}"))
}

/// The scene the arguments name, framed for `camera`.
pub(super) fn scene_for(args: &RenderArgs, camera: &LensCamera) -> anyhow::Result<Scene> {
    Ok(match (&args.backdrop, args.scene.as_str()) {
        (Some(path), _) => {
            let image = Arc::new(load_texture(path)?);
            let distance = args
                .backdrop_distance_m
                .unwrap_or_else(|| lensbench::render::scenes::Framing::of(camera).distance_m);
            anyhow::ensure!(distance > 0.0, "--backdrop-distance-m must be positive");
            backdrop(camera, image, distance)
        }
        (None, "default") => default_scene(camera),
        (None, "flat-field") => flat_field(),
        (None, file) if file.ends_with(".ron") => load_scene(std::path::Path::new(file))?,
        (None, other) => anyhow::bail!("unknown scene {other:?} (a .ron scene file, or built-in: default, flat-field)"),
    })
}

impl RenderArgs {
    /// Seed, dispersion and sampler into `render` for a frame of `spp`.
    pub(super) fn apply_sampling(&self, render: &mut RenderSettings, spp: u32) {
        render.seed = self.seed;
        render.dispersion = !self.no_dispersion;
        render.sampler = self.sampler;
        render.strata = if self.samples.is_some() { 4 } else { strata_side(spp) };
    }

    /// The scene as the user named it.
    fn scene_label(&self) -> String {
        match &self.backdrop {
            Some(path) => format!("backdrop {}", path.display()),
            None => self.scene.clone(),
        }
    }
}

/// What makes this render the same shot as another node's.
fn shot_of(camera: &LensCamera, scene: &Scene, scene_label: String, render: &RenderSettings) -> anyhow::Result<Shot> {
    let lens = camera.lens();
    let ron = lensbench::io::ron_lens::write_ron_lens(lens)?;
    let focus = camera.focus();
    let described = format!(
        "{ron}\nfilm distance {:?} mm\nlens model {}\npupil importance {}",
        focus.film_distance_mm,
        camera.model().name(),
        camera.pupil_importance()
    );
    Ok(Shot {
        lens: lens.name.clone(),
        lens_fingerprint: fingerprint(described.as_bytes()),
        scene: scene_label,
        scene_fingerprint: scene_fingerprint(scene),
        width: render.width,
        height: render.height,
        seed: render.seed,
        dispersion: render.dispersion,
        sampler: match render.sampler {
            SamplerKind::Stratified => format!("stratified {0}x{0}", render.strata),
            other => other.name().to_owned(),
        },
    })
}

/// A finished frame and where and how fast it was made.
pub(super) struct Rendered {
    pub(super) image: LinearImage,
    /// "GPU: ..." or "CPU: n threads".
    pub(super) device: String,
    pub(super) timings: FrameTimings,
    /// The GPU it ran on, for the stats.
    gpu: Option<Arc<GpuContext>>,
}

/// Refuses an output whose folder is missing, not a folder, or not
/// writable (found out now, not after the render).
pub(super) fn check_output_folder(out: &std::path::Path) -> anyhow::Result<()> {
    let folder = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => std::path::Path::new("."),
    };
    anyhow::ensure!(
        folder.is_dir(),
        "{}: the folder {} does not exist",
        out.display(),
        folder.display()
    );
    let probe = folder.join(format!(".lensbench-write-test-{}", std::process::id()));
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .map_err(|e| {
            anyhow::anyhow!(
                "{}: the folder {} is not writable: {e}",
                out.display(),
                folder.display()
            )
        })?;
    std::fs::remove_file(&probe).ok();
    Ok(())
}

/// Memory the system can give now (Linux: MemAvailable), bytes.
pub(super) fn available_memory_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// What to render: the shot and how many samples, and where progress goes.
pub(super) struct Job<'a> {
    pub(super) camera: &'a LensCamera,
    pub(super) scene: &'a Scene,
    pub(super) settings: RenderSettings,
    pub(super) spp: u32,
    pub(super) bar: Option<&'a indicatif::ProgressBar>,
}

/// Renders on the chosen device; a GPU that is missing or fails falls back
/// to the CPU path with a message on stderr.
pub(super) fn render_on(choice: DeviceChoice, job: &Job<'_>) -> Rendered {
    if choice != DeviceChoice::Cpu {
        match render_gpu(choice, job) {
            Ok(done) => return done,
            Err(e) if choice == DeviceChoice::Auto && matches!(e, GpuError::NoAdapter(_)) => {
                eprintln!("lensbench: {e}; rendering on the CPU");
            }
            Err(e) => eprintln!("lensbench: the GPU render failed ({e}); rendering on the CPU"),
        }
    }
    render_cpu(job)
}

fn render_gpu(choice: DeviceChoice, job: &Job<'_>) -> Result<Rendered, GpuError> {
    let ctx = Arc::new(GpuContext::new(choice)?);
    let mut progress = |done: u64, total: u64| {
        if let Some(bar) = job.bar {
            bar.set_position(done * u64::from(job.spp) / total.max(1));
        }
    };
    let (image, timings) = render_frame(&ctx, job.camera, job.scene, job.settings, job.spp, None, &mut progress)?;
    Ok(Rendered {
        image,
        device: ctx.label(),
        timings,
        gpu: Some(ctx),
    })
}

/// Renders `spp` samples per pixel in passes on the CPU.
fn render_cpu(job: &Job<'_>) -> Rendered {
    let spp = job.spp;
    let start = Instant::now();
    let mut renderer = Renderer::new(job.camera.clone(), job.scene.clone(), job.settings);
    let mut timings = FrameTimings {
        upload_s: start.elapsed().as_secs_f64(),
        ..FrameTimings::default()
    };
    let mut done = 0;
    while done < spp {
        // Small passes first so the estimate is usable early.
        let pass = (done.max(1)).min(spp - done).min(16);
        let pass_start = Instant::now();
        renderer.render_pass(pass);
        if done == 0 {
            timings.first_pass_s = pass_start.elapsed().as_secs_f64();
        }
        done += pass;
        if let Some(bar) = job.bar {
            bar.set_position(u64::from(done));
        }
    }
    timings.total_s = start.elapsed().as_secs_f64();
    Rendered {
        image: renderer.image(),
        device: format!("CPU: {} threads", rayon::current_num_threads()),
        timings,
        gpu: None,
    }
}

/// A progress bar in spp when standard error is a terminal.
pub(super) fn progress_bar(spp: u32) -> Option<indicatif::ProgressBar> {
    std::io::stderr().is_terminal().then(|| {
        let bar = indicatif::ProgressBar::new(u64::from(spp));
        bar.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} spp  {elapsed_precise} (eta {eta})")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar
    })
}

/// The `--stats` line: the frame's timings and the lens path's speed on
/// the same device.
fn print_stats(done: &Rendered, camera: &LensCamera, samples_per_s: f64) {
    let rays = camera_rays_per_s(done.gpu.as_ref(), camera);
    eprintln!(
        "stats: device={:?} setup_ms={:.2} first_pass_ms={:.2} first_preview_ms={:.2} samples_per_s={:.4e} camera_rays_per_s={}",
        done.device,
        done.timings.upload_s * 1e3,
        done.timings.first_pass_s * 1e3,
        (done.timings.upload_s + done.timings.first_pass_s) * 1e3,
        samples_per_s,
        rays.map_or_else(|e| format!("null ({e})"), |r| format!("{r:.4e}")),
    );
}

/// Camera rays per second through `camera`'s lens alone (pupil sample,
/// lens trace, weight), on the GPU that rendered, else on every CPU core.
fn camera_rays_per_s(gpu: Option<&Arc<GpuContext>>, camera: &LensCamera) -> Result<f64, String> {
    use lensbench::render::camera::CameraSample;
    let design = camera.lens().design_wavelength_um;
    if let Some(ctx) = gpu {
        let rays = lensbench::render::gpu::camera_rays::GpuCameraRays::new(Arc::clone(ctx), camera)
            .map_err(|e| e.to_string())?;
        let (threads, per_thread) = (1 << 16, 64);
        rays.throughput(threads, 4, design, 1).map_err(|e| e.to_string())?;
        let start = Instant::now();
        rays.throughput(threads, per_thread, design, 2)
            .map_err(|e| e.to_string())?;
        return Ok(f64::from(threads * per_thread) / start.elapsed().as_secs_f64());
    }
    let film = camera.film();
    let samples: Vec<CameraSample> = (0..1u32 << 18)
        .map(|i| {
            let u = glam::DVec2::new(f64::from(i % 512) / 512.0 - 0.5, f64::from(i / 512) / 512.0 - 0.5);
            CameraSample {
                film_mm: u * glam::DVec2::new(film.width_mm, film.height_mm),
                pupil: glam::DVec2::new((f64::from(i) * 0.618_034) % 1.0, (f64::from(i) * 0.754_878) % 1.0),
                wavelength_um: design,
            }
        })
        .collect();
    let mut out = Vec::new();
    let start = Instant::now();
    camera.generate_rays_parallel(&samples, &mut out);
    Ok(samples.len() as f64 / start.elapsed().as_secs_f64())
}
