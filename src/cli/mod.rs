//! The command line: headless commands over the library (`analyze`, `pupil`,
//! `quality`, `render`, `merge`, `optimize`, `tolerance`, `lenses`,
//! `convert`); with no command, the
//! desktop app.

mod analyze;
mod app;
mod compare;
mod lens_model;
mod merge;
mod numbers;
mod optimize;
mod pupil;
mod quality;
mod render;
mod tolerance;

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
    App(app::AppArgs),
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
    /// Optimise a lens by damped least squares on a merit file (or the
    /// default merit) and write the result.
    Optimize(optimize::OptimizeArgs),
    /// Tolerancing: sensitivity of every tolerance with the film
    /// refocused, inverse sensitivity, Monte Carlo copies.
    Tolerance(tolerance::ToleranceArgs),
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
    if let Some(command) = &cli.command {
        check_paths(command, &cli.glass_catalogs)?;
    }
    match cli.command {
        Some(Command::Analyze(args)) => analyze::run(&args),
        Some(Command::Pupil(args)) => pupil::run(&args),
        Some(Command::LensModel(args)) => lens_model::run(&args),
        Some(Command::Quality(args)) => quality::run(&args),
        Some(Command::App(args)) => app::run(&args, cli.glass_catalogs),
        Some(Command::Render(args)) => render::run(&args),
        Some(Command::Merge(args)) => merge::run(&args),
        Some(Command::Convert(args)) => convert(&args),
        Some(Command::Optimize(args)) => optimize::run(&args),
        Some(Command::Tolerance(args)) => tolerance::run(&args),
        Some(Command::Lenses) => {
            list_lenses();
            Ok(())
        }
        None => app::run_default(cli.glass_catalogs),
    }
}

/// Refuses, before anything is loaded or computed, an output that is also
/// an input or cannot be written (see [`lensbench::io::outputs`]): the
/// inputs are every file a command reads by name (lens and compared lens,
/// scene, backdrop, merit and tolerance files, parts, glass catalogs), the
/// outputs every file it writes.
fn check_paths(command: &Command, catalogs: &[std::path::PathBuf]) -> anyhow::Result<()> {
    let named = |s: &Option<String>| s.as_deref().map(std::path::PathBuf::from);
    let mut inputs: Vec<std::path::PathBuf> = catalogs.to_vec();
    let mut outputs: Vec<std::path::PathBuf> = Vec::new();
    match command {
        Command::Convert(a) => {
            inputs.push(a.lens.clone().into());
            outputs.push(a.out.clone());
        }
        Command::Render(a) => {
            inputs.extend(named(&a.lens));
            inputs.extend(named(&a.compare));
            inputs.push(a.scene.clone().into());
            inputs.extend(a.backdrop.clone());
            outputs.push(a.out.clone());
        }
        Command::Merge(a) => {
            inputs.extend(a.parts.iter().cloned());
            outputs.push(a.out.clone());
        }
        Command::Optimize(a) => {
            inputs.push(a.lens.clone().into());
            inputs.extend(a.merit.clone());
            outputs.push(a.out.clone());
            outputs.extend(a.save_merit.clone());
        }
        Command::Tolerance(a) => {
            if let Some(dir) = &a.keep_copies {
                // Created (with its parents) when missing: then the nearest
                // folder that exists must take it.
                let folder = dir
                    .ancestors()
                    .find(|p| !p.as_os_str().is_empty() && p.exists())
                    .unwrap_or(Path::new("."));
                lensbench::io::outputs::check_output_folder(folder)
                    .with_context(|| format!("--keep-copies {}", dir.display()))?;
            }
            return Ok(());
        }
        Command::App(a) => {
            inputs.extend(named(&a.lens));
            inputs.extend(named(&a.compare));
            inputs.extend(a.backdrop.clone());
            outputs.extend(a.screenshot.clone());
        }
        _ => return Ok(()),
    }
    let inputs: Vec<&Path> = inputs.iter().map(std::path::PathBuf::as_path).collect();
    let outputs: Vec<&Path> = outputs.iter().map(std::path::PathBuf::as_path).collect();
    lensbench::io::outputs::check_outputs(&inputs, &outputs)?;
    Ok(())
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
    let lost = lensbench::io::export_losses(&lens, &args.out);
    if !lost.is_empty() {
        eprintln!(
            "lensbench: warning: {} cannot hold {}: they are not written",
            args.out.display(),
            lost.join(", ")
        );
    }
    println!("wrote {} ({})", args.out.display(), lens.name);
    Ok(())
}

/// Loads a lens named on the command line: a file path, else a shipped id;
/// None is the default lens. Returns a label for messages and the lens.
pub fn resolve_lens(arg: Option<&str>) -> anyhow::Result<(String, Lens)> {
    let name = arg.unwrap_or(DEFAULT_LENS_ID);
    let path = Path::new(name);
    // A folder is never a lens file: a shipped id it shadows is meant.
    if path.is_dir() {
        let shipped = find_shipped(name)
            .with_context(|| format!("{name} is a folder, not a lens file (and not a shipped lens id)"))?;
        eprintln!(
            "lensbench: note: {name} is a folder here; reading the shipped lens {name} (give a file inside it by its path)"
        );
        return Ok((shipped.file_name(), shipped.load()?));
    }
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
