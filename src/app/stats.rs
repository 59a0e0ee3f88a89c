//! Frame statistics: how long the UI thread spends on a frame, and how
//! long an edit takes to show as a 1-spp preview. Shown with `--stats`.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// Frames the averages run over.
const WINDOW: usize = 120;

/// Rolling timings.
#[derive(Debug, Default)]
pub struct Stats {
    ui_ms: VecDeque<f64>,
    cpu_ms: VecDeque<f64>,
    pending: Option<(u64, Instant)>,
    previews_ms: VecDeque<f64>,
    pending_analysis: Option<(u64, Instant)>,
    analyses_ms: VecDeque<f64>,
    last_print: Option<Instant>,
}

/// A summary of the window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    /// Mean UI-thread time per frame (our code: layout and painting
    /// commands), ms.
    pub ui_mean_ms: f64,
    /// Worst of those, ms.
    pub ui_max_ms: f64,
    /// Mean CPU time of the whole previous frame as eframe measures it
    /// (our code plus tessellation), ms; 0 where the host does not say.
    pub frame_cpu_mean_ms: f64,
    /// Worst of those, ms.
    pub frame_cpu_max_ms: f64,
    /// Median time from an edit to its first preview on screen, ms.
    pub preview_median_ms: Option<f64>,
    /// Median time from an edit to its ray fans and analyses, ms.
    pub analysis_median_ms: Option<f64>,
    /// Frames in the window.
    pub frames: usize,
}

fn push(q: &mut VecDeque<f64>, v: f64) {
    if q.len() == WINDOW {
        q.pop_front();
    }
    q.push_back(v);
}

fn mean(q: &VecDeque<f64>) -> f64 {
    if q.is_empty() {
        0.0
    } else {
        q.iter().sum::<f64>() / q.len() as f64
    }
}

fn max(q: &VecDeque<f64>) -> f64 {
    q.iter().copied().fold(0.0, f64::max)
}

impl Stats {
    /// Records one frame: our UI time and eframe's CPU time of the
    /// previous frame (seconds), if known.
    pub fn frame(&mut self, ui: Duration, frame_cpu_s: Option<f32>) {
        push(&mut self.ui_ms, ui.as_secs_f64() * 1e3);
        if let Some(cpu) = frame_cpu_s {
            push(&mut self.cpu_ms, f64::from(cpu) * 1e3);
        }
    }

    /// An edit made revision `revision` at `at`.
    pub fn edited(&mut self, revision: u64, at: Instant) {
        self.pending = Some((revision, at));
        self.pending_analysis = Some((revision, at));
    }

    /// The analysis of `revision` arrived `now`.
    pub fn analysed(&mut self, revision: u64, now: Instant) {
        if let Some((r, at)) = self.pending_analysis
            && revision >= r
        {
            push(&mut self.analyses_ms, (now - at).as_secs_f64() * 1e3);
            self.pending_analysis = None;
        }
    }

    /// A frame of `revision` is on screen `now`.
    pub fn shown(&mut self, revision: u64, now: Instant) {
        if let Some((r, at)) = self.pending
            && revision >= r
        {
            push(&mut self.previews_ms, (now - at).as_secs_f64() * 1e3);
            self.pending = None;
        }
    }

    /// The summary.
    #[must_use]
    pub fn summary(&self) -> Summary {
        let median = |q: &VecDeque<f64>| {
            let mut v: Vec<f64> = q.iter().copied().collect();
            v.sort_by(f64::total_cmp);
            v.get(v.len() / 2).copied()
        };
        Summary {
            ui_mean_ms: mean(&self.ui_ms),
            ui_max_ms: max(&self.ui_ms),
            frame_cpu_mean_ms: mean(&self.cpu_ms),
            frame_cpu_max_ms: max(&self.cpu_ms),
            preview_median_ms: median(&self.previews_ms),
            analysis_median_ms: median(&self.analyses_ms),
            frames: self.ui_ms.len(),
        }
    }

    /// The overlay line.
    #[must_use]
    pub fn line(&self) -> String {
        let s = self.summary();
        let ms = |v: Option<f64>| v.map_or_else(|| "–".to_owned(), |ms| format!("{ms:.0} ms"));
        format!(
            "UI frame {:.1} ms mean, {:.1} ms max; whole frame CPU {:.1} ms mean, {:.1} ms max (last {}); \
             edit → fans {}, → 1-spp preview {}",
            s.ui_mean_ms,
            s.ui_max_ms,
            s.frame_cpu_mean_ms,
            s.frame_cpu_max_ms,
            s.frames,
            ms(s.analysis_median_ms),
            ms(s.preview_median_ms)
        )
    }

    /// Prints the line to stderr every `every` (for scripted runs).
    pub fn print_every(&mut self, every: Duration) {
        let now = Instant::now();
        if self.last_print.is_none_or(|t| now - t >= every) {
            if self.last_print.is_some() {
                eprintln!("lensbench stats: {}", self.line());
            }
            self.last_print = Some(now);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_of_frames_and_previews() {
        let mut s = Stats::default();
        for ms in [2, 4, 6] {
            s.frame(Duration::from_millis(ms), Some(0.010));
        }
        let t0 = Instant::now();
        s.edited(5, t0);
        s.shown(4, t0 + Duration::from_millis(10));
        s.shown(5, t0 + Duration::from_millis(80));
        let sum = s.summary();
        assert!((sum.ui_mean_ms - 4.0).abs() < 1e-9 && (sum.ui_max_ms - 6.0).abs() < 1e-9);
        assert!((sum.frame_cpu_mean_ms - 10.0).abs() < 1e-4);
        assert!((sum.preview_median_ms.unwrap() - 80.0).abs() < 1e-9);
        s.analysed(5, t0 + Duration::from_millis(15));
        assert!((s.summary().analysis_median_ms.unwrap() - 15.0).abs() < 1e-9);
        assert!(s.line().contains("→ fans 15 ms, → 1-spp preview 80 ms"), "{}", s.line());
    }
}
