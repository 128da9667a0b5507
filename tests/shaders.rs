//! Every shader variant validates through naga, every Rust struct that reaches WGSL has the
//! size and field offsets naga computes for the WGSL declaration, and every number Rust and
//! WGSL share reaches each of its users through the shader prefix.

use naga::{valid, Module, TypeInner};
use tilelight::render::gpu_data::{FrameUniforms, GpuLight, InstanceData, MaterialData, Vertex};
use tilelight::render::shaders::{ShaderVariant, SharedNumber};
use tilelight::render::TileSize;

fn parse(variant: &ShaderVariant) -> Result<Module, String> {
    parse_source(&variant.source())
}

fn parse_source(source: &str) -> Result<Module, String> {
    let module = naga::front::wgsl::parse_str(source).map_err(|e| e.emit_to_string(source))?;
    valid::Validator::new(
        valid::ValidationFlags::all(),
        valid::Capabilities::default(),
    )
    .validate(&module)
    .map_err(|e| e.emit_to_string(source))?;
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
        msaa: Default::default(),
        mode: Default::default(),
        culling: Default::default(),
    })
    .unwrap();
    let present = parse(&ShaderVariant::Present {
        tile: TileSize::Px16,
        msaa: Default::default(),
        encode_srgb: true,
        debug_views: false,
    })
    .unwrap();
    let frame = rust_layout!(
        FrameUniforms,
        [
            view_proj,
            view,
            ray_x,
            depth_scale,
            ray_y,
            depth_offset,
            ray_z,
            _pad2,
            camera_position,
            light_count,
            ambient,
            specular_tint,
            exposure,
            tonemap,
            debug_view,
            heatmap_max,
            viewport_width,
            viewport_height,
            near,
            coarse_size,
            projection_scale,
            coarse_tiles_x,
            coarse_tiles_y,
            summary_words,
            mask_words,
            cluster_depth_scale,
            far,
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

/// What a module computes, with every use of a constant replaced by its value: two sources
/// that differ only in an unused constant print the same, and a constant that reaches a
/// function, a type or a workgroup size changes the print when its value changes.
fn fingerprint(module: &Module) -> String {
    let mut out = String::new();
    for (_, ty) in module.types.iter() {
        out += &format!("{:?}\n", ty.inner);
    }
    let functions = module.functions.iter().map(|(_, f)| f);
    let entry_points = module.entry_points.iter().map(|e| &e.function);
    for function in functions.chain(entry_points) {
        for (_, expression) in function.expressions.iter() {
            out += &match expression {
                naga::Expression::Constant(c) => {
                    let init = module.constants[*c].init;
                    format!("{:?}\n", module.global_expressions[init])
                }
                other => format!("{other:?}\n"),
            };
        }
    }
    for entry_point in &module.entry_points {
        out += &format!("{:?}\n", entry_point.workgroup_size);
    }
    out
}

/// Whether `variant` computes something else when the prefix gives `name` another value:
/// twice its own, or half where twice overflows or leaves no valid module (a tile of more
/// cells than invocations); powers of two stay powers of two, as the shaders need.
fn moves_with(variant: &ShaderVariant, name: &str) -> bool {
    let numbers = variant.numbers();
    let value = numbers
        .iter()
        .find(|n| n.name == name)
        .unwrap_or_else(|| panic!("{} has no {name} in its prefix", variant.label()))
        .value;
    let with = |value: u32| -> Vec<SharedNumber> {
        let mut changed = numbers.clone();
        changed.iter_mut().find(|n| n.name == name).unwrap().value = value;
        changed
    };
    let before = fingerprint(&parse(variant).unwrap());
    let after = [value.checked_mul(2), Some(value / 2)]
        .into_iter()
        .flatten()
        .find_map(|v| parse_source(&variant.source_with(&with(v))).ok())
        .unwrap_or_else(|| {
            panic!(
                "{} has no valid module with {name} changed",
                variant.label()
            )
        });
    before != fingerprint(&after)
}

#[test]
fn every_user_of_a_shared_number_moves_with_it() {
    let all = ShaderVariant::all();
    let lighting = || {
        all.iter()
            .filter(|v| matches!(v, ShaderVariant::Lighting { .. }))
    };
    let present = || {
        all.iter()
            .filter(|v| matches!(v, ShaderVariant::Present { .. }))
    };
    let binning = || std::iter::once(&ShaderVariant::Binning);
    type Users<'a> = Box<dyn Iterator<Item = &'a ShaderVariant> + 'a>;
    let users: [(&str, Users); 7] = [
        // The statistics the lighting pass writes and the heatmap reads.
        ("TILE_STATS_WORDS", Box::new(lighting().chain(present()))),
        (
            "TILE_STATS_HEADER_WORDS",
            Box::new(lighting().chain(present())),
        ),
        // The header's geometry bit, which only the lighting pass writes.
        ("TILE_STATS_GEOMETRY", Box::new(lighting())),
        ("TILE_SIZE", Box::new(lighting().chain(present()))),
        ("CELL_SIZE", Box::new(lighting().chain(present()))),
        // The lighting pass's round, which a summary bit of the binning masks stands for.
        ("LIGHTS_PER_ROUND", Box::new(lighting().chain(binning()))),
        ("BINNING_GROUP_SIZE", Box::new(binning())),
    ];
    let mut still = Vec::new();
    for (name, variants) in users {
        for variant in variants {
            if !moves_with(variant, name) {
                still.push(format!("{} ignores {name}", variant.label()));
            }
        }
    }
    assert!(
        still.is_empty(),
        "hand copies of shared numbers:\n{}",
        still.join("\n")
    );
}
