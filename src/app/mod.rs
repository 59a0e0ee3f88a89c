//! The desktop viewer (eframe/egui): the cross-section and prescription
//! table (left), the progressive render (centre) and the ray fans and
//! analyses (right), all drawn from one document. Edits bump the document's
//! revision; the analysis and render workers compute the newest revision
//! off the UI thread, and results of older revisions are never shown over
//! newer ones.

pub mod analysis;
pub mod cross_section;
pub mod document;
pub mod plots;
pub mod render_worker;
pub mod table;
pub mod viewport;

use egui::{Key, KeyboardShortcut, Modifiers, Ui};

use crate::io::image_io::write_frame;
use crate::io::library::{SHIPPED, default_lens};
use crate::optics::Lens;

use analysis::{Analysis, AnalysisWorker, ComputeRequest};
use document::Document;
use plots::Tab;
use render_worker::{RenderRequest, RenderWorker};
use table::TableAction;
use viewport::Viewport;

const UNDO: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::Z);
const REDO: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND.plus(Modifiers::SHIFT), Key::Z);

/// The application.
pub struct LensbenchApp {
    doc: Document,
    analysis_worker: AnalysisWorker,
    render_worker: RenderWorker,
    analysis: Option<Analysis>,
    analysis_error: Option<String>,
    edit_error: Option<String>,
    sent_revision: u64,
    selected: Option<usize>,
    tab: Tab,
    viewport: Viewport,
    /// A lens waiting for the user to agree to drop unsaved changes.
    pending_open: Option<Lens>,
    /// The user asked to quit with unsaved changes.
    confirm_quit: bool,
    /// Quit without asking again.
    allow_close: bool,
    /// The last file message (errors, warnings, saved).
    file_message: Option<String>,
    /// The window title last sent.
    title: String,
}

impl LensbenchApp {
    /// The app on the default lens; workers wake the UI through `ctx`.
    #[must_use]
    pub fn new(ctx: &egui::Context) -> Self {
        Self::with(ctx, default_lens(), document::ViewSettings::default())
    }

    /// The app on `lens` with `view` settings.
    #[must_use]
    pub fn with(ctx: &egui::Context, lens: Lens, view: document::ViewSettings) -> Self {
        let (a, r) = (ctx.clone(), ctx.clone());
        let mut doc = Document::new(lens);
        doc.edit_view(view);
        doc.mark_saved();
        let mut app = Self {
            doc,
            analysis_worker: AnalysisWorker::start(move || a.request_repaint()),
            render_worker: RenderWorker::start(move || r.request_repaint()),
            analysis: None,
            analysis_error: None,
            edit_error: None,
            sent_revision: 0,
            selected: None,
            tab: Tab::Fans,
            viewport: Viewport::new("lensbench-frame.png"),
            pending_open: None,
            confirm_quit: false,
            allow_close: false,
            file_message: None,
            title: String::new(),
        };
        app.send_requests();
        app
    }

    /// The document (for tests).
    #[must_use]
    pub fn document(&self) -> &Document {
        &self.doc
    }

    /// The newest analysis shown (for tests).
    #[must_use]
    pub fn analysis(&self) -> Option<&Analysis> {
        self.analysis.as_ref()
    }

    /// Loads a lens as the document.
    pub fn load_lens(&mut self, lens: Lens) {
        self.doc.load(lens);
        self.selected = None;
        self.edit_error = None;
    }

    fn send_requests(&mut self) {
        let revision = self.doc.revision();
        if revision == self.sent_revision {
            return;
        }
        let state = self.doc.state().clone();
        self.analysis_worker.request(ComputeRequest {
            revision,
            lens: state.lens.clone(),
            view: state.view,
        });
        self.render_worker.request(RenderRequest {
            revision,
            lens: state.lens,
            view: state.view,
        });
        self.sent_revision = revision;
    }

    fn receive(&mut self) {
        if let Some((revision, result)) = self.analysis_worker.latest() {
            // Keep only results at least as new as what is shown.
            if self.analysis.as_ref().is_none_or(|a| a.revision <= revision) {
                match result {
                    Ok(a) => {
                        self.analysis = Some(a);
                        self.analysis_error = None;
                    }
                    Err(e) => self.analysis_error = Some(e),
                }
            }
        }
    }

    fn shortcuts(&mut self, ui: &Ui) {
        // Redo first: its shortcut is undo's plus shift.
        let (redo, undo) = ui.input_mut(|i| (i.consume_shortcut(&REDO), i.consume_shortcut(&UNDO)));
        if redo {
            self.doc.redo();
        } else if undo {
            self.doc.undo();
        }
    }

    /// Opens a lens file, asking first when there are unsaved changes.
    pub fn open_path(&mut self, path: &std::path::Path) {
        match crate::io::load_lens_with_warnings(path) {
            Ok((lens, warnings)) => {
                self.file_message = (!warnings.is_empty()).then(|| warnings.join("\n"));
                if self.doc.dirty() {
                    self.pending_open = Some(lens);
                } else {
                    self.load_lens(lens);
                }
            }
            Err(e) => self.file_message = Some(e.to_string()),
        }
    }

    fn open_dialog(&mut self) {
        if let Some(path) = rfd::FileDialog::new()
            .add_filter("lens", &["ron", "dat", "zmx"])
            .pick_file()
        {
            self.open_path(&path);
        }
    }

    fn save_as_dialog(&mut self) {
        let name = format!("{}.ron", self.doc.state().lens.name.replace(['/', '\\'], "-"));
        if let Some(path) = rfd::FileDialog::new()
            .add_filter("lensbench lens", &["ron"])
            .set_file_name(name)
            .save_file()
        {
            let text = crate::io::ron_lens::write_ron_lens(&self.doc.state().lens);
            match crate::io::image_io::write_atomically(&path, text.as_bytes()) {
                Ok(()) => {
                    self.doc.mark_saved();
                    self.file_message = Some(format!("saved {}", path.display()));
                }
                Err(e) => self.file_message = Some(e.to_string()),
            }
        }
    }

    /// Drag and drop of a lens file onto the window.
    fn dropped_files(&mut self, ui: &Ui) {
        let dropped: Vec<std::path::PathBuf> = ui.input(|i| {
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
    fn confirm_ui(&mut self, ui: &mut Ui) {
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
                if let Some(lens) = self.pending_open.take() {
                    self.load_lens(lens);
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

    fn menu_ui(&mut self, ui: &mut Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("Open…").clicked() {
                    ui.close();
                    self.open_dialog();
                }
                if ui.button("Save As…").clicked() {
                    ui.close();
                    self.save_as_dialog();
                }
            });
            ui.menu_button("Lens", |ui| {
                for shipped in &SHIPPED {
                    if ui.button(shipped.id).clicked() {
                        if let Ok(lens) = shipped.load() {
                            self.load_lens(lens);
                        }
                        ui.close();
                    }
                }
            });
            ui.menu_button("Edit", |ui| {
                if ui
                    .add(egui::Button::new("Undo").shortcut_text(ui.ctx().format_shortcut(&UNDO)))
                    .clicked()
                {
                    self.doc.undo();
                }
                if ui
                    .add(egui::Button::new("Redo").shortcut_text(ui.ctx().format_shortcut(&REDO)))
                    .clicked()
                {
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

    fn export(&mut self) {
        let message = match self.render_worker.frame() {
            Some(f) if f.width > 0 => {
                match write_frame(std::path::Path::new(&self.viewport.export_path), &f.linear, 1.0) {
                    Ok(()) => format!("wrote {} ({} spp)", self.viewport.export_path, f.spp),
                    Err(e) => format!("export failed: {e}"),
                }
            }
            _ => "nothing rendered yet".to_owned(),
        };
        self.viewport.export_message = Some(message);
    }
}

impl eframe::App for LensbenchApp {
    fn ui(&mut self, ui: &mut Ui, _frame: &mut eframe::Frame) {
        self.receive();
        self.shortcuts(ui);
        self.dropped_files(ui);
        self.confirm_ui(ui);
        let title = format!(
            "{}{} — lensbench",
            if self.doc.dirty() { "• " } else { "" },
            self.doc.state().lens.name
        );
        if title != self.title {
            ui.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.title = title;
        }
        egui::Panel::top("menu").show(ui, |ui| self.menu_ui(ui));
        let lens = self.doc.state().lens.clone();
        egui::Panel::left("lens")
            .resizable(true)
            .default_size(520.0)
            .show(ui, |ui| {
                if let Some(clicked) = cross_section::cross_section_ui(ui, &lens, self.analysis.as_ref(), self.selected)
                {
                    self.selected = Some(clicked);
                }
                egui::ScrollArea::vertical().show(ui, |ui| {
                    match table::table_ui(ui, &lens, self.selected, self.edit_error.as_deref()) {
                        TableAction::Edit(next) => match self.doc.edit_lens(next) {
                            Ok(()) => self.edit_error = None,
                            Err(e) => self.edit_error = Some(e.to_string()),
                        },
                        TableAction::Select(i) => self.selected = Some(i),
                        TableAction::None => {}
                    }
                });
            });
        egui::Panel::right("analysis")
            .resizable(true)
            .default_size(460.0)
            .show(ui, |ui| {
                if let Some(e) = &self.analysis_error {
                    ui.colored_label(egui::Color32::from_rgb(230, 90, 70), e);
                }
                if let Some(a) = &self.analysis {
                    ui.label(format!("EFL {:.3} mm   f/{:.2}", a.first.efl_mm, a.first.f_number));
                }
                plots::analysis_ui(ui, &mut self.tab, self.analysis.as_ref());
            });
        egui::CentralPanel::default().show(ui, |ui| {
            let view = self.doc.state().view;
            let frame = self.render_worker.frame().filter(|f| f.revision <= self.doc.revision());
            let (changed, export) = self.viewport.ui(ui, &view, frame.as_deref());
            if let Some(next) = changed {
                self.doc.edit_view(next);
            }
            if export {
                self.export();
            }
        });
        self.send_requests();
    }
}

/// Opens the desktop app on the default lens.
pub fn run() -> eframe::Result {
    run_with(default_lens(), document::ViewSettings::default())
}

/// Opens the desktop app on `lens` with `view` settings.
pub fn run_with(lens: Lens, view: document::ViewSettings) -> eframe::Result {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1440.0, 860.0])
            .with_title("lensbench"),
        ..eframe::NativeOptions::default()
    };
    eframe::run_native(
        "lensbench",
        options,
        Box::new(move |cc| Ok(Box::new(LensbenchApp::with(&cc.egui_ctx, lens, view)))),
    )
}
