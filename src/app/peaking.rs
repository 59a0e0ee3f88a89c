//! Focus peaking: the parts of the frame that lie within the depth of
//! field, marked over the image. The render worker's depth picker gives
//! the focus distance of the scene point each cell of a coarse grid sees
//! (through the real lens, so distortion and the pupil are in); a cell is
//! marked when that distance lies between the near and far limits of the
//! current depth of field.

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
    map: Option<DepthMap>,
}

/// A depth map and what it was made for.
struct DepthMap {
    revision: u64,
    /// The picker's address: a new picker (scene or lens) is a new map.
    picker: usize,
    rows: usize,
    /// Focus distance per cell, row by row from the top.
    distances: Vec<Option<f64>>,
}

impl FocusPeaking {
    /// Marks the in-focus cells over `rect`, the image of frame
    /// `revision` of aspect `height / width`; returns the share of the
    /// cells that see something and are in focus (None when off).
    pub fn paint(
        &mut self,
        ui: &Ui,
        rect: Rect,
        revision: u64,
        aspect: f64,
        picker: &std::sync::Arc<DepthPicker>,
        dof: &DepthOfField,
    ) -> Option<f64> {
        if !self.on {
            return None;
        }
        let identity = std::sync::Arc::as_ptr(picker) as usize;
        let rows = ((COLUMNS as f64 * aspect).round() as usize).clamp(1, 4 * COLUMNS);
        let fresh = self
            .map
            .as_ref()
            .is_some_and(|m| m.revision == revision && m.picker == identity && m.rows == rows);
        if !fresh {
            self.map = Some(DepthMap {
                revision,
                picker: identity,
                rows,
                distances: picker.focus_map(COLUMNS, rows),
            });
        }
        let distances = &self.map.as_ref()?.distances;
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
        Some(sharp as f64 / distances.len().max(1) as f64)
    }
}
