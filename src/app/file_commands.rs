//! The app's file commands: open (asking before unsaved changes are
//! dropped), save in place or as, glass catalogs, drag and drop, and the
//! frame and lens exports.

use std::path::{Path, PathBuf};

use egui::Ui;

use super::{LensbenchApp, dialogs};
use crate::io::image_io::write_frame;

impl LensbenchApp {
    /// Opens a lens file, asking first when there are unsaved changes.
    pub fn open_path(&mut self, path: &Path) {
        match crate::io::load_lens_in(path, &self.catalog) {
            Ok((lens, warnings)) => {
                self.file_message = (!warnings.is_empty()).then(|| warnings.join("\n"));
                self.offer_document(lens, Some(path.to_owned()));
            }
            Err(e) => {
                if dialogs::is_gone(path) {
                    self.persisted.forget(path);
                }
                self.file_message = Some(e.to_string());
            }
        }
    }

    /// Makes `lens` (from `path`, or the library) the document, asking
    /// first when there are unsaved changes.
    pub(super) fn offer_document(&mut self, lens: crate::optics::Lens, path: Option<PathBuf>) {
        if self.doc.dirty() {
            self.pending_open = Some((lens, path));
        } else {
            self.load_document(lens, path);
        }
    }

    pub(super) fn open_with_dialog(&mut self) {
        if let Some(path) = dialogs::open_dialog() {
            self.open_path(&path);
        }
    }

    /// Saves to the document's file when it is a `.ron`, else asks where.
    pub fn save(&mut self) {
        match self.path.clone() {
            Some(p) if dialogs::saves_in_place(&p) => self.save_to(&p),
            _ => self.save_as(),
        }
    }

    pub(super) fn save_as(&mut self) {
        if let Some(path) = dialogs::save_dialog(&self.doc.state().lens.name) {
            self.save_to(&path);
        }
    }

    /// Writes the document to `path` (in the format its extension names,
    /// through the one save path the CLI uses too) and makes it the
    /// document's file; on failure the document stays unsaved and says why.
    pub fn save_to(&mut self, path: &Path) {
        match crate::io::save_lens(&self.doc.state().lens, path) {
            Ok(()) => {
                self.doc.mark_saved();
                self.persisted.remember(path);
                self.path = Some(path.to_owned());
                self.file_message = Some(format!("saved {}", path.display()));
                self.save_merit_beside(path);
            }
            Err(e) => self.file_message = Some(format!("not saved: {e}")),
        }
    }

    /// Writes the lens to `path` in the format its extension names (an
    /// export: the document keeps its own file and stays as dirty as it
    /// was).
    pub fn export_lens_to(&mut self, path: &Path) {
        let lens = &self.doc.state().lens;
        self.file_message = Some(match crate::io::save_lens(lens, path) {
            Ok(()) => {
                let lost = crate::io::export_losses(lens, path);
                if lost.is_empty() {
                    format!("exported {}", path.display())
                } else {
                    format!("exported {} (it cannot hold {})", path.display(), lost.join(", "))
                }
            }
            Err(e) => format!("export failed: {e}"),
        });
    }

    /// Adds an AGF catalog to the glass search and to the catalogs opened
    /// files resolve in.
    /// A catalog that cannot be read is not added, and says why.
    pub fn add_glass_catalog(&mut self, path: &Path) {
        if let Err(e) = crate::io::GlassCatalog::with_agf_files(&[path.to_owned()]) {
            self.file_message = Some(format!("glass catalog not added: {e}"));
            return;
        }
        let mut paths = self.persisted.glass_catalogs.clone();
        if !paths.iter().any(|p| p == path) {
            paths.push(path.to_owned());
        }
        self.set_glass_catalogs(paths);
    }

    /// Uses `paths` as the user's catalogs (those that cannot be read now
    /// are left out of the search but stay listed).
    pub(super) fn set_glass_catalogs(&mut self, paths: Vec<PathBuf>) {
        let (catalog, failed) = dialogs::catalog_with(&paths);
        self.file_message = Some(dialogs::skipped_catalogs_message(&failed).unwrap_or_else(|| {
            format!(
                "{} glasses in {} makers' catalogs",
                catalog.glasses().len(),
                catalog.makers().len()
            )
        }));
        self.catalog = catalog;
        self.persisted.glass_catalogs = paths;
    }

    /// Drag and drop of a lens file onto the window.
    pub(super) fn dropped_files(&mut self, ui: &Ui) {
        let dropped: Vec<PathBuf> = ui.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .filter(|p| !p.as_os_str().is_empty())
                .collect()
        });
        if let Some(path) = dropped.first() {
            self.open_path(path);
        }
    }

    /// Asks before dropping unsaved changes (on open and on quit).
    pub(super) fn confirm_ui(&mut self, ui: &mut Ui) {
        if ui.input(|i| i.viewport().close_requested()) && self.doc.dirty() && !self.allow_close {
            ui.send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.confirm_quit = true;
        }
        if self.pending_open.is_none() && !self.confirm_quit {
            return;
        }
        let mut decision = None;
        egui::Modal::new(egui::Id::unique("discard unsaved changes")).show(ui.ctx(), |ui| {
            ui.label("The lens has unsaved changes. Discard them?");
            ui.horizontal(|ui| {
                if ui.button("Discard").clicked() {
                    decision = Some(true);
                }
                if ui.button("Cancel").clicked() {
                    decision = Some(false);
                }
            });
        });
        match decision {
            Some(true) => {
                if let Some((lens, path)) = self.pending_open.take() {
                    self.load_document(lens, path);
                }
                if self.confirm_quit {
                    self.allow_close = true;
                    ui.send_viewport_cmd(egui::ViewportCommand::Close);
                }
                self.confirm_quit = false;
            }
            Some(false) => {
                self.pending_open = None;
                self.confirm_quit = false;
            }
            None => {}
        }
    }

    /// Writes the newest frame to `path` (PNG or EXR by extension).
    pub fn export_to(&mut self, path: &Path) {
        let message = match self.render_worker.export_image(std::time::Duration::from_secs(20)) {
            Ok((image, spp)) => match write_frame(path, &image, 1.0) {
                Ok(()) => format!("wrote {} ({spp} spp)", path.display()),
                Err(e) => format!("export failed: {e}"),
            },
            Err(e) => format!("export failed: {e}"),
        };
        self.viewport.export_message = Some(message);
    }

    pub(super) fn export_with_dialog(&mut self) {
        if let Some(path) = dialogs::export_dialog() {
            self.viewport.export_path = path.display().to_string();
            self.export_to(&path);
        }
    }
}
