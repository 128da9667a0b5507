//! The library's typed errors: every failure a caller can cause or meet names its cause.

use std::path::PathBuf;

/// Result alias for the whole crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Why a light was rejected at the API boundary.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LightError {
    #[error("{field} is not finite ({value})")]
    NotFinite { field: &'static str, value: f32 },
    #[error("{field} must not be negative ({value})")]
    Negative { field: &'static str, value: f32 },
    #[error("range must be greater than zero ({0})")]
    ZeroRange(f32),
    #[error("direction has zero length")]
    ZeroDirection,
    #[error("inner cone angle {inner} is greater than outer cone angle {outer}")]
    InnerAboveOuter { inner: f32, outer: f32 },
    #[error("outer cone angle {0} must lie in (0, pi/2]")]
    OuterOutOfRange(f32),
}

/// Errors of the tilelight library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(
        "no GPU adapter found ({0}); on a machine without a GPU driver install software Vulkan: \
         apt-get install -y mesa-vulkan-drivers libvulkan1"
    )]
    NoAdapter(String),
    // Causes are part of each message (not also `#[source]`), so that a chain printed
    // with `{:#}` says each thing once.
    #[error("the adapter {adapter} refused a device: {cause}")]
    RequestDevice {
        adapter: String,
        cause: wgpu::RequestDeviceError,
    },
    #[error("light {index}: {reason}")]
    InvalidLight { index: usize, reason: LightError },
    #[error("invalid scene: {0}")]
    InvalidScene(String),
    #[error("invalid render size {width}x{height}: {reason}")]
    InvalidSize {
        width: u32,
        height: u32,
        reason: String,
    },
    #[error(
        "{count} lights need {bytes} bytes of light data, above this device's storage buffer \
         limit of {limit} bytes (at most {max_lights} lights)"
    )]
    TooManyLights {
        count: usize,
        bytes: u64,
        limit: u64,
        max_lights: u64,
    },
    #[error("{}: {reason}", path.display())]
    Gltf {
        path: PathBuf,
        reason: crate::scene::gltf_import::GltfError,
    },
    #[error("GPU validation error: {0}")]
    Gpu(String),
    #[error("reading back from the GPU failed: {0}")]
    Readback(String),
}
