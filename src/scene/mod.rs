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
    AlphaMode, BaseColorTexture, Material, MipFilter, NormalTexture, SamplerDesc, TextureImage,
    UvTransform, Wrap,
};
pub use mesh::Mesh;
pub use model::{validate_ambient, Instance, Scene};
