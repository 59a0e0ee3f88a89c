//! `lensbench analyze LENS [--json] [--wavelength-um W] [--fields-deg A,B,C] [--focus-m D]
//! [--ghosts [--ghost-field-deg F] [--coated none|all|S,S..] [--ghost-rays N]]`.

use anyhow::bail;
use clap::Args;
use lensbench::report::ghost::{Coated, DEFAULT_GHOST_RAYS, GhostReport, GhostRequest};
use lensbench::report::{AnalyzeOptions, Report, analyze};

use super::resolve_lens;

/// Arguments of `analyze`.
#[derive(Debug, Default, Args)]
pub struct AnalyzeArgs {
    /// A lens file (.ron or .dat) or a shipped lens id (see `lensbench
    /// lenses`); the default lens when omitted.
    pub lens: Option<String>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Wavelength in micrometres (default: the lens's design wavelength).
    #[arg(long, value_parser = super::numbers::positive, allow_hyphen_values = true)]
    pub wavelength_um: Option<f64>,
    /// Field angles for chief rays, degrees, comma separated.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub fields_deg: Option<Vec<f64>>,
    /// Focus distance, object plane to film, in metres (default: the lens
    /// file's, else infinity).
    #[arg(long, value_parser = super::numbers::focus_distance_m, allow_hyphen_values = true)]
    pub focus_m: Option<f64>,
    /// Working f-number (default: the lens file's, else wide open).
    #[arg(long, value_parser = super::numbers::positive, allow_hyphen_values = true)]
    pub f_stop: Option<f64>,
    /// Circle of confusion for the depth of field, mm (default: the film
    /// diagonal / 1500).
    #[arg(long)]
    pub coc_mm: Option<f64>,
    /// Rank every two-bounce ghost for a bright point source (paraxial and
    /// real rays).
    #[arg(long)]
    pub ghosts: bool,
    /// Field of the point source for --ghosts, degrees.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub ghost_field_deg: f64,
    /// Surfaces with a quarter-wave MgF2 coating for --ghosts: none, all
    /// (every glass-air face) or surface numbers (1-based), comma separated.
    #[arg(long, default_value = "none")]
    pub coated: String,
    /// Real rays across the entrance beam for --ghosts.
    #[arg(long, default_value_t = DEFAULT_GHOST_RAYS)]
    pub ghost_rays: usize,
    /// Ghosts printed in the table (the JSON has them all).
    #[arg(long, default_value_t = 10)]
    pub ghost_rows: usize,
    /// A second lens analysed with the same options: the table puts the
    /// two side by side, the JSON is {"a": .., "b": ..}.
    #[arg(long)]
    pub compare: Option<String>,
}

/// Runs `analyze`.
pub fn run(args: &AnalyzeArgs) -> anyhow::Result<()> {
    let (source, lens) = resolve_lens(args.lens.as_deref())?;
    let options = AnalyzeOptions {
        wavelength_um: args.wavelength_um,
        fields_deg: args.fields_deg.clone(),
        focus_distance_m: args.focus_m,
        f_stop: args.f_stop,
        coc_mm: args.coc_mm,
        ghosts: ghost_request(args, lens.surfaces.len())?,
    };
    let report = analyze(&lens, &options).map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
    if let Some(other) = &args.compare {
        let (source_b, lens_b) = resolve_lens(Some(other))?;
        let options_b = AnalyzeOptions {
            ghosts: ghost_request(args, lens_b.surfaces.len())?,
            ..options
        };
        let report_b = analyze(&lens_b, &options_b).map_err(|e| anyhow::anyhow!("{source_b}: {e}"))?;
        if args.json {
            let both = serde_json::json!({ "a": report, "b": report_b });
            println!("{}", serde_json::to_string_pretty(&both)?);
        } else {
            super::compare::print_reports(&report, &report_b);
        }
        return Ok(());
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_table(&report);
        if let Some(g) = &report.ghosts {
            print_ghosts(g, args.ghost_rows);
        }
    }
    Ok(())
}

/// The ghost request from the flags, with `--coated` checked against the
/// lens's `surfaces`.
fn ghost_request(args: &AnalyzeArgs, surfaces: usize) -> anyhow::Result<Option<GhostRequest>> {
    if !args.ghosts {
        return Ok(None);
    }
    if !(2..=4096).contains(&args.ghost_rays) {
        bail!("--ghost-rays {}: give 2 to 4096 rays across the beam", args.ghost_rays);
    }
    if !args.ghost_field_deg.is_finite() || args.ghost_field_deg.abs() >= 90.0 {
        bail!(
            "--ghost-field-deg {}: the source must be less than 90 degrees off the axis",
            args.ghost_field_deg
        );
    }
    Ok(Some(GhostRequest {
        field_deg: args.ghost_field_deg,
        coated: parse_coated(&args.coated, surfaces)?,
        rays_across: args.ghost_rays,
    }))
}

/// `none`, `all` or a list of 1-based surface numbers.
fn parse_coated(text: &str, surfaces: usize) -> anyhow::Result<Coated> {
    match text.trim() {
        "none" | "" => return Ok(Coated::None),
        "all" => return Ok(Coated::AllAirFaces),
        _ => {}
    }
    let mut list = Vec::new();
    for part in text.split(',') {
        let Ok(k) = part.trim().parse::<usize>() else {
            bail!(
                "--coated: '{}' is not a surface number (give none, all, or numbers like 1,2,5)",
                part.trim()
            );
        };
        if k == 0 || k > surfaces {
            bail!("--coated: surface {k} does not exist (the lens has surfaces 1 to {surfaces})");
        }
        list.push(k);
    }
    Ok(Coated::Surfaces(list))
}

fn print_ghosts(g: &GhostReport, rows: usize) {
    println!();
    let coated = if g.coated_surfaces.is_empty() {
        "no surface coated".to_owned()
    } else {
        format!("MgF2 on surfaces {:?}", g.coated_surfaces)
    };
    println!(
        "  ghosts of a point source at {} deg ({coated}; irradiance relative to the image spread over a {:.4} mm circle)",
        g.field_deg, g.coc_mm
    );
    if let Some(reason) = &g.reason {
        println!("  —: {reason}");
        return;
    }
    println!(
        "  {:>9} {:>14} {:>12} {:>12} {:>11} {:>12} {:>11} {:>12}",
        "surfaces", "focus mm", "parax. r mm", "R1 R2", "energy", "RMS r mm", "centre mm", "irradiance"
    );
    let dash = || "—".to_owned();
    for r in g.ghosts.iter().take(rows) {
        let focus = r
            .paraxial_focus_from_film_mm
            .map_or_else(|| "infinity".to_owned(), |f| format!("{f:+.3}"));
        println!(
            "  {:>9} {:>14} {:>12.4} {:>12.3e} {:>11} {:>12} {:>11} {:>12}",
            format!("{}-{}", r.surfaces[0], r.surfaces[1]),
            focus,
            r.paraxial_spot_radius_mm,
            r.reflectance_product,
            r.energy_fraction.map_or_else(dash, |e| format!("{e:.3e}")),
            r.rms_radius_mm.map_or_else(dash, |e| format!("{e:.4}")),
            r.centroid_y_mm.map_or_else(dash, |e| format!("{e:+.3}")),
            r.irradiance_ratio.map_or_else(dash, |e| format!("{e:.3e}")),
        );
    }
    let hidden = g.ghosts.len().saturating_sub(rows);
    if hidden > 0 {
        println!("  ... {hidden} weaker ghosts (all of them in --json)");
    }
    println!(
        "  focus: paraxial ghost focus from the film (+ behind it); energy: share of the image's power; — : too few real rays follow the path"
    );
}

/// A row whose value may be missing: "—" and the reason instead of a
/// number.
fn print_optional(label: &str, value: Option<f64>, reason: Option<&str>, unit: &str) {
    match value {
        Some(v) => println!("  {label:<46} {v:>14.6} {unit}"),
        None => println!("  {label:<46} {:>14} ({})", "—", reason.unwrap_or("not computed")),
    }
}

fn print_table(r: &Report) {
    println!("{}  (wavelength {} um)", r.name, r.wavelength_um);
    println!();
    let rows = [
        ("EFL", r.efl_mm, "mm"),
        ("BFL (last vertex to F')", r.bfl_mm, "mm"),
        ("FFL (first vertex to F)", r.ffl_mm, "mm"),
        (
            "front principal plane (from first vertex)",
            r.front_principal_plane_mm,
            "mm",
        ),
        (
            "rear principal plane (from last vertex)",
            r.rear_principal_plane_mm,
            "mm",
        ),
        (
            "entrance pupil position (from first vertex)",
            r.entrance_pupil_position_mm,
            "mm",
        ),
        ("entrance pupil diameter", r.entrance_pupil_diameter_mm, "mm"),
        ("exit pupil position (from last vertex)", r.exit_pupil_position_mm, "mm"),
        ("exit pupil diameter", r.exit_pupil_diameter_mm, "mm"),
        ("f-number (infinity)", r.f_number, ""),
        ("lens length", r.lens_length_mm, "mm"),
        ("total track", r.total_track_mm, "mm"),
        ("Petzval sum", r.petzval_sum_per_mm, "1/mm"),
        ("half field (film diagonal)", r.half_field_deg, "deg"),
    ];
    for (label, value, unit) in rows {
        println!("  {label:<46} {value:>14.6} {unit}");
    }
    print_optional(
        "on-axis RMS spot (paraxial focus)",
        r.rms_spot_um_on_axis,
        r.spot_reason.as_deref(),
        "um",
    );
    print_optional(
        "longitudinal colour F-C",
        r.longitudinal_color_mm,
        r.longitudinal_color_reason.as_deref(),
        "mm",
    );
    print_optional(
        &format!("lateral colour F-C at {:.2} deg", r.half_field_deg),
        r.lateral_color_mm,
        r.lateral_color_reason.as_deref(),
        "mm",
    );
    println!();
    println!(
        "  {:>10} {:>16} {:>16} {:>16}",
        "field deg", "height mm", "dist. % f.tan", "dist. % f.theta"
    );
    for c in &r.chief_rays {
        println!(
            "  {:>10.4} {:>16.6} {:>16.5} {:>16.5}",
            c.field_deg, c.image_height_mm, c.distortion_percent, c.ftheta_distortion_percent
        );
    }
    println!();
    match (&r.seidel, &r.seidel_reason) {
        (Some(s), _) => println!(
            "  Seidel sums at {:.2} deg (mm): SI {:.6}  SII {:.6}  SIII {:.6}  SIV {:.6}  SV {:.6}",
            s.field_deg, s.spherical, s.coma, s.astigmatism, s.petzval, s.distortion
        ),
        (None, reason) => println!("  Seidel sums: — ({})", reason.as_deref().unwrap_or("not computed")),
    }
    println!();
    println!("  {:>12} {:>12} {:>14}", "height mm", "rel. illum.", "unvignetted");
    for p in &r.relative_illumination {
        let v = p
            .unvignetted_fraction
            .map_or_else(|| "—".to_owned(), |v| format!("{v:.4}"));
        let rel = p.relative.map_or_else(|| "—".to_owned(), |r| format!("{r:.4}"));
        println!("  {:>12.3} {:>12} {:>14}", p.image_height_mm, rel, v);
    }
    let f = &r.focus;
    let at = f.distance_m.map_or_else(|| "infinity".to_owned(), |d| format!("{d} m"));
    println!(
        "  focus at {at}: film {:.6} mm behind the last vertex (paraxial {:.6}), magnification {:.5}, working f/{:.4}",
        f.film_distance_mm, f.paraxial_film_distance_mm, f.magnification, f.working_f_number
    );
    match (&r.depth_of_field, &r.depth_of_field_reason) {
        (Some(d), _) => {
            let far = d.far_m.map_or_else(|| "infinity".to_owned(), |m| format!("{m:.4} m"));
            println!(
                "  depth of field {:.4} m to {far} (CoC {:.4} mm), hyperfocal {:.4} m (object plane to film)",
                d.near_m, d.coc_mm, d.hyperfocal_m
            );
        }
        (None, reason) => println!("  depth of field —: {}", reason.as_deref().unwrap_or("not computed")),
    }
    let a = &r.angle_of_view;
    match (a.horizontal_deg, a.vertical_deg, a.diagonal_deg) {
        (Some(h), Some(v), Some(d)) => {
            println!("  angle of view {h:.2} x {v:.2} deg, {d:.2} deg diagonal (real chief rays, infinity focus)");
        }
        _ => println!("  angle of view —: {}", a.reason.as_deref().unwrap_or("not computed")),
    }
    match (a.diagonal_at_focus_deg, a.breathing_percent) {
        (Some(d), Some(b)) => println!("  at this focus {d:.2} deg diagonal (focus breathing {b:+.2} %)"),
        _ => println!(
            "  focus breathing —: {}",
            a.breathing_reason.as_deref().unwrap_or("not computed")
        ),
    }
}
