//! What the device allows: the most bytes a storage binding holds, the most lights, and every
//! buffer and texture of a scene checked against the limits before anything is uploaded.

use crate::error::{Error, Result};
use crate::render::gpu_data::{InstanceData, MaterialData, Vertex, LIGHT_BYTES};
use crate::scene::Scene;

/// Every buffer and texture of `scene` against this device's limits, before anything is
/// uploaded, so that a scene too big for the device is an error naming the part and the limit.
pub(crate) fn check_scene(device: &wgpu::Device, scene: &Scene) -> Result<()> {
    let limits = device.limits();
    let exceeds = |what: String, size: u64, limit: u64, unit| {
        if size > limit {
            Err(Error::ExceedsDevice {
                what,
                size,
                limit,
                unit,
            })
        } else {
            Ok(())
        }
    };
    let max_side = u64::from(limits.max_texture_dimension_2d);
    for texture in &scene.textures {
        let side = u64::from(texture.width.max(texture.height));
        exceeds(
            format!(
                "texture {} ({}x{})",
                texture.name, texture.width, texture.height
            ),
            side,
            max_side,
            "pixels a side",
        )?;
    }
    let storage = storage_limit(device);
    let bytes = |count: usize, each: usize| (count as u64).saturating_mul(each as u64);
    exceeds(
        format!(
            "the instance records of {} instances",
            scene.instances.len()
        ),
        bytes(scene.instances.len(), std::mem::size_of::<InstanceData>()),
        storage,
        "bytes",
    )?;
    exceeds(
        format!("the records of {} materials", scene.materials.len()),
        bytes(scene.materials.len(), std::mem::size_of::<MaterialData>()),
        storage,
        "bytes",
    )?;
    for mesh in &scene.meshes {
        exceeds(
            format!("the vertex buffer of mesh '{}'", mesh.name),
            bytes(mesh.positions.len(), std::mem::size_of::<Vertex>()),
            limits.max_buffer_size,
            "bytes",
        )?;
        exceeds(
            format!("the index buffer of mesh '{}'", mesh.name),
            bytes(mesh.indices.len(), 4),
            limits.max_buffer_size,
            "bytes",
        )?;
    }
    Ok(())
}

/// The most bytes one storage binding of this device can hold.
pub fn storage_limit(device: &wgpu::Device) -> u64 {
    let limits = device.limits();
    limits
        .max_storage_buffer_binding_size
        .min(limits.max_buffer_size)
}

/// The most lights one storage binding of this device can hold.
pub fn max_lights(device: &wgpu::Device) -> u64 {
    storage_limit(device) / LIGHT_BYTES
}

/// Whether `count` lights fit this device: checked before anything of that size is allocated.
pub fn check_light_count(device: &wgpu::Device, count: usize) -> Result<()> {
    let max = max_lights(device).min(u64::from(u32::MAX));
    if count as u64 <= max {
        return Ok(());
    }
    Err(Error::TooManyLights {
        count,
        bytes: (count as u64).saturating_mul(LIGHT_BYTES),
        limit: storage_limit(device),
        max_lights: max,
    })
}
