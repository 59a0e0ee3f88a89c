//! The command line: headless commands over the library (`analyze`, `pupil`,
//! `quality`, `render`, `merge`, `lenses`, `convert`); with no command, the
//! desktop app.

mod analyze;
mod compare;
mod lens_model;
mod merge;
mod pupil;
mod quality;
mod render;

use std::path::Path;

use anyhow::Context;
use clap::{Parser, Subcommand};
use lensbench::io::library::{DEFAULT_LENS_ID, SHIPPED, find_shipped};
use lensbench::io::{GlassCatalog, load_lens_in};
use lensbench::optics::Lens;

/// lensbench: see how a real camera lens behaves.
#[derive(Debug, Parser)]
#[command(name = "lensbench", version, about)]
pub struct Cli {
    /// What to do; with none, open the desktop app.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// A Zemax AGF glass catalog to search besides the built-in ones
    /// (repeatable; the file stem names the maker, as in GCAT).
    #[arg(long = "glass-catalog", value_name = "FILE.agf", global = true)]
    pub glass_catalogs: Vec<std::path::PathBuf>,
}

/// The glass catalogs lens files resolve in: the built-in ones plus the
/// command line's AGF files, loaded once at start.
static CATALOG: std::sync::OnceLock<GlassCatalog> = std::sync::OnceLock::new();

fn catalog() -> &'static GlassCatalog {
    CATALOG.get().unwrap_or_else(|| GlassCatalog::builtin())
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// First-order data, chief rays, distortion, spot, colour and focus.
    Analyze(analyze::AnalyzeArgs),
    /// Open the desktop app on a lens (the default with no command).
    App(AppArgs),
    /// Render a frame through the real lens to PNG or EXR (or, with
    /// --samples, a render node's part of it).
    Render(render::RenderArgs),
    /// Merge render nodes' parts (render --samples) into the frame.
    Merge(merge::MergeArgs),
    /// Image quality per field: field curves, wavefront, Strehl, MTF.
    Quality(quality::QualityArgs),
    /// Exit-pupil bounds per film radius: area, survival, coverage.
    Pupil(pupil::PupilArgs),
    /// What the ray-table and thick-lens models cost against the exact
    /// trace: ray errors, misclassified rays, speed.
    LensModel(lens_model::LensModelArgs),
    /// List the shipped lenses.
    Lenses,
    /// Convert a lens to another format, chosen by the output's extension:
    /// .ron, .zmx (Zemax) or .dat (pbrt).
    Convert(ConvertArgs),
}

/// Runs the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    if !cli.glass_catalogs.is_empty() {
        let user = GlassCatalog::with_agf_files(&cli.glass_catalogs).context("reading --glass-catalog")?;
        CATALOG.set(user).ok();
    }
    match cli.command {
        Some(Command::Analyze(args)) => analyze::run(&args),
        Some(Command::Pupil(args)) => pupil::run(&args),
        Some(Command::LensModel(args)) => lens_model::run(&args),
        Some(Command::Quality(args)) => quality::run(&args),
        Some(Command::App(args)) => {
            let (_, lens) = resolve_lens(args.lens.as_deref())?;
            let mut view = lensbench::app::document::ViewSettings {
                f_stop: args.f_stop,
                ..Default::default()
            };
            if let Some(d) = args.focus_m {
                view.focus_m = d;
            }
            view.lens_model = args.lens_model.unwrap_or_default();
            view.split = args
                .split_with
                .map(|right| lensbench::app::document::SplitView { right, divider: 0.5 });
            if let Some(photo) = &args.backdrop {
                anyhow::ensure!(photo.exists(), "--backdrop {}: no such file", photo.display());
                view.scene = lensbench::app::document::SceneChoice::Backdrop {
                    path: photo.as_path().into(),
                    distance_m: args.backdrop_distance_m.unwrap_or(view.focus_m),
                };
            } else if args.flat_field {
                view.scene = lensbench::app::document::SceneChoice::FlatField;
            }
            let compare = args.compare.as_deref().map(|b| resolve_lens(Some(b))).transpose()?;
            let options = lensbench::app::AppOptions {
                stats: args.stats,
                glass_catalogs: cli.glass_catalogs,
                compare: compare.map(|(source, lens)| (lens, source)),
                ..Default::default()
            };
            lensbench::app::run_with(lens, view, options)
                .map_err(|e| anyhow::anyhow!("the desktop app could not start: {e}"))
        }
        Some(Command::Render(args)) => render::run(&args),
        Some(Command::Merge(args)) => merge::run(&args),
        Some(Command::Convert(args)) => convert(&args),
        Some(Command::Lenses) => {
            list_lenses();
            Ok(())
        }
        None => {
            let options = lensbench::app::AppOptions {
                stats: false,
                glass_catalogs: cli.glass_catalogs,
                ..Default::default()
            };
            lensbench::app::run_with(lensbench::io::library::default_lens(), Default::default(), options)
                .map_err(|e| anyhow::anyhow!("the desktop app could not start: {e}"))
        }
    }
}

/// Arguments of `convert`.
#[derive(Debug, clap::Args)]
pub struct ConvertArgs {
    /// A lens file or shipped lens id.
    pub lens: String,
    /// The file to write: its extension picks the format.
    pub out: std::path::PathBuf,
}

fn convert(args: &ConvertArgs) -> anyhow::Result<()> {
    let (label, lens) = resolve_lens(Some(&args.lens))?;
    lensbench::io::save_lens(&lens, &args.out)
        .with_context(|| format!("converting {label} to {}", args.out.display()))?;
    println!("wrote {} ({})", args.out.display(), lens.name);
    Ok(())
}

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
    /// The backdrop's distance, m (default: the focus distance).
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

/// Loads a lens named on the command line: a file path, else a shipped id;
/// None is the default lens. Returns a label for messages and the lens.
pub fn resolve_lens(arg: Option<&str>) -> anyhow::Result<(String, Lens)> {
    let name = arg.unwrap_or(DEFAULT_LENS_ID);
    let path = Path::new(name);
    if arg.is_some() && (path.exists() || path.extension().is_some()) {
        let (lens, warnings) = load_lens_in(path, catalog())?;
        for w in warnings {
            eprintln!("lensbench: warning: {name}: {w}");
        }
        return Ok((name.to_owned(), lens));
    }
    let shipped = find_shipped(name).with_context(|| {
        let ids: Vec<&str> = SHIPPED.iter().map(|l| l.id).collect();
        format!("{name}: no such file, and not a shipped lens ({})", ids.join(", "))
    })?;
    Ok((shipped.file_name(), shipped.load()?))
}

fn list_lenses() {
    for shipped in &SHIPPED {
        match shipped.load() {
            Ok(lens) => println!("{:<20} {}", shipped.id, lens.name),
            Err(e) => println!("{:<20} (invalid: {e})", shipped.id),
        }
    }
}
