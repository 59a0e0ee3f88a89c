//! The menu bar: File (open, recent, save, export, glass catalogs), Lens
//! (the shipped library) and Edit (undo, redo), with their shortcuts.

use std::collections::HashMap;
use std::sync::OnceLock;

use egui::Ui;

use super::{EXPORT, LensbenchApp, OPEN, REDO, SAVE, SAVE_AS, UNDO, files};
use crate::io::library::SHIPPED;

fn item(ui: &mut Ui, text: &str, shortcut: Option<&egui::KeyboardShortcut>) -> bool {
    let mut button = egui::Button::new(text);
    if let Some(s) = shortcut {
        button = button.shortcut_text(ui.ctx().format_shortcut(s));
    }
    let clicked = ui.add(button).clicked();
    if clicked {
        ui.close();
    }
    clicked
}

/// The name of a shipped lens, parsed once (the menu is drawn each frame).
fn shipped_name(id: &str) -> String {
    static NAMES: OnceLock<HashMap<&'static str, String>> = OnceLock::new();
    NAMES
        .get_or_init(|| {
            SHIPPED
                .iter()
                .map(|s| (s.id, s.load().map_or_else(|e| format!("(invalid: {e})"), |l| l.name)))
                .collect()
        })
        .get(id)
        .cloned()
        .unwrap_or_default()
}

impl LensbenchApp {
    pub(super) fn menu_ui(&mut self, ui: &mut Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| self.file_menu(ui));
            ui.menu_button("Lens", |ui| {
                for shipped in &SHIPPED {
                    let clicked = ui
                        .add(egui::Button::new(shipped.id).shortcut_text(shipped_name(shipped.id)))
                        .clicked();
                    if clicked {
                        ui.close();
                        match shipped.load() {
                            Ok(lens) => self.offer_document(lens, None),
                            Err(e) => self.file_message = Some(e.to_string()),
                        }
                    }
                }
                ui.separator();
                self.compare_menu(ui);
            });
            ui.menu_button("Edit", |ui| {
                if item(ui, "Undo", Some(&UNDO)) {
                    self.doc.undo();
                }
                if item(ui, "Redo", Some(&REDO)) {
                    self.doc.redo();
                }
            });
            let dirty = if self.doc.dirty() { " •" } else { "" };
            ui.label(format!("{}{dirty}", self.doc.state().lens.name));
            if let Some(m) = &self.file_message {
                ui.weak(m.clone());
            }
        });
    }

    /// A/B: pick lens B, swap, stop.
    fn compare_menu(&mut self, ui: &mut Ui) {
        ui.menu_button("Compare with (B)", |ui| {
            for shipped in &SHIPPED {
                let clicked = ui
                    .add(egui::Button::new(format!("B: {}", shipped.id)).shortcut_text(shipped_name(shipped.id)))
                    .clicked();
                if clicked {
                    ui.close();
                    match shipped.load() {
                        Ok(lens) => self.compare_with(lens, shipped.id.to_owned()),
                        Err(e) => self.file_message = Some(e.to_string()),
                    }
                }
            }
            if item(ui, "B from a file…", None)
                && let Some(path) = files::open_dialog()
            {
                match crate::io::load_lens_in(&path, &self.catalog) {
                    Ok((lens, warnings)) => {
                        self.file_message = (!warnings.is_empty()).then(|| warnings.join("\n"));
                        self.compare_with(lens, path.display().to_string());
                    }
                    Err(e) => self.file_message = Some(e.to_string()),
                }
            }
        });
        if self.compare.is_some() {
            if item(ui, "Swap A and B", None) {
                self.swap_compared();
            }
            if item(ui, "Stop comparing", None) {
                self.stop_comparing();
            }
        }
    }

    fn file_menu(&mut self, ui: &mut Ui) {
        if item(ui, "Open…", Some(&OPEN)) {
            self.open_with_dialog();
        }
        ui.menu_button("Open Recent", |ui| {
            if self.persisted.recent.is_empty() {
                ui.weak("no recent files");
            }
            for path in self.persisted.recent.clone() {
                let name = path
                    .file_name()
                    .map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
                if ui.button(name).on_hover_text(path.display().to_string()).clicked() {
                    ui.close();
                    self.open_path(&path);
                }
            }
        });
        if item(ui, "Save", Some(&SAVE)) {
            self.save();
        }
        if item(ui, "Save As…", Some(&SAVE_AS)) {
            self.save_as();
        }
        if item(ui, "Export Lens As… (.zmx, .dat)", None)
            && let Some(path) = files::export_lens_dialog(&self.doc.state().lens.name)
        {
            self.export_lens_to(&path);
        }
        ui.separator();
        if item(ui, "Export Frame…", Some(&EXPORT)) {
            self.export_with_dialog();
        }
        ui.separator();
        ui.menu_button("Glass Catalogs", |ui| {
            if item(ui, "Add AGF Catalog…", None)
                && let Some(path) = files::catalog_dialog()
            {
                self.add_glass_catalog(&path);
            }
            for path in self.persisted.glass_catalogs.clone() {
                ui.horizontal(|ui| {
                    ui.label(path.display().to_string());
                    if ui.small_button("remove").clicked() {
                        let rest = self
                            .persisted
                            .glass_catalogs
                            .iter()
                            .filter(|p| **p != path)
                            .cloned()
                            .collect();
                        self.set_glass_catalogs(rest);
                    }
                });
            }
        });
    }
}
