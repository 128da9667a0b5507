//! Every shader variant validates through naga, and every Rust struct that reaches WGSL has
//! the size and field offsets naga computes for the WGSL declaration.

use naga::{valid, Module, TypeInner};
use tilelight::render::binning::{GROUP as BINNING_GROUP, SUMMARY_LIGHTS};
use tilelight::render::gpu_data::{FrameUniforms, GpuLight, InstanceData, MaterialData, Vertex};
use tilelight::render::shaders::ShaderVariant;
use tilelight::render::{Culling, DebugView, ShadingMode, TileSize, CELL_SIZE};

fn parse(variant: &ShaderVariant) -> Result<Module, String> {
    let source = variant.source();
    let module = naga::front::wgsl::parse_str(&source).map_err(|e| e.emit_to_string(&source))?;
    valid::Validator::new(
        valid::ValidationFlags::all(),
        valid::Capabilities::default(),
    )
    .validate(&module)
    .map_err(|e| e.emit_to_string(&source))?;
    Ok(module)
}

#[test]
fn every_shader_variant_validates() {
    let failures: Vec<String> = ShaderVariant::all()
        .iter()
        .filter_map(|v| parse(v).err().map(|e| format!("{}:\n{e}", v.label())))
        .collect();
    assert!(
        failures.is_empty(),
        "{} shader(s) failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// (size, [(member name, offset)]) of a WGSL struct, through naga's layouter.
fn wgsl_layout(module: &Module, name: &str) -> (u32, Vec<(String, u32)>) {
    let ty = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("struct {name} not found"))
        .1;
    match &ty.inner {
        TypeInner::Struct { members, span } => (
            *span,
            members
                .iter()
                .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                .collect(),
        ),
        other => panic!("{name} is not a struct: {other:?}"),
    }
}

macro_rules! rust_layout {
    ($ty:ty, [$($field:ident),* $(,)?]) => {
        (
            std::mem::size_of::<$ty>() as u32,
            vec![$((stringify!($field).to_string(), std::mem::offset_of!($ty, $field) as u32)),*],
        )
    };
}

#[test]
fn rust_structs_match_wgsl_layouts() {
    let gbuffer = parse(&ShaderVariant::GBuffer).unwrap();
    let lighting = parse(&ShaderVariant::Lighting {
        tile: Default::default(),
        mode: Default::default(),
        culling: Default::default(),
    })
    .unwrap();
    let present = parse(&ShaderVariant::Present {
        encode_srgb: true,
        debug_views: false,
    })
    .unwrap();
    let frame = rust_layout!(
        FrameUniforms,
        [
            view_proj,
            view,
            camera_position,
            light_count,
            ambient,
            specular_tint,
            exposure,
            tonemap,
            debug_view,
            heatmap_max,
            tile_size,
            viewport_width,
            viewport_height,
            near,
            projection_scale,
            coarse_size,
            coarse_tiles_x,
            coarse_tiles_y,
            summary_words,
            mask_words,
            _pad0,
        ]
    );
    for module in [&gbuffer, &lighting, &present] {
        assert_eq!(wgsl_layout(module, "FrameUniforms"), frame, "FrameUniforms");
    }
    assert_eq!(
        wgsl_layout(&lighting, "GpuLight"),
        rust_layout!(
            GpuLight,
            [
                position, range, color, kind, direction, cos_outer, cos_inner, sin_outer, _pad0,
                _pad1,
            ]
        ),
        "GpuLight"
    );
    assert_eq!(
        wgsl_layout(&gbuffer, "InstanceData"),
        rust_layout!(
            InstanceData,
            [model, normal_matrix, material, mirrored, _pad0, _pad1]
        ),
        "InstanceData"
    );
    assert_eq!(
        wgsl_layout(&gbuffer, "MaterialData"),
        rust_layout!(
            MaterialData,
            [
                base_color,
                shininess,
                specular,
                double_sided,
                alpha_cutoff,
                normal_scale,
                uv_row0,
                uv_row1,
                normal_uv_row0,
                normal_uv_row1,
                base_alpha,
                has_normal_map,
                _pad0,
                _pad1,
            ]
        ),
        "MaterialData"
    );
    // 64 bytes a light is the budget the benchmarks report against.
    assert_eq!(std::mem::size_of::<GpuLight>(), 64);
}

#[test]
fn vertex_attributes_match_the_gbuffer_vertex_input() {
    let module = parse(&ShaderVariant::GBuffer).unwrap();
    let input = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some("VertexInput"))
        .expect("VertexInput")
        .1;
    let TypeInner::Struct { members, .. } = &input.inner else {
        panic!("VertexInput is not a struct")
    };
    assert_eq!(members.len(), Vertex::ATTRIBUTES.len());
    let mut end = 0;
    for member in members {
        let Some(naga::Binding::Location { location, .. }) = member.binding else {
            panic!("{:?} has no location", member.name)
        };
        let attribute = Vertex::ATTRIBUTES
            .iter()
            .find(|a| a.shader_location == location)
            .unwrap_or_else(|| panic!("no attribute for location {location}"));
        let wgsl_size = module.types[member.ty].inner.size(module.to_ctx());
        assert_eq!(
            attribute.format.size(),
            u64::from(wgsl_size),
            "location {location}"
        );
        end = end.max(attribute.offset + attribute.format.size());
    }
    assert_eq!(end, std::mem::size_of::<Vertex>() as u64);
}

/// The value of a `const NAME: u32` of a module, as naga evaluated it.
fn u32_constant(module: &Module, name: &str) -> u32 {
    let (_, constant) = module
        .constants
        .iter()
        .find(|(_, c)| c.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no constant {name}"));
    match module.global_expressions[constant.init] {
        naga::Expression::Literal(naga::Literal::U32(v)) => v,
        ref other => panic!("{name} is {other:?}"),
    }
}

#[test]
fn the_tile_statistics_layout_agrees_with_rust() {
    for tile in TileSize::ALL {
        for (mode, culling) in [
            (ShadingMode::Tiled, Culling::Binned),
            (ShadingMode::BruteForce, Culling::Flat),
        ] {
            let module = parse(&ShaderVariant::Lighting {
                tile,
                mode,
                culling,
            })
            .unwrap();
            assert_eq!(
                u32_constant(&module, "STATS_WORDS"),
                tile.stats_words(),
                "{tile:?}"
            );
            assert_eq!(u32_constant(&module, "CELL_SIZE"), CELL_SIZE);
            assert_eq!(u32_constant(&module, "TILE_SIZE"), tile.pixels());
            assert_eq!(u32_constant(&module, "CHUNK"), SUMMARY_LIGHTS);
        }
    }
    let binning = parse(&ShaderVariant::Binning).unwrap();
    assert_eq!(u32_constant(&binning, "WINDOW"), SUMMARY_LIGHTS);
    assert_eq!(u32_constant(&binning, "GROUP"), BINNING_GROUP);
    let present = parse(&ShaderVariant::Present {
        encode_srgb: false,
        debug_views: true,
    })
    .unwrap();
    for view in DebugView::ALL {
        let name = format!("VIEW_{}", view.name().to_uppercase());
        assert_eq!(u32_constant(&present, &name), view.shader_id(), "{name}");
    }
}
