//! `lensbench render`: a frame of a scene through the real lens, written as
//! PNG or EXR, with a progress bar on a terminal and a final stats line.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use lensbench::io::image_io::{FrameFormat, load_texture, write_frame};
use lensbench::io::scene_ron::load_scene;
use lensbench::render::camera::{CameraSettings, LensCamera};
use lensbench::render::film::Exposure;
use lensbench::render::renderer::{RenderSettings, Renderer};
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
    /// Backdrop distance from the lens, metres (default: the focus
    /// distance).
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
    /// Manual exposure compensation in stops (default: auto exposure).
    #[arg(long, allow_hyphen_values = true)]
    pub exposure_ev: Option<f64>,
    /// Output file, .png or .exr.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `render`.
pub fn run(args: &RenderArgs) -> anyhow::Result<()> {
    FrameFormat::from_path(&args.out)?;
    let (source, lens) = resolve_lens(args.lens.as_deref())?;
    let focus = args.focus_m.or(lens.focus_distance_m).or(Some(2.0));
    let settings = CameraSettings {
        focus_distance_m: focus,
        f_stop: args.f_stop,
        ..CameraSettings::default()
    };
    let camera = LensCamera::new(&lens, &settings).map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
    let scene = match (&args.backdrop, args.scene.as_str()) {
        (Some(path), _) => {
            let image = Arc::new(load_texture(path)?);
            let distance = args
                .backdrop_distance_m
                .unwrap_or_else(|| lensbench::render::scenes::Framing::of(&camera).distance_m);
            anyhow::ensure!(distance > 0.0, "--backdrop-distance-m must be positive");
            backdrop(&camera, image, distance)
        }
        (None, "default") => default_scene(&camera),
        (None, "flat-field") => flat_field(),
        (None, file) if file.ends_with(".ron") => load_scene(std::path::Path::new(file))?,
        (None, other) => anyhow::bail!("unknown scene {other:?} (a .ron scene file, or built-in: default, flat-field)"),
    };
    let mut render = RenderSettings::for_film(args.width.max(1), &camera);
    render.height = args.height.unwrap_or(render.height).max(1);
    render.seed = args.seed;
    render.dispersion = !args.no_dispersion;
    let mut renderer = Renderer::new(camera, scene, render);
    let start = Instant::now();
    progressive(&mut renderer, args.spp.max(1));
    let seconds = start.elapsed().as_secs_f64();
    let image = renderer.image();
    let exposure = match args.exposure_ev {
        Some(ev) => Exposure::Manual { ev },
        None => Exposure::Auto,
    };
    write_frame(&args.out, &image, exposure.scale(&image)).with_context(|| "the frame was not written")?;
    let samples = (render.width * render.height) as f64 * f64::from(renderer.samples_per_pixel());
    eprintln!(
        "{}: {}x{} at {} spp in {:.2} s: {:.3} M samples/s ({} wavelengths a sample{})",
        args.out.display(),
        render.width,
        render.height,
        renderer.samples_per_pixel(),
        seconds,
        samples / seconds / 1e6,
        4,
        if render.dispersion {
            ", each its own lens ray"
        } else {
            ", one lens ray"
        }
    );
    Ok(())
}

/// Renders `spp` samples per pixel in passes, with a progress bar when
/// standard error is a terminal.
fn progressive(renderer: &mut Renderer, spp: u32) {
    let bar = std::io::stderr().is_terminal().then(|| {
        let bar = indicatif::ProgressBar::new(u64::from(spp));
        bar.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} spp  {elapsed_precise} (eta {eta})")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar
    });
    let mut done = 0;
    while done < spp {
        // Small passes first so the estimate is usable early.
        let pass = (done.max(1)).min(spp - done).min(16);
        renderer.render_pass(pass);
        done += pass;
        if let Some(bar) = &bar {
            bar.set_position(u64::from(done));
        }
    }
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
}
