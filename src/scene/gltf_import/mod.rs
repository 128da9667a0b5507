//! glTF 2.0 import: the node hierarchy, meshes, materials and base-colour textures, cameras and
//! KHR_lights_punctual lights, with a typed error naming the cause for every broken or hostile
//! file.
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
//!
//! What a file may make the importer do is bounded (see `docs/ARCHITECTURE.md`):
//! - external files only inside the glTF file's folder (`sources`);
//! - nodes form strict trees of bounded depth, walked without recursion (`nodes`);
//! - every accessor is checked against its buffer view and the [`ImportBudget`] before a
//!   byte is read, and images against the pixel budget before they are decoded.
//!
//! The parts: `preflight` (what the gltf crate assumes without checking), `importer` (the
//! state of one import), `sources` (files, buffers, images), `nodes` (hierarchy and cameras),
//! `meshes` (primitives), `materials` (materials and textures), `lights` (KHR_lights_punctual).

mod importer;
mod lights;
mod materials;
mod meshes;
mod nodes;
mod options;
mod preflight;
mod sources;

use std::path::Path;

pub use materials::phong_from_roughness;
pub use options::{ImportBudget, ImportOptions};

use crate::error::{Error, GltfError, Result};
use crate::scene::model::Scene;
use importer::Importer;

/// Extensions this importer implements; any other one in `extensionsUsed` gets a warning,
/// and in `extensionsRequired` it is an error.
const SUPPORTED_EXTENSIONS: &[&str] = &[
    "KHR_lights_punctual",
    "KHR_texture_transform",
    "KHR_materials_emissive_strength",
];

/// Loads a .gltf (external or embedded buffers) or .glb file as a [`Scene`]. External files
/// are read only from the file's own folder.
pub fn load(path: &Path, options: &ImportOptions) -> Result<Scene> {
    let fail = |reason| Error::Gltf {
        path: path.to_owned(),
        reason,
    };
    let metadata = std::fs::metadata(path).map_err(|_| fail(GltfError::NotFound))?;
    if !metadata.is_file() {
        return Err(fail(GltfError::NotAFile));
    }
    let bytes = std::fs::read(path)
        .map_err(|e| fail(GltfError::Load(format!("reading the file: {}", e.kind()))))?;
    let folder = path.parent().unwrap_or(Path::new("."));
    load_slice(&bytes, Some(folder), options).map_err(fail)
}

/// Imports a glTF document held in memory. `folder` is where its relative URIs point (none:
/// only embedded data is allowed). This is the entry point the fuzzer drives.
pub fn load_slice(
    bytes: &[u8],
    folder: Option<&Path>,
    options: &ImportOptions,
) -> Result<Scene, GltfError> {
    preflight::check(bytes)?;
    // Parsing validates the JSON and every index in it.
    let gltf = gltf::Gltf::from_slice(bytes).map_err(|e| parse_error(bytes, e))?;
    check_extensions(&gltf.document)?;
    let buffers =
        sources::load_buffers(&gltf.document, folder, gltf.blob.clone(), &options.budget)?;
    let scene = Importer::new(&gltf.document, &buffers, folder, options).run()?;
    scene
        .validate()
        .map_err(|e| GltfError::Scene(Box::new(e)))?;
    Ok(scene)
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

/// A required extension this importer lacks is an error; a merely used one is a warning, once.
fn check_extensions(document: &gltf::Document) -> Result<(), GltfError> {
    if let Some(ext) = document
        .extensions_required()
        .find(|e| !SUPPORTED_EXTENSIONS.contains(e))
    {
        return Err(GltfError::UnsupportedExtension(ext.to_owned()));
    }
    for ext in document
        .extensions_used()
        .filter(|e| !SUPPORTED_EXTENSIONS.contains(e))
    {
        log::warn!("the file uses the extension {ext}, which is not supported: it is ignored");
    }
    Ok(())
}
