//! `lensbench analyze LENS [--json] [--wavelength-um W] [--fields-deg A,B,C] [--focus-m D]`.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use lensbench::io::load_lens;
use lensbench::report::{AnalyzeOptions, Report, analyze};

/// Arguments of `analyze`.
#[derive(Debug, Default, Args)]
pub struct AnalyzeArgs {
    /// A lens file (.ron or .dat); the default lens when omitted.
    pub lens: Option<PathBuf>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Wavelength in micrometres (default: the lens's design wavelength).
    #[arg(long)]
    pub wavelength_um: Option<f64>,
    /// Field angles for chief rays, degrees, comma separated.
    #[arg(long, value_delimiter = ',')]
    pub fields_deg: Option<Vec<f64>>,
    /// Focus distance, object plane to film, in metres.
    #[arg(long)]
    pub focus_m: Option<f64>,
}

/// Runs `analyze`.
pub fn run(args: &AnalyzeArgs) -> anyhow::Result<()> {
    let Some(path) = &args.lens else {
        anyhow::bail!("no lens given");
    };
    let lens = load_lens(path)?;
    let options = AnalyzeOptions {
        wavelength_um: args.wavelength_um,
        fields_deg: args.fields_deg.clone(),
        focus_m: args.focus_m,
    };
    let report = analyze(&lens, &options).with_context(|| format!("{}: analysis failed", path.display()))?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_table(&report);
    }
    Ok(())
}

fn print_table(r: &Report) {
    println!("{} at {} um", r.name, r.wavelength_um);
    println!("  EFL {:.6} mm   BFL {:.6} mm   FFL {:.6} mm   f/{:.4}", r.efl_mm, r.bfl_mm, r.ffl_mm, r.f_number);
}
