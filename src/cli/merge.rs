//! `lensbench merge PART... --out FRAME`: combines the parts render nodes
//! wrote with `render --samples A..B` into the frame (PNG or EXR), as one
//! render of all their samples would have made it.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use lensbench::io::image_io::{FrameFormat, write_frame};
use lensbench::io::part::{merge_parts, read_part};
use lensbench::render::film::Exposure;

/// Arguments of `merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The part files (.exr from `render --samples`).
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// Output file: .png (tone-mapped) or .exr (linear).
    #[arg(long)]
    pub out: PathBuf,
    /// Exposure in stops (default: automatic, as `render`).
    #[arg(long, value_parser = super::numbers::exposure_ev, allow_hyphen_values = true)]
    pub exposure_ev: Option<f64>,
}

/// Runs `merge`.
pub fn run(args: &MergeArgs) -> anyhow::Result<()> {
    FrameFormat::from_path(&args.out)?;
    let mut parts = Vec::with_capacity(args.parts.len());
    for path in &args.parts {
        let (image, info) = read_part(path)?;
        parts.push((path.clone(), image, info));
    }
    let merged = merge_parts(&parts)?;
    let exposure = match args.exposure_ev {
        Some(ev) => Exposure::Manual { ev },
        None => Exposure::Auto,
    };
    write_frame(&args.out, &merged.image, exposure.scale(&merged.image))
        .with_context(|| "the frame was not written")?;
    let ranges: Vec<String> = merged.ranges.iter().map(|(a, b)| format!("{a}..{b}")).collect();
    eprintln!(
        "{}: {} parts, samples {} ({} spp), {}x{}, {} in {}",
        args.out.display(),
        parts.len(),
        ranges.join(", "),
        merged.samples,
        merged.shot.width,
        merged.shot.height,
        merged.shot.lens,
        merged.shot.scene
    );
    Ok(())
}
