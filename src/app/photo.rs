//! The photographer's line under the viewport: depth of field at the
//! current focus and aperture, the hyperfocal distance, the angle of
//! view and its focus breathing, from the analysis (optics::dof); "—" with the reason where a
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

/// The line's text, and the reasons for any value shown as —.
#[must_use]
pub fn photo_text(analysis: &Analysis) -> (String, Option<String>) {
    let mut reasons = Vec::new();
    let at_focus = match &analysis.breathing {
        Ok(b) if b.change_percent == 0.0 => String::new(),
        Ok(b) => format!(
            ", {:.1}° at this focus (breathing {:+.1}%)",
            b.diagonal_at_focus_deg, b.change_percent
        ),
        Err(e) => {
            reasons.push(e.clone());
            ", at this focus —".to_owned()
        }
    };
    let angles = match &analysis.angle_of_view {
        Ok(aov) => format!(
            "angle of view {:.1}° × {:.1}° ({:.1}° diagonal at ∞{at_focus})",
            aov.horizontal_deg, aov.vertical_deg, aov.diagonal_deg
        ),
        Err(e) => {
            reasons.push(e.clone());
            format!("angle of view —{at_focus}")
        }
    };
    let (text, reason) = match &analysis.depth_of_field {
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
    };
    reasons.extend(reason);
    (text, (!reasons.is_empty()).then(|| reasons.join("; ")))
}

/// Smallest and largest circle of confusion the field takes, mm.
const COC_RANGE_MM: std::ops::RangeInclusive<f64> = 0.001..=1.0;

/// Draws the line (nothing until the first analysis) and the circle of
/// confusion field; returns the view's new circle of confusion (None:
/// the film's default) when the user changed it.
pub fn photo_ui(ui: &mut Ui, analysis: Option<&Analysis>, coc_mm: Option<f64>) -> Option<Option<f64>> {
    let a = analysis?;
    let mut changed = None;
    ui.horizontal_wrapped(|ui| {
        let (text, reason) = photo_text(a);
        let label = ui.label(text);
        if let Some(reason) = reason {
            label.on_hover_text(reason);
        }
        ui.label("CoC");
        let mut value = coc_mm.unwrap_or(a.coc_mm);
        let drag = ui
            .add(
                egui::DragValue::new(&mut value)
                    .range(COC_RANGE_MM)
                    .speed(0.0005)
                    .max_decimals(4)
                    .suffix(" mm"),
            )
            .on_hover_text("circle of confusion for the depth of field and the ghost ranking");
        if drag.changed() {
            changed = Some(Some(value));
        }
        if coc_mm.is_some()
            && ui
                .button("film default")
                .on_hover_text("the film's diagonal / 1500")
                .clicked()
        {
            changed = Some(None);
        }
    });
    changed
}
