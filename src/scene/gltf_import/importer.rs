//! The state of one import: the document, its loaded buffers, the scene being built, and what
//! the budget has left. The other parts of the importer add methods to it.

use std::collections::HashMap;
use std::path::Path;

use crate::error::GltfError;
use crate::scene::camera::Camera;
use crate::scene::gltf_import::options::ImportOptions;
use crate::scene::model::Scene;

/// The state of one import: the document, its loaded buffers, and the scene being built.
pub(super) struct Importer<'a> {
    pub(super) document: &'a gltf::Document,
    pub(super) buffers: &'a [Vec<u8>],
    pub(super) folder: Option<&'a Path>,
    pub(super) options: &'a ImportOptions,
    pub(super) scene: Scene,
    /// (glTF mesh, primitive) -> (our mesh, our material); None for skipped primitives.
    pub(super) primitives: HashMap<(usize, usize), Option<(usize, usize)>>,
    pub(super) materials: HashMap<Option<usize>, usize>,
    /// (glTF image, decoded as sRGB colour) -> our texture.
    pub(super) textures: HashMap<(usize, bool), usize>,
    /// (glTF camera index, world transform) in traversal order.
    pub(super) cameras: Vec<(usize, glam::Mat4)>,
    /// What the budget has left.
    pub(super) vertices_left: u64,
    pub(super) indices_left: u64,
    pub(super) pixels_left: u64,
}

impl<'a> Importer<'a> {
    pub(super) fn new(
        document: &'a gltf::Document,
        buffers: &'a [Vec<u8>],
        folder: Option<&'a Path>,
        options: &'a ImportOptions,
    ) -> Self {
        Self {
            document,
            buffers,
            folder,
            options,
            scene: Scene::new(Camera::look_at(glam::Vec3::Z, glam::Vec3::ZERO)),
            primitives: HashMap::new(),
            materials: HashMap::new(),
            textures: HashMap::new(),
            cameras: Vec::new(),
            vertices_left: options.budget.vertices,
            indices_left: options.budget.indices,
            pixels_left: options.budget.texture_pixels,
        }
    }

    pub(super) fn run(mut self) -> Result<Scene, GltfError> {
        self.add_nodes()?;
        self.scene.camera = self.choose_camera()?;
        Ok(self.scene)
    }
}

/// "name" or "#index" for messages.
pub(super) fn display_name(name: Option<&str>, index: usize) -> String {
    name.map_or_else(|| format!("#{index}"), str::to_owned)
}
