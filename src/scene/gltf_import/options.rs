//! What a caller chooses about an imported file, and the budget a file must fit.

/// Choices a caller makes about an imported file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ImportOptions {
    /// Use glTF camera N (`cameras[N]`) instead of the first perspective camera.
    pub camera: Option<usize>,
    /// Range of point and spot lights that have none (instead of `16 * sqrt(intensity)`).
    pub default_light_range: Option<f32>,
    /// How much a file may make the importer allocate.
    pub budget: ImportBudget,
}

/// Upper bounds on what one file may contain, checked before anything of that size is
/// allocated. The defaults fit a desktop; a caller with bigger files raises them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ImportBudget {
    /// Vertices over all meshes (each accessor's count, sparse and zero-filled ones too).
    pub vertices: u64,
    /// Triangle-list indices over all meshes.
    pub indices: u64,
    /// Drawn mesh instances (node x primitive).
    pub instances: u64,
    /// Texture pixels over all images (4 bytes each once decoded).
    pub texture_pixels: u64,
    /// Depth of the node hierarchy.
    pub node_depth: usize,
    /// Bytes of buffer data over all buffers (as declared, before any is read).
    pub buffer_bytes: u64,
}

impl Default for ImportBudget {
    fn default() -> Self {
        Self {
            vertices: 1 << 25,
            indices: 3 << 25,
            instances: 1 << 18,
            texture_pixels: 1 << 28,
            node_depth: 1024,
            buffer_bytes: 1 << 32,
        }
    }
}
