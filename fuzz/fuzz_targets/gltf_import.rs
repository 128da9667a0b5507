//! Fuzzes the glTF importer's byte-slice entry point: any input must give a scene or a typed
//! error, never a panic, an abort or an allocation beyond the budget.
#![no_main]

use libfuzzer_sys::fuzz_target;
use tilelight::scene::gltf_import::{load_slice, ImportBudget, ImportOptions};

fuzz_target!(|data: &[u8]| {
    // A small budget keeps every run cheap; what it checks is the same at any size.
    let options = ImportOptions {
        budget: ImportBudget {
            vertices: 1 << 16,
            indices: 3 << 16,
            instances: 1 << 12,
            texture_pixels: 1 << 20,
            node_depth: 256,
            buffer_bytes: 1 << 22,
        },
        ..Default::default()
    };
    // No folder: only embedded data (GLB chunks, data: URIs) is read.
    let _ = load_slice(data, None, &options);
});
