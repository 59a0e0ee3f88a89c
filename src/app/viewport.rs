//! The render viewport: the progressive render and its controls (focus,
//! with click-to-focus on the image; f-stop; exposure; dispersion; scene;
//! film format and resolution; export).

use egui::{ColorImage, TextureHandle, TextureOptions, Ui};
use glam::DVec2;

use super::document::{SceneChoice, SplitView, ViewSettings};
use super::peaking::PeakingLine;
use super::render_worker::ViewportFrame;
use crate::optics::FilmSize;

/// Film formats offered in the film menu: (label, width mm, height mm).
pub const FILM_FORMATS: [(&str, f64, f64); 5] = [
    ("full frame 36×24", 36.0, 24.0),
    ("APS-C 23.6×15.6", 23.6, 15.6),
    ("Micro 4/3 17.3×13", 17.3, 13.0),
    ("6×6 56×56", 56.0, 56.0),
    ("1\" 13.2×8.8", 13.2, 8.8),
];

/// What the viewport asks of the app this frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ViewportAction {
    /// New view settings.
    pub view: Option<ViewSettings>,
    /// A new film format (a lens edit).
    pub film: Option<FilmSize>,
    /// Export the frame to the path field.
    pub export: bool,
    /// Export through a save dialog.
    pub export_dialog: bool,
    /// Pick a backdrop photo through an open dialog.
    pub pick_backdrop: bool,
    /// The image's size in physical pixels (HiDPI aware), which a GPU
    /// render matches.
    pub size_px: Option<[usize; 2]>,
}

/// Viewport state kept between frames.
#[derive(Default)]
pub struct Viewport {
    texture: Option<TextureHandle>,
    shown: Option<(u64, u32)>,
    /// eframe's wgpu state, to draw GPU frames from their texture.
    render_state: Option<eframe::egui_wgpu::RenderState>,
    /// The GPU texture registered with egui: (frame texture id, egui id).
    native: Option<(u64, egui::TextureId)>,
    /// Where Export writes.
    pub export_path: String,
    /// The last export's result.
    pub export_message: Option<String>,
    /// The focus-peaking overlay.
    pub peaking: super::peaking::FocusPeaking,
    /// The depth of field the overlay marks (the latest analysis's).
    pub depth_of_field: Option<crate::optics::dof::DepthOfField>,
    /// The split the image shows (the view's), for the divider.
    split: Option<(crate::render::camera::LensModel, SplitView)>,
    /// Where the divider is being dragged to, a fraction of the width.
    dragging: Option<f64>,
    /// A divider dropped this frame: the view's new split.
    dropped: Option<f64>,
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

    /// A viewport that draws GPU frames from eframe's device.
    #[must_use]
    pub fn with_gpu(mut self, render_state: eframe::egui_wgpu::RenderState) -> Self {
        self.render_state = Some(render_state);
        self
    }

    /// Draws the controls and the image.
    pub fn ui(
        &mut self,
        ui: &mut Ui,
        view: &ViewSettings,
        film: FilmSize,
        frame: Option<&ViewportFrame>,
    ) -> ViewportAction {
        self.ui_beside(ui, view, film, frame, None)
    }

    /// [`Self::ui`] with a second lens's image beside this one (A/B):
    /// `beside` is B's viewport, its newest frame and its name. Each half
    /// gets half the width (and a GPU render half the pixels).
    pub fn ui_beside(
        &mut self,
        ui: &mut Ui,
        view: &ViewSettings,
        film: FilmSize,
        frame: Option<&ViewportFrame>,
        beside: Option<(&mut Viewport, Option<&ViewportFrame>, &str)>,
    ) -> ViewportAction {
        let mut action = ViewportAction::default();
        let mut next = view.clone();
        ui.horizontal_wrapped(|ui| camera_controls(ui, &mut next));
        ui.horizontal_wrapped(|ui| model_controls(ui, &mut next));
        self.split = view.split.map(|s| (view.lens_model, s));
        ui.horizontal_wrapped(|ui| {
            action.pick_backdrop = scene_controls(ui, &mut next);
            action.film = film_controls(ui, film);
            ui.checkbox(&mut self.peaking.on, "focus peaking")
                .on_hover_text("mark what lies within the depth of field");
            // The GPU renders at the viewport's own pixel size.
            if self.render_state.is_none() || frame.is_some_and(|f| f.texture.is_none()) {
                let label = ui.label("CPU width px");
                ui.add(egui::DragValue::new(&mut next.render_width).range(32..=4096).speed(4.0))
                    .labelled_by(label.id);
            }
        });
        let halves = if beside.is_some() { 2.0 } else { 1.0 };
        if self.render_state.is_some() {
            let w = ui.available_width() * ui.ctx().pixels_per_point() / halves;
            // Never more than the GPU (and egui) can hold as one texture.
            let max_side = ui.ctx().input(|i| i.max_texture_side);
            action.size_px = Some(viewport_px(w, film.height_mm / film.width_mm, max_side));
        }
        let focus = match beside {
            None => self.frame_ui(ui, frame),
            Some((b, b_frame, b_name)) => {
                if view.exposure_ev.is_none() {
                    ui.weak("auto exposure exposes each half for itself: set an EV to compare brightness");
                }
                let mut focus = None;
                ui.columns(2, |columns| {
                    columns[0].strong("A");
                    focus = self.frame_ui(&mut columns[0], frame);
                    columns[1].strong(format!("B: {b_name}"));
                    focus = focus.or(b.frame_ui(&mut columns[1], b_frame));
                });
                focus
            }
        };
        if let Some(focus_distance_m) = focus {
            next.focus_distance_m = focus_distance_m;
        }
        if let (Some(d), Some(split)) = (self.dropped.take(), next.split.as_mut()) {
            split.divider = d;
        }
        ui.horizontal(|ui| {
            let label = ui.label("export to");
            ui.text_edit_singleline(&mut self.export_path).labelled_by(label.id);
            action.export = ui.button("Export frame").clicked();
            action.export_dialog = ui.button("Export…").clicked();
        });
        if let Some(m) = &self.export_message {
            ui.label(m);
        }
        action.view = (next != *view).then_some(next);
        action
    }

    /// One frame with its notices and status line; a click on the image
    /// returns the focus distance there.
    fn frame_ui(&mut self, ui: &mut Ui, frame: Option<&ViewportFrame>) -> Option<f64> {
        match frame {
            Some(f) if f.error.is_some() => {
                ui.colored_label(
                    egui::Color32::from_rgb(230, 90, 70),
                    f.error.clone().unwrap_or_default(),
                );
                None
            }
            Some(f) if f.width > 0 => {
                if let Some(notice) = &f.notice {
                    ui.colored_label(egui::Color32::from_rgb(230, 170, 60), notice);
                }
                let focus = self.image_ui(ui, f);
                ui.label(format!(
                    "{}   {}×{}   {} spp   {:.2} M samples/s",
                    f.device,
                    f.width,
                    f.height,
                    f.spp,
                    f.samples_per_second / 1e6
                ));
                focus
            }
            _ => {
                ui.label("rendering…");
                None
            }
        }
    }

    /// The image; a click focuses on the scene point under the cursor
    /// (returned as the new focus distance), hovering shows that distance.
    fn image_ui(&mut self, ui: &mut Ui, f: &ViewportFrame) -> Option<f64> {
        let id = match &f.texture {
            Some(texture) => self.native_texture(texture)?,
            None => self.cpu_texture(ui, f)?,
        };
        let w = ui.available_width();
        let size = egui::vec2(w, w * f.height as f32 / f.width as f32);
        let response = ui.add(
            egui::Image::new((id, size))
                .alt_text("rendered frame")
                .sense(egui::Sense::click()),
        );
        self.divider_ui(ui, response.rect);
        let picker = f.picker.as_ref()?;
        self.peaking_line(ui, response.rect, f, picker);
        let uv = |p: egui::Pos2| {
            let r = response.rect;
            DVec2::new(
                f64::from((p.x - r.left()) / r.width()),
                f64::from((p.y - r.top()) / r.height()),
            )
        };
        let hovered = response.hover_pos().map(|p| picker.focus_distance_at(uv(p)));
        if let Some(d) = hovered {
            let text = d.map_or_else(
                || "nothing to focus on here".to_owned(),
                |d| format!("click to focus at {d:.3} m"),
            );
            response.clone().on_hover_text_at_pointer(text);
        }
        let clicked = response.clicked().then(|| response.interact_pointer_pos()).flatten()?;
        picker.focus_distance_at(uv(clicked))
    }
}

impl Viewport {
    /// A split view's divider over the image at `rect`, each part labelled
    /// with its model; dragging moves it, and where it is dropped becomes
    /// the view's split (one edit, so the render restarts once).
    fn divider_ui(&mut self, ui: &mut Ui, rect: egui::Rect) {
        let Some((left, split)) = self.split else {
            self.dragging = None;
            return;
        };
        let at = self.dragging.unwrap_or(split.divider).clamp(0.0, 1.0);
        let x = rect.left() + rect.width() * at as f32;
        let grip = egui::Rect::from_x_y_ranges(x - 6.0..=x + 6.0, rect.y_range());
        let response = ui
            .interact(grip, ui.scope_id().with("split divider"), egui::Sense::drag())
            .on_hover_cursor(egui::CursorIcon::ResizeHorizontal)
            .on_hover_text("drag to move the divider");
        if let Some(p) = response.interact_pointer_pos().filter(|_| response.dragged()) {
            self.dragging = Some(f64::from((p.x - rect.left()) / rect.width()).clamp(0.0, 1.0));
        }
        if response.drag_stopped() {
            self.dropped = self.dragging.take();
        }
        let painter = ui.painter_at(rect);
        let line = egui::Stroke::new(2.0, egui::Color32::from_rgb(255, 210, 60));
        painter.vline(x, rect.y_range(), line);
        let font = egui::FontId::proportional(13.0);
        let colour = egui::Color32::from_rgb(255, 230, 140);
        let top = rect.top() + 4.0;
        painter.text(
            egui::pos2(x - 6.0, top),
            egui::Align2::RIGHT_TOP,
            left.name(),
            font.clone(),
            colour,
        );
        painter.text(
            egui::pos2(x + 6.0, top),
            egui::Align2::LEFT_TOP,
            split.right.name(),
            font,
            colour,
        );
    }

    /// The focus-peaking marks over the image at `rect`, and the line that
    /// says how much of the frame is in focus.
    fn peaking_line(
        &mut self,
        ui: &mut Ui,
        rect: egui::Rect,
        f: &ViewportFrame,
        picker: &std::sync::Arc<crate::render::pick::DepthPicker>,
    ) {
        if !self.peaking.on {
            return;
        }
        let Some(dof) = self.depth_of_field else {
            ui.label("focus peaking —")
                .on_hover_text("no depth of field at this focus (see the line below)");
            return;
        };
        let aspect = f.height as f64 / f.width.max(1) as f64;
        match self.peaking.paint(ui, rect, f.revision, aspect, picker, &dof) {
            Some(PeakingLine::InFocus(share)) => {
                ui.label(format!("focus peaking: {:.0}% of the frame in focus", 100.0 * share));
            }
            Some(PeakingLine::Measuring) => {
                ui.weak("focus peaking (measuring depth…)");
            }
            None => {}
        }
    }

    /// The egui texture of a CPU frame, uploaded when the frame changes.
    fn cpu_texture(&mut self, ui: &Ui, f: &ViewportFrame) -> Option<egui::TextureId> {
        if self.shown != Some((f.revision, f.spp)) {
            let image = ColorImage::from_rgba_unmultiplied([f.width, f.height], &f.rgba);
            match &mut self.texture {
                Some(t) => t.set(image, TextureOptions::LINEAR),
                None => self.texture = Some(ui.ctx().load_texture("render", image, TextureOptions::LINEAR)),
            }
            self.shown = Some((f.revision, f.spp));
        }
        self.texture.as_ref().map(TextureHandle::id)
    }

    /// The egui id of a GPU frame's texture, registered with egui's wgpu
    /// renderer when the worker made a new one (no pixels are copied).
    fn native_texture(&mut self, texture: &super::render_worker::FrameTexture) -> Option<egui::TextureId> {
        let state = self.render_state.as_ref()?;
        match self.native {
            Some((shown, id)) if shown == texture.id => Some(id),
            Some((_, id)) => {
                state.renderer.write().update_egui_texture_from_wgpu_texture(
                    &state.device,
                    &texture.view,
                    wgpu::FilterMode::Linear,
                    id,
                );
                self.native = Some((texture.id, id));
                Some(id)
            }
            None => {
                let id = state.renderer.write().register_native_texture(
                    &state.device,
                    &texture.view,
                    wgpu::FilterMode::Linear,
                );
                self.native = Some((texture.id, id));
                Some(id)
            }
        }
    }
}

fn camera_controls(ui: &mut Ui, next: &mut ViewSettings) {
    let focus = ui.label("focus (m)");
    ui.add(
        egui::DragValue::new(&mut next.focus_distance_m)
            .range(0.05..=10_000.0)
            .speed(0.01)
            .max_decimals(3),
    )
    .labelled_by(focus.id)
    .on_hover_text("object plane to film; or click the image to focus there");
    ui.add(
        egui::Slider::new(&mut next.focus_distance_m, 0.1..=100.0)
            .logarithmic(true)
            .show_value(false),
    )
    .labelled_by(focus.id);
    let mut stopped = next.f_stop.is_some();
    ui.checkbox(&mut stopped, "stop down");
    if stopped {
        let mut n = next.f_stop.unwrap_or(4.0);
        let label = ui.label("f/");
        ui.add(egui::Slider::new(&mut n, 0.5..=32.0).logarithmic(true).max_decimals(1))
            .labelled_by(label.id);
        next.f_stop = Some(n);
    } else {
        next.f_stop = None;
    }
    ui.checkbox(&mut next.dispersion, "dispersion");
    egui::ComboBox::from_label("sampler")
        .selected_text(next.sampler.name())
        .show_ui(ui, |ui| {
            for kind in crate::render::sampling::SamplerKind::ALL {
                ui.selectable_value(&mut next.sampler, kind, kind.name());
            }
        })
        .response
        .on_hover_text("sample points: Sobol (default), jittered strata with film and pupil stratified independently, or independent random points; the GPU draws Sobol points only");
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
}

/// The lens model, and a split view setting it against a second one.
fn model_controls(ui: &mut Ui, next: &mut ViewSettings) {
    use crate::render::camera::LensModel;
    let pick = |ui: &mut Ui, label: &str, model: &mut LensModel| {
        egui::ComboBox::from_label(label)
            .selected_text(model.name())
            .show_ui(ui, |ui| {
                for m in LensModel::ALL {
                    ui.selectable_value(model, m, m.name());
                }
            })
            .response
    };
    pick(ui, "lens model", &mut next.lens_model).on_hover_text(
        "exact: every ray traced; table: rays interpolated from a traced grid; thick: the ideal thick lens (no aberrations, no vignetting); the GPU traces the exact lens only",
    );
    let mut split = next.split.is_some();
    ui.checkbox(&mut split, "split view")
        .on_hover_text("the picture's right part through a second model, same samples, with a draggable divider");
    next.split = match (split, next.split) {
        (false, _) => None,
        (true, Some(s)) => Some(s),
        (true, None) => Some(SplitView {
            right: if next.lens_model == LensModel::Exact {
                LensModel::ThickLens
            } else {
                LensModel::Exact
            },
            divider: 0.5,
        }),
    };
    if let Some(s) = next.split.as_mut() {
        pick(ui, "right part", &mut s.right);
    }
    ui.checkbox(&mut next.pupil_importance, "pupil importance").on_hover_text(
        "draw pupil points with density following the ray weight (unbiased; quieter with random points, not with Sobol); renders on the CPU",
    );
}

/// The scene menu; true when the user asked for a backdrop photo.
fn scene_controls(ui: &mut Ui, next: &mut ViewSettings) -> bool {
    let mut pick = false;
    let current = match &next.scene {
        SceneChoice::Default => "default".to_owned(),
        SceneChoice::FlatField => "flat field".to_owned(),
        SceneChoice::File(path) | SceneChoice::Backdrop { path, .. } => path
            .file_name()
            .map_or_else(|| "photo".to_owned(), |n| n.to_string_lossy().into_owned()),
    };
    egui::ComboBox::from_label("scene")
        .selected_text(current)
        .show_ui(ui, |ui| {
            ui.selectable_value(&mut next.scene, SceneChoice::Default, "default");
            ui.selectable_value(&mut next.scene, SceneChoice::FlatField, "flat field");
            pick = ui.button("backdrop photo…").clicked();
        });
    let focus_distance_m = next.focus_distance_m;
    if let SceneChoice::Backdrop { distance_m, .. } = &mut next.scene {
        let mut on_focus = distance_m.is_none();
        if ui
            .checkbox(&mut on_focus, "on the focus plane")
            .on_hover_text("the backdrop sits on the focused object plane and follows the focus")
            .changed()
        {
            *distance_m = (!on_focus).then_some(if focus_distance_m.is_finite() {
                focus_distance_m
            } else {
                10.0
            });
        }
        if let Some(d) = distance_m {
            let label = ui.label("at (m from the film)");
            ui.add(egui::DragValue::new(d).range(0.1..=1000.0).speed(0.02))
                .labelled_by(label.id)
                .on_hover_text("object plane to film, like the focus distance");
        }
    }
    pick
}

/// The film menu; a new format when one was chosen.
fn film_controls(ui: &mut Ui, film: FilmSize) -> Option<FilmSize> {
    let mut chosen = None;
    let current = FILM_FORMATS
        .iter()
        .find(|(_, w, h)| (w - film.width_mm).abs() < 1e-9 && (h - film.height_mm).abs() < 1e-9)
        .map_or_else(
            || format!("{:.1}×{:.1} mm", film.width_mm, film.height_mm),
            |(label, ..)| (*label).to_owned(),
        );
    egui::ComboBox::from_label("film")
        .selected_text(current)
        .show_ui(ui, |ui| {
            for (label, w, h) in FILM_FORMATS {
                if ui.selectable_label(false, label).clicked() {
                    chosen = Some(FilmSize {
                        width_mm: w,
                        height_mm: h,
                    });
                }
            }
        });
    chosen
}

/// The viewport's render size for a panel `width_px` wide and a film of
/// `aspect` (height over width): at most `max_side` (and
/// `MAX_VIEWPORT_PX`) a side, shrunk as a whole so the film's shape holds.
pub fn viewport_px(width_px: f32, aspect: f64, max_side: usize) -> [usize; 2] {
    let max_side = max_side.clamp(16, super::render_worker::MAX_VIEWPORT_PX) as f64;
    let aspect = if aspect.is_finite() && aspect > 0.0 {
        aspect
    } else {
        1.0
    };
    let mut w = f64::from(width_px).max(16.0).min(max_side);
    if w * aspect > max_side {
        w = max_side / aspect;
    }
    let h = (w * aspect).round().clamp(1.0, max_side);
    [(w.round() as usize).max(16), h as usize]
}

#[cfg(test)]
mod tests {
    use super::viewport_px;

    #[test]
    fn the_viewport_never_asks_for_a_texture_the_gpu_cannot_hold() {
        assert_eq!(viewport_px(960.0, 2.0 / 3.0, 8192), [960, 640]);
        assert_eq!(viewport_px(12000.0, 2.0 / 3.0, 8192), [8192, 5461]);
        // A tall film on a small limit keeps its shape.
        assert_eq!(viewport_px(3000.0, 2.0, 2048), [1024, 2048]);
        assert_eq!(viewport_px(f32::NAN, 1.0, 2048), [16, 16]);
    }
}
