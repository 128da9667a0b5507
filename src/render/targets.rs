//! The frame's render targets: the G-buffer, the HDR lighting output and per-tile statistics,
//! and the groups through which the passes bind them.

use crate::error::{Error, Result};
use crate::render::config::{ClassList, Msaa, TileSize};
use crate::render::layout::{storage_entry, texture_entry};
use crate::render::limits::storage_limit;

/// One plane of the G-buffer: its name (`gbuffer_<name>` in WGSL, `GBufferPass::<name>` as a
/// label) and its format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GBufferPlane {
    pub name: &'static str,
    pub format: wgpu::TextureFormat,
}

/// The G-buffer's layout, the one description that its textures, the G-buffer pass's
/// attachments, every reader's layout entries and bindings (group 1, bindings 0.. in this
/// order) and the WGSL declarations (emitted by the shader prefix) are made from. Depth comes
/// first (the depth attachment); the colour planes follow at locations 0, 1, ... of the
/// G-buffer pass's output (`GBufferOutput` in gbuffer.wgsl).
pub const GBUFFER_PLANES: [GBufferPlane; 5] = [
    // Depth, from which the shaders reconstruct each sample's world position (the inverse
    // view-projection of the sample's point in the pixel at that depth); 1.0, the clear
    // value, marks background. 32-bit float: positions need more than 16 or 24 bits give.
    GBufferPlane {
        name: "depth",
        format: wgpu::TextureFormat::Depth32Float,
    },
    // Unit normal (xyz) and Phong's specular intensity or the metallic-roughness metalness (w).
    GBufferPlane {
        name: "normal",
        format: wgpu::TextureFormat::Rgba16Float,
    },
    // Linear albedo or base colour (rgb), and Phong's shininess or the perceptual roughness (a);
    // 16-bit floats hold shininess up to 65504 and roughness to 2^-11 near 1.
    GBufferPlane {
        name: "albedo",
        format: wgpu::TextureFormat::Rgba16Float,
    },
    // The view depth of the drawn surface's plane at the pixel centre: the same in every
    // sample a surface covers, so a pixel whose samples disagree here holds an edge.
    GBufferPlane {
        name: "surface",
        format: wgpu::TextureFormat::R32Float,
    },
    // Emitted radiance (rgb, HDR: a float format, and WebGPU renders no 4-byte float RGB
    // format without an optional feature) and ambient occlusion (a). With the planes above,
    // 28 of the 32 bytes a sample WebGPU allows its colour attachments.
    GBufferPlane {
        name: "emission",
        format: wgpu::TextureFormat::Rgba16Float,
    },
];

/// The depth plane's format (the G-buffer and transparent passes test against it).
pub const DEPTH_FORMAT: wgpu::TextureFormat = GBUFFER_PLANES[0].format;
/// Linear HDR radiance written by the lighting pass.
pub const HDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// A texture and its default view.
pub struct Target {
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
}

impl Target {
    /// A single-level 2D texture of `format` with `samples` samples a texel.
    pub fn new(
        device: &wgpu::Device,
        label: &str,
        (width, height): (u32, u32),
        samples: u32,
        format: wgpu::TextureFormat,
        usage: wgpu::TextureUsages,
    ) -> Self {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: samples,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        });
        let view = texture.create_view(&Default::default());
        Self { texture, view }
    }
}

/// All size-dependent GPU memory of the renderer, rebuilt on resize.
pub struct RenderTargets {
    pub width: u32,
    pub height: u32,
    pub tiles_x: u32,
    pub tiles_y: u32,
    pub tile: TileSize,
    pub msaa: Msaa,
    /// The G-buffer, `msaa.samples()` samples a pixel, in [`GBUFFER_PLANES`] order.
    pub gbuffer: [Target; GBUFFER_PLANES.len()],
    /// The resolved lighting, one value a pixel: radiance in rgb, the samples shaded in alpha.
    pub hdr: Target,
    /// Culling statistics, `TileSize::stats_words` u32 a tile (see `TileStats`).
    pub tile_stats: wgpu::Buffer,
    /// The tile class lists (shaders/class_lists.wgsl): a count a list, then a slot a tile
    /// for each list, then each tile's own light list, then each tile's bounds record.
    pub class_lists: wgpu::Buffer,
    /// Per list, the lighting pass's indirect dispatch over it (x, y, z).
    pub class_arguments: wgpu::Buffer,
}

/// The words of the class lists buffer for `tiles` tiles (shaders/class_lists.wgsl) that hold
/// the tiles' bounds records, which end it.
fn class_list_words(tiles: u64, tile: TileSize) -> std::ops::Range<u64> {
    let lists = ClassList::SLOTS as u64;
    let records = lists * (1 + tiles) + tiles * u64::from(tile.list_words());
    records..records + tiles * u64::from(tile.bounds_words())
}

impl RenderTargets {
    /// The bytes of `class_lists` that hold the tiles' bounds records, which each classed frame
    /// clears.
    pub fn tile_bounds_bytes(&self) -> std::ops::Range<u64> {
        let words = class_list_words(u64::from(self.tiles_x * self.tiles_y), self.tile);
        4 * words.start..4 * words.end
    }

    pub fn new(
        device: &wgpu::Device,
        (width, height): (u32, u32),
        tile: TileSize,
        msaa: Msaa,
    ) -> Result<Self> {
        check_size(device, width, height)?;
        // Read by textureLoad only: multisampled textures cannot be copied, so readback goes
        // through a compute pass (`GBufferReadback`).
        let gbuffer = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
        let samples = msaa.samples();
        let plane = |plane: &GBufferPlane| {
            let label = format!("GBufferPass::{}", plane.name);
            Target::new(
                device,
                &label,
                (width, height),
                samples,
                plane.format,
                gbuffer,
            )
        };
        let tiles_x = width.div_ceil(tile.pixels());
        let tiles_y = height.div_ceil(tile.pixels());
        let lists = ClassList::SLOTS as u64;
        let tiles = u64::from(tiles_x * tiles_y);
        let class_list_bytes = 4 * class_list_words(tiles, tile).end;
        let limit = storage_limit(device);
        if class_list_bytes > limit {
            return Err(Error::ExceedsDevice {
                what: format!("the tile class lists of {tiles_x}x{tiles_y} tiles"),
                size: class_list_bytes,
                limit,
                unit: "bytes",
            });
        }
        Ok(Self {
            width,
            height,
            tiles_x,
            tiles_y,
            tile,
            msaa,
            gbuffer: GBUFFER_PLANES.each_ref().map(plane),
            hdr: Target::new(
                device,
                "LightingPass::hdr",
                (width, height),
                1,
                HDR_FORMAT,
                wgpu::TextureUsages::STORAGE_BINDING
                    | wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::COPY_SRC,
            ),
            tile_stats: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("LightingPass::tile_stats"),
                size: u64::from(tiles_x * tiles_y * tile.stats_words()) * 4,
                // COPY_DST: clustered frames clear it first.
                usage: wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_SRC
                    | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            // COPY_DST: each classed frame clears the counts first.
            class_lists: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("ClassifyPass::class_lists"),
                size: class_list_bytes,
                usage: wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_SRC
                    | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            class_arguments: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("ClassifyPass::class_arguments"),
                size: 12 * lists,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::INDIRECT,
                mapped_at_creation: false,
            }),
        })
    }

    /// Bytes of render targets per pixel at `msaa`, without the caller's output texture and
    /// the tile statistics: the G-buffer's bytes a sample times the samples, and the HDR image.
    pub fn bytes_per_pixel(msaa: Msaa) -> u64 {
        let bytes = |f: wgpu::TextureFormat| u64::from(f.block_copy_size(None).unwrap_or(4));
        let gbuffer: u64 = GBUFFER_PLANES.iter().map(|plane| bytes(plane.format)).sum();
        gbuffer * u64::from(msaa.samples()) + bytes(HDR_FORMAT)
    }

    /// The G-buffer's depth plane.
    pub fn depth(&self) -> &Target {
        &self.gbuffer[0]
    }

    /// The G-buffer's colour planes, in the G-buffer pass's output order.
    pub fn gbuffer_colours(&self) -> &[Target] {
        &self.gbuffer[1..]
    }

    /// The G-buffer views in the order every pass binds them ([`GBUFFER_PLANES`] order).
    pub fn gbuffer_views(&self) -> [wgpu::BindingResource<'_>; GBUFFER_PLANES.len()] {
        self.gbuffer
            .each_ref()
            .map(|t| wgpu::BindingResource::TextureView(&t.view))
    }
}

/// A render size the device can hold, or an error naming why not.
pub fn check_size(device: &wgpu::Device, width: u32, height: u32) -> Result<()> {
    let max = device.limits().max_texture_dimension_2d;
    let reason = if width == 0 || height == 0 {
        "width and height must be at least 1".to_string()
    } else if width > max || height > max {
        format!("this device allows at most {max} pixels a side")
    } else {
        return Ok(());
    };
    Err(Error::InvalidSize {
        width,
        height,
        reason,
    })
}

/// The layout entries of the G-buffer at bindings `first`.. in [`GBUFFER_PLANES`] order,
/// multisampled at 4 samples; read with textureLoad.
fn gbuffer_entries(
    first: u32,
    visibility: wgpu::ShaderStages,
    msaa: Msaa,
) -> Vec<wgpu::BindGroupLayoutEntry> {
    (first..)
        .zip(GBUFFER_PLANES)
        .map(|(binding, plane)| wgpu::BindGroupLayoutEntry {
            binding,
            visibility,
            ty: wgpu::BindingType::Texture {
                sample_type: if plane.format.is_depth_stencil_format() {
                    wgpu::TextureSampleType::Depth
                } else {
                    wgpu::TextureSampleType::Float { filterable: false }
                },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: msaa != Msaa::X1,
            },
            count: None,
        })
        .collect()
}

/// A target a pass reads or writes through its group of targets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum TargetBinding {
    /// The G-buffer: a binding a plane, in [`GBUFFER_PLANES`] order, read with textureLoad (the
    /// shader prefix declares them).
    GBuffer,
    /// The HDR image as a write-only storage texture.
    HdrOutput,
    /// The HDR image as a texture read with textureLoad.
    HdrImage,
    /// The tile statistics, a storage buffer.
    TileStats { writable: bool },
    /// The tile class lists, a storage buffer.
    ClassLists { writable: bool },
    /// The class lists' indirect dispatch arguments, a storage buffer written.
    ClassArguments,
}

/// A pass's group of the frame's targets (group 1 of the lighting, marker and present passes
/// and the G-buffer readback): its layout, built once, and its group over the current
/// targets, bound again on resize and never per frame.
pub(crate) struct TargetsGroup {
    label: &'static str,
    bindings: &'static [TargetBinding],
    pub(crate) layout: wgpu::BindGroupLayout,
    group: wgpu::BindGroup,
}

impl TargetsGroup {
    /// The `bindings`, numbered from 0 in order, visible to `stages`, over `targets`.
    pub(crate) fn new(
        device: &wgpu::Device,
        label: &'static str,
        stages: wgpu::ShaderStages,
        bindings: &'static [TargetBinding],
        targets: &RenderTargets,
    ) -> Self {
        let mut entries = Vec::new();
        for binding in bindings {
            let next = entries.len() as u32;
            match *binding {
                TargetBinding::GBuffer => {
                    entries.extend(gbuffer_entries(next, stages, targets.msaa));
                }
                TargetBinding::HdrOutput => entries.push(wgpu::BindGroupLayoutEntry {
                    binding: next,
                    visibility: stages,
                    ty: wgpu::BindingType::StorageTexture {
                        access: wgpu::StorageTextureAccess::WriteOnly,
                        format: HDR_FORMAT,
                        view_dimension: wgpu::TextureViewDimension::D2,
                    },
                    count: None,
                }),
                TargetBinding::HdrImage => entries.push(texture_entry(next, stages, false)),
                TargetBinding::TileStats { writable } | TargetBinding::ClassLists { writable } => {
                    entries.push(storage_entry(next, stages, !writable));
                }
                TargetBinding::ClassArguments => entries.push(storage_entry(next, stages, false)),
            }
        }
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(label),
            entries: &entries,
        });
        let group = Self::bind(device, label, &layout, bindings, targets);
        Self {
            label,
            bindings,
            layout,
            group,
        }
    }

    /// Binds a new set of targets (after a resize).
    pub(crate) fn resize(&mut self, device: &wgpu::Device, targets: &RenderTargets) {
        self.group = Self::bind(device, self.label, &self.layout, self.bindings, targets);
    }

    pub(crate) fn group(&self) -> &wgpu::BindGroup {
        &self.group
    }

    fn bind(
        device: &wgpu::Device,
        label: &str,
        layout: &wgpu::BindGroupLayout,
        bindings: &[TargetBinding],
        targets: &RenderTargets,
    ) -> wgpu::BindGroup {
        let mut resources = Vec::new();
        for binding in bindings {
            match binding {
                TargetBinding::GBuffer => resources.extend(targets.gbuffer_views()),
                TargetBinding::HdrOutput | TargetBinding::HdrImage => {
                    resources.push(wgpu::BindingResource::TextureView(&targets.hdr.view));
                }
                TargetBinding::TileStats { .. } => {
                    resources.push(targets.tile_stats.as_entire_binding());
                }
                TargetBinding::ClassLists { .. } => {
                    resources.push(targets.class_lists.as_entire_binding());
                }
                TargetBinding::ClassArguments => {
                    resources.push(targets.class_arguments.as_entire_binding());
                }
            }
        }
        let entries: Vec<wgpu::BindGroupEntry> = resources
            .into_iter()
            .enumerate()
            .map(|(binding, resource)| wgpu::BindGroupEntry {
                binding: binding as u32,
                resource,
            })
            .collect();
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(label),
            layout,
            entries: &entries,
        })
    }
}
