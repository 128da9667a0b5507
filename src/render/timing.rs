//! Per-pass GPU timing, on wgpu-profiler: a named scope around each pass, read back a few
//! frames late so that a frame never waits for the GPU, and optionally kept for a Chrome
//! trace (`chrome://tracing`, Perfetto).

use std::fmt;
use std::path::Path;

use wgpu_profiler::{GpuProfiler, GpuProfilerQuery, GpuProfilerSettings, GpuTimerQueryResult};

use crate::error::{Error, Result};

/// The timing scopes, one a pass: each pass's label is its scope's name.
pub mod scope {
    /// The light-binning pre-pass, in frames that bin.
    pub const BINNING: &str = "BinningPass";
    /// The cluster pass, in clustered frames.
    pub const CLUSTERS: &str = "ClusterPass";
    pub const GBUFFER: &str = "GBufferPass";
    pub const LIGHTING: &str = "LightingPass";
    /// The transparent pass (with its composite at four samples), in frames with
    /// alpha-blended draws.
    pub const TRANSPARENT: &str = "TransparentPass";
    /// The light markers, in frames that draw them.
    pub const MARKERS: &str = "MarkerPass";
    pub const PRESENT: &str = "PresentPass";
    /// Every scope, in the order a frame runs them.
    pub const ALL: [&str; 7] = [
        BINNING,
        CLUSTERS,
        GBUFFER,
        LIGHTING,
        TRANSPARENT,
        MARKERS,
        PRESENT,
    ];
}

/// GPU milliseconds of each pass of one frame.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PassTimes {
    pub gbuffer_ms: f64,
    /// The light-binning pre-pass (0 in frames without it).
    pub binning_ms: f64,
    /// The cluster pass (0 in frames without it).
    pub clusters_ms: f64,
    pub lighting_ms: f64,
    /// The transparent pass (0 in frames without alpha-blended draws).
    pub transparent_ms: f64,
    pub present_ms: f64,
    /// The light markers (0 in frames without them).
    pub markers_ms: f64,
}

impl PassTimes {
    pub fn total_ms(&self) -> f64 {
        self.gbuffer_ms
            + self.binning_ms
            + self.clusters_ms
            + self.lighting_ms
            + self.transparent_ms
            + self.markers_ms
            + self.present_ms
    }

    /// The times of one frame's scopes; None unless every pass was timed.
    fn from_scopes(scopes: &[GpuTimerQueryResult]) -> Option<Self> {
        // A scope may time several passes (the transparent pass and its composite).
        let ms = |name: &str| {
            let mut times = scopes.iter().filter(|s| s.label == name).peekable();
            times.peek()?;
            times.try_fold(0.0, |sum, scope| {
                let time = scope.time.as_ref()?;
                Some(sum + (time.end - time.start).max(0.0) * 1e3)
            })
        };
        Some(Self {
            gbuffer_ms: ms(scope::GBUFFER)?,
            binning_ms: ms(scope::BINNING).unwrap_or(0.0),
            clusters_ms: ms(scope::CLUSTERS).unwrap_or(0.0),
            lighting_ms: ms(scope::LIGHTING)?,
            transparent_ms: ms(scope::TRANSPARENT).unwrap_or(0.0),
            present_ms: ms(scope::PRESENT)?,
            markers_ms: ms(scope::MARKERS).unwrap_or(0.0),
        })
    }
}

impl fmt::Display for PassTimes {
    /// The passes' GPU milliseconds, leaving out the optional passes in frames without
    /// them: `G-buffer 1.20, binning 0.31, lighting 5.02, present 0.40 ms`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "G-buffer {:.2}", self.gbuffer_ms)?;
        if self.binning_ms > 0.0 {
            write!(f, ", binning {:.2}", self.binning_ms)?;
        }
        if self.clusters_ms > 0.0 {
            write!(f, ", clusters {:.2}", self.clusters_ms)?;
        }
        write!(f, ", lighting {:.2}", self.lighting_ms)?;
        if self.transparent_ms > 0.0 {
            write!(f, ", transparent {:.2}", self.transparent_ms)?;
        }
        if self.markers_ms > 0.0 {
            write!(f, ", markers {:.2}", self.markers_ms)?;
        }
        write!(f, ", present {:.2} ms", self.present_ms)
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

/// Timestamp scopes around the passes. Create with [`GpuTimer::new`] (None where the
/// device lacks `TIMESTAMP_QUERY`), pass to `Renderer::render`, call [`GpuTimer::after_submit`]
/// after each submit and [`GpuTimer::collect`] whenever results are wanted.
pub struct GpuTimer {
    profiler: GpuProfiler,
    queue: wgpu::Queue,
    /// Every frame's scopes since [`GpuTimer::keep_trace`], for [`GpuTimer::write_trace`].
    trace: Option<Vec<GpuTimerQueryResult>>,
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

    /// Resolves this frame's queries (after the last timed pass of the frame).
    pub(crate) fn end_frame(&mut self, encoder: &mut wgpu::CommandEncoder) {
        self.profiler.resolve_queries(encoder);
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
    /// submitted frame has arrived.
    pub fn collect(&mut self, device: &wgpu::Device, wait: bool) -> Vec<PassTimes> {
        let poll = if wait {
            wgpu::PollType::wait_indefinitely()
        } else {
            wgpu::PollType::Poll
        };
        // A failed poll (device lost) leaves frames pending; a later call reports them.
        let _ = device.poll(poll);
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
        let times = PassTimes {
            gbuffer_ms: 1.2,
            binning_ms: 0.0,
            clusters_ms: 0.0,
            lighting_ms: 5.024,
            transparent_ms: 0.0,
            present_ms: 0.4,
            markers_ms: 0.25,
        };
        assert_eq!(
            times.to_string(),
            "G-buffer 1.20, lighting 5.02, markers 0.25, present 0.40 ms"
        );
        let glass = PassTimes {
            transparent_ms: 0.5,
            ..times
        };
        assert_eq!(
            glass.to_string(),
            "G-buffer 1.20, lighting 5.02, transparent 0.50, markers 0.25, present 0.40 ms"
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
