//! The Ghosts tab: the strongest two-bounce ghosts for a bright point
//! source at 0.7 of the field, bare or with every glass-air face coated,
//! computed by `optics::ghost` in the analysis worker; the selected
//! ghost's rays are drawn in the cross-section.

use egui::{Color32, RichText, Ui};
use glam::DVec2;

use crate::optics::analysis::Analyzer;
use crate::optics::ghost::{Ghost, GhostOptions, coatings_where, ghost_analysis, ghost_ray_paths, is_air_face};

use super::analysis::Analysis;

/// Ghosts kept per finish (the tab's rows).
const SHOWN: usize = 12;
/// Real rays across the beam (the CLI's default is finer).
const RAYS_ACROSS: usize = 32;
/// Meridional rays drawn per ghost.
const DRAWN_RAYS: usize = 9;

/// The colour of ghost rays in the cross-section.
pub const GHOST_COLOUR: Color32 = Color32::from_rgb(230, 70, 200);

/// One ghost and its rays for the drawing, lens frame (z, y) mm.
#[derive(Clone, Debug, PartialEq)]
pub struct ShownGhost {
    /// The ghost.
    pub ghost: Ghost,
    /// Meridional rays that reach the film along its path.
    pub paths: Vec<Vec<DVec2>>,
}

/// The tab's data: the strongest ghosts bare and coated, or why none.
#[derive(Clone, Debug, PartialEq)]
pub struct ViewerGhosts {
    /// Field of the point source, degrees.
    pub field_deg: f64,
    /// Circle of confusion the ranking uses, mm.
    pub coc_mm: f64,
    /// Every surface bare.
    pub bare: Result<Vec<ShownGhost>, String>,
    /// Every glass-air face with a quarter-wave MgF2 layer.
    pub coated: Result<Vec<ShownGhost>, String>,
}

/// The tab's choices.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GhostView {
    /// Show the coated lens.
    pub coated: bool,
    /// The ghost drawn in the cross-section, as its (later, earlier)
    /// surfaces (0-based): it stays selected across edits while it is
    /// among the strongest.
    pub selected: Option<(usize, usize)>,
}

/// Computes the tab's data for the source at `field_rad`, the object
/// `object_distance_mm` in front (None: infinity), the film at
/// `film_z_mm`.
#[must_use]
pub fn compute(
    an: &Analyzer,
    field_rad: f64,
    object_distance_mm: Option<f64>,
    film_z_mm: f64,
    coc_mm: f64,
) -> ViewerGhosts {
    let run = |coated: bool| {
        let coatings = coatings_where(an, |k| coated && is_air_face(an, k));
        let options = GhostOptions {
            field_rad,
            object_distance_mm,
            film_z_mm,
            coatings,
            rays_across: RAYS_ACROSS,
            coc_mm,
        };
        ghost_analysis(an, &options)
            .map(|a| {
                a.ghosts
                    .into_iter()
                    .take(SHOWN)
                    .map(|ghost| ShownGhost {
                        paths: ghost_ray_paths(an, &options, ghost.later_surface, ghost.earlier_surface, DRAWN_RAYS)
                            .iter()
                            .map(|p| p.iter().map(|q| DVec2::new(q.z, q.y)).collect())
                            .collect(),
                        ghost,
                    })
                    .collect()
            })
            .map_err(|e| e.to_string())
    };
    ViewerGhosts {
        field_deg: field_rad.to_degrees(),
        coc_mm,
        bare: run(false),
        coated: run(true),
    }
}

fn shown<'a>(a: &'a Analysis, view: &GhostView) -> Option<&'a Result<Vec<ShownGhost>, String>> {
    let g = a.ghosts.as_deref()?;
    Some(if view.coated { &g.coated } else { &g.bare })
}

/// The selected ghost's rays for the cross-section.
#[must_use]
pub fn selected_paths<'a>(a: &'a Analysis, view: &GhostView) -> Option<&'a [Vec<DVec2>]> {
    let list = shown(a, view)?.as_ref().ok()?;
    let pair = view.selected?;
    Some(list.iter().find(|s| pair_of(&s.ghost) == pair)?.paths.as_slice())
}

/// A ghost's name in the tab: "ghost LATER-EARLIER", 1-based surfaces
/// (what [`parse_ghost_name`] reads back, without the word).
fn ghost_name(g: &Ghost) -> String {
    format!("ghost {}-{}", g.later_surface + 1, g.earlier_surface + 1)
}

/// Parses a ghost's name as the tab shows it, `LATER-EARLIER` (1-based
/// surface numbers, e.g. "8-3"), into its (later, earlier) 0-based pair,
/// for a lens of `surface_count` surfaces.
///
/// # Errors
/// Why the text names no two-bounce ghost of this lens.
pub fn parse_ghost_name(text: &str, surface_count: usize) -> Result<(usize, usize), String> {
    let number = |t: &str| {
        t.trim()
            .parse::<usize>()
            .map_err(|_| format!("\"{text}\": expected LATER-EARLIER surface numbers, e.g. 8-3"))
    };
    let (later, earlier) = text
        .split_once('-')
        .ok_or_else(|| format!("\"{text}\": expected LATER-EARLIER surface numbers, e.g. 8-3"))?;
    let (later, earlier) = (number(later)?, number(earlier)?);
    if earlier == 0 || later > surface_count {
        return Err(format!("\"{text}\": the lens has surfaces 1 to {surface_count}"));
    }
    if later <= earlier {
        return Err(format!(
            "\"{text}\": the light reflects at the later surface first, so LATER is the larger number"
        ));
    }
    Ok((later - 1, earlier - 1))
}

fn pair_of(g: &Ghost) -> (usize, usize) {
    (g.later_surface, g.earlier_surface)
}

fn dash(ui: &mut Ui, why: &str) {
    ui.label("—").on_hover_text(why);
}

/// Draws the tab.
pub fn ghosts_ui(ui: &mut Ui, a: &Analysis, view: &mut GhostView) {
    let Some(g) = a.ghosts.as_deref() else {
        ui.weak("tracing ghost paths…");
        return;
    };
    ui.horizontal(|ui| {
        ui.label(format!("bright point source at {:.1}°", g.field_deg));
        ui.radio_value(&mut view.coated, false, "bare glass");
        ui.radio_value(&mut view.coated, true, "MgF₂ on every air face");
    });
    ui.weak(format!(
        "strongest first: mean irradiance on the film relative to the source's image spread over the {:.3} mm circle of confusion; click a row to draw its rays",
        g.coc_mm
    ));
    let list = match if view.coated { &g.coated } else { &g.bare } {
        Ok(list) => list,
        Err(why) => {
            ui.label(format!("no ghosts: {why}"));
            return;
        }
    };
    egui::Grid::new("ghosts").striped(true).show(ui, |ui| {
        for h in ["reflected at", "focus from film", "energy", "RMS radius", "irradiance"] {
            ui.label(RichText::new(h).strong());
        }
        ui.end_row();
        for s in list {
            ghost_row(ui, s, view);
            ui.end_row();
        }
    });
    if let Some(s) = list.iter().find(|s| Some(pair_of(&s.ghost)) == view.selected) {
        ui.colored_label(
            GHOST_COLOUR,
            format!(
                "{} drawn in the cross-section ({} of {DRAWN_RAYS} meridional rays reach the film)",
                ghost_name(&s.ghost),
                s.paths.len()
            ),
        );
    }
}

fn ghost_row(ui: &mut Ui, s: &ShownGhost, view: &mut GhostView) {
    let g = &s.ghost;
    let name = ghost_name(g);
    let picked = view.selected == Some(pair_of(g));
    if ui
        .selectable_label(picked, name)
        .on_hover_text("reflected at the later surface, then at the earlier one")
        .clicked()
    {
        view.selected = if picked { None } else { Some(pair_of(g)) };
    }
    match g.paraxial.focus_from_film_mm {
        Some(f) => ui.label(format!("{f:+.2} mm")),
        None => ui.label("∞").on_hover_text("the ghost leaves the lens collimated"),
    };
    match &g.real {
        Ok(r) => {
            ui.label(format!("{:.2e}", r.energy_fraction));
            ui.label(format!("{:.3} mm", r.rms_radius_mm));
            ui.label(format!("{:.2e}", r.irradiance_ratio));
        }
        Err(why) => {
            dash(ui, why);
            dash(ui, why);
            ui.label(format!("{:.2e}", g.paraxial.irradiance_ratio))
                .on_hover_text(format!("paraxial estimate: {why}"));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ghost_is_named_later_then_earlier_surface() {
        assert_eq!(parse_ghost_name("8-3", 10), Ok((7, 2)));
        assert_eq!(parse_ghost_name(" 10 - 1 ", 10), Ok((9, 0)));
        for (text, says) in [
            ("3-8", "LATER is the larger"),
            ("11-3", "surfaces 1 to 10"),
            ("3-0", "surfaces 1 to 10"),
            ("8", "LATER-EARLIER"),
            ("a-b", "LATER-EARLIER"),
        ] {
            let e = parse_ghost_name(text, 10).unwrap_err();
            assert!(e.contains(says), "{text}: {e}");
        }
    }
}
