//! A/B: a second lens ("B") rendered and analysed beside the document's
//! lens ("A") through the same scene, focus distance, f-number, film
//! format and exposure (the scene framed for A), each lens framing it by
//! its own focal length as on a real camera. B has its own analysis and render workers; it is
//! re-requested whenever the document (A's lens or the view) changes.
//! Swapping makes B the document's lens as one undoable edit, so either
//! lens can be edited.

use std::sync::Arc;
use std::time::Instant;

use crate::optics::Lens;
use crate::render::gpu::GpuContext;

use super::analysis::{Analysis, AnalysisWorker, ComputeRequest};
use super::document::State;
use super::render_worker::{RenderRequest, RenderWorker, ViewportFrame};
use super::viewport::Viewport;

/// Lens B and what is computed for it.
pub struct Comparison {
    /// Lens B as chosen (its film is replaced by A's on each request).
    pub lens: Lens,
    /// Where B came from (a shipped lens id or a file), for the status.
    pub source: String,
    analysis_worker: AnalysisWorker,
    render_worker: RenderWorker,
    analysis: Option<Analysis>,
    analysis_error: Option<String>,
    /// The document revision and viewport size last sent.
    sent: Option<(u64, Option<[usize; 2]>)>,
    /// B's own request counter (its workers' revisions).
    revision: u64,
    /// B's image in the viewport (its texture cache).
    pub viewport: Viewport,
}

impl Comparison {
    /// Starts B's workers on `lens`; `gpu` renders it when given.
    pub fn new(
        lens: Lens,
        source: String,
        gpu: Option<Arc<GpuContext>>,
        viewport: Viewport,
        wake: impl Fn() + Send + Clone + 'static,
    ) -> Self {
        Self {
            lens,
            source,
            analysis_worker: AnalysisWorker::start(wake.clone()),
            render_worker: RenderWorker::start_on(None, gpu, wake),
            analysis: None,
            analysis_error: None,
            sent: None,
            revision: 0,
            viewport,
        }
    }

    /// B as it is rendered beside `a`: A's film format.
    #[must_use]
    pub fn lens_beside(&self, a: &State) -> Lens {
        let mut lens = self.lens.clone();
        lens.film = a.lens.film;
        lens
    }

    /// Sends B's requests when the document (revision `doc_revision`,
    /// state `a`) or the viewport size changed since the last ones.
    pub fn sync(&mut self, a: &State, doc_revision: u64, size_px: Option<[usize; 2]>) {
        let key = (doc_revision, size_px);
        if self.sent == Some(key) {
            return;
        }
        let analyse = self.sent.is_none_or(|(r, _)| r != doc_revision);
        self.sent = Some(key);
        self.revision += 1;
        let lens = self.lens_beside(a);
        if analyse {
            self.analysis_worker.request(ComputeRequest {
                revision: self.revision,
                lens: lens.clone(),
                view: a.view.clone(),
            });
        }
        self.render_worker.request(RenderRequest {
            revision: self.revision,
            lens,
            view: a.view.clone(),
            sent_at: Instant::now(),
            size_px,
            scene_lens: Some(a.lens.clone()),
        });
    }

    /// Takes B's newest analysis.
    pub fn receive(&mut self) {
        if let Some((revision, result)) = self.analysis_worker.latest()
            && self.analysis.as_ref().is_none_or(|a| a.revision <= revision)
        {
            match result {
                Ok(a) => {
                    self.analysis = Some(a);
                    self.analysis_error = None;
                }
                Err(e) => self.analysis_error = Some(e),
            }
        }
    }

    /// B's newest analysis.
    #[must_use]
    pub fn analysis(&self) -> Option<&Analysis> {
        self.analysis.as_ref()
    }

    /// Why B's newest analysis failed.
    #[must_use]
    pub fn analysis_error(&self) -> Option<&str> {
        self.analysis_error.as_deref()
    }

    /// B's newest frame.
    #[must_use]
    pub fn frame(&self) -> Option<Arc<ViewportFrame>> {
        self.render_worker.frame()
    }
}
