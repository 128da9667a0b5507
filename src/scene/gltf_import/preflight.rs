//! What the gltf crate (1.4) assumes about a file without checking, and would panic on, checked
//! on the raw JSON before the crate's own validation or any of its accessors runs.
//!
//! Every `unwrap` and `expect` in the crate that the importer reaches is covered either by the
//! crate's validation (indices in range, known enum values, required objects present) or here:
//! - a GLB header declaring a length shorter than itself (an unchecked subtraction);
//! - attribute accessors that do not exist (the validator indexes them unchecked);
//! - an image with neither `uri` nor `bufferView`, or a `bufferView` without `mimeType`
//!   (`Image::source`);
//! - a camera whose `type` names a projection the camera does not hold (`Camera::projection`:
//!   validation only asks for one of the two).

use gltf::json::camera::Type as CameraType;
use gltf::json::validation::Checked;

use crate::error::GltfError;

/// Refuses, with the element and the cause, what the gltf crate would panic on.
pub(super) fn check(bytes: &[u8]) -> Result<(), GltfError> {
    let root = raw_root(bytes)?;
    check_attribute_accessors(&root)?;
    check_images(&root)?;
    check_cameras(&root)
}

/// The document's JSON, unvalidated: from the GLB's JSON chunk or the bytes themselves.
fn raw_root(bytes: &[u8]) -> Result<gltf::json::Root, GltfError> {
    let parse =
        |e: &dyn std::fmt::Display| GltfError::Parse(format!("not a glTF file or malformed: {e}"));
    if !bytes.starts_with(b"glTF") {
        return gltf::json::Root::from_slice(bytes).map_err(|e| parse(&e));
    }
    // gltf 1.4 subtracts the header size from the declared length unchecked (a panic in debug
    // builds): a declared length shorter than the header is refused first.
    let declared = bytes
        .get(8..12)
        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
    if declared.is_none_or(|length| length < 12) {
        return Err(GltfError::Parse(
            "not a glTF file or malformed: the GLB header declares a length shorter than the \
             header"
                .into(),
        ));
    }
    let glb = gltf::binary::Glb::from_slice(bytes).map_err(|e| parse(&e))?;
    gltf::json::Root::from_slice(&glb.json).map_err(|e| parse(&e))
}

fn check_attribute_accessors(root: &gltf::json::Root) -> Result<(), GltfError> {
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            for (semantic, accessor) in &primitive.attributes {
                if accessor.value() >= root.accessors.len() {
                    return Err(GltfError::Parse(format!(
                        "meshes[{m}].primitives[{p}].attributes.{}: accessor {} does not exist \
                         (the file has {})",
                        match semantic {
                            Checked::Valid(s) => s.to_string(),
                            Checked::Invalid => "?".into(),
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

fn check_images(root: &gltf::json::Root) -> Result<(), GltfError> {
    for (index, image) in root.images.iter().enumerate() {
        let reason = match (&image.uri, &image.buffer_view, &image.mime_type) {
            (None, None, _) => "it has neither a uri nor a bufferView",
            (Some(_), Some(_), _) => "it has both a uri and a bufferView",
            (None, Some(_), None) => "it has a bufferView but no mimeType",
            _ => continue,
        };
        return Err(GltfError::BadImage {
            image: index,
            reason: reason.into(),
        });
    }
    Ok(())
}

fn check_cameras(root: &gltf::json::Root) -> Result<(), GltfError> {
    for (index, camera) in root.cameras.iter().enumerate() {
        let missing = match camera.type_ {
            Checked::Valid(CameraType::Perspective) => camera.perspective.is_none(),
            Checked::Valid(CameraType::Orthographic) => camera.orthographic.is_none(),
            // An unknown type is the validator's to report.
            Checked::Invalid => false,
        };
        if missing {
            return Err(GltfError::UnusableCamera(
                index,
                "missing the properties of the projection its type names",
            ));
        }
    }
    Ok(())
}
