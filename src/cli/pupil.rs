//! `lensbench pupil LENS [--json] [--verify] [--f-stop F]`: the exit-pupil
//! bounds per film radius, how many sampled rays survive, and with
//! `--verify` how much of the passing light they cover (brute force).

use std::time::Instant;

use clap::Args;
use lensbench::optics::analysis::Analyzer;
use lensbench::optics::aperture::{stop_down, working_lens};
use lensbench::optics::focus::focus_with;
use lensbench::optics::pupil::ExitPupil;
use lensbench::optics::pupil_check::{coverage_at, survival_at};
use lensbench::optics::trace::Apertures;
use serde::Serialize;

use super::resolve_lens;

/// Samples per axis for the survival estimate.
const SURVIVAL_GRID: usize = 32;
/// Grid per axis for the brute-force coverage.
const COVERAGE_GRID: usize = 256;
/// Recomputes timed; the median is reported.
const TIMING_RUNS: usize = 7;

/// Arguments of `pupil`.
#[derive(Debug, Args)]
pub struct PupilArgs {
    /// A lens file or shipped lens id; the default lens when omitted.
    pub lens: Option<String>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Check coverage against a brute-force trace.
    #[arg(long)]
    pub verify: bool,
    /// Working f-number (default: the lens file's, else wide open).
    #[arg(long, value_parser = super::numbers::positive, allow_hyphen_values = true)]
    pub f_stop: Option<f64>,
    /// Check N film azimuths per radius (0, 360/N, ... degrees), each a
    /// row with its `azimuth_deg`: a blade polygon fixed in the lens is
    /// not symmetric about every film direction (default: +x only).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=360))]
    pub azimuths: Option<u32>,
}

#[derive(Serialize)]
struct Segment {
    film_radius_mm: f64,
    /// Film azimuth, degrees from +x (with `--azimuths`).
    #[serde(skip_serializing_if = "Option::is_none")]
    azimuth_deg: Option<f64>,
    area_mm2: f64,
    survival: Option<f64>,
    /// With `--verify`: the covered share, null where no ray passes.
    #[serde(skip_serializing_if = "Option::is_none")]
    coverage: Option<Option<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    coverage_reason: Option<&'static str>,
}

#[derive(Serialize)]
struct PupilReport {
    recompute_ms: f64,
    /// Clearance traces one recompute takes.
    clearance_evaluations: usize,
    /// A blade stop's table: the polygon rotations against the radial
    /// axis its rows are at, degrees (null for a round stop).
    blade_rotations_deg: Option<Vec<f64>>,
    sampling_plane_z_mm: f64,
    film_z_mm: f64,
    segments: Vec<Segment>,
}

/// Runs `pupil`.
pub fn run(args: &PupilArgs) -> anyhow::Result<()> {
    let (source, lens) = resolve_lens(args.lens.as_deref())?;
    let lens = match args.f_stop {
        Some(n) => stop_down(&lens, n),
        None => working_lens(&lens),
    }
    .map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
    let an = Analyzer::new(&lens, lens.design_wavelength_um).map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
    let focus = focus_with(&an, lens.focus_distance_m).map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
    let corner = lens.film.half_diagonal_mm();
    // Bounds as the camera computes them (the stop's circle and, for
    // blades, the polygon's table); the checks trace the real stop.
    let build = || {
        ExitPupil::for_film(
            &an.system,
            an.first.exit_pupil_position_mm,
            focus.film_distance_mm,
            corner,
            Apertures::All,
        )
    };
    let mut times: Vec<f64> = (0..TIMING_RUNS)
        .map(|_| {
            let start = Instant::now();
            std::hint::black_box(build());
            start.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    let pupil = build();
    let azimuths = args.azimuths.unwrap_or(1);
    let mut segments = Vec::new();
    for &r in &pupil.film_radii_mm {
        for k in 0..azimuths {
            let phi = std::f64::consts::TAU * f64::from(k) / f64::from(azimuths);
            let film = glam::DVec2::new(phi.cos(), phi.sin()) * r;
            let region = pupil.region_for(film);
            let coverage = args
                .verify
                .then(|| coverage_at(&an.system, &pupil, film, COVERAGE_GRID));
            segments.push(Segment {
                film_radius_mm: r,
                azimuth_deg: args.azimuths.map(|_| phi.to_degrees()),
                area_mm2: region.as_ref().map_or(0.0, |g| g.area_mm2),
                survival: survival_at(&an.system, &pupil, film, SURVIVAL_GRID),
                coverage_reason: matches!(coverage, Some(None)).then_some("no ray passes the lens here"),
                coverage,
            });
        }
    }
    let report = PupilReport {
        recompute_ms: times[TIMING_RUNS / 2],
        clearance_evaluations: pupil.clearance_evaluations,
        blade_rotations_deg: pupil
            .blades
            .as_ref()
            .map(|b| b.betas_rad.iter().map(|x| x.to_degrees()).collect()),
        sampling_plane_z_mm: pupil.plane_z_mm,
        film_z_mm: pupil.film_z_mm,
        segments,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_table(&lens.name, &report, args.verify);
    }
    Ok(())
}

fn print_table(name: &str, r: &PupilReport, verify: bool) {
    println!(
        "{name}: exit-pupil bounds recomputed in {:.3} ms (median of {TIMING_RUNS})",
        r.recompute_ms
    );
    println!(
        "  sampling plane z = {:.4} mm, film z = {:.4} mm (lens frame); {} clearance traces",
        r.sampling_plane_z_mm, r.film_z_mm, r.clearance_evaluations
    );
    if let Some(rows) = &r.blade_rotations_deg {
        let list: Vec<String> = rows.iter().map(|b| format!("{b:.2}")).collect();
        println!(
            "  blade table: {} rows at polygon rotations {} deg",
            rows.len(),
            list.join(", ")
        );
    }
    println!(
        "  {:>14} {:>8} {:>12} {:>10} {:>10}",
        "film r mm",
        "az deg",
        "area mm2",
        "survival",
        if verify { "coverage" } else { "" }
    );
    for s in &r.segments {
        let survival = s
            .survival
            .map_or_else(|| "no light".to_owned(), |v| format!("{:.4}", v));
        let coverage = match s.coverage {
            Some(Some(v)) => format!("{v:.5}"),
            Some(None) => "—".to_owned(),
            None => String::new(),
        };
        let azimuth = s.azimuth_deg.map_or_else(String::new, |a| format!("{a:.1}"));
        println!(
            "  {:>14.4} {:>8} {:>12.4} {:>10} {:>10}",
            s.film_radius_mm, azimuth, s.area_mm2, survival, coverage
        );
    }
    let lit: Vec<f64> = r.segments.iter().filter_map(|s| s.survival).collect();
    if let Some(worst) = lit.iter().copied().reduce(f64::min) {
        println!("  worst survival {worst:.4}");
    }
    if let Some(worst) = r.segments.iter().filter_map(|s| s.coverage.flatten()).reduce(f64::min) {
        println!("  worst coverage {worst:.5}");
    }
}
