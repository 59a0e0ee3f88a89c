//! `lensbench analyze LENS [--json] [--wavelength-um W] [--fields-deg A,B,C] [--focus-m D]`.

use clap::Args;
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
    #[arg(long)]
    pub wavelength_um: Option<f64>,
    /// Field angles for chief rays, degrees, comma separated.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub fields_deg: Option<Vec<f64>>,
    /// Focus distance, object plane to film, in metres (default: the lens
    /// file's, else infinity).
    #[arg(long)]
    pub focus_m: Option<f64>,
    /// Working f-number (default: the lens file's, else wide open).
    #[arg(long)]
    pub f_stop: Option<f64>,
    /// Circle of confusion for the depth of field, mm (default: the film
    /// diagonal / 1500).
    #[arg(long)]
    pub coc_mm: Option<f64>,
}

/// Runs `analyze`.
pub fn run(args: &AnalyzeArgs) -> anyhow::Result<()> {
    let (source, lens) = resolve_lens(args.lens.as_deref())?;
    let options = AnalyzeOptions {
        wavelength_um: args.wavelength_um,
        fields_deg: args.fields_deg.clone(),
        focus_m: args.focus_m,
        f_stop: args.f_stop,
        coc_mm: args.coc_mm,
    };
    let report = analyze(&lens, &options).map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_table(&report);
    }
    Ok(())
}

/// A row whose value may be missing: "—" and the reason instead of a
/// number.
fn print_optional(label: &str, value: Option<f64>, reason: Option<&str>) {
    match value {
        Some(v) => println!("  {label:<46} {v:>14.6} mm"),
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
        ("on-axis RMS spot (paraxial focus)", r.rms_spot_um_on_axis, "um"),
    ];
    for (label, value, unit) in rows {
        println!("  {label:<46} {value:>14.6} {unit}");
    }
    print_optional(
        "longitudinal colour F-C",
        r.longitudinal_color_mm,
        r.longitudinal_color_reason.as_deref(),
    );
    print_optional(
        &format!("lateral colour F-C at {:.2} deg", r.seidel.field_deg),
        r.lateral_color_mm,
        r.lateral_color_reason.as_deref(),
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
    let s = &r.seidel;
    println!();
    println!(
        "  Seidel sums at {:.2} deg (mm): SI {:.6}  SII {:.6}  SIII {:.6}  SIV {:.6}  SV {:.6}",
        s.field_deg, s.spherical, s.coma, s.astigmatism, s.petzval, s.distortion
    );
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
    println!(
        "  angle of view {:.2} x {:.2} deg, {:.2} deg diagonal (real chief rays, infinity focus)",
        a.horizontal_deg, a.vertical_deg, a.diagonal_deg
    );
}
