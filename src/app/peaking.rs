//! Focus peaking: the parts of the frame that lie within the depth of
//! field, marked over the image. The render worker's depth picker gives
//! the focus distance of the scene point each cell of a coarse grid sees
//! (through the real lens, so distortion and the pupil are in); a cell is
//! marked when that distance lies between the near and far limits of the
//! current depth of field.

use std::sync::Arc;
use std::sync::mpsc::{self, Receiver, TryRecvError};

use egui::{Color32, Rect, Ui};

use crate::optics::dof::DepthOfField;
use crate::render::pick::DepthPicker;

/// Grid cells across the image.
const COLUMNS: usize = 96;
/// The marks' colour.
const MARK: Color32 = Color32::from_rgba_premultiplied(40, 150, 40, 110);

/// The overlay's switch and its depth map, kept between frames.
#[derive(Default)]
pub struct FocusPeaking {
    /// Draw the overlay.
    pub on: bool,
    /// The latest depth map made, and what it was made for.
    map: Option<(MapKey, Vec<Option<f64>>)>,
    /// The depth map being made off the UI thread (at most one).
    pending: Option<(MapKey, Receiver<Vec<Option<f64>>>)>,
}

/// What a depth map was made for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct MapKey {
    revision: u64,
    /// The picker's address: a new picker (scene or lens) is a new map.
    picker: usize,
    rows: usize,
}

/// What the overlay's line says.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PeakingLine {
    /// The depth map of this frame is still being made (the marks, if
    /// any, are the previous frame's).
    Measuring,
    /// The share of the cells that see something and are in focus.
    InFocus(f64),
}

impl FocusPeaking {
    /// Marks the in-focus cells over `rect`, the image of frame
    /// `revision` of aspect `height / width` (None when off). The depth
    /// map (about 6000 rays through the lens, some 16 ms) is made on a
    /// thread of its own, so a drag does not stall the UI; until it is
    /// there the previous frame's marks stay.
    pub fn paint(
        &mut self,
        ui: &Ui,
        rect: Rect,
        revision: u64,
        aspect: f64,
        picker: &Arc<DepthPicker>,
        dof: &DepthOfField,
    ) -> Option<PeakingLine> {
        if !self.on {
            return None;
        }
        let key = MapKey {
            revision,
            picker: Arc::as_ptr(picker) as usize,
            rows: ((COLUMNS as f64 * aspect).round() as usize).clamp(1, 4 * COLUMNS),
        };
        self.collect();
        let fresh = self.map.as_ref().is_some_and(|(k, _)| *k == key);
        if !fresh && self.pending.is_none() {
            self.start(key, picker, ui.ctx());
        }
        let share = self.map.as_ref().map(|(k, d)| (*k, mark(ui, rect, k.rows, d, dof)));
        match share {
            Some((k, share)) if k == key => Some(PeakingLine::InFocus(share)),
            _ => Some(PeakingLine::Measuring),
        }
    }

    /// Takes the finished depth map, if one is.
    fn collect(&mut self) {
        let Some((key, rx)) = &self.pending else { return };
        match rx.try_recv() {
            Ok(distances) => {
                self.map = Some((*key, distances));
                self.pending = None;
            }
            Err(TryRecvError::Empty) => {}
            // The thread died (a panic in the trace): try again next frame.
            Err(TryRecvError::Disconnected) => self.pending = None,
        }
    }

    /// Starts making the depth map for `key`; it repaints when done.
    fn start(&mut self, key: MapKey, picker: &Arc<DepthPicker>, ctx: &egui::Context) {
        let (tx, rx) = mpsc::channel();
        let (worker_picker, ctx) = (Arc::clone(picker), ctx.clone());
        let spawned = std::thread::Builder::new().name("focus-peaking".into()).spawn(move || {
            let _ = tx.send(worker_picker.focus_map(COLUMNS, key.rows));
            ctx.request_repaint();
        });
        match spawned {
            Ok(_) => self.pending = Some((key, rx)),
            // No thread to be had: make it here.
            Err(_) => self.map = Some((key, picker.focus_map(COLUMNS, key.rows))),
        }
    }
}

/// Paints the in-focus cells of a `rows`-row depth map over `rect`;
/// returns their share of all cells.
fn mark(ui: &Ui, rect: Rect, rows: usize, distances: &[Option<f64>], dof: &DepthOfField) -> f64 {
    let cell = egui::vec2(rect.width() / COLUMNS as f32, rect.height() / rows as f32);
    let painter = ui.painter_at(rect);
    let mut sharp = 0;
    for (k, d) in distances.iter().enumerate() {
        if !d.is_some_and(|d| dof.contains(d)) {
            continue;
        }
        sharp += 1;
        let min = rect.min + egui::vec2((k % COLUMNS) as f32 * cell.x, (k / COLUMNS) as f32 * cell.y);
        painter.rect_filled(Rect::from_min_size(min, cell), 0.0, MARK);
    }
    sharp as f64 / distances.len().max(1) as f64
}
