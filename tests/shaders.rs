//! Every shader variant validates through naga, every Rust struct that reaches WGSL has the
//! size and field offsets naga computes for the WGSL declaration, and every number Rust and
//! WGSL share reaches each of its users through the shader prefix.

use naga::{valid, Module, TypeInner};
use tilelight::render::gpu_data::{
    FrameUniforms, GpuLight, GpuShadowView, InstanceData, MaterialData, Vertex,
};
use tilelight::render::shaders::{ShaderVariant, SharedNumber};
use tilelight::render::targets::GBUFFER_PLANES;
use tilelight::render::{TileSize, ViewBinding, VIEW_GROUP};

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
        shadows: true,
        class: None,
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
            shadow_views,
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
            first_shadowed,
            brdf,
            few_lights,
            _pad2,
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
                position, range, color, kind, direction, cos_outer, cos_inner, sin_outer, shadow,
                _pad1,
            ]
        ),
        "GpuLight"
    );
    assert_eq!(
        wgsl_layout(&lighting, "ShadowView"),
        rust_layout!(
            GpuShadowView,
            [view_proj, rect, texel_size, split_far, light, _pad1]
        ),
        "ShadowView"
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
                metallic,
                roughness,
                emissive,
                occlusion_strength,
                metallic_roughness_uv_row0,
                metallic_roughness_uv_row1,
                occlusion_uv_row0,
                occlusion_uv_row1,
                emissive_uv_row0,
                emissive_uv_row1,
                maps,
                _pad0,
                _pad1,
                _pad2,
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
/// cells than invocations), so that powers of two stay powers of two, as the shaders need; one
/// more for a zero (a light kind).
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
    let after = [value.checked_mul(2), Some(value / 2), value.checked_add(1)]
        .into_iter()
        .flatten()
        .filter(|&v| v != value)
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
    // The class pipelines assemble the same files as the others (their switches change code
    // paths, not which numbers the files read), so the common numbers are checked in the
    // unclassed variants and the class numbers in the classed ones.
    let lighting = || {
        all.iter()
            .filter(|v| matches!(v, ShaderVariant::Lighting { class: None, .. }))
    };
    let classed = || {
        all.iter()
            .filter(|v| matches!(v, ShaderVariant::Lighting { class: Some(_), .. }))
    };
    // Those with the shadow lookup, which shade the second half of each list.
    let classed_shadowed =
        || classed().filter(|v| matches!(v, ShaderVariant::Lighting { shadows: true, .. }));
    let classify = || {
        all.iter()
            .filter(|v| matches!(v, ShaderVariant::Classify { .. }))
    };
    let present = || {
        all.iter()
            .filter(|v| matches!(v, ShaderVariant::Present { .. }))
    };
    let binning = || std::iter::once(&ShaderVariant::Binning);
    let clusters = || std::iter::once(&ShaderVariant::Clusters);
    let readback = || {
        all.iter()
            .filter(|v| matches!(v, ShaderVariant::GBufferReadback { .. }))
    };
    let transparent = || {
        all.iter()
            .filter(|v| matches!(v, ShaderVariant::Transparent { .. }))
    };
    let markers = || {
        all.iter()
            .filter(|v| matches!(v, ShaderVariant::Markers { .. }))
    };
    type Users<'a> = Box<dyn Iterator<Item = &'a ShaderVariant> + 'a>;
    let users: [(&str, Users); 24] = [
        // The class lists the classification writes and the class pipelines read, the class
        // bits of their entries and of the tile headers, which the classes view reads.
        ("LIST_SLOTS", Box::new(classify().chain(classed()))),
        ("LIST_COUNT", Box::new(classify().chain(classed_shadowed()))),
        ("TILE_STATS_SHADOWED", Box::new(classify().chain(classed()))),
        // The classification's own: its workgroups and the tiles' bounds records.
        ("CLASSIFY_GROUP_SIZE", Box::new(classify())),
        ("TILE_BOUNDS_WORDS", Box::new(classify())),
        ("TILE_LIST_WORDS", Box::new(classify().chain(classed()))),
        (
            "TILE_STATS_CLASS_SHIFT",
            Box::new(classify().chain(classed()).chain(present())),
        ),
        ("CLASS_COUNT", Box::new(present())),
        ("MAX_GROUPS_X", Box::new(classify())),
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
        ("CLUSTER_GROUP_SIZE", Box::new(clusters())),
        ("READBACK_GROUP_SIZE", Box::new(readback())),
        ("READBACK_VEC4S_PER_SAMPLE", Box::new(readback())),
        // The shadow lookup's word for a light without views: every pass that looks shadows
        // up.
        (
            "SHADOW_NONE",
            Box::new(lighting().chain(transparent()).chain(present())),
        ),
        // The froxel grid: the cluster pass builds it, the clustered lighting variant and the
        // transparent pass read it (every lighting variant carries the froxel functions).
        (
            "CLUSTER_SLICES",
            Box::new(clusters().chain(lighting()).chain(transparent())),
        ),
        (
            "CLUSTER_TILE",
            Box::new(clusters().chain(lighting()).chain(transparent())),
        ),
        // The light kinds the shaders test (a point light is the kind that is neither).
        (
            "LIGHT_DIRECTIONAL",
            Box::new(
                binning()
                    .chain(clusters())
                    .chain(lighting())
                    .chain(transparent())
                    .chain(present())
                    .chain(markers()),
            ),
        ),
        (
            "LIGHT_SPOT",
            Box::new(
                binning()
                    .chain(clusters())
                    .chain(lighting())
                    .chain(transparent())
                    .chain(present()),
            ),
        ),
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

/// The resources of `module` bound at `group`: (binding, name, is a storage buffer).
fn group_bindings(module: &Module, group: u32) -> Vec<(u32, String, bool)> {
    let mut bindings: Vec<_> = module
        .global_variables
        .iter()
        .filter_map(|(_, var)| {
            let binding = var.binding.as_ref().filter(|b| b.group == group)?;
            let storage = matches!(var.space, naga::AddressSpace::Storage { .. });
            Some((
                binding.binding,
                var.name.clone().unwrap_or_default(),
                storage,
            ))
        })
        .collect();
    bindings.sort();
    bindings
}

/// Every module but the mip-chain pass's declares the view group at group 0 exactly as
/// `ViewBinding` lays it out (view.wgsl is the one file that declares it), and no module
/// passes WebGPU's default limits: 4 bind groups, 8 storage buffers a stage (counted over
/// every storage buffer the module declares, a bound on what any of its stages sees). The
/// mip-chain and shadow passes bind no view group: the first is no pass of a frame, the
/// second writes the atlas the view group samples.
#[test]
fn every_pass_binds_the_view_group_within_webgpu_limits() {
    let view: Vec<(u32, String)> = ViewBinding::ALL
        .iter()
        .map(|&b| (b as u32, b.name().to_owned()))
        .collect();
    assert_eq!(VIEW_GROUP, 0);
    let limits = wgpu::Limits::default();
    let mut failures = Vec::new();
    let mut checked = 0;
    for variant in ShaderVariant::all() {
        let module = parse(&variant).unwrap();
        let groups: std::collections::BTreeSet<u32> = module
            .global_variables
            .iter()
            .filter_map(|(_, var)| var.binding.as_ref().map(|b| b.group))
            .collect();
        if groups.len() as u32 > limits.max_bind_groups {
            failures.push(format!("{}: groups {groups:?}", variant.label()));
        }
        let storage = groups
            .iter()
            .flat_map(|&g| group_bindings(&module, g))
            .filter(|(_, _, storage)| *storage)
            .count() as u32;
        if storage > limits.max_storage_buffers_per_shader_stage {
            failures.push(format!("{}: {storage} storage buffers", variant.label()));
        }
        if matches!(
            variant,
            ShaderVariant::Mipmap | ShaderVariant::ShadowCasters
        ) {
            continue;
        }
        let declared: Vec<(u32, String)> = group_bindings(&module, VIEW_GROUP)
            .into_iter()
            .map(|(binding, name, _)| (binding, name))
            .collect();
        if declared != view {
            failures.push(format!("{}: view group {declared:?}", variant.label()));
        }
        checked += 1;
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert_eq!(checked, ShaderVariant::all().len() - 2);
}

/// view.wgsl alone declares the view group: no other shader file names group 0.
#[test]
fn only_view_wgsl_declares_the_view_group() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut declaring = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        if text.contains("@group(0)") {
            declaring.push(path.file_name().unwrap().to_string_lossy().into_owned());
        }
    }
    declaring.sort();
    // The mip-chain pass is no pass of a frame: its one group is its source texture. The
    // shadow pass's group 0 is its view's matrix: it writes the atlas the view group samples.
    assert_eq!(
        declaring,
        ["mipmap.wgsl", "shadow_casters.wgsl", "view.wgsl"]
    );
}

/// The G-buffer pass writes one output a colour plane of `targets::GBUFFER_PLANES`, at locations 0..
/// in its order, each with the plane's channel count, and every reader's module declares the
/// planes at group 1 in that order.
#[test]
fn the_gbuffer_pass_and_its_readers_follow_the_gbuffer_descriptor() {
    let module = parse(&ShaderVariant::GBuffer).unwrap();
    let fs = module
        .entry_points
        .iter()
        .find(|e| e.name == "fs_main")
        .expect("fs_main");
    let ty = fs.function.result.as_ref().expect("a result").ty;
    let TypeInner::Struct { members, .. } = &module.types[ty].inner else {
        panic!("fs_main returns a struct");
    };
    let outputs: Vec<(u32, u32)> = members
        .iter()
        .map(|m| {
            let Some(naga::Binding::Location { location, .. }) = m.binding else {
                panic!("{:?} has no location", m.name);
            };
            let channels = match module.types[m.ty].inner {
                TypeInner::Scalar(_) => 1,
                TypeInner::Vector { size, .. } => size as u32,
                ref other => panic!("{other:?}"),
            };
            (location, channels)
        })
        .collect();
    let planes: Vec<(u32, u32)> = GBUFFER_PLANES[1..]
        .iter()
        .enumerate()
        .map(|(i, plane)| (i as u32, plane.format.components() as u32))
        .collect();
    assert_eq!(outputs, planes);
    let names: Vec<(u32, String)> = GBUFFER_PLANES
        .iter()
        .enumerate()
        .map(|(i, plane)| (i as u32, format!("gbuffer_{}", plane.name)))
        .collect();
    let mut readers = 0;
    for variant in ShaderVariant::all() {
        let module = parse(&variant).unwrap();
        let declared: Vec<(u32, String)> = group_bindings(&module, 1)
            .into_iter()
            .filter(|(_, name, _)| name.starts_with("gbuffer_"))
            .map(|(binding, name, _)| (binding, name))
            .collect();
        if !declared.is_empty() {
            assert_eq!(declared, names, "{}", variant.label());
            readers += 1;
        }
    }
    // The lighting, present, marker and readback variants.
    assert!(readers > 20, "{readers} readers");
}
