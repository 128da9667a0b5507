//! Where a glTF file's bytes come from: the GLB blob, data URIs, and files beside the glTF
//! file. A URI may name only a file inside the glTF file's folder: absolute paths, `..` that
//! leaves the folder, links that lead out of it and every scheme but `data:` are refused
//! before anything is opened, and messages name the URI as written, never what it resolves to.

use std::io::Read;
use std::path::{Component, Path, PathBuf};

use base64::Engine;

use crate::error::GltfError;
use crate::scene::gltf_import::options::ImportBudget;

/// The bytes of every buffer, in document order, each at least as long as it claims.
pub(super) fn load_buffers(
    document: &gltf::Document,
    folder: Option<&Path>,
    mut blob: Option<Vec<u8>>,
    budget: &ImportBudget,
) -> Result<Vec<Vec<u8>>, GltfError> {
    // What the buffers declare is checked against the budget before any is read.
    let declared_total = document
        .buffers()
        .fold(0u64, |sum, b| sum.saturating_add(b.length() as u64));
    if declared_total > budget.buffer_bytes {
        return Err(GltfError::OverBudget {
            element: "the buffers".into(),
            what: "bytes",
            count: declared_total,
            limit: budget.buffer_bytes,
        });
    }
    let mut buffers = Vec::with_capacity(document.buffers().len());
    for buffer in document.buffers() {
        let declared = buffer.length() as u64;
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => blob.take().ok_or_else(|| {
                GltfError::Load(format!(
                    "buffer {} refers to the GLB binary chunk, which is missing",
                    buffer.index()
                ))
            })?,
            gltf::buffer::Source::Uri(uri) => read_uri("buffer", uri, folder, Some(declared))?,
        };
        if (data.len() as u64) < declared {
            return Err(GltfError::Load(format!(
                "buffer {} declares {declared} bytes but holds {}",
                buffer.index(),
                data.len()
            )));
        }
        buffers.push(data);
    }
    Ok(buffers)
}

/// The encoded bytes of an image: from a buffer view or a URI. A file is read only up to what
/// the pixel budget could decode from (4 bytes a pixel and a mebibyte of headers).
pub(super) fn image_bytes<'b>(
    image: &gltf::Image,
    buffers: &'b [Vec<u8>],
    folder: Option<&Path>,
    budget: &ImportBudget,
) -> Result<std::borrow::Cow<'b, [u8]>, GltfError> {
    match image.source() {
        gltf::image::Source::View { view, .. } => {
            let data = &buffers[view.buffer().index()];
            let range = view
                .offset()
                .checked_add(view.length())
                .filter(|&end| end <= data.len())
                .map(|end| view.offset()..end)
                .ok_or_else(|| GltfError::BadImage {
                    image: image.index(),
                    reason: "its buffer view reads outside its buffer".into(),
                })?;
            Ok(std::borrow::Cow::Borrowed(&data[range]))
        }
        gltf::image::Source::Uri { uri, .. } => {
            let limit = budget
                .texture_pixels
                .saturating_mul(4)
                .saturating_add(1 << 20);
            let bytes = read_uri("image", uri, folder, Some(limit))?;
            if bytes.len() as u64 > limit {
                return Err(GltfError::OverBudget {
                    element: format!("image {}", image.index()),
                    what: "bytes of encoded image",
                    count: bytes.len() as u64,
                    limit,
                });
            }
            Ok(std::borrow::Cow::Owned(bytes))
        }
    }
}

/// Reads a `data:` URI or a file inside `folder`. `expected` is the size the file declares:
/// a file far larger than that is not read whole.
fn read_uri(
    what: &'static str,
    uri: &str,
    folder: Option<&Path>,
    expected: Option<u64>,
) -> Result<Vec<u8>, GltfError> {
    let refuse = |reason: &'static str| GltfError::UriRefused {
        what,
        uri: uri.to_owned(),
        reason,
    };
    if let Some(data) = uri.strip_prefix("data:") {
        let (_, payload) = data
            .split_once(";base64,")
            .ok_or_else(|| refuse("a data URI must be base64 encoded"))?;
        return base64::engine::general_purpose::STANDARD
            .decode(payload)
            .map_err(|_| refuse("its base64 data is malformed"));
    }
    let path = resolve(uri, folder).map_err(refuse)?;
    let missing = || GltfError::MissingFile {
        what,
        uri: uri.to_owned(),
    };
    let file = std::fs::File::open(&path).map_err(|_| missing())?;
    if !file.metadata().map_err(|_| missing())?.is_file() {
        return Err(refuse("it is not a regular file"));
    }
    // Read at most a little more than declared, so a huge file costs no more memory than the
    // file says it needs (and a short one is reported by the caller).
    let limit = expected.map_or(u64::MAX, |n| n.saturating_add(4));
    let mut bytes = Vec::new();
    file.take(limit)
        .read_to_end(&mut bytes)
        .map_err(|e| GltfError::Load(format!("{what} '{uri}': reading failed: {}", e.kind())))?;
    Ok(bytes)
}

/// The path a relative URI names inside `folder`, or why it may not be opened.
pub(super) fn resolve(uri: &str, folder: Option<&Path>) -> Result<PathBuf, &'static str> {
    let Some(folder) = folder else {
        return Err("a file in memory may only embed its data (data: URIs or a GLB chunk)");
    };
    // A scheme is letters, digits, '+', '-' or '.' before a ':' (RFC 3986); a Windows drive
    // letter looks the same and is refused alike.
    if let Some((scheme, _)) = uri.split_once(':') {
        if !scheme.is_empty()
            && scheme
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c))
        {
            return Err("only relative paths and data: URIs are allowed");
        }
    }
    let decoded = percent_encoding::percent_decode_str(uri)
        .decode_utf8()
        .map_err(|_| "it is not valid UTF-8 once percent-decoded")?;
    if decoded.contains('\0') || decoded.contains('\\') {
        return Err("it contains a NUL or backslash");
    }
    let relative = Path::new(decoded.as_ref());
    let mut depth = 0usize;
    for component in relative.components() {
        match component {
            Component::Normal(_) => depth += 1,
            Component::CurDir => {}
            Component::ParentDir => {
                depth = depth
                    .checked_sub(1)
                    .ok_or("it leads out of the glTF file's folder")?;
            }
            Component::RootDir | Component::Prefix(_) => {
                return Err("absolute paths are not allowed");
            }
        }
    }
    if depth == 0 {
        return Err("it names no file");
    }
    let path = folder.join(relative);
    // Links may lead elsewhere: what is opened must still lie inside the folder.
    if let (Ok(real_folder), Ok(real_path)) = (folder.canonicalize(), path.canonicalize()) {
        if !real_path.starts_with(&real_folder) {
            return Err("it leads out of the glTF file's folder");
        }
    }
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_relative_paths_inside_the_folder_resolve() {
        let folder = Path::new("/nonexistent/scene");
        assert_eq!(
            resolve("my%20scene.bin", Some(folder)),
            Ok(folder.join("my scene.bin"))
        );
        assert_eq!(
            resolve("textures/../a.png", Some(folder)),
            Ok(folder.join("textures/../a.png"))
        );
        for bad in [
            "/etc/passwd",
            "../../../../etc/passwd",
            "%2e%2e/%2e%2e/etc/passwd",
            "a/../../b",
            "file:///etc/passwd",
            "file:a.bin",
            "http://example.com/a.bin",
            "C:/a.bin",
            "%2fetc%2fpasswd",
            "",
            ".",
            "a%00b",
        ] {
            assert!(resolve(bad, Some(folder)).is_err(), "{bad} resolved");
        }
        assert!(resolve("a.bin", None).is_err());
    }
}
