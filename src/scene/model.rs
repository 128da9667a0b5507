//! The scene itself: what the renderer draws (meshes, materials, textures, instances, lights,
//! ambient, camera) and the checks it passes before upload.

use glam::{Mat4, Vec3};

use crate::error::{Error, Result, SceneError};
use crate::scene::camera::Camera;
use crate::scene::light::{validate_lights, Light};
use crate::scene::material::{Material, TextureImage};
use crate::scene::mesh::Mesh;

/// An ambient colour must be finite and non-negative.
pub fn validate_ambient(ambient: Vec3) -> Result<()> {
    if ambient.is_finite() && ambient.min_element() >= 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidScene(SceneError::Ambient(ambient)))
    }
}

/// One placement of a mesh with a material.
#[derive(Debug, Clone, PartialEq)]
pub struct Instance {
    /// Index into `Scene::meshes`.
    pub mesh: usize,
    /// Index into `Scene::materials`.
    pub material: usize,
    pub transform: Mat4,
}

/// Everything the renderer draws. Validate with [`Scene::validate`] (the GPU upload does).
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    pub meshes: Vec<Mesh>,
    pub materials: Vec<Material>,
    pub textures: Vec<TextureImage>,
    pub instances: Vec<Instance>,
    pub lights: Vec<Light>,
    /// Linear ambient colour, multiplied by the surface colour everywhere.
    pub ambient: Vec3,
    pub camera: Camera,
}

impl Scene {
    /// An empty scene with the given camera and a dim grey ambient.
    pub fn new(camera: Camera) -> Self {
        Self {
            meshes: Vec::new(),
            materials: Vec::new(),
            textures: Vec::new(),
            instances: Vec::new(),
            lights: Vec::new(),
            ambient: Vec3::splat(0.02),
            camera,
        }
    }

    pub fn add_mesh(&mut self, mesh: Mesh) -> usize {
        self.meshes.push(mesh);
        self.meshes.len() - 1
    }

    pub fn add_material(&mut self, material: Material) -> usize {
        self.materials.push(material);
        self.materials.len() - 1
    }

    pub fn add_instance(&mut self, mesh: usize, material: usize, transform: Mat4) {
        self.instances.push(Instance {
            mesh,
            material,
            transform,
        });
    }

    /// Checks every part of the scene; the first problem found is returned as a typed error.
    pub fn validate(&self) -> Result<()> {
        for mesh in &self.meshes {
            mesh.validate().map_err(|reason| Error::InvalidMesh {
                mesh: mesh.name.clone(),
                reason,
            })?;
        }
        for material in &self.materials {
            material
                .validate()
                .map_err(|reason| Error::InvalidMaterial {
                    material: material.name.clone(),
                    reason,
                })?;
            let textures = [
                material.base_color_texture.as_ref().map(|t| t.texture),
                material.normal_texture.as_ref().map(|t| t.texture),
            ];
            if let Some(texture) = textures
                .into_iter()
                .flatten()
                .find(|&t| t >= self.textures.len())
            {
                return Err(Error::InvalidScene(SceneError::MissingTexture {
                    material: material.name.clone(),
                    texture,
                    count: self.textures.len(),
                }));
            }
        }
        for (index, t) in self.textures.iter().enumerate() {
            let expected = u64::from(t.width) * u64::from(t.height) * 4;
            if t.width == 0 || t.height == 0 || t.rgba8.len() as u64 != expected {
                return Err(Error::InvalidScene(SceneError::BadTexture {
                    index,
                    width: t.width,
                    height: t.height,
                    bytes: t.rgba8.len(),
                }));
            }
        }
        for (index, inst) in self.instances.iter().enumerate() {
            if inst.mesh >= self.meshes.len() || inst.material >= self.materials.len() {
                return Err(Error::InvalidScene(SceneError::MissingPart {
                    index,
                    mesh: inst.mesh,
                    meshes: self.meshes.len(),
                    material: inst.material,
                    materials: self.materials.len(),
                }));
            }
            if !inst.transform.is_finite() || inst.transform.determinant() == 0.0 {
                return Err(Error::InvalidScene(SceneError::BadTransform(index)));
            }
        }
        validate_ambient(self.ambient)?;
        self.camera.validate().map_err(Error::InvalidCamera)?;
        validate_lights(&self.lights)
    }

    /// World-space bounds of all instances, `None` when nothing is drawn.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        self.instances
            .iter()
            .filter_map(|inst| {
                let (lo, hi) = self.meshes.get(inst.mesh)?.bounds()?;
                let corners = (0..8).map(|k| {
                    let pick = |bit: u32, a: f32, b: f32| if k & bit == 0 { a } else { b };
                    inst.transform.transform_point3(Vec3::new(
                        pick(1, lo.x, hi.x),
                        pick(2, lo.y, hi.y),
                        pick(4, lo.z, hi.z),
                    ))
                });
                Some(
                    corners.fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(a, b), p| {
                        (a.min(p), b.max(p))
                    }),
                )
            })
            .reduce(|(a, b), (c, d)| (a.min(c), b.max(d)))
    }
}
