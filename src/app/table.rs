//! The prescription table: one row a surface, editable cells. An edit that
//! makes the lens invalid shows the reason and leaves the document alone.

use egui::{DragValue, Grid, RichText, Ui};

use crate::optics::{Lens, Surface};

/// What the table asks of the document.
#[derive(Clone, Debug, PartialEq)]
pub enum TableAction {
    /// Nothing.
    None,
    /// Apply this lens.
    Edit(Lens),
    /// Select a surface.
    Select(usize),
}

/// Draws the table for `lens`; `error` is shown under it.
pub fn table_ui(ui: &mut Ui, lens: &Lens, selected: Option<usize>, error: Option<&str>) -> TableAction {
    let mut action = TableAction::None;
    let mut edited = lens.clone();
    let mut changed = false;
    Grid::new("prescription").striped(true).num_columns(8).show(ui, |ui| {
        for h in [
            "#",
            "radius mm",
            "thickness mm",
            "material",
            "semi-ap. mm",
            "conic",
            "stop",
            "",
        ] {
            ui.label(RichText::new(h).strong());
        }
        ui.end_row();
        let count = edited.surfaces.len();
        for i in 0..count {
            let label = if selected == Some(i) {
                RichText::new(format!("{}", i + 1)).color(egui::Color32::YELLOW)
            } else {
                RichText::new(format!("{}", i + 1))
            };
            if ui.selectable_label(selected == Some(i), label).clicked() {
                action = TableAction::Select(i);
            }
            let s: &mut Surface = &mut edited.surfaces[i];
            let mut radius = if s.radius_mm.is_finite() { s.radius_mm } else { 0.0 };
            if ui
                .add(DragValue::new(&mut radius).speed(0.05).max_decimals(4))
                .on_hover_text(format!("surface {} radius (0 = flat)", i + 1))
                .changed()
            {
                s.radius_mm = if radius == 0.0 { f64::INFINITY } else { radius };
                changed = true;
            }
            changed |= ui
                .add(DragValue::new(&mut s.thickness_mm).speed(0.02).max_decimals(4))
                .on_hover_text(format!("surface {} thickness", i + 1))
                .changed();
            ui.label(s.medium.label());
            changed |= ui
                .add(
                    DragValue::new(&mut s.semi_aperture_mm)
                        .speed(0.02)
                        .range(0.001..=1e4)
                        .max_decimals(3),
                )
                .on_hover_text(format!("surface {} clear semi-aperture", i + 1))
                .changed();
            changed |= ui
                .add(DragValue::new(&mut s.conic).speed(0.01).max_decimals(4))
                .on_hover_text(format!("surface {} conic", i + 1))
                .changed();
            let make_stop = ui
                .radio(s.is_stop, "")
                .on_hover_text(format!("surface {} is the stop", i + 1))
                .clicked()
                && !s.is_stop;
            if make_stop {
                for (k, other) in edited.surfaces.iter_mut().enumerate() {
                    other.is_stop = k == i;
                }
                changed = true;
            }
            ui.end_row();
        }
    });
    if let Some(e) = error {
        ui.colored_label(egui::Color32::from_rgb(230, 90, 70), e);
    }
    if changed {
        action = TableAction::Edit(edited);
    }
    action
}
