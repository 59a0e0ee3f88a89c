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
    /// Working f-number (default: wide open).
    #[arg(long)]
    pub f_stop: Option<f64>,
    /// Focus distance, object plane to film, m (default 2).
    #[arg(long)]
    pub focus_m: Option<f64>,
    /// Start on a photo (PNG, JPEG or EXR) on a backdrop instead of the
    /// default scene.
    #[arg(long, value_name = "IMAGE")]
    pub backdrop: Option<std::path::PathBuf>,
    /// The backdrop's distance in front of the lens's first vertex, m
    /// (default: the focused object plane's, as `render`).
    #[arg(long)]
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
}

/// Runs `app`.
#[cfg(feature = "app")]
pub fn run(args: &AppArgs, glass_catalogs: Vec<PathBuf>) -> anyhow::Result<()> {
    let (_, lens) = resolve_lens(args.lens.as_deref())?;
    let mut view = lensbench::app::document::ViewSettings {
        f_stop: args.f_stop,
        ..Default::default()
    };
    // The lens file's focus, else 2 m: the rule `render` follows.
    view.focus_m = args.focus_m.or(lens.focus_distance_m).unwrap_or(view.focus_m);
    view.lens_model = args.lens_model.unwrap_or_default();
    view.split = args
        .split_with
        .map(|right| lensbench::app::document::SplitView { right, divider: 0.5 });
    if let Some(photo) = &args.backdrop {
        anyhow::ensure!(photo.exists(), "--backdrop {}: no such file", photo.display());
        view.scene = lensbench::app::document::SceneChoice::Backdrop {
            path: photo.as_path().into(),
            distance_m: match args.backdrop_distance_m {
                Some(d) => d,
                // On the focused object plane, as `render --backdrop`.
                None => lensbench::optics::focus::focus(&lens, Some(view.focus_m), lens.design_wavelength_um)
                    .ok()
                    .and_then(|f| f.object_distance_mm)
                    .map_or(view.focus_m, |d| d * 1e-3),
            },
        };
    } else if args.flat_field {
        view.scene = lensbench::app::document::SceneChoice::FlatField;
    }
    let compare = args.compare.as_deref().map(|b| resolve_lens(Some(b))).transpose()?;
    let options = lensbench::app::AppOptions {
        stats: args.stats,
        glass_catalogs,
        compare: compare.map(|(source, lens)| (lens, source)),
        ..Default::default()
    };
    lensbench::app::run_with(lens, view, options).map_err(|e| anyhow::anyhow!("the desktop app could not start: {e}"))
}

/// Opens the viewer on the default lens (no command given).
#[cfg(feature = "app")]
pub fn run_default(glass_catalogs: Vec<PathBuf>) -> anyhow::Result<()> {
    let options = lensbench::app::AppOptions {
        stats: false,
        glass_catalogs,
        ..Default::default()
    };
    lensbench::app::run_with(lensbench::io::library::default_lens(), Default::default(), options)
        .map_err(|e| anyhow::anyhow!("the desktop app could not start: {e}"))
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
