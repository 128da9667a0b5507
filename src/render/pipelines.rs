//! The pipeline builders every pass shares: a pipeline layout over its groups, a compute
//! pipeline from one entry point, a fullscreen-triangle pipeline, and a dispatch's shape.

use crate::render::constants::MAX_GROUPS_PER_DIMENSION;

/// A pipeline layout over `groups`, group 0 first.
pub(crate) fn pipeline_layout(
    device: &wgpu::Device,
    label: &str,
    groups: &[&wgpu::BindGroupLayout],
) -> wgpu::PipelineLayout {
    let groups: Vec<Option<&wgpu::BindGroupLayout>> = groups.iter().copied().map(Some).collect();
    device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &groups,
        immediate_size: 0,
    })
}

/// How a compute pipeline treats workgroup memory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum WorkgroupMemory {
    /// Zeroed before the first read, as WebGPU does by default.
    Zeroed,
    /// Left as it is: for shaders that write every workgroup variable before reading it,
    /// since the zeroing costs some devices (SwiftShader) more than a small frame's work.
    WrittenFirst,
}

/// The compute pipeline of `entry` in `module`.
pub(crate) fn compute_pipeline(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    entry: &str,
    memory: WorkgroupMemory,
) -> wgpu::ComputePipeline {
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        module,
        entry_point: Some(entry),
        compilation_options: wgpu::PipelineCompilationOptions {
            zero_initialize_workgroup_memory: memory == WorkgroupMemory::Zeroed,
            ..Default::default()
        },
        cache: None,
    })
}

/// A pipeline that draws one triangle over the target (`vs_fullscreen` of fullscreen.wgsl,
/// three vertices, no buffers) with the fragment entry `fragment` of `module` into `target`.
pub(crate) fn fullscreen_pipeline(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    fragment: &str,
    target: wgpu::ColorTargetState,
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_fullscreen"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: Default::default(),
        depth_stencil: None,
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(fragment),
            compilation_options: Default::default(),
            targets: &[Some(target)],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// `groups` workgroups as a dispatch's x and y, x within the per-dimension limit; shaders
/// number a workgroup `y * x_groups + x`.
pub(crate) fn dispatch_shape(groups: u32) -> (u32, u32) {
    (
        groups.min(MAX_GROUPS_PER_DIMENSION),
        groups.div_ceil(MAX_GROUPS_PER_DIMENSION),
    )
}
