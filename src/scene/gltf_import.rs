//! glTF 2.0 import: the node hierarchy, meshes, materials and base-colour textures, cameras and
//! KHR_lights_punctual lights, with a typed error naming the cause for every broken file.
//!
//! How glTF maps onto the Phong model of this renderer:
//! - shininess = 2 / roughness^4 - 2 (the usual Blinn-Phong / GGX correspondence), clamped to
//!   1..4096; specular intensity = (1 - roughness)^2, so rough surfaces reflect little. A
//!   material's `extras` `{"shininess": 64, "specular": 0.5}` override either. Metalness is
//!   not modelled.
//! - Light intensity (candela, lux) is used as the light's intensity as it is; the falloff is
//!   this renderer's windowed one. A point or spot light without `range` gets
//!   `16 * sqrt(intensity)`, where an inverse-square light would fall below 1/256 of a unit,
//!   so it stays finite and cullable; [`ImportOptions::default_light_range`] overrides it.
//! - Without a camera (or with only orthographic ones) the view frames the scene's bounds.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use glam::{Mat4, Vec2, Vec3};
use gltf::mesh::Mode;
use gltf::Semantic;

use super::{
    BaseColorTexture, Camera, Light, Material, Mesh, SamplerDesc, Scene, TextureImage, Wrap,
};
use crate::error::{Error, LightError, Result};

/// Choices a caller makes about an imported file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ImportOptions {
    /// Use glTF camera N (`cameras[N]`) instead of the first perspective camera.
    pub camera: Option<usize>,
    /// Range of point and spot lights that have none (instead of `16 * sqrt(intensity)`).
    pub default_light_range: Option<f32>,
}

/// Why a glTF file could not be imported (the file's path comes with [`Error::Gltf`]).
#[derive(Debug, thiserror::Error)]
pub enum GltfError {
    #[error("file not found")]
    NotFound,
    #[error("{0}")]
    Parse(String),
    #[error("it requires the extension {0}, which is not supported")]
    UnsupportedExtension(String),
    #[error("{what} '{uri}' is missing (looked for {})", path.display())]
    MissingFile {
        what: &'static str,
        uri: String,
        path: PathBuf,
    },
    #[error("{0}")]
    Load(String),
    #[error("mesh '{mesh}': {what} accessor {accessor} reads outside its buffer or is empty")]
    AccessorOutOfRange {
        mesh: String,
        what: &'static str,
        accessor: usize,
    },
    #[error("mesh '{mesh}': {reason}")]
    BadMesh { mesh: String, reason: String },
    #[error("mesh '{0}' has no triangles")]
    NoTriangles(String),
    #[error("the node graph has a cycle through node '{0}'")]
    Cycle(String),
    #[error("the file has no scene and no nodes")]
    Empty,
    #[error("camera {0} does not exist (the file has {1} cameras)")]
    NoSuchCamera(usize, usize),
    #[error("camera {0} is {1}")]
    UnusableCamera(usize, &'static str),
    #[error("light '{name}': {reason}")]
    BadLight { name: String, reason: LightError },
    #[error("{0}")]
    Invalid(String),
}

/// Loads a .gltf (external or embedded buffers) or .glb file as a [`Scene`].
pub fn load(path: &Path, options: &ImportOptions) -> Result<Scene> {
    let fail = |reason| Error::Gltf {
        path: path.to_owned(),
        reason,
    };
    if !path.is_file() {
        return Err(fail(GltfError::NotFound));
    }
    let bytes =
        std::fs::read(path).map_err(|e| fail(GltfError::Load(format!("reading the file: {e}"))))?;
    check_position_accessors(&bytes).map_err(fail)?;
    // Parsing validates the JSON and every index in it; buffers and images load afterwards,
    // once their files are known to exist, so a missing one is named.
    let gltf = gltf::Gltf::from_slice(&bytes).map_err(|e| fail(parse_error(&bytes, e)))?;
    let base = path.parent().unwrap_or(Path::new("."));
    check_external_files(&gltf.document, base).map_err(fail)?;
    let buffers = gltf::import_buffers(&gltf.document, Some(base), gltf.blob.clone())
        .map_err(|e| fail(GltfError::Load(format!("loading buffers: {e}"))))?;
    let images = gltf::import_images(&gltf.document, Some(base), &buffers)
        .map_err(|e| fail(GltfError::Load(format!("loading images: {e}"))))?;
    let scene = Importer::new(&gltf.document, &buffers, &images, options)
        .run()
        .map_err(fail)?;
    scene.validate().map_err(|e| match e {
        Error::InvalidScene(m) => fail(GltfError::Invalid(m)),
        other => other,
    })?;
    Ok(scene)
}

/// gltf-json 1.4's validator indexes a primitive's POSITION accessor without a bounds check
/// and panics on a bad index; check those references first on the unvalidated JSON.
fn check_position_accessors(bytes: &[u8]) -> Result<(), GltfError> {
    let parse =
        |e: &dyn std::fmt::Display| GltfError::Parse(format!("not a glTF file or malformed: {e}"));
    let glb;
    let json: &[u8] = if bytes.starts_with(b"glTF") {
        glb = gltf::binary::Glb::from_slice(bytes).map_err(|e| parse(&e))?;
        &glb.json
    } else {
        bytes
    };
    let root = gltf::json::Root::from_slice(json).map_err(|e| parse(&e))?;
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            for (semantic, accessor) in &primitive.attributes {
                if accessor.value() >= root.accessors.len() {
                    return Err(GltfError::Parse(format!(
                        "meshes[{m}].primitives[{p}].attributes.{}: accessor {} does not exist \
                         (the file has {})",
                        match semantic {
                            gltf::json::validation::Checked::Valid(s) => s.to_string(),
                            gltf::json::validation::Checked::Invalid => "?".into(),
                        },
                        accessor.value(),
                        root.accessors.len()
                    )));
                }
            }
        }
    }
    Ok(())
}

/// A readable cause for a file the gltf crate refused.
fn parse_error(bytes: &[u8], error: gltf::Error) -> GltfError {
    match error {
        gltf::Error::Validation(problems) => {
            let required = gltf::json::Root::from_slice(bytes)
                .ok()
                .map(|root| root.extensions_required)
                .unwrap_or_default();
            for (path, _) in &problems {
                if let Some(ext) = required.iter().find(|e| path.as_str().contains(e.as_str())) {
                    return GltfError::UnsupportedExtension(ext.clone());
                }
            }
            let list: Vec<String> = problems
                .iter()
                .map(|(path, problem)| format!("{}: {problem}", path.as_str()))
                .collect();
            GltfError::Parse(format!("invalid glTF: {}", list.join("; ")))
        }
        other => GltfError::Parse(format!("not a glTF file or malformed: {other}")),
    }
}

fn check_external_files(document: &gltf::Document, base: &Path) -> Result<(), GltfError> {
    let external = |uri: &str| !uri.starts_with("data:");
    let resolve = |uri: &str| {
        let decoded = urlencoding_decode(uri);
        base.join(decoded)
    };
    for buffer in document.buffers() {
        if let gltf::buffer::Source::Uri(uri) = buffer.source() {
            if external(uri) && !resolve(uri).is_file() {
                return Err(GltfError::MissingFile {
                    what: "buffer",
                    uri: uri.to_owned(),
                    path: resolve(uri),
                });
            }
        }
    }
    for image in document.images() {
        if let gltf::image::Source::Uri { uri, .. } = image.source() {
            if external(uri) && !resolve(uri).is_file() {
                return Err(GltfError::MissingFile {
                    what: "image",
                    uri: uri.to_owned(),
                    path: resolve(uri),
                });
            }
        }
    }
    Ok(())
}

/// Percent-decoding of a relative URI (glTF URIs may escape spaces and the like).
fn urlencoding_decode(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let Ok(b) = u8::from_str_radix(&uri[i + 1..i + 3], 16) {
                out.push(b);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

struct Importer<'a> {
    document: &'a gltf::Document,
    buffers: &'a [gltf::buffer::Data],
    images: &'a [gltf::image::Data],
    options: &'a ImportOptions,
    scene: Scene,
    /// (glTF mesh, primitive) -> (our mesh, our material); None for skipped primitives.
    primitives: HashMap<(usize, usize), Option<(usize, usize)>>,
    materials: HashMap<Option<usize>, usize>,
    textures: HashMap<usize, usize>,
    /// (glTF camera index, world transform) in traversal order.
    cameras: Vec<(usize, Mat4)>,
}

impl<'a> Importer<'a> {
    fn new(
        document: &'a gltf::Document,
        buffers: &'a [gltf::buffer::Data],
        images: &'a [gltf::image::Data],
        options: &'a ImportOptions,
    ) -> Self {
        Self {
            document,
            buffers,
            images,
            options,
            scene: Scene::new(Camera::look_at(Vec3::Z, Vec3::ZERO)),
            primitives: HashMap::new(),
            materials: HashMap::new(),
            textures: HashMap::new(),
            cameras: Vec::new(),
        }
    }

    fn run(mut self) -> Result<Scene, GltfError> {
        let roots: Vec<gltf::Node> = match self
            .document
            .default_scene()
            .or_else(|| self.document.scenes().next())
        {
            Some(scene) => scene.nodes().collect(),
            None => {
                // No scene: draw the nodes nobody lists as a child.
                let mut is_child = vec![false; self.document.nodes().len()];
                for node in self.document.nodes() {
                    for child in node.children() {
                        is_child[child.index()] = true;
                    }
                }
                self.document
                    .nodes()
                    .filter(|n| !is_child[n.index()])
                    .collect()
            }
        };
        if self.document.nodes().len() == 0 {
            return Err(GltfError::Empty);
        }
        if let Some(node) = find_cycle(self.document) {
            return Err(GltfError::Cycle(name_of(node)));
        }
        for root in roots {
            self.visit(root, Mat4::IDENTITY)?;
        }
        self.scene.camera = self.choose_camera()?;
        Ok(self.scene)
    }

    /// Adds a node and its subtree (the graph is known to be acyclic).
    fn visit(&mut self, node: gltf::Node, parent: Mat4) -> Result<(), GltfError> {
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        if let Some(mesh) = node.mesh() {
            let mut drawn = false;
            for primitive in mesh.primitives() {
                if let Some((mesh_index, material)) = self.primitive(&mesh, &primitive)? {
                    self.scene.add_instance(mesh_index, material, world);
                    drawn = true;
                }
            }
            if !drawn {
                return Err(GltfError::NoTriangles(mesh_name(&mesh)));
            }
        }
        if let Some(camera) = node.camera() {
            self.cameras.push((camera.index(), world));
        }
        if let Some(light) = node.light() {
            let converted = self.light(&light, world);
            converted.validate().map_err(|reason| GltfError::BadLight {
                name: light
                    .name()
                    .map_or_else(|| format!("#{}", light.index()), str::to_owned),
                reason,
            })?;
            self.scene.lights.push(converted);
        }
        for child in node.children() {
            self.visit(child, world)?;
        }
        Ok(())
    }

    fn primitive(
        &mut self,
        mesh: &gltf::Mesh,
        primitive: &gltf::Primitive,
    ) -> Result<Option<(usize, usize)>, GltfError> {
        let key = (mesh.index(), primitive.index());
        if let Some(&known) = self.primitives.get(&key) {
            return Ok(known);
        }
        let name = mesh_name(mesh);
        let converted = match primitive.mode() {
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan => {
                let material = self.material(primitive.material())?;
                let uv_set = self.scene.materials[material]
                    .base_color_texture
                    .as_ref()
                    .map_or(0, |t| t.texcoord);
                let mut converted = self.mesh(&name, primitive, uv_set)?;
                converted.name = format!("{name}/{}", primitive.index());
                Some((self.scene.add_mesh(converted), material))
            }
            other => {
                log::warn!(
                    "mesh '{name}': primitive {} is {other:?}, not triangles; skipped",
                    primitive.index()
                );
                None
            }
        };
        self.primitives.insert(key, converted);
        Ok(converted)
    }

    fn mesh(
        &self,
        name: &str,
        primitive: &gltf::Primitive,
        uv_set: u32,
    ) -> Result<Mesh, GltfError> {
        let reader = primitive.reader(|b| self.buffers.get(b.index()).map(|d| &d.0[..]));
        let out_of_range = |what, accessor: &gltf::Accessor| GltfError::AccessorOutOfRange {
            mesh: name.to_owned(),
            what,
            accessor: accessor.index(),
        };
        // The reader subtracts 1 from the count: an empty accessor must not reach it.
        let usable = |accessor: &gltf::Accessor| accessor.count() > 0;
        let position_accessor =
            primitive
                .get(&Semantic::Positions)
                .ok_or_else(|| GltfError::BadMesh {
                    mesh: name.to_owned(),
                    reason: "a primitive has no POSITION attribute".into(),
                })?;
        if !usable(&position_accessor) {
            return Err(GltfError::NoTriangles(name.to_owned()));
        }
        let positions: Vec<Vec3> = reader
            .read_positions()
            .ok_or_else(|| out_of_range("POSITION", &position_accessor))?
            .map(Vec3::from)
            .collect();
        let normals: Option<Vec<Vec3>> = match primitive.get(&Semantic::Normals) {
            Some(accessor) if usable(&accessor) => Some(
                reader
                    .read_normals()
                    .ok_or_else(|| out_of_range("NORMAL", &accessor))?
                    .map(Vec3::from)
                    .collect(),
            ),
            Some(accessor) => return Err(out_of_range("NORMAL", &accessor)),
            None => None,
        };
        let uvs: Vec<Vec2> = match primitive.get(&Semantic::TexCoords(uv_set)) {
            Some(accessor) if usable(&accessor) => reader
                .read_tex_coords(uv_set)
                .ok_or_else(|| out_of_range("TEXCOORD", &accessor))?
                .into_f32()
                .map(Vec2::from)
                .collect(),
            Some(accessor) => return Err(out_of_range("TEXCOORD", &accessor)),
            None => Vec::new(),
        };
        let vertex_indices: Vec<u32> = match primitive.indices() {
            Some(accessor) if usable(&accessor) => reader
                .read_indices()
                .ok_or_else(|| out_of_range("indices", &accessor))?
                .into_u32()
                .collect(),
            Some(_) => Vec::new(),
            None => (0..positions.len() as u32).collect(),
        };
        let indices = triangulate(primitive.mode(), &vertex_indices);
        if indices.is_empty() {
            return Err(GltfError::NoTriangles(name.to_owned()));
        }
        let bad = |reason: String| GltfError::BadMesh {
            mesh: name.to_owned(),
            reason,
        };
        if let Some(&i) = indices.iter().find(|&&i| i as usize >= positions.len()) {
            return Err(bad(format!(
                "index {i} is out of range ({} vertices)",
                positions.len()
            )));
        }
        if let Some(p) = positions.iter().find(|p| !p.is_finite()) {
            return Err(bad(format!("non-finite position {p}")));
        }
        if uvs.len() != positions.len() && !uvs.is_empty() {
            return Err(bad("TEXCOORD count differs from POSITION count".into()));
        }
        let mesh = Mesh {
            name: name.to_owned(),
            normals: Vec::new(),
            positions,
            uvs,
            indices,
        };
        match normals {
            Some(normals) if normals.len() == mesh.positions.len() => Ok(Mesh { normals, ..mesh }),
            Some(_) => Err(bad("NORMAL count differs from POSITION count".into())),
            None => {
                log::warn!("mesh '{name}' has no normals: generated face normals");
                Ok(with_face_normals(&mesh))
            }
        }
    }

    fn material(&mut self, material: gltf::Material) -> Result<usize, GltfError> {
        if let Some(&known) = self.materials.get(&material.index()) {
            return Ok(known);
        }
        let pbr = material.pbr_metallic_roughness();
        let [r, g, b, _] = pbr.base_color_factor();
        let roughness = pbr.roughness_factor().clamp(0.0, 1.0);
        let mut converted = Material {
            name: material.name().map_or_else(
                || format!("#{}", material.index().map_or(-1, |i| i as i64)),
                str::to_owned,
            ),
            base_color: Vec3::new(r, g, b),
            base_color_texture: None,
            shininess: (2.0 / roughness.powi(4).max(1e-4) - 2.0).clamp(1.0, 4096.0),
            specular: (1.0 - roughness).powi(2),
            double_sided: material.double_sided(),
        };
        if material.index().is_none() {
            converted.name = "default".into();
        }
        if let Some(extras) = material.extras() {
            let value: serde_json::Value = serde_json::from_str(extras.get()).map_err(|e| {
                GltfError::Invalid(format!("material '{}' extras: {e}", converted.name))
            })?;
            let number = |key: &str| value.get(key).map(|v| v.as_f64().map(|f| f as f32));
            match number("shininess") {
                Some(Some(s)) => converted.shininess = s,
                Some(None) => {
                    return Err(GltfError::Invalid(format!(
                        "material '{}': extras.shininess is not a number",
                        converted.name
                    )))
                }
                None => {}
            }
            match number("specular") {
                Some(Some(s)) => converted.specular = s,
                Some(None) => {
                    return Err(GltfError::Invalid(format!(
                        "material '{}': extras.specular is not a number",
                        converted.name
                    )))
                }
                None => {}
            }
        }
        if let Some(info) = pbr.base_color_texture() {
            let texture = info.texture();
            converted.base_color_texture = Some(BaseColorTexture {
                texture: self.texture(&texture)?,
                sampler: sampler(&texture.sampler()),
                texcoord: info.tex_coord(),
            });
        }
        converted.validate().map_err(GltfError::Invalid)?;
        let index = self.scene.add_material(converted);
        self.materials.insert(material.index(), index);
        Ok(index)
    }

    fn texture(&mut self, texture: &gltf::Texture) -> Result<usize, GltfError> {
        let source = texture.source().index();
        if let Some(&known) = self.textures.get(&source) {
            return Ok(known);
        }
        let data = self
            .images
            .get(source)
            .ok_or_else(|| GltfError::Invalid(format!("image {source} did not load")))?;
        let image = to_rgba8(data).ok_or_else(|| {
            GltfError::Invalid(format!(
                "image {source} has an unsupported format {:?}",
                data.format
            ))
        })?;
        self.scene.textures.push(image);
        let index = self.scene.textures.len() - 1;
        self.textures.insert(source, index);
        Ok(index)
    }

    fn light(&self, light: &gltf::khr_lights_punctual::Light, world: Mat4) -> Light {
        use gltf::khr_lights_punctual::Kind;
        let position = world.transform_point3(Vec3::ZERO);
        // Lights shine down their node's -Z axis.
        let direction = world.transform_vector3(Vec3::NEG_Z).normalize_or_zero();
        let color = Vec3::from(light.color());
        let intensity = light.intensity();
        let range = light
            .range()
            .or(self.options.default_light_range)
            .unwrap_or_else(|| 16.0 * intensity.max(0.0).sqrt());
        match light.kind() {
            Kind::Directional => Light::directional(direction, color, intensity),
            Kind::Point => Light::point(position, range, color, intensity),
            Kind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => Light::spot(
                position,
                direction,
                range,
                inner_cone_angle,
                outer_cone_angle,
                color,
                intensity,
            ),
        }
    }

    fn choose_camera(&self) -> Result<Camera, GltfError> {
        let count = self.document.cameras().len();
        let chosen = match self.options.camera {
            Some(n) => {
                let camera = self
                    .document
                    .cameras()
                    .nth(n)
                    .ok_or(GltfError::NoSuchCamera(n, count))?;
                if !matches!(
                    camera.projection(),
                    gltf::camera::Projection::Perspective(_)
                ) {
                    return Err(GltfError::UnusableCamera(
                        n,
                        "orthographic; only perspective cameras are supported",
                    ));
                }
                let &(_, world) = self.cameras.iter().find(|(index, _)| *index == n).ok_or(
                    GltfError::UnusableCamera(n, "not placed by any node of the scene"),
                )?;
                Some((camera, world))
            }
            None => self.cameras.iter().find_map(|&(index, world)| {
                let camera = self.document.cameras().nth(index)?;
                matches!(
                    camera.projection(),
                    gltf::camera::Projection::Perspective(_)
                )
                .then_some((camera, world))
            }),
        };
        let bounds = self.scene.bounds();
        Ok(match chosen {
            Some((camera, world)) => {
                let gltf::camera::Projection::Perspective(p) = camera.projection() else {
                    unreachable!("only perspective cameras are chosen")
                };
                let (_, rotation, eye) = world.to_scale_rotation_translation();
                let forward = (rotation * Vec3::NEG_Z).normalize_or(Vec3::NEG_Z);
                let near = p.znear().max(1e-4);
                // An infinite far plane: reach past the farthest corner of the scene.
                let far = p.zfar().unwrap_or_else(|| {
                    bounds.map_or(1000.0, |(lo, hi)| {
                        (eye.distance(0.5 * (lo + hi)) + 0.5 * lo.distance(hi)) * 1.5
                    })
                });
                Camera {
                    eye,
                    target: eye + forward,
                    up: (rotation * Vec3::Y).normalize_or(Vec3::Y),
                    fov_y: p.yfov(),
                    near,
                    far: far.max(near * 2.0),
                }
            }
            None => frame_bounds(bounds),
        })
    }
}

/// A camera that sees all of `bounds` from in front and above.
pub fn frame_bounds(bounds: Option<(Vec3, Vec3)>) -> Camera {
    let (lo, hi) = bounds.unwrap_or((Vec3::splat(-1.0), Vec3::splat(1.0)));
    let center = 0.5 * (lo + hi);
    let radius = (0.5 * lo.distance(hi)).max(1e-3);
    let fov_y = 50f32.to_radians();
    let distance = radius / (0.5 * fov_y).sin() * 1.05;
    let eye = center + Vec3::new(0.0, 0.5, 1.0).normalize() * distance;
    Camera {
        eye,
        target: center,
        up: Vec3::Y,
        fov_y,
        near: distance * 0.01,
        far: distance + radius * 2.0,
    }
}

/// A node on a cycle of the child graph, if there is one (depth-first, iterative, so a deep
/// but valid hierarchy cannot overflow the stack).
fn find_cycle(document: &gltf::Document) -> Option<gltf::Node<'_>> {
    const NEW: u8 = 0;
    const OPEN: u8 = 1;
    const DONE: u8 = 2;
    let nodes: Vec<gltf::Node> = document.nodes().collect();
    let mut state = vec![NEW; nodes.len()];
    for start in 0..nodes.len() {
        if state[start] != NEW {
            continue;
        }
        // (node, next child to look at)
        let mut stack = vec![(start, 0usize)];
        state[start] = OPEN;
        while let Some(&mut (node, ref mut next)) = stack.last_mut() {
            match nodes[node].children().nth(*next) {
                Some(child) => {
                    *next += 1;
                    match state[child.index()] {
                        OPEN => return Some(child),
                        NEW => {
                            state[child.index()] = OPEN;
                            stack.push((child.index(), 0));
                        }
                        _ => {}
                    }
                }
                None => {
                    state[node] = DONE;
                    stack.pop();
                }
            }
        }
    }
    None
}

fn name_of(node: gltf::Node) -> String {
    node.name()
        .map_or_else(|| format!("#{}", node.index()), str::to_owned)
}

fn mesh_name(mesh: &gltf::Mesh) -> String {
    mesh.name()
        .map_or_else(|| format!("#{}", mesh.index()), str::to_owned)
}

/// Triangle-list indices from a list, strip or fan.
fn triangulate(mode: Mode, v: &[u32]) -> Vec<u32> {
    match mode {
        Mode::TriangleStrip => (0..v.len().saturating_sub(2))
            .flat_map(|i| {
                // Every other triangle of a strip is wound the other way round.
                if i % 2 == 0 {
                    [v[i], v[i + 1], v[i + 2]]
                } else {
                    [v[i + 1], v[i], v[i + 2]]
                }
            })
            .collect(),
        Mode::TriangleFan => (1..v.len().saturating_sub(1))
            .flat_map(|i| [v[0], v[i], v[i + 1]])
            .collect(),
        _ => v[..v.len() - v.len() % 3].to_vec(),
    }
}

/// The mesh with one normal per triangle (each triangle gets its own vertices). Degenerate
/// triangles, which cover no pixel, get +Y rather than a NaN.
fn with_face_normals(mesh: &Mesh) -> Mesh {
    let mut out = Mesh {
        name: mesh.name.clone(),
        ..Default::default()
    };
    for tri in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[tri[k] as usize]);
        let normal = (b - a).cross(c - a).normalize_or(Vec3::Y);
        for &i in tri {
            out.indices.push(out.positions.len() as u32);
            out.positions.push(mesh.positions[i as usize]);
            out.normals.push(normal);
            if let Some(&uv) = mesh.uvs.get(i as usize) {
                out.uvs.push(uv);
            }
        }
    }
    out
}

fn sampler(sampler: &gltf::texture::Sampler) -> SamplerDesc {
    use gltf::texture::{MagFilter, MinFilter, WrappingMode};
    let wrap = |w| match w {
        WrappingMode::Repeat => Wrap::Repeat,
        WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
        WrappingMode::ClampToEdge => Wrap::ClampToEdge,
    };
    let min = sampler.min_filter();
    SamplerDesc {
        mag_linear: sampler.mag_filter() != Some(MagFilter::Nearest),
        min_linear: !matches!(
            min,
            Some(
                MinFilter::Nearest
                    | MinFilter::NearestMipmapNearest
                    | MinFilter::NearestMipmapLinear
            )
        ),
        wrap_u: wrap(sampler.wrap_s()),
        wrap_v: wrap(sampler.wrap_t()),
    }
}

/// An 8-bit RGBA copy of a decoded image (16-bit channels keep their high byte).
fn to_rgba8(data: &gltf::image::Data) -> Option<TextureImage> {
    use gltf::image::Format;
    let p = &data.pixels;
    let rgba8: Vec<u8> = match data.format {
        Format::R8G8B8A8 => p.clone(),
        Format::R8G8B8 => p
            .chunks_exact(3)
            .flat_map(|c| [c[0], c[1], c[2], 255])
            .collect(),
        Format::R8G8 => p
            .chunks_exact(2)
            .flat_map(|c| [c[0], c[0], c[0], c[1]])
            .collect(),
        Format::R8 => p.iter().flat_map(|&c| [c, c, c, 255]).collect(),
        Format::R16G16B16A16 => p
            .chunks_exact(8)
            .flat_map(|c| [c[1], c[3], c[5], c[7]])
            .collect(),
        Format::R16G16B16 => p
            .chunks_exact(6)
            .flat_map(|c| [c[1], c[3], c[5], 255])
            .collect(),
        Format::R16 => p
            .chunks_exact(2)
            .flat_map(|c| [c[1], c[1], c[1], 255])
            .collect(),
        Format::R16G16 => p
            .chunks_exact(4)
            .flat_map(|c| [c[1], c[1], c[1], c[3]])
            .collect(),
        _ => return None,
    };
    (rgba8.len() == (data.width * data.height * 4) as usize).then_some(TextureImage {
        width: data.width,
        height: data.height,
        rgba8,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_fans_become_lists() {
        assert_eq!(
            triangulate(Mode::TriangleStrip, &[0, 1, 2, 3]),
            vec![0, 1, 2, 2, 1, 3]
        );
        assert_eq!(
            triangulate(Mode::TriangleFan, &[0, 1, 2, 3]),
            vec![0, 1, 2, 0, 2, 3]
        );
        assert_eq!(triangulate(Mode::Triangles, &[0, 1, 2, 3]), vec![0, 1, 2]);
    }

    #[test]
    fn roughness_maps_to_shininess() {
        let shininess = |r: f32| (2.0 / r.powi(4).max(1e-4) - 2.0).clamp(1.0, 4096.0);
        assert_eq!(shininess(1.0), 1.0);
        assert!((shininess(0.5) - 30.0).abs() < 1e-3);
        assert_eq!(shininess(0.0), 4096.0);
    }

    #[test]
    fn percent_escapes_decode() {
        assert_eq!(urlencoding_decode("my%20scene.bin"), "my scene.bin");
        assert_eq!(urlencoding_decode("plain.bin"), "plain.bin");
    }

    #[test]
    fn framing_looks_at_the_middle() {
        let camera = frame_bounds(Some((Vec3::splat(-2.0), Vec3::splat(2.0))));
        assert_eq!(camera.target, Vec3::ZERO);
        assert!(camera.eye.length() > 4.0);
    }
}
