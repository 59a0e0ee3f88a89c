//! The viewer's own screenshot (`lensbench app --screenshot PATH
//! --after-spp N`): once the viewport (and lens B's, comparing) holds N
//! samples per pixel and the analysis is complete, the window is captured
//! through eframe, written as PNG, and the app closes. Reproducible where
//! fixed sleeps and an outside screen grab were not.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// What the screenshot came to, for the caller once the app has closed.
pub type Outcome = Arc<Mutex<Option<Result<PathBuf, String>>>>;

/// A screenshot to take when the picture is ready.
#[derive(Clone, Debug)]
pub struct AutoScreenshot {
    /// The PNG to write.
    pub path: PathBuf,
    /// Samples per pixel the viewport must hold first.
    pub after_spp: u32,
    /// Take it anyway (and say so) after this long.
    pub timeout: Duration,
    /// Written by the app: the file, or why not.
    pub outcome: Outcome,
}

impl AutoScreenshot {
    /// A screenshot to `path` after `after_spp` samples per pixel, giving
    /// up waiting after 10 minutes.
    #[must_use]
    pub fn new(path: PathBuf, after_spp: u32) -> Self {
        Self {
            path,
            after_spp,
            timeout: Duration::from_secs(600),
            outcome: Arc::default(),
        }
    }
}

/// Where a screenshot in progress stands.
#[derive(Debug)]
pub(super) struct Pending {
    shot: AutoScreenshot,
    started: Instant,
    requested: bool,
}

impl Pending {
    pub(super) fn new(shot: AutoScreenshot) -> Self {
        Self {
            shot,
            started: Instant::now(),
            requested: false,
        }
    }

    /// Called every frame with the samples per pixel shown (the smallest
    /// of A and B) and whether the analysis is complete: asks eframe for
    /// the screenshot once they are ready (or the wait timed out), and
    /// closes the window once it has been written. True while it waits,
    /// so the caller keeps repainting.
    pub(super) fn step(&mut self, ctx: &egui::Context, spp: u32, analysed: bool) -> bool {
        if self.shot.outcome.lock().is_ok_and(|o| o.is_some()) {
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            return false;
        }
        let timed_out = self.started.elapsed() >= self.shot.timeout;
        if !self.requested && ((spp >= self.shot.after_spp && analysed) || timed_out) {
            self.requested = true;
            if timed_out {
                eprintln!(
                    "lensbench: the screenshot waited {:.0} s for {} spp (has {spp}); taking it now",
                    self.shot.timeout.as_secs_f64(),
                    self.shot.after_spp
                );
            }
            let path = self.shot.path.clone();
            let outcome = Arc::clone(&self.shot.outcome);
            let repaint = ctx.clone();
            ctx.request_screenshot(move |image| {
                let result = write_png(&path, &image).map(|()| path.clone());
                if let Ok(mut slot) = outcome.lock() {
                    *slot = Some(result);
                }
                repaint.request_repaint();
            });
        }
        ctx.request_repaint_after(Duration::from_millis(100));
        true
    }
}

/// `image` as an RGBA PNG at `path`, written atomically.
fn write_png(path: &std::path::Path, image: &egui::ColorImage) -> Result<(), String> {
    let [w, h] = image.size;
    let rgba: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
    let buffer = image::RgbaImage::from_raw(w as u32, h as u32, rgba).ok_or("the screenshot has no pixels")?;
    let mut bytes = Vec::new();
    buffer
        .write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)
        .map_err(|e| format!("{}: could not be encoded: {e}", path.display()))?;
    crate::io::atomic::write_atomically(path, &bytes).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs one frame of `pending` and says whether it asked for a
    /// screenshot and whether it closed the window.
    fn frame(ctx: &egui::Context, pending: &mut Pending, spp: u32, analysed: bool) -> (bool, bool) {
        let mut out = ctx.run_ui(egui::RawInput::default(), |ui| {
            pending.step(ui.ctx(), spp, analysed);
        });
        // No painter here: the font atlas is dropped on purpose.
        out.textures_delta.clear();
        let commands = &out.viewport_output[&egui::ViewportId::ROOT].commands;
        (
            commands
                .iter()
                .any(|c| matches!(c, egui::ViewportCommand::Screenshot(_))),
            commands.iter().any(|c| matches!(c, egui::ViewportCommand::Close)),
        )
    }

    #[test]
    fn the_screenshot_waits_for_the_samples_and_the_analysis_then_closes() {
        let ctx = egui::Context::default();
        let shot = AutoScreenshot::new(PathBuf::from("unused.png"), 16);
        let outcome = Arc::clone(&shot.outcome);
        let mut pending = Pending::new(shot);
        assert_eq!(frame(&ctx, &mut pending, 8, true), (false, false), "too few samples");
        assert_eq!(frame(&ctx, &mut pending, 16, false), (false, false), "analysis running");
        assert_eq!(frame(&ctx, &mut pending, 16, true), (true, false), "ready");
        assert_eq!(frame(&ctx, &mut pending, 32, true), (false, false), "asked once");
        // The capture arrives (here, by hand): the window closes.
        *outcome.lock().unwrap() = Some(Ok(PathBuf::from("unused.png")));
        assert_eq!(frame(&ctx, &mut pending, 32, true), (false, true));
    }

    #[test]
    fn a_wait_past_the_timeout_takes_it_anyway() {
        let ctx = egui::Context::default();
        let mut shot = AutoScreenshot::new(PathBuf::from("unused.png"), 1 << 20);
        shot.timeout = Duration::ZERO;
        let mut pending = Pending::new(shot);
        assert_eq!(frame(&ctx, &mut pending, 0, false), (true, false));
    }

    #[test]
    fn the_png_is_written_whole_or_not_at_all() {
        let dir = std::env::temp_dir().join(format!("lensbench-autoshot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("window.png");
        let image = egui::ColorImage::new([3, 2], vec![egui::Color32::from_rgb(10, 20, 30); 6]);
        write_png(&path, &image).unwrap();
        let back = image::open(&path).unwrap().to_rgba8();
        assert_eq!((back.width(), back.height()), (3, 2));
        assert_eq!(back.get_pixel(2, 1).0, [10, 20, 30, 255]);
        let missing = dir.join("no-such-folder").join("window.png");
        assert!(write_png(&missing, &image).is_err());
        assert!(!missing.exists());
        std::fs::remove_dir_all(&dir).ok();
    }
}
