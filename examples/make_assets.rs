//! Writes the bundled glTF scenes of assets/ (`cargo run --example make_assets`): a colonnade
//! for many-light work and a showcase of the three light types on a metal and two dielectrics,
//! lit in KHR_lights_punctual's units (candela, lux). They are generated from the library's own
//! meshes so that they are reproducible and free of third-party licences.

use std::path::Path;

use glam::{Mat4, Quat, Vec3};
use serde_json::{json, Value};
use tilelight::scene::Mesh;

/// A glTF document under construction, with its binary buffer.
#[derive(Default)]
struct Document {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
    meshes: Vec<Value>,
    materials: Vec<Value>,
    nodes: Vec<Value>,
    lights: Vec<Value>,
    cameras: Vec<Value>,
    images: Vec<Value>,
    textures: Vec<Value>,
}

const FLOAT: u32 = 5126;
const UNSIGNED_SHORT: u32 = 5123;
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;

impl Document {
    fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        let mut view =
            json!({"buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len()});
        if let Some(t) = target {
            view["target"] = json!(t);
        }
        self.bin.extend_from_slice(bytes);
        self.views.push(view);
        self.views.len() - 1
    }

    fn floats(&mut self, data: &[f32], kind: &str, width: usize, bounds: bool) -> usize {
        let view = self.view(bytemuck::cast_slice(data), Some(ARRAY_BUFFER));
        let mut accessor = json!({"bufferView": view, "componentType": FLOAT, "count": data.len() / width, "type": kind});
        if bounds {
            let (mut lo, mut hi) = (vec![f32::MAX; width], vec![f32::MIN; width]);
            for item in data.chunks_exact(width) {
                for (k, &v) in item.iter().enumerate() {
                    lo[k] = lo[k].min(v);
                    hi[k] = hi[k].max(v);
                }
            }
            accessor["min"] = json!(lo);
            accessor["max"] = json!(hi);
        }
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }

    fn mesh(&mut self, name: &str, mesh: &Mesh, material: usize, uv_scale: f32) -> usize {
        let flat = |v: &[Vec3]| v.iter().flat_map(|p| p.to_array()).collect::<Vec<f32>>();
        let positions = self.floats(&flat(&mesh.positions), "VEC3", 3, true);
        let normals = self.floats(&flat(&mesh.normals), "VEC3", 3, false);
        let uvs: Vec<f32> = mesh
            .uvs
            .iter()
            .flat_map(|uv| (*uv * uv_scale).to_array())
            .collect();
        let uvs = self.floats(&uvs, "VEC2", 2, false);
        assert!(mesh.positions.len() < 65536);
        let indices: Vec<u16> = mesh.indices.iter().map(|&i| i as u16).collect();
        let view = self.view(bytemuck::cast_slice(&indices), Some(ELEMENT_ARRAY_BUFFER));
        self.accessors.push(json!({"bufferView": view, "componentType": UNSIGNED_SHORT, "count": indices.len(), "type": "SCALAR"}));
        let indices = self.accessors.len() - 1;
        self.meshes.push(json!({"name": name, "primitives": [{
            "attributes": {"POSITION": positions, "NORMAL": normals, "TEXCOORD_0": uvs},
            "indices": indices, "material": material}]}));
        self.meshes.len() - 1
    }

    fn material(&mut self, value: Value) -> usize {
        self.materials.push(value);
        self.materials.len() - 1
    }

    fn node(&mut self, value: Value) -> usize {
        self.nodes.push(value);
        self.nodes.len() - 1
    }

    /// A light node at `at` shining towards `toward` (lights shine down their -Z axis).
    fn light(&mut self, name: &str, light: Value, at: Vec3, toward: Vec3) -> usize {
        self.lights.push(light);
        let rotation = Quat::from_rotation_arc(Vec3::NEG_Z, (toward - at).normalize());
        self.node(
            json!({"name": name, "translation": at.to_array(), "rotation": rotation.to_array(),
            "extensions": {"KHR_lights_punctual": {"light": self.lights.len() - 1}}}),
        )
    }

    fn camera(&mut self, eye: Vec3, target: Vec3, yfov: f32) -> usize {
        self.cameras.push(json!({"type": "perspective", "perspective": {"yfov": yfov, "znear": 0.1, "zfar": 200.0}}));
        let world = Mat4::look_at_rh(eye, target, Vec3::Y).inverse();
        let (_, rotation, translation) = world.to_scale_rotation_translation();
        self.node(json!({"name": "camera", "camera": self.cameras.len() - 1,
            "translation": translation.to_array(), "rotation": rotation.to_array()}))
    }

    fn json(&self, roots: &[usize], buffer_uri: Option<&str>) -> Value {
        let mut buffer = json!({"byteLength": self.bin.len()});
        if let Some(uri) = buffer_uri {
            buffer["uri"] = json!(uri);
        }
        let mut root = json!({
            "asset": {"version": "2.0", "generator": "tilelight examples/make_assets.rs", "copyright": "CC0-1.0"},
            "extensionsUsed": ["KHR_lights_punctual"],
            "extensions": {"KHR_lights_punctual": {"lights": self.lights}},
            "scene": 0,
            "scenes": [{"nodes": roots}],
            "nodes": self.nodes, "meshes": self.meshes, "materials": self.materials,
            "cameras": self.cameras, "accessors": self.accessors, "bufferViews": self.views,
            "buffers": [buffer],
        });
        if !self.images.is_empty() {
            root["images"] = json!(self.images);
            root["textures"] = json!(self.textures);
            // LINEAR_MIPMAP_LINEAR: trilinear. A plain LINEAR min filter means one level by
            // glTF's rules, and the distant floor would alias.
            root["samplers"] =
                json!([{"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497}]);
        }
        root
    }

    fn write_gltf(&self, dir: &Path, name: &str, roots: &[usize]) {
        let bin = format!("{name}.bin");
        std::fs::write(dir.join(&bin), &self.bin).unwrap();
        let text = serde_json::to_string_pretty(&self.json(roots, Some(&bin))).unwrap();
        std::fs::write(dir.join(format!("{name}.gltf")), text).unwrap();
    }

    fn write_glb(&self, path: &Path, roots: &[usize]) {
        let mut json = serde_json::to_vec(&self.json(roots, None)).unwrap();
        while json.len() % 4 != 0 {
            json.push(b' ');
        }
        let mut bin = self.bin.clone();
        while bin.len() % 4 != 0 {
            bin.push(0);
        }
        let mut out = Vec::new();
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&((12 + 8 + json.len() + 8 + bin.len()) as u32).to_le_bytes());
        out.extend_from_slice(&(json.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&json);
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
        std::fs::write(path, out).unwrap();
    }
}

fn trs(name: &str, mesh: usize, at: Vec3, scale: Vec3) -> Value {
    json!({"name": name, "mesh": mesh, "translation": at.to_array(), "scale": scale.to_array()})
}

/// A colonnade in the spirit of Sponza: a textured floor between walls, two rows of columns
/// under lintels, warm point lights down the aisle and two cool spots.
fn colonnade(dir: &Path) {
    let mut d = Document::default();
    let checker = image::RgbaImage::from_fn(64, 64, |x, y| {
        if (x / 8 + y / 8) % 2 == 0 {
            image::Rgba([200, 190, 170, 255])
        } else {
            image::Rgba([120, 110, 100, 255])
        }
    });
    checker.save(dir.join("checker.png")).unwrap();
    d.images.push(json!({"uri": "checker.png"}));
    d.textures.push(json!({"source": 0, "sampler": 0}));
    let floor_material = d.material(json!({"name": "floor", "pbrMetallicRoughness": {
        "baseColorTexture": {"index": 0}, "roughnessFactor": 0.7, "metallicFactor": 0.0}}));
    let stone = d.material(json!({"name": "stone", "pbrMetallicRoughness": {
        "baseColorFactor": [0.8, 0.75, 0.65, 1.0], "roughnessFactor": 0.45, "metallicFactor": 0.0}}));
    let plaster = d.material(json!({"name": "plaster", "pbrMetallicRoughness": {
        "baseColorFactor": [0.6, 0.55, 0.5, 1.0], "roughnessFactor": 0.9, "metallicFactor": 0.0},
        "extras": {"specular": 0.1}}));
    let floor = d.mesh("floor", &Mesh::plane(1.0), floor_material, 8.0);
    let column = d.mesh("column", &Mesh::cylinder(0.35, 4.0, 24), stone, 1.0);
    let block = d.mesh("block", &Mesh::cuboid(Vec3::ONE), stone, 1.0);
    let wall = d.mesh("wall", &Mesh::cuboid(Vec3::ONE), plaster, 1.0);

    let mut roots = vec![d.node(trs("floor", floor, Vec3::ZERO, Vec3::new(26.0, 1.0, 14.0)))];
    // Two rows of columns, each a parent node with its columns as children: one row placed by
    // translation, the other by a matrix, so both kinds of node transform are exercised.
    for (row, z) in [("north_row", -3.0f32), ("south_row", 3.0)] {
        let mut children: Vec<usize> = (0..6)
            .map(|i| {
                let x = -10.0 + 4.0 * i as f32;
                d.node(json!({"name": format!("{row}_column_{i}"), "mesh": column, "translation": [x, 0.0, 0.0]}))
            })
            .collect();
        children.push(d.node(trs(
            &format!("{row}_lintel"),
            block,
            Vec3::new(0.0, 4.25, 0.0),
            Vec3::new(22.0, 0.5, 0.8),
        )));
        let parent = if row == "north_row" {
            json!({"name": row, "translation": [0.0, 0.0, z], "children": children})
        } else {
            json!({"name": row, "matrix": Mat4::from_translation(Vec3::new(0.0, 0.0, z)).to_cols_array(), "children": children})
        };
        roots.push(d.node(parent));
    }
    roots.push(d.node(trs(
        "back_wall",
        wall,
        Vec3::new(0.0, 2.5, -7.0),
        Vec3::new(26.0, 5.0, 0.3),
    )));
    roots.push(d.node(trs(
        "west_wall",
        wall,
        Vec3::new(-13.0, 2.5, 0.0),
        Vec3::new(0.3, 5.0, 14.0),
    )));
    roots.push(d.node(trs(
        "east_wall",
        wall,
        Vec3::new(13.0, 2.5, 0.0),
        Vec3::new(0.3, 5.0, 14.0),
    )));
    for i in 0..6 {
        let at = Vec3::new(-10.0 + 4.0 * i as f32, 2.5, 0.0);
        roots.push(d.light(
            &format!("lamp_{i}"),
            json!({"type": "point", "color": [1.0, 0.75, 0.45], "intensity": 32.0, "range": 6.5}),
            at,
            at - Vec3::Y,
        ));
    }
    roots.push(d.light(
        "spot_west",
        json!({"type": "spot", "color": [0.5, 0.7, 1.0], "intensity": 200.0, "range": 12.0,
        "spot": {"innerConeAngle": 0.25, "outerConeAngle": 0.5}}),
        Vec3::new(-6.0, 4.0, -3.0),
        Vec3::new(-4.0, 0.0, 1.0),
    ));
    // No range: the importer derives one from the intensity.
    roots.push(d.light(
        "spot_east",
        json!({"type": "spot", "color": [0.5, 0.7, 1.0], "intensity": 30.0,
        "spot": {"innerConeAngle": 0.25, "outerConeAngle": 0.5}}),
        Vec3::new(6.0, 4.0, -3.0),
        Vec3::new(4.0, 0.0, 1.0),
    ));
    roots.push(d.camera(Vec3::new(0.0, 2.4, 12.5), Vec3::new(0.0, 1.8, 0.0), 0.9));
    d.write_gltf(dir, "colonnade", &roots);
}

/// The three light types on three spheres: a low sun, a warm point light and a cool spot.
fn showcase(dir: &Path) {
    let mut d = Document::default();
    let grey = d.material(json!({"name": "floor", "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1.0], "roughnessFactor": 0.8, "metallicFactor": 0.0}}));
    let pedestal = d.material(json!({"name": "pedestal", "pbrMetallicRoughness": {"baseColorFactor": [0.7, 0.7, 0.72, 1.0], "roughnessFactor": 0.6, "metallicFactor": 0.0}}));
    // A gold metal beside two dielectrics.
    let spheres = [([1.0, 0.77, 0.33], 1.0, 0.3), ([0.9, 0.25, 0.2], 0.0, 0.35), ([0.2, 0.45, 0.9], 0.0, 0.35)].map(|(c, metallic, roughness)| {
        d.material(json!({"name": "sphere", "pbrMetallicRoughness": {"baseColorFactor": [c[0], c[1], c[2], 1.0], "roughnessFactor": roughness, "metallicFactor": metallic},
            "extras": {"shininess": 64.0}}))
    });
    let floor = d.mesh("floor", &Mesh::plane(1.0), grey, 1.0);
    let block = d.mesh("pedestal", &Mesh::cuboid(Vec3::ONE), pedestal, 1.0);
    let ball = Mesh::sphere(0.7, 32, 16);
    let balls: Vec<usize> = spheres
        .iter()
        .map(|&m| d.mesh("sphere", &ball, m, 1.0))
        .collect();
    let mut roots = vec![d.node(trs("floor", floor, Vec3::ZERO, Vec3::new(16.0, 1.0, 16.0)))];
    for (i, &ball) in balls.iter().enumerate() {
        let x = -3.0 + 3.0 * i as f32;
        // Resting on the pedestal: half its height plus the radius above its centre.
        let top = d.node(
            json!({"name": format!("sphere_{i}"), "mesh": ball, "translation": [0.0, 1.2, 0.0]}),
        );
        roots.push(d.node(json!({"name": format!("pedestal_{i}"), "mesh": block, "translation": [x, 0.5, 0.0], "children": [top]})));
    }
    roots.push(d.light(
        "sun",
        json!({"type": "directional", "color": [1.0, 0.95, 0.85], "intensity": 1.1}),
        Vec3::new(0.0, 10.0, 0.0),
        Vec3::new(-5.0, 0.0, -3.0),
    ));
    roots.push(d.light(
        "lamp",
        json!({"type": "point", "color": [1.0, 0.6, 0.3], "intensity": 24.0, "range": 5.0}),
        Vec3::new(-3.0, 2.8, 1.6),
        Vec3::new(-3.0, 0.0, 1.6),
    ));
    roots.push(d.light(
        "spot",
        json!({"type": "spot", "color": [0.4, 0.8, 1.0], "intensity": 190.0, "range": 10.0,
        "spot": {"innerConeAngle": 0.26, "outerConeAngle": 0.5}}),
        Vec3::new(3.0, 4.5, 2.5),
        Vec3::new(3.0, 1.0, 0.0),
    ));
    roots.push(d.camera(Vec3::new(0.0, 3.5, 9.0), Vec3::new(0.0, 1.0, 0.0), 0.8));
    d.write_glb(&dir.join("showcase.glb"), &roots);
}

fn main() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    std::fs::create_dir_all(&dir).unwrap();
    colonnade(&dir);
    showcase(&dir);
    println!("wrote {}", dir.display());
}
