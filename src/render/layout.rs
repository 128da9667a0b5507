//! Bind-group layouts shared between the passes and the uploaded scene, and the entry helpers
//! every layout is built from. Group 0 of every pass is the view group (`view.rs`).

/// A layout entry for a 2D float texture (read with textureLoad unless `filterable`).
pub(crate) fn texture_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
    filterable: bool,
) -> wgpu::BindGroupLayoutEntry {
    texture_entry_of(
        binding,
        visibility,
        wgpu::TextureSampleType::Float { filterable },
    )
}

/// A layout entry for a single-sampled 2D texture of `sample_type`.
pub(crate) fn texture_entry_of(
    binding: u32,
    visibility: wgpu::ShaderStages,
    sample_type: wgpu::TextureSampleType,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Texture {
            sample_type,
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

/// A layout entry for a filtering sampler of the fragment stage.
pub(crate) fn sampler_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
        count: None,
    }
}

/// A layout entry for a storage buffer.
pub(crate) fn storage_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
    read_only: bool,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// Bind-group entries binding 0, 1, ... to `resources`, in order.
pub(crate) fn entries<'a, const N: usize>(
    resources: [wgpu::BindingResource<'a>; N],
) -> [wgpu::BindGroupEntry<'a>; N] {
    let mut binding = 0;
    resources.map(|resource| {
        binding += 1;
        wgpu::BindGroupEntry {
            binding: binding - 1,
            resource,
        }
    })
}

/// The maps a material binds, each a texture and its sampler (bindings 2k and 2k + 1 of the
/// material group): base colour, normal, metallic-roughness, occlusion and emission.
pub(crate) const MATERIAL_MAPS: usize = 5;

/// The layouts of what an uploaded scene binds: the passes' pipelines are built on them, and
/// a `GpuScene` makes its bind groups from them.
pub struct SceneLayouts {
    /// G-buffer and transparent group 1: instance and material records.
    pub(crate) instances: wgpu::BindGroupLayout,
    /// G-buffer and transparent group 2: a material's base-colour texture, normal map,
    /// metallic-roughness, occlusion and emissive maps, each with its sampler.
    pub(crate) material: wgpu::BindGroupLayout,
}

impl SceneLayouts {
    pub fn new(device: &wgpu::Device) -> Self {
        let storage = |binding| storage_entry(binding, wgpu::ShaderStages::VERTEX_FRAGMENT, true);
        Self {
            instances: device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("SceneLayouts::instances"),
                entries: &[storage(0), storage(1)],
            }),
            material: device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("SceneLayouts::material"),
                entries: &std::array::from_fn::<_, { 2 * MATERIAL_MAPS }, _>(|binding| {
                    let binding = binding as u32;
                    if binding % 2 == 0 {
                        texture_entry(binding, wgpu::ShaderStages::FRAGMENT, true)
                    } else {
                        sampler_entry(binding)
                    }
                }),
            }),
        }
    }
}
