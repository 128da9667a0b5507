//! Per-pass GPU timing, on wgpu-profiler: a named scope around each pass, read back a few
//! frames late so that a frame never waits for the GPU, and optionally kept for a Chrome
//! trace (`chrome://tracing`, Perfetto).

use std::fmt;
use std::path::Path;
use std::sync::{Arc, Mutex};

use wgpu_profiler::{GpuProfiler, GpuProfilerQuery, GpuProfilerSettings, GpuTimerQueryResult};

use crate::error::{Error, Result};
use crate::render::config::ClassList;

/// The passes of a frame, in the order a frame runs them. Each pass declares here its name,
/// which is its timing scope and its GPU objects' label; [`PassTimes`], the CLI's GPU line,
/// the stress table and panel and the bench's columns all come from this list.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Pass {
    /// The light-binning pre-pass, in frames that bin.
    Binning,
    /// The cluster pass, in frames with froxel lists.
    Clusters,
    /// The shadow pass, in frames that redraw a shadow view.
    Shadows,
    GBuffer,
    /// The tile classification pass, in tiled frames with binned culling and tile classes.
    Classify,
    Lighting,
    /// The transparent pass (with its composite at four samples), in frames with
    /// alpha-blended draws.
    Transparent,
    /// The light markers, in frames that draw them.
    Markers,
    Present,
}

impl Pass {
    /// Every pass, in the order a frame runs them.
    pub const ALL: [Self; 9] = [
        Self::Binning,
        Self::Clusters,
        Self::Shadows,
        Self::GBuffer,
        Self::Classify,
        Self::Lighting,
        Self::Transparent,
        Self::Markers,
        Self::Present,
    ];

    /// The timing scope, and the label of the pass's GPU passes: `LightingPass`.
    pub const fn scope(self) -> &'static str {
        match self {
            Self::Binning => "BinningPass",
            Self::Clusters => "ClusterPass",
            Self::Shadows => "ShadowPass",
            Self::GBuffer => "GBufferPass",
            Self::Classify => "ClassifyPass",
            Self::Lighting => "LightingPass",
            Self::Transparent => "TransparentPass",
            Self::Markers => "MarkerPass",
            Self::Present => "PresentPass",
        }
    }

    /// The name people read in the CLI's GPU line and the stress table: `G-buffer`.
    pub const fn title(self) -> &'static str {
        match self {
            Self::Binning => "binning",
            Self::Clusters => "clusters",
            Self::Shadows => "shadows",
            Self::GBuffer => "G-buffer",
            Self::Classify => "classify",
            Self::Lighting => "lighting",
            Self::Transparent => "transparent",
            Self::Markers => "light markers",
            Self::Present => "present",
        }
    }

    /// The key of the pass's column in the bench's and the stress report's files (`gbuffer`,
    /// written as `gbuffer_ms`).
    pub const fn key(self) -> &'static str {
        match self {
            Self::Binning => "binning",
            Self::Clusters => "clusters",
            Self::Shadows => "shadows",
            Self::GBuffer => "gbuffer",
            Self::Classify => "classify",
            Self::Lighting => "lighting",
            Self::Transparent => "transparent",
            Self::Markers => "markers",
            Self::Present => "present",
        }
    }

    /// Whether every frame runs the pass; a pass that does not has no time in frames without
    /// it.
    pub const fn every_frame(self) -> bool {
        matches!(self, Self::GBuffer | Self::Lighting | Self::Present)
    }
}

/// The timing scope of the lighting pass's GPU pass over a list of classed tiles
/// (`LightingPass::per_pixel`): the lighting pass's time is the sum of its lists'.
pub(crate) fn list_scope(list: ClassList) -> String {
    format!("{}::{}", Pass::Lighting.scope(), list.name())
}

/// GPU milliseconds of each pass of one frame, in [`Pass::ALL`] order, None for a pass the
/// frame did not run; and of the lighting pass's lists of classed tiles, in [`ClassList::ALL`]
/// order, None in a frame that does not class its tiles.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PassTimes {
    ms: [Option<f64>; Pass::ALL.len()],
    lists: [Option<f64>; ClassList::ALL.len()],
}

impl PassTimes {
    /// Times from `ms`, called for each pass: its milliseconds, None where it did not run.
    pub fn from_fn(ms: impl FnMut(Pass) -> Option<f64>) -> Self {
        Self::from_fns(ms, |_| None)
    }

    /// Times from `ms`, called for each pass, and `list_ms`, for each list of classed tiles.
    pub fn from_fns(
        mut ms: impl FnMut(Pass) -> Option<f64>,
        mut list_ms: impl FnMut(ClassList) -> Option<f64>,
    ) -> Self {
        Self {
            ms: Pass::ALL.map(&mut ms),
            lists: ClassList::ALL.map(&mut list_ms),
        }
    }

    /// The lighting pass's milliseconds over the tiles of `list`, None when the frame did not
    /// class its tiles or its lists do not include it.
    pub fn list_ms(&self, list: ClassList) -> Option<f64> {
        self.lists[list as usize]
    }

    /// The pass's milliseconds, 0 when the frame did not run it.
    pub fn ms(&self, pass: Pass) -> f64 {
        self.ran(pass).unwrap_or(0.0)
    }

    /// The pass's milliseconds, None when the frame did not run it.
    pub fn ran(&self, pass: Pass) -> Option<f64> {
        self.ms[pass as usize]
    }

    /// The lighting pass's time by list of classed tiles, for a readout:
    /// `lighting by tile list: per_pixel 2.10, many 3.00, ambient 0.30 ms`; None unclassed.
    pub fn list_line(&self) -> Option<String> {
        let lists: Vec<String> = ClassList::ALL
            .into_iter()
            .filter_map(|list| Some(format!("{} {:.2}", list.name(), self.list_ms(list)?)))
            .collect();
        (!lists.is_empty()).then(|| format!("lighting by tile list: {} ms", lists.join(", ")))
    }

    /// The passes the frame ran, in order, with their milliseconds.
    pub fn iter(&self) -> impl Iterator<Item = (Pass, f64)> + '_ {
        Pass::ALL
            .into_iter()
            .filter_map(|pass| Some((pass, self.ran(pass)?)))
    }

    pub fn total_ms(&self) -> f64 {
        self.iter().map(|(_, ms)| ms).sum()
    }

    /// The times of one frame's scopes; None unless every pass of every frame was timed.
    fn from_scopes(scopes: &[GpuTimerQueryResult]) -> Option<Self> {
        // A pass may have several scopes (the transparent pass and its composite; the
        // lighting pass's lists, `list_scope`).
        let ms = |of_pass: &dyn Fn(&str) -> bool| {
            let mut times = scopes.iter().filter(|s| of_pass(&s.label)).peekable();
            times.peek()?;
            times.try_fold(0.0, |sum, scope| {
                let time = scope.time.as_ref()?;
                Some(sum + (time.end - time.start).max(0.0) * 1e3)
            })
        };
        let lists = ClassList::ALL.map(list_scope);
        let times = Self::from_fns(
            |pass| {
                let scope = pass.scope();
                let of_lists = pass == Pass::Lighting;
                ms(&|label| label == scope || (of_lists && lists.iter().any(|l| l == label)))
            },
            |list| ms(&|label| label == lists[list as usize]),
        );
        Pass::ALL
            .iter()
            .all(|&pass| !pass.every_frame() || times.ran(pass).is_some())
            .then_some(times)
    }
}

impl fmt::Display for PassTimes {
    /// The GPU milliseconds of the passes the frame ran:
    /// `G-buffer 1.20, binning 0.31, lighting 5.02, present 0.40 ms`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, (pass, ms)) in self.iter().enumerate() {
            let separator = if i == 0 { "" } else { ", " };
            write!(f, "{separator}{} {ms:.2}", pass.title())?;
        }
        write!(f, " ms")
    }
}

/// Median, 95th percentile (nearest rank) and extremes of a set of samples.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(feature = "cli", derive(serde::Serialize))]
pub struct Spread {
    pub median: f64,
    pub p95: f64,
    pub min: f64,
    pub max: f64,
}

impl Spread {
    /// The spread of `values` (zeros when there are none).
    pub fn of(mut values: Vec<f64>) -> Self {
        if values.is_empty() {
            return Self::default();
        }
        values.sort_by(f64::total_cmp);
        let at = |q: f64| values[((values.len() - 1) as f64 * q).round() as usize];
        Self {
            median: at(0.5),
            p95: at(0.95),
            min: values[0],
            max: values[values.len() - 1],
        }
    }
}

/// Why a device was lost, once its lost callback has said so: the renderer's record, which the
/// timer reads too.
pub(crate) type LossRecord = Arc<Mutex<Option<String>>>;

/// Timestamp scopes around the passes. Create with [`GpuTimer::new`] (None where the
/// device lacks `TIMESTAMP_QUERY`), pass to `Renderer::render`, call [`GpuTimer::after_submit`]
/// after each submit and [`GpuTimer::collect`] whenever results are wanted.
pub struct GpuTimer {
    profiler: GpuProfiler,
    queue: wgpu::Queue,
    /// Every frame's scopes since [`GpuTimer::keep_trace`], for [`GpuTimer::write_trace`].
    trace: Option<Vec<GpuTimerQueryResult>>,
    /// The loss record of the renderer that last recorded into this timer. Once it holds a
    /// reason no frame is read: wgpu-profiler reads a finished frame's mapped range with an
    /// `expect`, and on a destroyed device that range is gone.
    lost: Option<LossRecord>,
}

impl GpuTimer {
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue) -> Option<Self> {
        if !device.features().contains(wgpu::Features::TIMESTAMP_QUERY) {
            return None;
        }
        let settings = GpuProfilerSettings {
            // Frames beyond this many unread are dropped from timing, never waited for.
            max_num_pending_frames: 4,
            ..Default::default()
        };
        let profiler = GpuProfiler::new(device, settings).ok()?;
        Some(Self {
            profiler,
            queue: queue.clone(),
            trace: None,
            lost: None,
        })
    }

    /// Keeps every frame's scopes from now on, for a trace file.
    pub fn keep_trace(&mut self) {
        self.trace.get_or_insert_with(Vec::new);
    }

    /// Opens the scope of a pass (`FrameContext`'s timed passes); its timestamp writes go into
    /// the pass descriptor.
    pub(crate) fn begin_pass(
        &self,
        scope: &str,
        encoder: &mut wgpu::CommandEncoder,
    ) -> GpuProfilerQuery {
        self.profiler.begin_pass_query(scope, encoder)
    }

    pub(crate) fn end_pass(&self, encoder: &mut wgpu::CommandEncoder, query: GpuProfilerQuery) {
        self.profiler.end_query(encoder, query);
    }

    /// Resolves this frame's queries (after the last timed pass of the frame), and keeps the
    /// recording renderer's loss record.
    pub(crate) fn end_frame(&mut self, encoder: &mut wgpu::CommandEncoder, lost: &LossRecord) {
        self.profiler.resolve_queries(encoder);
        if !self.lost.as_ref().is_some_and(|l| Arc::ptr_eq(l, lost)) {
            self.lost = Some(lost.clone());
        }
    }

    /// Closes the frame just submitted. A frame the GPU is too far behind to time is dropped
    /// from timing, which costs nothing.
    pub fn after_submit(&mut self) {
        let _ = self.profiler.end_frame();
    }

    /// Closes the frame just submitted and returns the newest frame's times that have arrived,
    /// never waiting: what a live display (the stress window, the web page) shows.
    pub fn latest_after_submit(&mut self, device: &wgpu::Device) -> Option<PassTimes> {
        self.after_submit();
        self.collect(device, false).pop()
    }

    /// The frames whose timings have arrived, oldest first; `wait` blocks until every
    /// submitted frame has arrived. None once the device is lost.
    pub fn collect(&mut self, device: &wgpu::Device, wait: bool) -> Vec<PassTimes> {
        let poll = if wait {
            wgpu::PollType::wait_indefinitely()
        } else {
            wgpu::PollType::Poll
        };
        // A failed poll leaves frames pending; a later call reports them. The poll also
        // delivers a loss to the recording renderer's callback.
        let _ = device.poll(poll);
        let lost = |l: &LossRecord| l.lock().unwrap_or_else(|e| e.into_inner()).is_some();
        if self.lost.as_ref().is_some_and(lost) {
            return Vec::new();
        }
        let mut frames = Vec::new();
        while let Some(scopes) = self
            .profiler
            .process_finished_frame(self.queue.get_timestamp_period())
        {
            frames.extend(PassTimes::from_scopes(&scopes));
            if let Some(trace) = self.trace.as_mut() {
                trace.extend(scopes);
            }
        }
        frames
    }

    /// Writes the kept frames as a Chrome trace (JSON trace events), which Perfetto and
    /// `chrome://tracing` open.
    pub fn write_trace(&self, path: &Path) -> Result<()> {
        let scopes = self.trace.as_deref().unwrap_or_default();
        wgpu_profiler::chrometrace::write_chrometrace(path, scopes)
            .map_err(|e| Error::Trace(format!("writing {}: {e}", path.display())))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pass_times_name_the_passes_that_ran() {
        let times = PassTimes::from_fn(|pass| match pass {
            Pass::GBuffer => Some(1.2),
            Pass::Lighting => Some(5.024),
            Pass::Present => Some(0.4),
            Pass::Markers => Some(0.25),
            _ => None,
        });
        assert_eq!(
            times.to_string(),
            "G-buffer 1.20, lighting 5.02, light markers 0.25, present 0.40 ms"
        );
        let glass = PassTimes::from_fn(|pass| match pass {
            Pass::Transparent => Some(0.5),
            _ => times.ran(pass),
        });
        assert_eq!(
            glass.to_string(),
            "G-buffer 1.20, lighting 5.02, transparent 0.50, light markers 0.25, present 0.40 ms"
        );
        assert!((glass.total_ms() - 7.374).abs() < 1e-9);
        assert_eq!(glass.list_line(), None);
        let classed = PassTimes::from_fns(
            |pass| times.ran(pass),
            |list| match list {
                ClassList::PerPixel => Some(2.1),
                ClassList::Ambient => Some(0.3),
                _ => None,
            },
        );
        assert_eq!(
            classed.list_line().as_deref(),
            Some("lighting by tile list: per_pixel 2.10, ambient 0.30 ms")
        );
    }

    #[test]
    fn spread_takes_the_nearest_rank() {
        assert_eq!(Spread::of(Vec::new()), Spread::default());
        let spread = Spread::of((1..=100).rev().map(f64::from).collect());
        assert_eq!(spread.median, 51.0);
        assert_eq!(spread.p95, 95.0);
        assert_eq!((spread.min, spread.max), (1.0, 100.0));
    }
}
