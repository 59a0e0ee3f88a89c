//! The photographer's line under the viewport: depth of field at the
//! current focus and aperture, the hyperfocal distance and the angle of
//! view, from the analysis (optics::dof); "—" with the reason where a
//! value cannot be given.

use egui::Ui;

use super::analysis::Analysis;

/// A distance for the line: metres with sensible digits.
fn metres(m: f64) -> String {
    if m < 1.0 {
        format!("{:.0} mm", m * 1e3)
    } else if m < 10.0 {
        format!("{m:.2} m")
    } else {
        format!("{m:.1} m")
    }
}

/// The line's text, and the reason when the depth of field is missing.
#[must_use]
pub fn photo_text(analysis: &Analysis) -> (String, Option<String>) {
    let aov = &analysis.angle_of_view;
    let angles = format!(
        "angle of view {:.1}° × {:.1}° ({:.1}° diagonal)",
        aov.horizontal_deg, aov.vertical_deg, aov.diagonal_deg
    );
    match &analysis.depth_of_field {
        Ok(dof) => {
            let far = dof.far_m.map_or_else(|| "∞".to_owned(), metres);
            (
                format!(
                    "in focus {} – {far} (CoC {:.3} mm)   hyperfocal {}   {angles}",
                    metres(dof.near_m),
                    dof.coc_mm,
                    metres(dof.hyperfocal_m)
                ),
                None,
            )
        }
        Err(e) => (format!("in focus —   hyperfocal —   {angles}"), Some(e.clone())),
    }
}

/// Draws the line (nothing until the first analysis).
pub fn photo_ui(ui: &mut Ui, analysis: Option<&Analysis>) {
    let Some(a) = analysis else { return };
    let (text, reason) = photo_text(a);
    let label = ui.label(text);
    if let Some(reason) = reason {
        label.on_hover_text(reason);
    }
}
