//! `lensbench lens-model LENS [--model table|table-cubic|thick] [--json]`:
//! what each approximation of the lens costs against the exact trace
//! (see `render::camera::accuracy`).

use clap::Args;
use lensbench::render::camera::accuracy::{ModelAccuracy, model_accuracy};
use lensbench::render::camera::{CameraSettings, LensModel};
use serde::Serialize;

use super::resolve_lens;

/// Arguments of `lens-model`.
#[derive(Debug, Args)]
pub struct LensModelArgs {
    /// A lens file or shipped lens id; the default lens when omitted.
    pub lens: Option<String>,
    /// The model to compare with the exact trace: `table` (trilinear ray
    /// table), `table-cubic` (Catmull-Rom across the pupil) or `thick`
    /// (the thick lens); every one when omitted.
    #[arg(long, value_parser = clap::value_parser!(LensModel))]
    pub model: Option<LensModel>,
    /// Focus distance, object plane to film, metres (default: the lens
    /// file's, else 2 m or just beyond the nearest focus, as `render`).
    #[arg(long, value_parser = super::numbers::focus_distance_m, allow_hyphen_values = true)]
    pub focus_m: Option<f64>,
    /// Working f-number (default: the lens file's, else wide open).
    #[arg(long, value_parser = super::numbers::positive, allow_hyphen_values = true)]
    pub f_stop: Option<f64>,
    /// Print JSON: one object for --model, else {lens, models: [...]}.
    #[arg(long)]
    pub json: bool,
}

/// One model's row, as printed.
#[derive(Serialize)]
struct Row {
    model: &'static str,
    samples: usize,
    rays_compared: usize,
    rms_error_mm: Option<f64>,
    max_error_mm: Option<f64>,
    rms_error_px_1920: Option<f64>,
    max_error_px_1920: Option<f64>,
    misclassified_fraction: f64,
    rays_per_s: f64,
    exact_rays_per_s: f64,
    build_ms: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    note: Option<String>,
}

impl From<ModelAccuracy> for Row {
    fn from(a: ModelAccuracy) -> Self {
        Self {
            model: a.model.name(),
            samples: a.samples,
            rays_compared: a.rays_compared,
            rms_error_mm: a.rms_error_mm,
            max_error_mm: a.max_error_mm,
            rms_error_px_1920: a.rms_error_px_1920,
            max_error_px_1920: a.max_error_px_1920,
            misclassified_fraction: a.misclassified_fraction,
            rays_per_s: a.rays_per_s,
            exact_rays_per_s: a.exact_rays_per_s,
            build_ms: a.build_ms,
            note: a.note,
        }
    }
}

/// Runs `lens-model`.
pub fn run(args: &LensModelArgs) -> anyhow::Result<()> {
    let (source, lens) = resolve_lens(args.lens.as_deref())?;
    let settings = CameraSettings {
        focus_distance_m: args
            .focus_m
            .or(lensbench::render::shot::ShotSettings::for_lens(&lens).focus_distance_m),
        f_stop: args.f_stop,
        ..CameraSettings::default()
    };
    let models: Vec<LensModel> = match args.model {
        Some(LensModel::Exact) => {
            anyhow::bail!("--model exact is the reference itself; name table, table-cubic or thick")
        }
        Some(m) => vec![m],
        None => LensModel::ALL.into_iter().filter(|m| *m != LensModel::Exact).collect(),
    };
    let mut rows = Vec::new();
    for model in models {
        let accuracy = model_accuracy(&lens, &settings, model).map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
        rows.push(Row::from(accuracy));
    }
    if args.json {
        let text = if args.model.is_some() {
            serde_json::to_string_pretty(&rows[0])?
        } else {
            serde_json::to_string_pretty(&serde_json::json!({ "lens": lens.name, "models": rows }))?
        };
        println!("{text}");
        return Ok(());
    }
    println!("{}: lens models against the exact trace", lens.name);
    println!(
        "  {:<12} {:>12} {:>12} {:>10} {:>10} {:>12} {:>12} {:>12} {:>9}",
        "model", "rms mm", "max mm", "rms px", "max px", "misclass.", "rays/s", "exact/s", "build ms"
    );
    let opt = super::quality::cell;
    for r in &rows {
        println!(
            "  {:<12} {:>12} {:>12} {:>10} {:>10} {:>12.5} {:>12.3e} {:>12.3e} {:>9.3}",
            r.model,
            opt(r.rms_error_mm, 5),
            opt(r.max_error_mm, 5),
            opt(r.rms_error_px_1920, 3),
            opt(r.max_error_px_1920, 3),
            r.misclassified_fraction,
            r.rays_per_s,
            r.exact_rays_per_s,
            r.build_ms
        );
        if let Some(note) = &r.note {
            println!("  {:<12} ({note})", "");
        }
    }
    println!("  errors on the focused object plane over the rays both pass; px of a 1920-wide render; one thread");
    Ok(())
}
