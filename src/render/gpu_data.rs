//! Rust mirrors of the structs the shaders read; tests/shaders.rs checks sizes and offsets
//! against the WGSL declarations through naga's reflection.

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3};

use crate::render::config::{RenderOptions, TileClasses};
use crate::render::constants::{
    CLUSTER_SLICES, LIGHT_DIRECTIONAL, LIGHT_POINT, LIGHT_SPOT, SHADOW_NONE,
};
use crate::render::grids::BinningGrid;
use crate::scene::{AlphaMode, Camera, Instance, Light, LightKind, Material, UvTransform};

/// `FrameUniforms` of shaders/view.wgsl: the camera and its projection, the light count and
/// ambient, the present pass's settings, the viewport, and the frame's binning grid.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct FrameUniforms {
    pub view_proj: [[f32; 4]; 4],
    pub view: [[f32; 4]; 4],
    pub ray_x: [f32; 3],
    pub depth_scale: f32,
    pub ray_y: [f32; 3],
    pub depth_offset: f32,
    pub ray_z: [f32; 3],
    /// Views in the shadow atlas this frame (the shadow debug views walk them).
    pub shadow_views: u32,
    pub camera_position: [f32; 3],
    pub light_count: u32,
    pub ambient: [f32; 3],
    pub specular_tint: u32,
    pub exposure: f32,
    pub tonemap: u32,
    pub debug_view: u32,
    pub heatmap_max: u32,
    pub viewport_width: u32,
    pub viewport_height: u32,
    pub near: f32,
    pub coarse_size: u32,
    pub projection_scale: [f32; 2],
    pub coarse_tiles_x: u32,
    pub coarse_tiles_y: u32,
    pub summary_words: u32,
    pub mask_words: u32,
    /// Cluster slices per doubling of the view distance: slice k starts at
    /// near * 2^(k / cluster_depth_scale).
    pub cluster_depth_scale: f32,
    pub far: f32,
    /// The lighting order: lights from this index on have shadow views this frame, those
    /// before it none (the light count in a frame without shadow views).
    pub first_shadowed: u32,
    /// The shading model's `BRDF_*` number.
    pub brdf: u32,
    /// The few-light threshold of the tile classes (shaders/classify.wgsl).
    pub few_lights: u32,
    pub _pad2: u32,
}

impl FrameUniforms {
    /// The uniforms of a frame of `width` x `height` pixels seen by `camera`, with `lights`
    /// lights binned into `grid`.
    pub fn new(
        camera: &Camera,
        (width, height): (u32, u32),
        lights: u32,
        ambient: Vec3,
        options: &RenderOptions,
        grid: &BinningGrid,
    ) -> Self {
        let aspect = width as f32 / height as f32;
        let (view_proj, view, eye) = camera_matrices(camera, aspect);
        let projection = camera.projection(aspect);
        // The camera's axes in world space (the view matrix is a rigid look-at).
        let camera_to_world = glam::Mat3::from_mat4(view).transpose();
        // Depth d to view distance n*f / (f - d (f - n)), as a / (d + b) (wgpu's 0..1 depth).
        let range = camera.near - camera.far;
        let depth = (camera.near * camera.far / range, camera.far / range);
        Self {
            view_proj: view_proj.to_cols_array_2d(),
            view: view.to_cols_array_2d(),
            ray_x: (camera_to_world.x_axis / projection.x_axis.x).to_array(),
            depth_scale: depth.0,
            ray_y: (camera_to_world.y_axis / projection.y_axis.y).to_array(),
            depth_offset: depth.1,
            ray_z: (-camera_to_world.z_axis).to_array(),
            shadow_views: 0,
            camera_position: eye.to_array(),
            light_count: lights,
            ambient: ambient.to_array(),
            specular_tint: u32::from(options.specular_tint),
            exposure: options.exposure,
            tonemap: options.tonemap.shader_id(),
            debug_view: options.debug_view.shader_id(),
            heatmap_max: if options.heatmap_max == 0 {
                lights.max(1)
            } else {
                options.heatmap_max
            },
            viewport_width: width,
            viewport_height: height,
            near: camera.near,
            coarse_size: grid.coarse_size,
            projection_scale: [projection.x_axis.x, projection.y_axis.y],
            coarse_tiles_x: grid.tiles_x,
            coarse_tiles_y: grid.tiles_y,
            summary_words: grid.summary_words,
            mask_words: grid.mask_words,
            cluster_depth_scale: CLUSTER_SLICES as f32 / (camera.far / camera.near).log2(),
            far: camera.far,
            first_shadowed: lights,
            brdf: options.brdf.shader_id(),
            few_lights: match options.tile_classes {
                TileClasses::FewLights(n) => n,
                TileClasses::Off => 0,
            },
            _pad2: 0,
        }
    }
}

// The sizes the shaders and the memory budget expect; tests/shaders.rs checks every offset.
const _: () = assert!(std::mem::size_of::<FrameUniforms>() == 288);
const _: () = assert!(std::mem::size_of::<GpuLight>() == 64);
const _: () = assert!(std::mem::size_of::<GpuShadowView>() == 96);
const _: () = assert!(std::mem::size_of::<InstanceData>() == 144);
const _: () = assert!(std::mem::size_of::<MaterialData>() == 240);
const _: () = assert!(std::mem::size_of::<Vertex>() == 64);

/// Bytes of light data per light on the GPU.
pub const LIGHT_BYTES: u64 = std::mem::size_of::<GpuLight>() as u64;

/// `GpuLight` of shaders/view.wgsl: 64 bytes a light.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuLight {
    pub position: [f32; 3],
    pub range: f32,
    pub color: [f32; 3],
    pub kind: u32,
    pub direction: [f32; 3],
    pub cos_outer: f32,
    pub cos_inner: f32,
    pub sin_outer: f32,
    /// `SHADOW_NONE`, or the light's first shadow view in the low 24 bits and its view
    /// count above (the renderer sets it in the frames where the light casts).
    pub shadow: u32,
    pub _pad1: f32,
}

impl From<&Light> for GpuLight {
    /// Expects a validated light (finite, non-zero direction). It casts no shadow.
    fn from(light: &Light) -> Self {
        let color = (light.color * light.intensity).to_array();
        let zero = Self {
            color,
            shadow: SHADOW_NONE,
            ..Self::zeroed()
        };
        match light.kind {
            LightKind::Directional { direction } => Self {
                kind: LIGHT_DIRECTIONAL,
                direction: direction.normalize().to_array(),
                ..zero
            },
            LightKind::Point { position, range } => Self {
                kind: LIGHT_POINT,
                position: position.to_array(),
                range,
                ..zero
            },
            LightKind::Spot {
                position,
                direction,
                range,
                inner_angle,
                outer_angle,
            } => Self {
                kind: LIGHT_SPOT,
                position: position.to_array(),
                range,
                direction: direction.normalize().to_array(),
                cos_outer: outer_angle.cos(),
                cos_inner: inner_angle.cos(),
                sin_outer: outer_angle.sin(),
                ..zero
            },
        }
    }
}

/// `ShadowView` of shaders/view.wgsl: one view of the shadow atlas, 96 bytes.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuShadowView {
    /// World to the view's clip space (depth 0 at its near plane, 1 at its far one).
    pub view_proj: [[f32; 4]; 4],
    /// The view's tile in atlas UV: origin x, y and side x, y.
    pub rect: [f32; 4],
    /// The world size of one texel times the clip w (the distance along a perspective view's
    /// axis; 1 for an orthographic view): how far the lookup offsets along the normal.
    pub texel_size: f32,
    /// A cascade shades up to this view distance (the last cascade's is the shadow's reach;
    /// other views have f32::MAX).
    pub split_far: f32,
    /// The light the view belongs to: its index in the scene in a plan
    /// (`ShadowPlan::views`), its index in the lighting order in the records the shaders read.
    pub light: u32,
    pub _pad1: f32,
}

/// `InstanceData` of shaders/surface.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct InstanceData {
    pub model: [[f32; 4]; 4],
    pub normal_matrix: [[f32; 4]; 4],
    pub material: u32,
    pub mirrored: u32,
    pub _pad0: u32,
    pub _pad1: u32,
}

impl From<&Instance> for InstanceData {
    fn from(instance: &Instance) -> Self {
        let m = instance.transform;
        Self {
            model: m.to_cols_array_2d(),
            normal_matrix: Mat4::from_mat3(glam::Mat3::from_mat4(m).inverse().transpose())
                .to_cols_array_2d(),
            material: instance.material as u32,
            mirrored: u32::from(m.determinant() < 0.0),
            _pad0: 0,
            _pad1: 0,
        }
    }
}

/// `MaterialData` of shaders/surface.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct MaterialData {
    pub base_color: [f32; 3],
    pub shininess: f32,
    pub specular: f32,
    pub double_sided: u32,
    /// Fragments with less alpha are dropped from the G-buffer; -1 for opaque and blended
    /// materials.
    pub alpha_cutoff: f32,
    pub normal_scale: f32,
    /// The base-colour texture's UV transform, two rows of a 2x3 matrix (w unused).
    pub uv_row0: [f32; 4],
    pub uv_row1: [f32; 4],
    /// The normal map's UV transform, likewise.
    pub normal_uv_row0: [f32; 4],
    pub normal_uv_row1: [f32; 4],
    pub base_alpha: f32,
    pub has_normal_map: u32,
    pub metallic: f32,
    pub roughness: f32,
    /// Emitted radiance (the texture multiplies it).
    pub emissive: [f32; 3],
    pub occlusion_strength: f32,
    /// The UV transforms of the metallic-roughness, occlusion and emissive maps.
    pub metallic_roughness_uv_row0: [f32; 4],
    pub metallic_roughness_uv_row1: [f32; 4],
    pub occlusion_uv_row0: [f32; 4],
    pub occlusion_uv_row1: [f32; 4],
    pub emissive_uv_row0: [f32; 4],
    pub emissive_uv_row1: [f32; 4],
    /// Which of those maps the material has: bit 0 metallic-roughness, 1 occlusion, 2
    /// emissive (`MAP_*` in the WGSL); the shader samples only those.
    pub maps: u32,
    pub _pad0: u32,
    pub _pad1: u32,
    pub _pad2: u32,
}

impl From<&Material> for MaterialData {
    fn from(material: &Material) -> Self {
        let rows = |t: Option<UvTransform>| {
            let [a, b] = t.unwrap_or_default().rows();
            [[a[0], a[1], a[2], 0.0], [b[0], b[1], b[2], 0.0]]
        };
        let [uv_row0, uv_row1] = rows(material.base_color_texture.as_ref().map(|t| t.transform));
        let [normal_uv_row0, normal_uv_row1] =
            rows(material.normal_texture.as_ref().map(|t| t.transform));
        let map_rows = |t: Option<&crate::scene::MaterialTexture>| rows(t.map(|t| t.transform));
        let [metallic_roughness_uv_row0, metallic_roughness_uv_row1] =
            map_rows(material.metallic_roughness_texture.as_ref());
        let occlusion = material.occlusion_texture.as_ref();
        let [occlusion_uv_row0, occlusion_uv_row1] = map_rows(occlusion.map(|t| &t.texture));
        let [emissive_uv_row0, emissive_uv_row1] = map_rows(material.emissive_texture.as_ref());
        Self {
            base_color: material.base_color.to_array(),
            shininess: material.shininess,
            specular: material.specular,
            double_sided: u32::from(material.double_sided),
            alpha_cutoff: match material.alpha_mode {
                AlphaMode::Opaque | AlphaMode::Blend => -1.0,
                AlphaMode::Mask(cutoff) => cutoff,
            },
            normal_scale: material.normal_texture.as_ref().map_or(0.0, |t| t.scale),
            uv_row0,
            uv_row1,
            normal_uv_row0,
            normal_uv_row1,
            base_alpha: material.base_alpha,
            has_normal_map: u32::from(material.normal_texture.is_some()),
            metallic: material.metallic,
            roughness: material.roughness,
            emissive: material.emissive.to_array(),
            // Without a map the stand-in reads 1, which no strength changes.
            occlusion_strength: occlusion.map_or(0.0, |t| t.strength),
            metallic_roughness_uv_row0,
            metallic_roughness_uv_row1,
            occlusion_uv_row0,
            occlusion_uv_row1,
            emissive_uv_row0,
            emissive_uv_row1,
            maps: u32::from(material.metallic_roughness_texture.is_some())
                | u32::from(occlusion.is_some()) << 1
                | u32::from(material.emissive_texture.is_some()) << 2,
            _pad0: 0,
            _pad1: 0,
            _pad2: 0,
        }
    }
}

/// One mesh vertex as the G-buffer pass reads it (locations 0, 1, 2).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub uv: [f32; 2],
    /// xyz the tangent, w the bitangent's sign; (1, 0, 0, 1) where the mesh has none.
    pub tangent: [f32; 4],
    /// Linear RGBA; white where the mesh has none.
    pub color: [f32; 4],
}

impl Vertex {
    pub const ATTRIBUTES: [wgpu::VertexAttribute; 5] = wgpu::vertex_attr_array![
        0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Float32x4, 4 => Float32x4
    ];

    pub fn layout() -> wgpu::VertexBufferLayout<'static> {
        wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Self>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &Self::ATTRIBUTES,
        }
    }
}

/// Position of the camera and the view/projection matrices for a frame.
pub fn camera_matrices(camera: &crate::scene::Camera, aspect: f32) -> (Mat4, Mat4, Vec3) {
    let view = camera.view();
    (camera.projection(aspect) * view, view, camera.eye)
}
