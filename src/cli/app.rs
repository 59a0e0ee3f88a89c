//! `lensbench app` (and `lensbench` with no command): the desktop viewer,
//! with the `app` cargo feature (on by default); a build without it is the
//! headless library and CLI, and says so here.

use std::path::PathBuf;

#[cfg(feature = "app")]
use super::resolve_lens;

/// Arguments of `app`.
#[derive(Debug, clap::Args)]
pub struct AppArgs {
    /// A lens file or shipped lens id (default: the default lens).
    pub lens: Option<String>,
    /// Working f-number (default: the lens file's, else wide open).
    #[arg(long, value_parser = super::numbers::positive, allow_hyphen_values = true)]
    pub f_stop: Option<f64>,
    /// Focus distance, object plane to film, m (default: the lens file's,
    /// else 2 m or just beyond the nearest focus, as `render`).
    #[arg(long, value_parser = super::numbers::focus_distance_m, allow_hyphen_values = true)]
    pub focus_m: Option<f64>,
    /// Start on a photo (PNG, JPEG or EXR) on a backdrop instead of the
    /// default scene.
    #[arg(long, value_name = "IMAGE")]
    pub backdrop: Option<std::path::PathBuf>,
    /// The backdrop's distance, object plane to film like --focus-m, m
    /// (default: on the focused object plane, as `render`).
    #[arg(long, value_parser = super::numbers::positive, allow_hyphen_values = true)]
    pub backdrop_distance_m: Option<f64>,
    /// Start on the flat field (relative illumination) instead.
    #[arg(long, conflicts_with = "backdrop")]
    pub flat_field: bool,
    /// Show UI frame times and the edit-to-preview latency in the window,
    /// and print them to stderr every 5 s.
    #[arg(long)]
    pub stats: bool,
    /// Start comparing with a second lens (B): a file or shipped lens id.
    #[arg(long, value_name = "LENS_B")]
    pub compare: Option<String>,
    /// Start on this model of the lens: exact, table, table-cubic, thick.
    #[arg(long, value_parser = clap::value_parser!(lensbench::render::camera::LensModel))]
    pub lens_model: Option<lensbench::render::camera::LensModel>,
    /// Start with the picture split: its right half through this model.
    #[arg(long, value_name = "MODEL", value_parser = clap::value_parser!(lensbench::render::camera::LensModel))]
    pub split_with: Option<lensbench::render::camera::LensModel>,
    /// Start on this analysis tab: fans, spots, distortion, illumination,
    /// first-order, mtf, psf, wavefront, field-curves, colour-focus,
    /// through-focus, ghosts.
    #[arg(long)]
    pub tab: Option<String>,
    /// Start with the material picker open on this surface (its number in
    /// the prescription table, 1 = the front surface).
    #[arg(long, value_name = "SURFACE")]
    pub material_picker: Option<usize>,
    /// Start with this ghost drawn in the cross-section, named as the
    /// Ghosts tab names it: LATER-EARLIER surface numbers (e.g. 8-3).
    #[arg(long, value_name = "LATER-EARLIER")]
    pub ghost: Option<String>,
    /// Start with focus peaking on.
    #[arg(long)]
    pub focus_peaking: bool,
    /// Start with the Optimise window open (the default merit).
    #[arg(long)]
    pub optimize: bool,
    /// Start with the Optimise window open and a run of the default merit
    /// going.
    #[arg(long)]
    pub optimize_run: bool,
    /// Start with the Tolerance window open.
    #[arg(long)]
    pub tolerance: bool,
    /// Start with the Tolerance window open and a Monte Carlo run of this
    /// many copies going (commercial grade, MTF at 30 lp/mm).
    #[arg(long, value_name = "N")]
    pub tolerance_run: Option<usize>,
    /// Write the window to this PNG once the picture holds --after-spp
    /// samples per pixel and the analysis is complete, then close.
    #[arg(long, value_name = "PNG")]
    pub screenshot: Option<PathBuf>,
    /// Samples per pixel before the screenshot.
    #[arg(long, default_value_t = 16, requires = "screenshot")]
    pub after_spp: u32,
}

/// Runs `app`.
#[cfg(feature = "app")]
pub fn run(args: &AppArgs, glass_catalogs: Vec<PathBuf>) -> anyhow::Result<()> {
    let (_, lens) = resolve_lens(args.lens.as_deref())?;
    // The shot defaults for this lens (its file's focus, else 2 m), as
    // `render` starts from.
    let mut view = lensbench::app::document::ViewSettings::for_lens(&lens);
    view.f_stop = args.f_stop;
    if let Some(d) = args.focus_m {
        view.focus_distance_m = d;
    }
    view.lens_model = args.lens_model.unwrap_or(view.lens_model);
    view.split = args
        .split_with
        .map(|right| lensbench::app::document::SplitView { right, divider: 0.5 });
    if let Some(photo) = &args.backdrop {
        anyhow::ensure!(photo.exists(), "--backdrop {}: no such file", photo.display());
        if let Some(d) = args.backdrop_distance_m {
            anyhow::ensure!(d > 0.0, "--backdrop-distance-m must be positive (got {d})");
        }
        view.scene = lensbench::app::document::SceneChoice::Backdrop {
            path: photo.as_path().into(),
            distance_m: args.backdrop_distance_m,
        };
    } else if args.flat_field {
        view.scene = lensbench::app::document::SceneChoice::FlatField;
    }
    let compare = args.compare.as_deref().map(|b| resolve_lens(Some(b))).transpose()?;
    let tab = args
        .tab
        .as_deref()
        .map(str::parse::<lensbench::app::analysis_panel::Tab>)
        .transpose()
        .map_err(|e| anyhow::anyhow!("--tab {e}"))?;
    let surfaces = lens.surfaces.len();
    let material_picker = args
        .material_picker
        .map(|n| {
            anyhow::ensure!(
                (1..=surfaces).contains(&n),
                "--material-picker {n}: the lens has surfaces 1 to {surfaces}"
            );
            Ok(n - 1)
        })
        .transpose()?;
    let ghost = args
        .ghost
        .as_deref()
        .map(|g| lensbench::app::ghosts::parse_ghost_name(g, surfaces))
        .transpose()
        .map_err(|e| anyhow::anyhow!("--ghost {e}"))?;
    if let Some(path) = &args.screenshot {
        anyhow::ensure!(
            path.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")),
            "--screenshot {}: the screenshot is written as .png",
            path.display()
        );
    }
    let screenshot = args
        .screenshot
        .clone()
        .map(|p| lensbench::app::autoshot::AutoScreenshot::new(p, args.after_spp));
    let outcome = screenshot.as_ref().map(|s| std::sync::Arc::clone(&s.outcome));
    let options = lensbench::app::AppOptions {
        stats: args.stats,
        glass_catalogs,
        compare: compare.map(|(source, lens)| (lens, source)),
        tab,
        screenshot,
        material_picker,
        ghost,
        focus_peaking: args.focus_peaking,
        optimize: args.optimize,
        optimize_run: args.optimize_run,
        tolerance: args.tolerance,
        tolerance_run: args.tolerance_run,
        ..Default::default()
    };
    lensbench::app::run_with(lens, view, options)
        .map_err(|e| anyhow::anyhow!("the desktop app could not start: {e}"))?;
    match outcome.map(|o| o.lock().ok().and_then(|mut slot| slot.take())) {
        None => Ok(()),
        Some(Some(Ok(path))) => {
            eprintln!("{}: the window after {} spp", path.display(), args.after_spp);
            Ok(())
        }
        Some(Some(Err(e))) => anyhow::bail!("the screenshot was not written: {e}"),
        Some(None) => anyhow::bail!("the app closed before the screenshot was taken"),
    }
}

/// Opens the viewer on the default lens (no command given).
#[cfg(feature = "app")]
pub fn run_default(glass_catalogs: Vec<PathBuf>) -> anyhow::Result<()> {
    let options = lensbench::app::AppOptions {
        stats: false,
        glass_catalogs,
        ..Default::default()
    };
    let lens = lensbench::io::library::default_lens();
    let view = lensbench::app::document::ViewSettings::for_lens(&lens);
    lensbench::app::run_with(lens, view, options).map_err(|e| anyhow::anyhow!("the desktop app could not start: {e}"))
}

/// Without the viewer: say how to get it.
#[cfg(not(feature = "app"))]
pub fn run(_: &AppArgs, _: Vec<PathBuf>) -> anyhow::Result<()> {
    run_default(Vec::new())
}

/// Without the viewer: say how to get it.
#[cfg(not(feature = "app"))]
pub fn run_default(_: Vec<PathBuf>) -> anyhow::Result<()> {
    anyhow::bail!(
        "this lensbench was built without the desktop app (cargo feature `app`); run a command (see --help) or rebuild with default features"
    )
}
