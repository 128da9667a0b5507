//! Mesh primitives: each accessor checked against its buffer view and the vertex and index
//! budgets before it is read, triangle strips and fans turned into lists, face normals made
//! where the file has none.

use glam::{Vec2, Vec3, Vec4};
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::Mode;
use gltf::Semantic;

use crate::error::GltfError;
use crate::scene::gltf_import::importer::{display_name, Importer};
use crate::scene::mesh::Mesh;

impl Importer<'_> {
    /// Our mesh and material for a glTF primitive (converted once, however many nodes use
    /// it); None for points and lines, which are skipped.
    pub(super) fn primitive(
        &mut self,
        mesh: &gltf::Mesh,
        primitive: &gltf::Primitive,
    ) -> Result<Option<(usize, usize)>, GltfError> {
        let key = (mesh.index(), primitive.index());
        if let Some(&known) = self.primitives.get(&key) {
            return Ok(known);
        }
        let name = display_name(mesh.name(), mesh.index());
        let converted = match primitive.mode() {
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan => {
                let material = self.material(primitive.material())?;
                let ours = &self.scene.materials[material];
                let uv_set = ours.base_color_texture.as_ref().map_or(0, |t| t.texcoord);
                let needs_tangents = ours.normal_texture.is_some();
                let mut converted = self.mesh(&name, primitive, uv_set, needs_tangents)?;
                converted.name = format!("{name}/{}", primitive.index());
                Some((self.scene.add_mesh(converted), material))
            }
            other => {
                log::warn!(
                    "mesh '{name}': primitive {} is {other:?}, not triangles; skipped",
                    primitive.index()
                );
                None
            }
        };
        self.primitives.insert(key, converted);
        Ok(converted)
    }

    fn mesh(
        &mut self,
        name: &str,
        primitive: &gltf::Primitive,
        uv_set: u32,
        needs_tangents: bool,
    ) -> Result<Mesh, GltfError> {
        let buffers = self.buffers;
        let reader = primitive.reader(|b| buffers.get(b.index()).map(|d| &d[..]));
        let out_of_range = |what, accessor: &gltf::Accessor| GltfError::AccessorOutOfRange {
            mesh: name.to_owned(),
            what,
            accessor: accessor.index(),
        };
        let position_accessor = primitive
            .get(&Semantic::Positions)
            .ok_or_else(|| GltfError::NoPositions(name.to_owned()))?;
        if position_accessor.count() == 0 {
            return Err(GltfError::NoTriangles(name.to_owned()));
        }
        let vertex_count = position_accessor.count() as u64;
        self.vertices_left = take_budget(
            self.vertices_left,
            vertex_count,
            name,
            "vertices",
            self.options.budget.vertices,
        )?;
        let float3 = [(DataType::F32, false)];
        self.check_accessor(
            name,
            "POSITION",
            &position_accessor,
            Dimensions::Vec3,
            &float3,
        )?;
        let positions: Vec<Vec3> = reader
            .read_positions()
            .ok_or_else(|| out_of_range("POSITION", &position_accessor))?
            .map(Vec3::from)
            .collect();

        let normals: Option<Vec<Vec3>> = match primitive.get(&Semantic::Normals) {
            Some(accessor) => {
                self.check_attribute(name, "NORMAL", &accessor, vertex_count)?;
                self.check_accessor(name, "NORMAL", &accessor, Dimensions::Vec3, &float3)?;
                Some(
                    reader
                        .read_normals()
                        .ok_or_else(|| out_of_range("NORMAL", &accessor))?
                        .map(Vec3::from)
                        .collect(),
                )
            }
            None => None,
        };
        let uvs: Vec<Vec2> = match primitive.get(&Semantic::TexCoords(uv_set)) {
            Some(accessor) => {
                self.check_attribute(name, "TEXCOORD", &accessor, vertex_count)?;
                let kinds = [
                    (DataType::F32, false),
                    (DataType::U8, true),
                    (DataType::U16, true),
                ];
                self.check_accessor(name, "TEXCOORD", &accessor, Dimensions::Vec2, &kinds)?;
                reader
                    .read_tex_coords(uv_set)
                    .ok_or_else(|| out_of_range("TEXCOORD", &accessor))?
                    .into_f32()
                    .map(Vec2::from)
                    .collect()
            }
            None => Vec::new(),
        };
        let tangents: Vec<Vec4> = match primitive.get(&Semantic::Tangents) {
            Some(accessor) if needs_tangents => {
                self.check_attribute(name, "TANGENT", &accessor, vertex_count)?;
                let float = [(DataType::F32, false)];
                self.check_accessor(name, "TANGENT", &accessor, Dimensions::Vec4, &float)?;
                reader
                    .read_tangents()
                    .ok_or_else(|| out_of_range("TANGENT", &accessor))?
                    .map(Vec4::from)
                    .collect()
            }
            _ => Vec::new(),
        };
        let colors: Vec<Vec4> = match primitive.get(&Semantic::Colors(0)) {
            Some(accessor) => {
                self.check_attribute(name, "COLOR_0", &accessor, vertex_count)?;
                let kinds = [
                    (DataType::F32, false),
                    (DataType::U8, true),
                    (DataType::U16, true),
                ];
                let dimensions = match accessor.dimensions() {
                    Dimensions::Vec3 => Dimensions::Vec3,
                    _ => Dimensions::Vec4,
                };
                self.check_accessor(name, "COLOR_0", &accessor, dimensions, &kinds)?;
                reader
                    .read_colors(0)
                    .ok_or_else(|| out_of_range("COLOR_0", &accessor))?
                    .into_rgba_f32()
                    .map(Vec4::from)
                    .collect()
            }
            None => Vec::new(),
        };
        let vertex_indices: Vec<u32> = match primitive.indices() {
            Some(accessor) if accessor.count() > 0 => {
                self.indices_left = take_budget(
                    self.indices_left,
                    accessor.count() as u64,
                    name,
                    "indices",
                    self.options.budget.indices,
                )?;
                let kinds = [
                    (DataType::U8, false),
                    (DataType::U16, false),
                    (DataType::U32, false),
                ];
                self.check_accessor(name, "indices", &accessor, Dimensions::Scalar, &kinds)?;
                reader
                    .read_indices()
                    .ok_or_else(|| out_of_range("indices", &accessor))?
                    .into_u32()
                    .collect()
            }
            Some(_) => Vec::new(),
            None => {
                self.indices_left = take_budget(
                    self.indices_left,
                    vertex_count,
                    name,
                    "indices",
                    self.options.budget.indices,
                )?;
                (0..positions.len() as u32).collect()
            }
        };
        let indices = triangulate(primitive.mode(), &vertex_indices);
        if indices.is_empty() {
            return Err(GltfError::NoTriangles(name.to_owned()));
        }
        let generate_normals = normals.is_none();
        let mut mesh = Mesh {
            name: name.to_owned(),
            // Placeholder normals until the face normals are made, after validation.
            normals: normals.unwrap_or_else(|| vec![Vec3::Y; positions.len()]),
            positions,
            uvs,
            tangents,
            colors,
            indices,
        };
        mesh.validate().map_err(|reason| GltfError::BadMesh {
            mesh: name.to_owned(),
            reason,
        })?;
        if generate_normals {
            log::warn!("mesh '{name}' has no normals: generated face normals");
            mesh = mesh.faceted();
        }
        // A normal map needs a tangent basis: MikkTSpace's, which is what maps are baked with.
        if needs_tangents && mesh.tangents.is_empty() {
            mesh = mesh.with_tangents();
        }
        Ok(mesh)
    }

    /// An attribute besides POSITION must have as many elements as POSITION.
    fn check_attribute(
        &self,
        mesh: &str,
        what: &'static str,
        accessor: &gltf::Accessor,
        vertices: u64,
    ) -> Result<(), GltfError> {
        if accessor.count() as u64 == vertices {
            return Ok(());
        }
        Err(GltfError::BadAccessor {
            mesh: mesh.to_owned(),
            what,
            accessor: accessor.index(),
            reason: format!(
                "has {} elements where POSITION has {vertices}",
                accessor.count()
            ),
        })
    }

    /// Everything the gltf crate's reader assumes about an accessor, checked with checked
    /// arithmetic so that no count can wrap round: its element type, and that it and its
    /// sparse parts lie inside their buffer views and the views inside their buffers.
    fn check_accessor(
        &self,
        mesh: &str,
        what: &'static str,
        accessor: &gltf::Accessor,
        dimensions: Dimensions,
        kinds: &[(DataType, bool)],
    ) -> Result<(), GltfError> {
        let bad = |reason: String| GltfError::BadAccessor {
            mesh: mesh.to_owned(),
            what,
            accessor: accessor.index(),
            reason,
        };
        let kind = (accessor.data_type(), accessor.normalized());
        if accessor.dimensions() != dimensions || !kinds.contains(&kind) {
            return Err(bad(format!(
                "is {:?} of {:?}{}, not a kind this attribute may have",
                accessor.dimensions(),
                accessor.data_type(),
                if accessor.normalized() {
                    " (normalized)"
                } else {
                    ""
                }
            )));
        }
        let out_of_range = || GltfError::AccessorOutOfRange {
            mesh: mesh.to_owned(),
            what,
            accessor: accessor.index(),
        };
        let element = accessor.size();
        if let Some(view) = accessor.view() {
            self.check_range(&view, accessor.offset(), accessor.count(), element)
                .ok_or_else(out_of_range)?;
        }
        if let Some(sparse) = accessor.sparse() {
            let count = sparse.count();
            if count == 0 || count > accessor.count() {
                return Err(bad(format!(
                    "has {count} sparse elements of {}",
                    accessor.count()
                )));
            }
            let indices = sparse.indices();
            self.check_range(
                &indices.view(),
                indices.offset(),
                count,
                indices.index_type().size(),
            )
            .ok_or_else(out_of_range)?;
            let values = sparse.values();
            self.check_range(&values.view(), values.offset(), count, element)
                .ok_or_else(out_of_range)?;
        }
        Ok(())
    }

    /// Some(()) when `count` elements of `element` bytes from `offset` fit in the view, and
    /// the view in its buffer.
    fn check_range(
        &self,
        view: &gltf::buffer::View,
        offset: usize,
        count: usize,
        element: usize,
    ) -> Option<()> {
        let stride = view.stride().unwrap_or(element);
        if count == 0 || element == 0 || stride < element {
            return None;
        }
        let end = stride
            .checked_mul(count - 1)?
            .checked_add(element)?
            .checked_add(offset)?;
        let view_end = view.offset().checked_add(view.length())?;
        let buffer = self.buffers.get(view.buffer().index())?;
        (end <= view.length() && view_end <= buffer.len()).then_some(())
    }
}

/// What is left of a budget after taking `count`, or the error naming the element and limit.
fn take_budget(
    left: u64,
    count: u64,
    mesh: &str,
    what: &'static str,
    limit: u64,
) -> Result<u64, GltfError> {
    left.checked_sub(count)
        .ok_or_else(|| GltfError::OverBudget {
            element: format!("mesh '{mesh}'"),
            what,
            count: (limit - left).saturating_add(count),
            limit,
        })
}

/// Triangle-list indices from a list, strip or fan.
fn triangulate(mode: Mode, v: &[u32]) -> Vec<u32> {
    match mode {
        Mode::TriangleStrip => (0..v.len().saturating_sub(2))
            .flat_map(|i| {
                // Every other triangle of a strip is wound the other way round.
                if i % 2 == 0 {
                    [v[i], v[i + 1], v[i + 2]]
                } else {
                    [v[i + 1], v[i], v[i + 2]]
                }
            })
            .collect(),
        Mode::TriangleFan => (1..v.len().saturating_sub(1))
            .flat_map(|i| [v[0], v[i], v[i + 1]])
            .collect(),
        _ => v[..v.len() - v.len() % 3].to_vec(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_fans_become_lists() {
        assert_eq!(
            triangulate(Mode::TriangleStrip, &[0, 1, 2, 3]),
            vec![0, 1, 2, 2, 1, 3]
        );
        assert_eq!(
            triangulate(Mode::TriangleFan, &[0, 1, 2, 3]),
            vec![0, 1, 2, 0, 2, 3]
        );
        assert_eq!(triangulate(Mode::Triangles, &[0, 1, 2, 3]), vec![0, 1, 2]);
    }
}
