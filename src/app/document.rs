//! The document: the lens and the view settings, with a revision number
//! that every edit bumps, and undo/redo.

use crate::optics::validate::validate;
use crate::optics::{Lens, LensError};

/// Which scene the viewport renders.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneChoice {
    /// The default lens-test scene.
    Default,
    /// The uniform white flat field.
    FlatField,
}

/// Camera and render settings the user edits beside the lens.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewSettings {
    /// Focus distance, object plane to film, m.
    pub focus_m: f64,
    /// Working f-number; None is wide open.
    pub f_stop: Option<f64>,
    /// Per-wavelength lens tracing.
    pub dispersion: bool,
    /// Exposure compensation (stops); None is auto.
    pub exposure_ev: Option<f64>,
    /// What to render.
    pub scene: SceneChoice,
    /// Render width, pixels.
    pub render_width: usize,
}

impl Default for ViewSettings {
    fn default() -> Self {
        Self {
            focus_m: 2.0,
            f_stop: None,
            dispersion: true,
            exposure_ev: None,
            scene: SceneChoice::Default,
            render_width: 360,
        }
    }
}

/// One state of the document.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// The lens (always valid).
    pub lens: Lens,
    /// The view settings.
    pub view: ViewSettings,
}

/// The document with history.
#[derive(Clone, Debug)]
pub struct Document {
    current: State,
    undo: Vec<State>,
    redo: Vec<State>,
    revision: u64,
    saved_revision: u64,
}

impl Document {
    /// A document around a valid lens.
    #[must_use]
    pub fn new(lens: Lens) -> Self {
        Self {
            current: State {
                lens,
                view: ViewSettings::default(),
            },
            undo: Vec::new(),
            redo: Vec::new(),
            revision: 1,
            saved_revision: 1,
        }
    }

    /// The current state.
    #[must_use]
    pub fn state(&self) -> &State {
        &self.current
    }

    /// The revision: bumped by every change, never reused.
    #[must_use]
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// True when there are changes since the last load or save.
    #[must_use]
    pub fn dirty(&self) -> bool {
        self.revision != self.saved_revision
    }

    /// Marks the current revision as saved.
    pub fn mark_saved(&mut self) {
        self.saved_revision = self.revision;
    }

    /// Applies an edit of the lens; an invalid lens is refused with the
    /// reason and the document keeps its last valid state.
    pub fn edit_lens(&mut self, lens: Lens) -> Result<(), LensError> {
        validate(&lens)?;
        if lens != self.current.lens {
            let mut next = self.current.clone();
            next.lens = lens;
            self.push(next);
        }
        Ok(())
    }

    /// Applies a change of the view settings.
    pub fn edit_view(&mut self, view: ViewSettings) {
        if view != self.current.view {
            let mut next = self.current.clone();
            next.view = view;
            self.push(next);
        }
    }

    /// Replaces the lens as a new document state (loading a lens).
    pub fn load(&mut self, lens: Lens) {
        let mut next = self.current.clone();
        next.lens = lens;
        self.push(next);
        self.saved_revision = self.revision;
    }

    fn push(&mut self, next: State) {
        self.undo.push(std::mem::replace(&mut self.current, next));
        self.redo.clear();
        self.revision += 1;
    }

    /// Steps back; false when there is nothing to undo.
    pub fn undo(&mut self) -> bool {
        let Some(prev) = self.undo.pop() else { return false };
        self.redo.push(std::mem::replace(&mut self.current, prev));
        self.revision += 1;
        true
    }

    /// Steps forward again; false when there is nothing to redo.
    pub fn redo(&mut self) -> bool {
        let Some(next) = self.redo.pop() else { return false };
        self.undo.push(std::mem::replace(&mut self.current, next));
        self.revision += 1;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::library::default_lens;

    #[test]
    fn edits_bump_revisions_and_undo_redo_restore() {
        let mut doc = Document::new(default_lens());
        let r0 = doc.revision();
        let mut lens = doc.state().lens.clone();
        lens.surfaces[0].radius_mm = 30.0;
        doc.edit_lens(lens.clone()).unwrap();
        assert!(doc.revision() > r0 && doc.dirty());
        assert!(doc.undo());
        assert_eq!(doc.state().lens, default_lens());
        assert!(doc.redo());
        assert_eq!(doc.state().lens, lens);
        assert!(!doc.redo());
    }

    #[test]
    fn invalid_edits_keep_the_last_valid_lens() {
        let mut doc = Document::new(default_lens());
        let mut lens = doc.state().lens.clone();
        lens.surfaces[0].semi_aperture_mm = 100.0;
        let r = doc.revision();
        assert!(doc.edit_lens(lens).is_err());
        assert_eq!(doc.revision(), r);
        assert_eq!(doc.state().lens, default_lens());
    }
}
