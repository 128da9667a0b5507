//! The view group: group 0 of every pass that draws, culls or shades. It holds the frame
//! uniforms, the lights (in the lighting order), the light-binning masks, the cluster lists
//! and the shadow atlas with its views, declared once here and once in `shaders/view.wgsl`;
//! groups after it are each pass's own.

use crate::render::gpu_data::FrameUniforms;
use crate::render::layout::{storage_entry, texture_entry_of};

/// The group index every pass binds the view group at.
pub const VIEW_GROUP: u32 = 0;

/// The view group's bindings, in the order `shaders/view.wgsl` declares them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ViewBinding {
    /// `frame`: the per-frame uniforms.
    Frame,
    /// `lights`: the light records, in the lighting order (the scene's, or the shadow pass's
    /// with the frame's shadow-casting lights last).
    Lights,
    /// `coarse_masks`: the light-binning masks (written by the binning pass).
    CoarseMasks,
    /// `cluster_offsets`: where each froxel's list starts (written by the cluster pass).
    ClusterOffsets,
    /// `cluster_indices`: the froxels' light lists (written by the cluster pass).
    ClusterIndices,
    /// `shadow_atlas`: the shadow views' depth (written by the shadow pass).
    ShadowAtlas,
    /// `shadow_sampler`: the comparison sampler the shadow lookups filter with.
    ShadowSampler,
    /// `shadow_views`: each shadow view's matrix and tile.
    ShadowViews,
}

impl ViewBinding {
    pub const ALL: [Self; 8] = [
        Self::Frame,
        Self::Lights,
        Self::CoarseMasks,
        Self::ClusterOffsets,
        Self::ClusterIndices,
        Self::ShadowAtlas,
        Self::ShadowSampler,
        Self::ShadowViews,
    ];

    /// The binding's name in WGSL.
    pub fn name(self) -> &'static str {
        match self {
            Self::Frame => "frame",
            Self::Lights => "lights",
            Self::CoarseMasks => "coarse_masks",
            Self::ClusterOffsets => "cluster_offsets",
            Self::ClusterIndices => "cluster_indices",
            Self::ShadowAtlas => "shadow_atlas",
            Self::ShadowSampler => "shadow_sampler",
            Self::ShadowViews => "shadow_views",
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
            Self::CoarseMasks | Self::ClusterOffsets | Self::ClusterIndices | Self::ShadowViews => {
                storage_entry(binding, stages, true)
            }
            Self::ShadowAtlas => texture_entry_of(binding, stages, wgpu::TextureSampleType::Depth),
            Self::ShadowSampler => wgpu::BindGroupLayoutEntry {
                binding,
                visibility: stages,
                ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                count: None,
            },
        }
    }
}

/// The resources a view group binds besides the frame uniforms and the shadow sampler.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct ViewBuffers<'a> {
    pub lights: &'a wgpu::Buffer,
    pub coarse_masks: &'a wgpu::Buffer,
    pub cluster_offsets: &'a wgpu::Buffer,
    pub cluster_indices: &'a wgpu::Buffer,
    pub shadow_atlas: &'a wgpu::TextureView,
    pub shadow_views: &'a wgpu::Buffer,
}

impl<'a> ViewBuffers<'a> {
    fn as_array(self) -> [&'a wgpu::Buffer; 5] {
        [
            self.lights,
            self.coarse_masks,
            self.cluster_offsets,
            self.cluster_indices,
            self.shadow_views,
        ]
    }

    fn cloned(self) -> ([wgpu::Buffer; 5], wgpu::TextureView) {
        (self.as_array().map(Clone::clone), self.shadow_atlas.clone())
    }
}

/// The owner of the view group: its layout, the frame-uniform buffer, the shadow sampler and
/// two groups over the same layout. `shading` binds everything; `culling`, for the passes that write the masks
/// and lists through groups of their own, binds a placeholder in those slots, since a buffer
/// may not be read and written in one dispatch. Both are rebuilt only when a buffer they bind
/// is replaced (a new scene, or grown masks or lists), never per frame otherwise.
pub struct ViewBindings {
    pub(crate) layout: wgpu::BindGroupLayout,
    pub(crate) uniforms: wgpu::Buffer,
    placeholder: wgpu::Buffer,
    /// What the atlas slot binds before the first frame that casts: one texel, never read.
    pub(crate) no_atlas: wgpu::TextureView,
    shadow_sampler: wgpu::Sampler,
    /// What the groups bind now: lights, masks, offsets, indices, shadow views; the shadow
    /// atlas.
    bound: ([wgpu::Buffer; 5], wgpu::TextureView),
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
        // The lookup gathers 2x2 comparisons with it and weighs them itself (a gather does
        // not filter).
        let shadow_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("ViewBindings::shadow_sampler"),
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let no_atlas = device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some("ViewBindings::no_atlas"),
                size: wgpu::Extent3d {
                    width: 1,
                    height: 1,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Depth32Float,
                usage: wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            })
            .create_view(&Default::default());
        let unbound = ViewBuffers {
            lights: &placeholder,
            coarse_masks: &placeholder,
            cluster_offsets: &placeholder,
            cluster_indices: &placeholder,
            shadow_atlas: &no_atlas,
            shadow_views: &placeholder,
        };
        let (shading, culling) = Self::bind(
            device,
            &layout,
            &uniforms,
            &placeholder,
            &shadow_sampler,
            unbound,
        );
        let bound = unbound.cloned();
        Self {
            layout,
            uniforms,
            placeholder,
            no_atlas,
            shadow_sampler,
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
            .zip(&self.bound.0)
            .all(|(a, b)| *a == b)
            && *buffers.shadow_atlas == self.bound.1;
        if !same {
            (self.shading, self.culling) = Self::bind(
                device,
                &self.layout,
                &self.uniforms,
                &self.placeholder,
                &self.shadow_sampler,
                buffers,
            );
            self.bound = buffers.cloned();
        }
    }

    /// The group of the passes that read everything (all but binning and the cluster pass).
    pub fn shading(&self) -> &wgpu::BindGroup {
        &self.shading
    }

    /// The group of the binning and cluster passes: the frame, the lights and the shadows,
    /// with placeholders where the masks and lists go.
    pub fn culling(&self) -> &wgpu::BindGroup {
        &self.culling
    }

    fn bind(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        uniforms: &wgpu::Buffer,
        placeholder: &wgpu::Buffer,
        shadow_sampler: &wgpu::Sampler,
        bound: ViewBuffers,
    ) -> (wgpu::BindGroup, wgpu::BindGroup) {
        let group = |label,
                     masks: &wgpu::Buffer,
                     offsets: &wgpu::Buffer,
                     indices: &wgpu::Buffer| {
            let resource = |binding| match binding {
                ViewBinding::Frame => uniforms.as_entire_binding(),
                ViewBinding::Lights => bound.lights.as_entire_binding(),
                ViewBinding::CoarseMasks => masks.as_entire_binding(),
                ViewBinding::ClusterOffsets => offsets.as_entire_binding(),
                ViewBinding::ClusterIndices => indices.as_entire_binding(),
                ViewBinding::ShadowAtlas => wgpu::BindingResource::TextureView(bound.shadow_atlas),
                ViewBinding::ShadowSampler => wgpu::BindingResource::Sampler(shadow_sampler),
                ViewBinding::ShadowViews => bound.shadow_views.as_entire_binding(),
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
