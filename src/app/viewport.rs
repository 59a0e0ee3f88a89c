//! The render viewport: the progressive render and its controls.

use egui::{ColorImage, TextureHandle, TextureOptions, Ui};

use super::document::{SceneChoice, ViewSettings};
use super::render_worker::Frame;

/// Viewport state kept between frames.
#[derive(Default)]
pub struct Viewport {
    texture: Option<TextureHandle>,
    shown: Option<(u64, u32)>,
    /// Where Export writes.
    pub export_path: String,
    /// The last export's result.
    pub export_message: Option<String>,
}

impl Viewport {
    /// A viewport exporting to `export_path`.
    #[must_use]
    pub fn new(export_path: impl Into<String>) -> Self {
        Self {
            export_path: export_path.into(),
            ..Self::default()
        }
    }

    /// Draws the controls and the image; returns changed settings and
    /// whether Export was pressed.
    pub fn ui(&mut self, ui: &mut Ui, view: &ViewSettings, frame: Option<&Frame>) -> (Option<ViewSettings>, bool) {
        let mut next = *view;
        let mut export = false;
        ui.horizontal_wrapped(|ui| {
            let focus = ui.label("focus (m)");
            ui.add(
                egui::DragValue::new(&mut next.focus_m)
                    .range(0.05..=10_000.0)
                    .speed(0.01)
                    .max_decimals(3),
            )
            .labelled_by(focus.id);
            let mut stopped = next.f_stop.is_some();
            ui.checkbox(&mut stopped, "stop down");
            if stopped {
                let mut n = next.f_stop.unwrap_or(4.0);
                let label = ui.label("f/");
                ui.add(
                    egui::DragValue::new(&mut n)
                        .range(0.5..=64.0)
                        .speed(0.05)
                        .max_decimals(2),
                )
                .labelled_by(label.id);
                next.f_stop = Some(n);
            } else {
                next.f_stop = None;
            }
            ui.checkbox(&mut next.dispersion, "dispersion");
            let mut auto = next.exposure_ev.is_none();
            ui.checkbox(&mut auto, "auto exposure");
            if auto {
                next.exposure_ev = None;
            } else {
                let mut ev = next.exposure_ev.unwrap_or(0.0);
                let label = ui.label("EV");
                ui.add(
                    egui::DragValue::new(&mut ev)
                        .range(-12.0..=12.0)
                        .speed(0.05)
                        .max_decimals(2),
                )
                .labelled_by(label.id);
                next.exposure_ev = Some(ev);
            }
            egui::ComboBox::from_label("scene")
                .selected_text(match next.scene {
                    SceneChoice::Default => "default",
                    SceneChoice::FlatField => "flat field",
                })
                .show_ui(ui, |ui| {
                    ui.selectable_value(&mut next.scene, SceneChoice::Default, "default");
                    ui.selectable_value(&mut next.scene, SceneChoice::FlatField, "flat field");
                });
        });
        match frame {
            Some(f) if f.error.is_some() => {
                ui.colored_label(
                    egui::Color32::from_rgb(230, 90, 70),
                    f.error.clone().unwrap_or_default(),
                );
            }
            Some(f) if f.width > 0 => {
                if self.shown != Some((f.revision, f.spp)) {
                    let image = ColorImage::from_rgba_unmultiplied([f.width, f.height], &f.rgba);
                    match &mut self.texture {
                        Some(t) => t.set(image, TextureOptions::LINEAR),
                        None => self.texture = Some(ui.ctx().load_texture("render", image, TextureOptions::LINEAR)),
                    }
                    self.shown = Some((f.revision, f.spp));
                }
                if let Some(t) = &self.texture {
                    let w = ui.available_width();
                    let size = egui::vec2(w, w * f.height as f32 / f.width as f32);
                    ui.image((t.id(), size));
                }
                ui.label(format!("{} spp   {:.2} M samples/s", f.spp, f.samples_per_second / 1e6));
            }
            _ => {
                ui.label("rendering…");
            }
        }
        ui.horizontal(|ui| {
            let label = ui.label("export to");
            ui.text_edit_singleline(&mut self.export_path).labelled_by(label.id);
            export = ui.button("Export frame").clicked();
        });
        if let Some(m) = &self.export_message {
            ui.label(m);
        }
        ((next != *view).then_some(next), export)
    }
}
