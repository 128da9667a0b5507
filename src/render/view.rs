//! The view group: group 0 of every pass that draws, culls or shades. It holds the frame
//! uniforms, the scene's lights, the light-binning masks and the cluster lists, declared once
//! here and once in `shaders/view.wgsl`; groups after it are each pass's own.

use crate::render::gpu_data::FrameUniforms;
use crate::render::layout::storage_entry;

/// The group index every pass binds the view group at.
pub const VIEW_GROUP: u32 = 0;

/// The view group's bindings, in the order `shaders/view.wgsl` declares them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ViewBinding {
    /// `frame`: the per-frame uniforms.
    Frame,
    /// `lights`: the scene's light records.
    Lights,
    /// `coarse_masks`: the light-binning masks (written by the binning pass).
    CoarseMasks,
    /// `cluster_offsets`: where each froxel's list starts (written by the cluster pass).
    ClusterOffsets,
    /// `cluster_indices`: the froxels' light lists (written by the cluster pass).
    ClusterIndices,
}

impl ViewBinding {
    pub const ALL: [Self; 5] = [
        Self::Frame,
        Self::Lights,
        Self::CoarseMasks,
        Self::ClusterOffsets,
        Self::ClusterIndices,
    ];

    /// The binding's name in WGSL.
    pub fn name(self) -> &'static str {
        match self {
            Self::Frame => "frame",
            Self::Lights => "lights",
            Self::CoarseMasks => "coarse_masks",
            Self::ClusterOffsets => "cluster_offsets",
            Self::ClusterIndices => "cluster_indices",
        }
    }

    fn layout_entry(self) -> wgpu::BindGroupLayoutEntry {
        let binding = self as u32;
        // Lights are read by vertex stages too (the light markers); the masks and lists by the
        // compute passes and the transparent pass's fragments.
        let stages = wgpu::ShaderStages::COMPUTE | wgpu::ShaderStages::FRAGMENT;
        match self {
            Self::Frame => wgpu::BindGroupLayoutEntry {
                binding,
                visibility: stages | wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(
                        std::mem::size_of::<FrameUniforms>() as u64
                    ),
                },
                count: None,
            },
            Self::Lights => storage_entry(binding, stages | wgpu::ShaderStages::VERTEX, true),
            Self::CoarseMasks | Self::ClusterOffsets | Self::ClusterIndices => {
                storage_entry(binding, stages, true)
            }
        }
    }
}

/// The buffers a view group binds besides the frame uniforms.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct ViewBuffers<'a> {
    pub lights: &'a wgpu::Buffer,
    pub coarse_masks: &'a wgpu::Buffer,
    pub cluster_offsets: &'a wgpu::Buffer,
    pub cluster_indices: &'a wgpu::Buffer,
}

impl<'a> ViewBuffers<'a> {
    fn as_array(self) -> [&'a wgpu::Buffer; 4] {
        [
            self.lights,
            self.coarse_masks,
            self.cluster_offsets,
            self.cluster_indices,
        ]
    }

    fn cloned(self) -> [wgpu::Buffer; 4] {
        self.as_array().map(Clone::clone)
    }
}

/// The owner of the view group: its layout, the frame-uniform buffer and two groups over the
/// same layout. `shading` binds everything; `culling`, for the passes that write the masks
/// and lists through groups of their own, binds a placeholder in those slots, since a buffer
/// may not be read and written in one dispatch. Both are rebuilt only when a buffer they bind
/// is replaced (a new scene, or grown masks or lists), never per frame otherwise.
pub struct ViewBindings {
    pub(crate) layout: wgpu::BindGroupLayout,
    pub(crate) uniforms: wgpu::Buffer,
    placeholder: wgpu::Buffer,
    /// What the groups bind now: lights, masks, offsets, indices.
    bound: [wgpu::Buffer; 4],
    shading: wgpu::BindGroup,
    culling: wgpu::BindGroup,
}

impl ViewBindings {
    pub fn new(device: &wgpu::Device) -> Self {
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("ViewBindings::layout"),
            entries: &ViewBinding::ALL.map(ViewBinding::layout_entry),
        });
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("ViewBindings::uniforms"),
            size: std::mem::size_of::<FrameUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        // A storage binding may not be empty: one word, never read.
        let placeholder = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("ViewBindings::placeholder"),
            size: 4,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let unbound = ViewBuffers {
            lights: &placeholder,
            coarse_masks: &placeholder,
            cluster_offsets: &placeholder,
            cluster_indices: &placeholder,
        };
        let (shading, culling) = Self::bind(device, &layout, &uniforms, &placeholder, unbound);
        let bound = unbound.cloned();
        Self {
            layout,
            uniforms,
            placeholder,
            bound,
            shading,
            culling,
        }
    }

    /// Binds `buffers`, unless they are what the groups bind already (no GPU object is made
    /// then).
    pub(crate) fn prepare(&mut self, device: &wgpu::Device, buffers: ViewBuffers) {
        let same = buffers
            .as_array()
            .iter()
            .zip(&self.bound)
            .all(|(a, b)| *a == b);
        if !same {
            (self.shading, self.culling) = Self::bind(
                device,
                &self.layout,
                &self.uniforms,
                &self.placeholder,
                buffers,
            );
            self.bound = buffers.cloned();
        }
    }

    /// The group of the passes that read everything (all but binning and the cluster pass).
    pub fn shading(&self) -> &wgpu::BindGroup {
        &self.shading
    }

    /// The group of the binning and cluster passes: the frame and the lights, with
    /// placeholders where the masks and lists go.
    pub fn culling(&self) -> &wgpu::BindGroup {
        &self.culling
    }

    fn bind(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        uniforms: &wgpu::Buffer,
        placeholder: &wgpu::Buffer,
        bound: ViewBuffers,
    ) -> (wgpu::BindGroup, wgpu::BindGroup) {
        let group =
            |label, masks: &wgpu::Buffer, offsets: &wgpu::Buffer, indices: &wgpu::Buffer| {
                let resource = |binding| match binding {
                    ViewBinding::Frame => uniforms.as_entire_binding(),
                    ViewBinding::Lights => bound.lights.as_entire_binding(),
                    ViewBinding::CoarseMasks => masks.as_entire_binding(),
                    ViewBinding::ClusterOffsets => offsets.as_entire_binding(),
                    ViewBinding::ClusterIndices => indices.as_entire_binding(),
                };
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some(label),
                    layout,
                    entries: &ViewBinding::ALL.map(|binding| wgpu::BindGroupEntry {
                        binding: binding as u32,
                        resource: resource(binding),
                    }),
                })
            };
        (
            group(
                "ViewBindings::shading",
                bound.coarse_masks,
                bound.cluster_offsets,
                bound.cluster_indices,
            ),
            group(
                "ViewBindings::culling",
                placeholder,
                placeholder,
                placeholder,
            ),
        )
    }
}
