//! The frame context: what every pass binds in one frame, and the timed passes each pass
//! records into. A pass's `encode(&FrameContext, &mut CommandEncoder)` finds all it needs here.

use crate::render::binning::{BinningGrid, CoarseMasks};
use crate::render::clusters::ClusterLists;
use crate::render::config::RenderOptions;
use crate::render::gpu_scene::GpuScene;
use crate::render::targets::RenderTargets;
use crate::render::timing::GpuTimer;

/// One frame's bindings, borrowed from the renderer and the caller for the length of
/// `Renderer::render`.
pub struct FrameContext<'a> {
    /// Group 0 of every pass: the frame uniforms.
    pub frame: &'a wgpu::BindGroup,
    /// The uploaded scene: draws, materials and the lights' bind group.
    pub scene: &'a GpuScene,
    pub options: &'a RenderOptions,
    /// The G-buffer, the HDR image and the tile statistics.
    pub targets: &'a RenderTargets,
    /// The light-binning masks, and the grid this frame bins into.
    pub masks: &'a CoarseMasks,
    pub grid: BinningGrid,
    /// The cluster lists (the lighting pass's group 3 in every variant, with the masks).
    pub clusters: &'a ClusterLists,
    /// The caller's view, which the present pass draws into.
    pub output: &'a wgpu::TextureView,
    pub(crate) timer: Option<&'a GpuTimer>,
}

impl FrameContext<'_> {
    /// Records a compute pass labelled `label`, timed under the same name when the frame is
    /// timed.
    pub fn compute_pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        label: &str,
        record: impl FnOnce(&mut wgpu::ComputePass<'_>),
    ) {
        let query = self.timer.map(|t| t.begin_pass(label, encoder));
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(label),
            timestamp_writes: query
                .as_ref()
                .and_then(|q| q.compute_pass_timestamp_writes()),
        });
        record(&mut pass);
        drop(pass);
        self.end(encoder, query);
    }

    /// Records the render pass `desc`, timed under its label when the frame is timed (its
    /// `timestamp_writes` are filled in here).
    pub fn render_pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        desc: wgpu::RenderPassDescriptor<'_>,
        record: impl FnOnce(&mut wgpu::RenderPass<'_>),
    ) {
        let label = desc.label.unwrap_or("unlabelled pass");
        let query = self.timer.map(|t| t.begin_pass(label, encoder));
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            timestamp_writes: query
                .as_ref()
                .and_then(|q| q.render_pass_timestamp_writes()),
            ..desc
        });
        record(&mut pass);
        drop(pass);
        self.end(encoder, query);
    }

    fn end(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        query: Option<wgpu_profiler::GpuProfilerQuery>,
    ) {
        if let (Some(timer), Some(query)) = (self.timer, query) {
            timer.end_pass(encoder, query);
        }
    }
}
