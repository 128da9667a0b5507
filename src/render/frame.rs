//! The frame context: what every pass binds in one frame, and the timed passes each pass
//! records into. A pass's `encode(&FrameContext, &mut CommandEncoder)` finds here what the
//! frame shares; what a pass alone uses, it owns.

use crate::render::config::{Culling, RenderOptions, ShadingMode, TileClasses};
use crate::render::gpu_scene::GpuScene;
use crate::render::targets::RenderTargets;
use crate::render::timing::{GpuTimer, Pass};

/// A pass of the frame: which one it is in the pass list, whether this frame runs it, and how
/// it records. `Renderer::render` walks its passes in [`Pass::ALL`] order.
pub trait FramePass {
    fn pass(&self) -> Pass;

    /// Whether `frame` runs this pass (most passes run in every frame).
    fn runs(&self, _frame: &FrameContext) -> bool {
        true
    }

    /// Records the pass into `encoder`, under the timing scope `self.pass().scope()`.
    fn encode(&self, frame: &FrameContext, encoder: &mut wgpu::CommandEncoder);
}

/// Which culling structures a frame builds, decided once a frame from its options and scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FramePlan {
    /// The binning pass fills the coarse masks (binned culling, or froxel lists to build).
    pub bins: bool,
    /// The cluster pass fills the froxel lists (clustered culling, or tiled shading of
    /// alpha-blended draws, which shade from them whatever the opaque culling).
    pub lists: bool,
    /// The frame has shadow views: the lighting pass runs its variant with the shadow lookup.
    pub shadows: bool,
    /// The classification pass sorts the tiles into classes, which the lighting pass shades
    /// one pipeline a class (tiled shading, binned culling, tile classes on).
    pub classes: bool,
}

impl FramePlan {
    /// The plan of a frame shaded with `options`, of a scene with alpha-blended draws or not,
    /// with shadow views or not.
    pub fn new(options: &RenderOptions, glass: bool, shadows: bool) -> Self {
        let tiled = options.mode == ShadingMode::Tiled;
        // The transparent pass shades from froxel lists, which start from the binning masks,
        // whatever the opaque surfaces' culling.
        let lists = tiled && (options.culling == Culling::Clustered || glass);
        let binned = tiled && options.culling.needs_binning();
        Self {
            bins: binned || lists,
            lists,
            shadows,
            classes: binned && options.tile_classes != TileClasses::Off,
        }
    }
}

/// One frame's bindings, borrowed from the renderer and the caller for the length of
/// `Renderer::render`.
pub struct FrameContext<'a> {
    /// The view group (group 0) of the passes that shade: frame uniforms, lights, binning
    /// masks and cluster lists.
    pub view: &'a wgpu::BindGroup,
    /// The view group of the passes that write the masks and lists (binning, clusters).
    pub culling_view: &'a wgpu::BindGroup,
    /// The uploaded scene: draws, materials and lights.
    pub scene: &'a GpuScene,
    pub options: &'a RenderOptions,
    pub plan: FramePlan,
    /// The G-buffer, the HDR image and the tile statistics.
    pub targets: &'a RenderTargets,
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
