//! `lensbench render`: a frame of a scene through the real lens, written as
//! PNG or EXR, with a progress bar on a terminal and a final stats line.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use lensbench::io::image_io::{FrameFormat, write_frame};
use lensbench::io::part::{PART_FORMAT, PartInfo, PartShot, fingerprint, scene_fingerprint, write_part};
use lensbench::io::shot::{TextureCache, scene_of};
use lensbench::optics::Lens;
use lensbench::render::camera::{LensCamera, LensModel};
use lensbench::render::film::{Exposure, LinearImage};
use lensbench::render::gpu::renderer::{FrameTimings, render_frame};
use lensbench::render::gpu::{DeviceChoice, GpuContext, GpuError};
use lensbench::render::limits;
use lensbench::render::renderer::{RenderSettings, Renderer};
use lensbench::render::sampling::{SamplerKind, strata_side};
use lensbench::render::scene::Scene;
use lensbench::render::shot::{SceneChoice, Shot};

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
    /// Backdrop distance, object plane to film like --focus-m, metres
    /// (default: the focused object plane, so it is sharp).
    #[arg(long, value_parser = super::numbers::positive, allow_hyphen_values = true)]
    pub backdrop_distance_m: Option<f64>,
    /// Image width, pixels (default: 960).
    #[arg(long)]
    pub width: Option<usize>,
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
    /// Focus distance, object plane to film, metres; `inf` for infinity
    /// (default: the lens file's, else 2 m, or just beyond the nearest focus of a lens that cannot focus so close).
    #[arg(long, value_parser = super::numbers::focus_distance_m, allow_hyphen_values = true)]
    pub focus_m: Option<f64>,
    /// Working f-number (default: the lens file's, else wide open).
    #[arg(long, value_parser = super::numbers::positive, allow_hyphen_values = true)]
    pub f_stop: Option<f64>,
    /// Seed of every sample (default: 1).
    #[arg(long)]
    pub seed: Option<u32>,
    /// Trace one wavelength through the lens (no chromatic aberration).
    #[arg(long)]
    pub no_dispersion: bool,
    /// Sample points: `sobol` (Owen-scrambled Sobol), `stratified`
    /// (jittered n x n strata with n^2 <= spp, film and pupil stratified
    /// independently; a part of --samples uses 4 x 4 blocks, so every
    /// node's blocks line up) or `random`. The GPU draws Sobol points only:
    /// another sampler renders on the CPU.
    /// (default: sobol).
    #[arg(long, value_parser = clap::value_parser!(SamplerKind))]
    pub sampler: Option<SamplerKind>,
    /// The model of the lens: `exact` (every ray traced), `table` or
    /// `table-cubic` (rays interpolated from a traced grid) or `thick`
    /// (the ideal thick lens: no aberrations, no vignetting). The GPU
    /// traces the exact lens only: another model renders on the CPU.
    /// (default: exact).
    #[arg(long, value_parser = clap::value_parser!(LensModel))]
    pub lens_model: Option<LensModel>,
    /// Draw pupil points with density following the ray weight (cos^4,
    /// transmission, vignetting) instead of uniformly over the pupil
    /// bounds; unbiased, quieter with `--sampler random`, not with
    /// stratified or Sobol points (README). Renders on the CPU.
    #[arg(long)]
    pub pupil_importance: bool,
    /// Manual exposure compensation in stops (default: auto exposure).
    #[arg(long, value_parser = super::numbers::exposure_ev, allow_hyphen_values = true)]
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
    // What can be refused is refused before anything is loaded or drawn
    // (the output against the inputs and its folder: `cli::check_paths`).
    if let Some(width) = args.width {
        limits::check_side("width", width)?;
    }
    if let Some(height) = args.height {
        limits::check_side("height", height)?;
    }
    limits::check_spp(spp)?;
    let (source, lens) = resolve_lens(args.lens.as_deref())?;
    if lens.designed_outside_visible() {
        eprintln!(
            "lensbench: note: {source} is designed at {} um, outside the visible spectrum the renderer traces (0.36-0.83 um): the frame shows it in visible light, focused at the d line",
            lens.design_wavelength_um
        );
    }
    if args.compare.is_some() {
        return super::compare::render(args, &source, &lens);
    }
    let shot = args.shot(lens)?;
    let camera = shot.camera().map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
    let scene = scene_of(&shot, &camera, &mut TextureCache::default())?;
    let strata = if args.samples.is_some() { 4 } else { strata_side(spp) };
    let mut render = shot.render_settings(&camera, strata);
    limits::check(
        render.width,
        render.height,
        spp,
        lensbench::io::memory::available_bytes(),
    )?;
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
    let exposure = shot.settings.exposure;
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

impl RenderArgs {
    /// The shot these arguments describe for `lens`: each argument given
    /// replaces the shot's default ([`Shot::new`]).
    ///
    /// # Errors
    /// An unknown scene name.
    pub fn shot(&self, lens: Lens) -> anyhow::Result<Shot> {
        let mut shot = Shot::new(lens);
        let s = &mut shot.settings;
        if let Some(d) = self.focus_m {
            s.focus_distance_m = d.is_finite().then_some(d);
        }
        s.f_stop = self.f_stop.or(s.f_stop);
        s.scene = self.scene_choice()?;
        if let Some(ev) = self.exposure_ev {
            s.exposure = Exposure::Manual { ev };
        }
        s.dispersion = !self.no_dispersion;
        s.sampler = self.sampler.unwrap_or(s.sampler);
        s.lens_model = self.lens_model.unwrap_or(s.lens_model);
        s.pupil_importance = self.pupil_importance;
        s.width_px = self.width.unwrap_or(s.width_px);
        s.height_px = self.height.or(s.height_px);
        s.seed = self.seed.unwrap_or(s.seed);
        Ok(shot)
    }

    /// What `--scene` and `--backdrop` name.
    fn scene_choice(&self) -> anyhow::Result<SceneChoice> {
        Ok(match (&self.backdrop, self.scene.as_str()) {
            (Some(path), _) => {
                if let Some(d) = self.backdrop_distance_m {
                    anyhow::ensure!(d > 0.0, "--backdrop-distance-m must be positive (got {d})");
                }
                SceneChoice::Backdrop {
                    path: path.as_path().into(),
                    distance_m: self.backdrop_distance_m,
                }
            }
            (None, "default") => SceneChoice::Default,
            (None, "flat-field") => SceneChoice::FlatField,
            (None, file) if file.ends_with(".ron") => SceneChoice::File(std::path::Path::new(file).into()),
            (None, other) => {
                anyhow::bail!("unknown scene {other:?} (a .ron scene file, or built-in: default, flat-field)")
            }
        })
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
fn shot_of(
    camera: &LensCamera,
    scene: &Scene,
    scene_label: String,
    render: &RenderSettings,
) -> anyhow::Result<PartShot> {
    let lens = camera.lens();
    let ron = lensbench::io::ron_lens::write_ron_lens(lens)?;
    let focus = camera.focus();
    let described = format!(
        "{ron}\nfilm distance {:?} mm\nlens model {}\npupil importance {}",
        focus.film_distance_mm,
        camera.model().name(),
        camera.pupil_importance()
    );
    Ok(PartShot {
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

/// The same shot through `render`'s arguments and through the viewer's
/// document: one description, one set of defaults.
#[cfg(all(test, feature = "app"))]
mod shot_tests {
    use clap::Parser;
    use lensbench::app::document::{Document, SceneChoice, ViewSettings};
    use lensbench::render::camera::LensModel;
    use lensbench::render::sampling::SamplerKind;
    use lensbench::render::shot::Shot;

    use super::super::{Cli, Command, resolve_lens};

    fn cli_shot(args: &[&str]) -> Shot {
        let all: Vec<&str> = ["lensbench", "render"].iter().chain(args).copied().collect();
        let Some(Command::Render(render)) = Cli::try_parse_from(all).unwrap().command else {
            panic!("not a render command");
        };
        let (_, lens) = resolve_lens(render.lens.as_deref()).unwrap();
        render.shot(lens).unwrap()
    }

    fn viewer_shot(doc: &Document) -> Shot {
        doc.state().view.shot(&doc.state().lens)
    }

    #[test]
    fn defaults_agree_for_a_shipped_lens_and_a_lens_file_with_a_focus() {
        let (_, lens) = resolve_lens(Some("zeiss-sonnar-50mm")).unwrap();
        let doc = Document::new(lens);
        // The viewer's preview is 360 px wide; everything else is default.
        assert_eq!(
            cli_shot(&["--lens", "zeiss-sonnar-50mm", "--width", "360", "--out", "x.png"]),
            viewer_shot(&doc)
        );
        assert_eq!(viewer_shot(&doc).settings.focus_distance_m, Some(2.0));

        let dir = std::env::temp_dir().join(format!("lensbench-shot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("focused.ron");
        let (_, mut lens) = resolve_lens(None).unwrap();
        lens.focus_distance_m = Some(4.5);
        lensbench::io::save_lens(&lens, &path).unwrap();
        let (_, loaded) = resolve_lens(path.to_str()).unwrap();
        let doc = Document::new(loaded);
        let from_cli = cli_shot(&["--lens", path.to_str().unwrap(), "--width", "360", "--out", "x.png"]);
        assert_eq!(from_cli, viewer_shot(&doc));
        assert_eq!(from_cli.settings.focus_distance_m, Some(4.5));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn every_setting_means_the_same_in_both() {
        let from_cli = cli_shot(&[
            "--lens",
            "takumar-50mm",
            "--focus-m",
            "3.5",
            "--f-stop",
            "4",
            "--no-dispersion",
            "--sampler",
            "random",
            "--lens-model",
            "table",
            "--pupil-importance",
            "--exposure-ev",
            "-1.5",
            "--backdrop",
            "photo.png",
            "--backdrop-distance-m",
            "7",
            "--width",
            "360",
            "--out",
            "x.png",
        ]);
        let (_, lens) = resolve_lens(Some("takumar-50mm")).unwrap();
        let mut doc = Document::new(lens);
        let view = ViewSettings {
            focus_distance_m: 3.5,
            f_stop: Some(4.0),
            dispersion: false,
            sampler: SamplerKind::Random,
            lens_model: "table".parse::<LensModel>().unwrap(),
            pupil_importance: true,
            exposure_ev: Some(-1.5),
            scene: SceneChoice::Backdrop {
                path: std::path::Path::new("photo.png").into(),
                distance_m: Some(7.0),
            },
            ..doc.state().view.clone()
        };
        doc.edit_view(view);
        assert_eq!(from_cli, viewer_shot(&doc));
        // And the two differ where they should.
        let infinity = cli_shot(&["--lens", "takumar-50mm", "--focus-m", "inf", "--out", "x.png"]);
        assert_eq!(infinity.settings.focus_distance_m, None);
        assert_ne!(infinity, from_cli);
    }
}
