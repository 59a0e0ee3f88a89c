//! `lensbench render --lens A --compare B`: two lenses through one scene.
//!
//! Both render the same scene (framed for A), at the same focus distance,
//! f-number and film format, with the same sample sequence, and are
//! exposed alike (manual, or auto from A's frame), so a slower or
//! vignetting lens shows darker. Each frames the scene by its own focal
//! length unless `--match-fov` crops the wider one's film to the narrower
//! one's diagonal angle of view.

use anyhow::Context;
use lensbench::io::image_io::write_frame;
use lensbench::io::shot::{TextureCache, scene_of};
use lensbench::optics::analysis::Analyzer;
use lensbench::optics::dof::{angle_of_view, crop_to_angle};
use lensbench::optics::{FilmSize, Lens};
use lensbench::render::limits;
use lensbench::render::sampling::strata_side;

use super::render::{Job, RenderArgs, progress_bar, render_on};
use super::resolve_lens;

/// Renders A (`lens`, from `source`) and the `--compare` lens side by side.
pub fn render(args: &RenderArgs, source: &str, lens: &Lens) -> anyhow::Result<()> {
    let other = args.compare.as_deref().unwrap_or_default();
    let (source_b, mut lens_b) = resolve_lens(Some(other))?;
    // One film format for both: A's.
    lens_b.film = lens.film;
    let mut shot_a = args.shot(lens.clone())?;
    limits::check_side("width of the two halves", 2 * shot_a.settings.width_px)?;
    let (film_a, film_b) = if args.match_fov {
        matched_films(lens, &lens_b)?
    } else {
        (lens.film, lens.film)
    };
    // B: the same shot but the lens (and its film, when cropped); A's focus
    // distance even where B's lens file names another.
    shot_a.settings.film = Some(film_a);
    let mut shot_b = shot_a.clone();
    shot_b.lens = lens_b.clone();
    shot_b.settings.film = Some(film_b);
    let camera_a = shot_a.camera().map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
    let camera_b = shot_b.camera().map_err(|e| anyhow::anyhow!("{source_b}: {e}"))?;
    let scene = scene_of(&shot_a, &camera_a, &mut TextureCache::default())?;
    let render = shot_a.render_settings(&camera_a, strata_side(args.spp));
    limits::check(
        2 * render.width,
        render.height,
        args.spp,
        lensbench::io::memory::available_bytes(),
    )?;
    let mut halves = Vec::new();
    for (camera, name) in [(&camera_a, source), (&camera_b, source_b.as_str())] {
        let bar = progress_bar(args.spp);
        let job = Job {
            camera,
            scene: &scene,
            settings: render,
            spp: args.spp,
            bar: bar.as_ref(),
        };
        let done = render_on(args.device, &job);
        if let Some(bar) = bar {
            bar.finish_and_clear();
        }
        eprintln!(
            "{name}: {}x{} at {} spp in {:.2} s on {}",
            render.width, render.height, args.spp, done.timings.total_s, done.device
        );
        halves.push(done.image);
    }
    let exposure = shot_a.settings.exposure.scale(&halves[0]);
    let both = halves[0]
        .beside(&halves[1])
        .context("the two halves came out at different heights")?;
    write_frame(&args.out, &both, exposure).with_context(|| "the frame was not written")?;
    eprintln!(
        "{}: {} (left) and {} (right), {}x{}, exposed alike{}",
        args.out.display(),
        lens.name,
        lens_b.name,
        both.width,
        both.height,
        if args.match_fov {
            ", the wider cropped to the narrower's angle of view"
        } else {
            ""
        }
    );
    Ok(())
}

/// The films of A and B with the wider lens's cropped to the narrower's
/// diagonal angle of view (infinity focus, real chief rays).
fn matched_films(a: &Lens, b: &Lens) -> anyhow::Result<(FilmSize, FilmSize)> {
    let diagonal = |lens: &Lens| -> anyhow::Result<f64> {
        let an = Analyzer::new(lens, lens.design_wavelength_um).map_err(|e| anyhow::anyhow!("{}: {e}", lens.name))?;
        angle_of_view(&an, lens.film.width_mm, lens.film.height_mm)
            .map(|a| a.diagonal_deg)
            .map_err(|e| anyhow::anyhow!("{}: the angle of view: {e}", lens.name))
    };
    let (da, db) = (diagonal(a)?, diagonal(b)?);
    let crop = |from: f64, to: f64| {
        crop_to_angle(a.film, from, to)
            .with_context(|| format!("--match-fov: no crop from {from:.2} to {to:.2} degrees"))
    };
    if da > db {
        Ok((crop(da, db)?, a.film))
    } else {
        Ok((a.film, crop(db, da)?))
    }
}

/// `analyze A --compare B`: the two reports' main numbers in two columns.
pub fn print_reports(a: &lensbench::report::Report, b: &lensbench::report::Report) {
    use lensbench::report::Report;
    let dash = || "—".to_owned();
    let num = |v: Option<f64>| v.map_or_else(dash, |v| format!("{v:.4}"));
    let corner = |r: &Report| r.relative_illumination.last().and_then(|p| p.relative);
    let full_field = |r: &Report| r.chief_rays.last().map(|c| c.distortion_percent);
    let near = |r: &Report| r.depth_of_field.as_ref().map(|d| d.near_m);
    let far = |r: &Report| {
        r.depth_of_field
            .as_ref()
            .map(|d| d.far_m.map_or_else(|| "infinity".to_owned(), |f| format!("{f:.4}")))
            .unwrap_or_else(dash)
    };
    let rows: Vec<(&str, String, String)> = vec![
        ("EFL mm", num(Some(a.efl_mm)), num(Some(b.efl_mm))),
        ("f-number (infinity)", num(Some(a.f_number)), num(Some(b.f_number))),
        (
            "entrance pupil diameter mm",
            num(Some(a.entrance_pupil_diameter_mm)),
            num(Some(b.entrance_pupil_diameter_mm)),
        ),
        ("BFL mm", num(Some(a.bfl_mm)), num(Some(b.bfl_mm))),
        (
            "total track mm",
            num(Some(a.total_track_mm)),
            num(Some(b.total_track_mm)),
        ),
        (
            "half field deg",
            num(Some(a.half_field_deg)),
            num(Some(b.half_field_deg)),
        ),
        (
            "angle of view, diagonal deg",
            num(a.angle_of_view.diagonal_deg),
            num(b.angle_of_view.diagonal_deg),
        ),
        (
            "focus breathing %",
            num(a.angle_of_view.breathing_percent),
            num(b.angle_of_view.breathing_percent),
        ),
        ("distortion at the full field %", num(full_field(a)), num(full_field(b))),
        ("relative illumination, corner", num(corner(a)), num(corner(b))),
        (
            "on-axis RMS spot um",
            num(a.rms_spot_um_on_axis),
            num(b.rms_spot_um_on_axis),
        ),
        (
            "longitudinal colour F-C mm",
            num(a.longitudinal_color_mm),
            num(b.longitudinal_color_mm),
        ),
        (
            "lateral colour F-C mm",
            num(a.lateral_color_mm),
            num(b.lateral_color_mm),
        ),
        (
            "working f-number at the focus",
            num(Some(a.focus.working_f_number)),
            num(Some(b.focus.working_f_number)),
        ),
        (
            "magnification",
            num(Some(a.focus.magnification)),
            num(Some(b.focus.magnification)),
        ),
        ("depth of field, near m", num(near(a)), num(near(b))),
        ("depth of field, far m", far(a), far(b)),
    ];
    let width = 22;
    println!(
        "  {:<34} {:>width$} {:>width$}",
        "",
        short(&a.name, width),
        short(&b.name, width)
    );
    for (label, va, vb) in rows {
        println!("  {label:<34} {va:>width$} {vb:>width$}");
    }
    let at = a
        .focus
        .distance_m
        .map_or_else(|| "infinity".to_owned(), |d| format!("{d} m"));
    let wavelengths = if a.wavelength_um == b.wavelength_um {
        format!("wavelength {} um", a.wavelength_um)
    } else {
        format!(
            "wavelengths {} and {} um (each lens's design wavelength)",
            a.wavelength_um, b.wavelength_um
        )
    };
    println!("  (both focused at {at}, {wavelengths}; — : not computed, see --json)");
}

/// `name` cut to `width` characters.
fn short(name: &str, width: usize) -> String {
    if name.chars().count() <= width {
        name.to_owned()
    } else {
        let cut: String = name.chars().take(width - 1).collect();
        format!("{cut}…")
    }
}
