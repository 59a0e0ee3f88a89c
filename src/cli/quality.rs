//! `lensbench quality LENS [--json] [--wavelength-um W] [--fields-deg A,B,..]
//! [--frequencies-lpmm F1,F2,..] [--focus-m D]`: field curves, wavefront,
//! Strehl ratio and MTF per field.

use clap::Args;
use lensbench::optics::analysis::quality::PupilSampling;
use lensbench::report::quality::{QualityOptions, QualityReport, quality};

use super::resolve_lens;

/// Arguments of `quality`.
#[derive(Debug, Args)]
pub struct QualityArgs {
    /// A lens file or shipped lens id; the default lens when omitted.
    pub lens: Option<String>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Wavelength in micrometres (default: the lens's design wavelength).
    #[arg(long, value_parser = super::numbers::positive, allow_hyphen_values = true)]
    pub wavelength_um: Option<f64>,
    /// Field angles, degrees, comma separated (default: 0, 0.5, 0.7 and 1
    /// of the half field).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub fields_deg: Option<Vec<f64>>,
    /// MTF frequencies, lp/mm, comma separated.
    #[arg(long, value_delimiter = ',')]
    pub frequencies_lpmm: Option<Vec<f64>>,
    /// Object plane to film, m (default: object at infinity, image plane at
    /// the paraxial focus).
    #[arg(long, value_parser = super::numbers::focus_distance_m, allow_hyphen_values = true)]
    pub focus_m: Option<f64>,
    /// Working f-number (default: the lens file's, else wide open).
    #[arg(long, value_parser = super::numbers::positive, allow_hyphen_values = true)]
    pub f_stop: Option<f64>,
    /// Pupil grid points across the diameter (16 to 1024; 256 is the
    /// library's fine sampling).
    #[arg(long, default_value_t = 256, value_parser = clap::value_parser!(u16).range(16..=1024))]
    pub pupil_grid: u16,
}

/// Runs `quality`.
pub fn run(args: &QualityArgs) -> anyhow::Result<()> {
    let (source, lens) = resolve_lens(args.lens.as_deref())?;
    if let Some(f) = args
        .frequencies_lpmm
        .as_ref()
        .and_then(|v| v.iter().find(|f| !(f.is_finite() && **f >= 0.0)))
    {
        anyhow::bail!("--frequencies-lpmm: {f} is not a frequency (finite, >= 0)");
    }
    let grid = usize::from(args.pupil_grid);
    let options = QualityOptions {
        wavelength_um: args.wavelength_um,
        fields_deg: args.fields_deg.clone(),
        frequencies_lpmm: args.frequencies_lpmm.clone(),
        focus_distance_m: args.focus_m,
        f_stop: args.f_stop,
        sampling: PupilSampling {
            grid,
            rim_points: (8 * grid).max(256),
            mtf_nodes: 96,
        },
    };
    let report = quality(&lens, &options).map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_table(&report);
    }
    Ok(())
}

/// A value to `digits` decimals, or "—" where it is absent.
pub(super) fn cell(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "—".to_owned(), |v| format!("{v:.digits$}"))
}

fn print_table(r: &QualityReport) {
    println!(
        "{}  (wavelength {} um, image plane: {}, pupil grid {})",
        r.name, r.wavelength_um, r.image_plane, r.pupil_grid
    );
    println!();
    println!(
        "  {:>9} {:>12} {:>12} {:>11} {:>11} {:>8} {:>9}",
        "field deg", "T focus mm", "S focus mm", "RMS waves", "PV waves", "Strehl", "diff.lim"
    );
    for f in &r.fields {
        let limited = f.diffraction_limited.map_or("—", |d| if d { "yes" } else { "no" });
        println!(
            "  {:>9.3} {:>12} {:>12} {:>11} {:>11} {:>8} {:>9}",
            f.field_deg,
            cell(f.tangential_focus_mm, 5),
            cell(f.sagittal_focus_mm, 5),
            cell(f.wavefront_rms_waves, 4),
            cell(f.wavefront_pv_waves, 4),
            cell(f.strehl, 4),
            limited
        );
        for reason in [&f.focus_reason, &f.wavefront_reason, &f.strehl_reason, &f.mtf_reason]
            .into_iter()
            .flatten()
        {
            println!("  {:>9}   — {reason}", "");
        }
    }
    println!();
    for f in &r.fields {
        let Some(m) = &f.mtf else { continue };
        println!(
            "  MTF at {:.3} deg (cut-off T {:.1}, S {:.1} lp/mm)",
            f.field_deg, m.cutoff_tangential_lpmm, m.cutoff_sagittal_lpmm
        );
        println!("    {:>8} {:>8} {:>8} {:>8}", "lp/mm", "T", "S", "limit T");
        for (i, freq) in m.frequencies_lpmm.iter().enumerate() {
            println!(
                "    {:>8.1} {:>8.4} {:>8.4} {:>8.4}",
                freq, m.tangential[i], m.sagittal[i], m.diffraction_limit_tangential[i]
            );
        }
    }
    println!();
    match (r.longitudinal_color_mm, &r.longitudinal_color_reason) {
        (Some(v), _) => println!("  longitudinal colour F-C {v:.6} mm"),
        (None, reason) => println!("  longitudinal colour F-C — ({})", reason.as_deref().unwrap_or("")),
    }
}
