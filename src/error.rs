//! The library's typed errors: every failure a caller can cause or meet names its cause, and
//! each kind of cause is a variant a caller can match.

use std::path::PathBuf;

use glam::{Vec2, Vec3};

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

/// Why a mesh was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    #[error("{positions} positions, {normals} normals, {uvs} uvs, {tangents} tangents and {colors} colours (normals must match positions; the others too, or be absent)")]
    AttributeCounts {
        positions: usize,
        normals: usize,
        uvs: usize,
        tangents: usize,
        colors: usize,
    },
    #[error("{0} indices: not a non-empty triangle list")]
    NotTriangles(usize),
    #[error("index {index} is out of range ({vertices} vertices)")]
    IndexOutOfRange { index: u32, vertices: usize },
    #[error("non-finite position {0}")]
    NonFinitePosition(Vec3),
    #[error("position {0} lies beyond ±1e18, where the lighting's squared distances overflow")]
    PositionTooLarge(Vec3),
    #[error("non-finite normal {0}")]
    NonFiniteNormal(Vec3),
    #[error("non-finite uv {0}")]
    NonFiniteUv(Vec2),
    #[error("non-finite tangent or colour {0}")]
    NonFiniteAttribute(glam::Vec4),
}

/// Why a material was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MaterialError {
    #[error("base colour {0} must be finite and non-negative")]
    BaseColor(Vec3),
    #[error("shininess {0} must be finite and above 0")]
    Shininess(f32),
    #[error("specular intensity {0} must be finite and not negative")]
    Specular(f32),
    #[error("its texture transform or normal scale is not finite")]
    UvTransform,
    #[error("its alpha or alpha cutoff is not finite and non-negative")]
    Alpha,
    #[error("{name} {value} must lie in 0..1")]
    OutOfUnitRange { name: &'static str, value: f32 },
    #[error("emission {0} must be finite and non-negative")]
    Emissive(Vec3),
    #[error("its occlusion strength {0} must lie in 0..1, or its occlusion map's transform is not finite")]
    Occlusion(f32),
}

/// Why a camera was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CameraError {
    #[error("camera has a non-finite value")]
    NotFinite,
    #[error("camera eye and target coincide")]
    EyeAtTarget,
    #[error("camera up vector is parallel to the view direction")]
    UpParallel,
    #[error("camera fov_y {0} must lie in (0, pi)")]
    FieldOfView(f32),
    #[error("camera planes need 0 < near < far (near {near}, far {far})")]
    Planes { near: f32, far: f32 },
}

/// Why a scene's parts do not fit together.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneError {
    #[error("material '{material}' uses texture {texture} of {count}")]
    MissingTexture {
        material: String,
        texture: usize,
        count: usize,
    },
    #[error("texture {index} is {width}x{height} with {bytes} bytes of RGBA8")]
    BadTexture {
        index: usize,
        width: u32,
        height: u32,
        bytes: usize,
    },
    #[error(
        "instance {index} uses mesh {mesh} of {meshes} and material {material} of {materials}"
    )]
    MissingPart {
        index: usize,
        mesh: usize,
        meshes: usize,
        material: usize,
        materials: usize,
    },
    #[error("instance {0} has a non-finite or singular transform")]
    BadTransform(usize),
    #[error("ambient colour {0} must be finite and non-negative")]
    Ambient(Vec3),
}

/// Why per-frame render options were rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OptionsError {
    #[error("exposure must be finite and positive, not {0}")]
    Exposure(f32),
    #[error("the shadow atlas side must be a power of two from 1024 to 16384, not {0}")]
    ShadowAtlas(u32),
}

/// Why a glTF file could not be imported (the file's path comes with [`Error::Gltf`]).
#[derive(Debug, thiserror::Error)]
pub enum GltfError {
    #[error("file not found")]
    NotFound,
    #[error("not a regular file")]
    NotAFile,
    #[error("{what} '{uri}' is refused: {reason}")]
    UriRefused {
        what: &'static str,
        uri: String,
        reason: &'static str,
    },
    #[error("{0}")]
    Parse(String),
    #[error("it requires the extension {0}, which is not supported")]
    UnsupportedExtension(String),
    // The URI as the file writes it, never the path it resolved to.
    #[error("{what} '{uri}' is missing")]
    MissingFile { what: &'static str, uri: String },
    #[error("{0}")]
    Load(String),
    #[error("mesh '{mesh}': {what} accessor {accessor} reads outside its buffer or is empty")]
    AccessorOutOfRange {
        mesh: String,
        what: &'static str,
        accessor: usize,
    },
    #[error("mesh '{mesh}': {what} accessor {accessor} {reason}")]
    BadAccessor {
        mesh: String,
        what: &'static str,
        accessor: usize,
        reason: String,
    },
    #[error("{element}: {count} {what} exceed the import budget of {limit}")]
    OverBudget {
        element: String,
        what: &'static str,
        count: u64,
        limit: u64,
    },
    #[error("mesh '{0}': a primitive has no POSITION attribute")]
    NoPositions(String),
    #[error("mesh '{mesh}': {reason}")]
    BadMesh { mesh: String, reason: MeshError },
    #[error("mesh '{0}' has no triangles")]
    NoTriangles(String),
    #[error("the node graph has a cycle through node '{0}'")]
    Cycle(String),
    #[error("node '{0}' has more than one parent (glTF nodes form strict trees)")]
    SharedNode(String),
    #[error("node '{node}' lies deeper than {limit} levels in the hierarchy")]
    TooDeep { node: String, limit: usize },
    #[error("the file has no scene and no nodes")]
    Empty,
    #[error("camera {0} does not exist (the file has {1} cameras)")]
    NoSuchCamera(usize, usize),
    #[error("camera {0} is {1}")]
    UnusableCamera(usize, &'static str),
    #[error("light '{name}': {reason}")]
    BadLight { name: String, reason: LightError },
    #[error("material '{material}': {reason}")]
    BadMaterial {
        material: String,
        reason: MaterialError,
    },
    #[error("material '{material}': extras.{key} is not a number")]
    BadExtras { material: String, key: String },
    #[error("image {image}: {reason}")]
    BadImage { image: usize, reason: String },
    /// The imported scene failed the renderer's own validation.
    #[error("{0}")]
    Scene(Box<Error>),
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
    #[error("mesh '{mesh}': {reason}")]
    InvalidMesh { mesh: String, reason: MeshError },
    #[error("material '{material}': {reason}")]
    InvalidMaterial {
        material: String,
        reason: MaterialError,
    },
    #[error("{0}")]
    InvalidCamera(CameraError),
    #[error("invalid scene: {0}")]
    InvalidScene(SceneError),
    #[error("invalid render options: {0}")]
    InvalidOptions(OptionsError),
    #[error("unknown built-in scene '{name}' (known: {known})")]
    UnknownScene { name: String, known: String },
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
    #[error("{what} is {size} {unit}, above this device's limit of {limit}")]
    ExceedsDevice {
        what: String,
        size: u64,
        limit: u64,
        unit: &'static str,
    },
    #[error("{}: {reason}", path.display())]
    Gltf { path: PathBuf, reason: GltfError },
    #[error("GPU validation error: {0}")]
    Gpu(String),
    /// The device is gone (a driver reset, a GPU switch, `Device::destroy`): nothing made on it
    /// works again. Recover with a new device, renderer and scene.
    #[error("the GPU device was lost ({0}); a new device, renderer and scene are needed")]
    DeviceLost(String),
    #[error("GPU trace: {0}")]
    Trace(String),
    #[error("reading back from the GPU failed: {0}")]
    Readback(String),
}
