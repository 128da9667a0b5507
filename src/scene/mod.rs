//! The scene model: meshes, materials, instances, lights, ambient colour and camera.

pub mod animation;
pub mod camera;
pub mod generated;
pub mod gltf_import;
pub mod light;
pub mod material;
pub mod mesh;
pub mod model;
pub mod stage;

pub use camera::Camera;
pub use light::{validate_lights, Light, LightKind};
pub use material::{
    roughness_from_shininess, AlphaMode, Material, MaterialTexture, MipFilter, NormalTexture,
    OcclusionTexture, SamplerDesc, TextureImage, UvTransform, Wrap, MIN_ROUGHNESS,
};
pub use mesh::Mesh;
pub use model::{validate_ambient, Instance, Scene};
