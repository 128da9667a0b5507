//! Triangle meshes and the primitive shapes the generated scenes are built from.

use glam::{Vec2, Vec3, Vec4};

use crate::error::MeshError;

/// An indexed triangle list. `normals`, `uvs`, `tangents` and `colors` run parallel to
/// `positions`; the last three may be empty.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    pub name: String,
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    /// Texture coordinates; empty means all zero.
    pub uvs: Vec<Vec2>,
    /// Tangent-space basis for normal maps: xyz the tangent, w (±1) the bitangent's sign, as
    /// glTF's TANGENT. Empty: none (see [`Mesh::with_tangents`]).
    pub tangents: Vec<Vec4>,
    /// Linear vertex colours (RGBA) multiplying the material's colour; empty means white.
    pub colors: Vec<Vec4>,
    pub indices: Vec<u32>,
}

impl Mesh {
    /// The largest coordinate a position may have: its square still fits in an f32.
    pub const MAX_COORDINATE: f32 = 1e18;

    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Checks counts, indices and finiteness; the first problem found is returned.
    pub fn validate(&self) -> Result<(), MeshError> {
        let n = self.positions.len();
        let optional = |len: usize| len == 0 || len == n;
        if self.normals.len() != n
            || !optional(self.uvs.len())
            || !optional(self.tangents.len())
            || !optional(self.colors.len())
        {
            return Err(MeshError::AttributeCounts {
                positions: n,
                normals: self.normals.len(),
                uvs: self.uvs.len(),
                tangents: self.tangents.len(),
                colors: self.colors.len(),
            });
        }
        if self.indices.is_empty() || self.indices.len() % 3 != 0 {
            return Err(MeshError::NotTriangles(self.indices.len()));
        }
        if let Some(&index) = self.indices.iter().find(|&&i| i as usize >= n) {
            return Err(MeshError::IndexOutOfRange { index, vertices: n });
        }
        if let Some(&p) = self.positions.iter().find(|p| !p.is_finite()) {
            return Err(MeshError::NonFinitePosition(p));
        }
        if let Some(&p) = self
            .positions
            .iter()
            .find(|p| p.abs().max_element() > Self::MAX_COORDINATE)
        {
            return Err(MeshError::PositionTooLarge(p));
        }
        if let Some(&v) = self.normals.iter().find(|v| !v.is_finite()) {
            return Err(MeshError::NonFiniteNormal(v));
        }
        if let Some(&uv) = self.uvs.iter().find(|uv| !uv.is_finite()) {
            return Err(MeshError::NonFiniteUv(uv));
        }
        if let Some(&v) = self
            .tangents
            .iter()
            .chain(&self.colors)
            .find(|v| !v.is_finite())
        {
            return Err(MeshError::NonFiniteAttribute(v));
        }
        Ok(())
    }

    /// Axis-aligned bounds of the vertices, `None` for an empty mesh.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let first = *self.positions.first()?;
        Some(
            self.positions
                .iter()
                .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p))),
        )
    }

    /// A square in the XZ plane centred on the origin, facing +Y.
    pub fn plane(size: f32) -> Self {
        let h = size * 0.5;
        let positions = vec![
            Vec3::new(-h, 0.0, -h),
            Vec3::new(-h, 0.0, h),
            Vec3::new(h, 0.0, h),
            Vec3::new(h, 0.0, -h),
        ];
        Self {
            name: "plane".into(),
            normals: vec![Vec3::Y; 4],
            uvs: vec![Vec2::ZERO, Vec2::Y, Vec2::ONE, Vec2::X],
            positions,
            indices: vec![0, 1, 2, 0, 2, 3],
            ..Default::default()
        }
    }

    /// A box centred on the origin with hard (per-face) normals.
    pub fn cuboid(size: Vec3) -> Self {
        let h = size * 0.5;
        let mut mesh = Self {
            name: "box".into(),
            ..Default::default()
        };
        // Each face: its normal and two tangent axes whose cross product is the normal, so the
        // quad below winds counter-clockwise seen from outside.
        for (n, u, v) in [
            (Vec3::X, Vec3::NEG_Z, Vec3::Y),
            (Vec3::NEG_X, Vec3::Z, Vec3::Y),
            (Vec3::Y, Vec3::X, Vec3::NEG_Z),
            (Vec3::NEG_Y, Vec3::X, Vec3::Z),
            (Vec3::Z, Vec3::X, Vec3::Y),
            (Vec3::NEG_Z, Vec3::NEG_X, Vec3::Y),
        ] {
            let base = mesh.positions.len() as u32;
            for (su, sv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                mesh.positions.push((n + u * su + v * sv) * h);
                mesh.normals.push(n);
                mesh.uvs.push(Vec2::new((su + 1.0) * 0.5, (1.0 - sv) * 0.5));
            }
            mesh.indices
                .extend([base, base + 1, base + 2, base, base + 2, base + 3]);
        }
        mesh
    }

    /// A UV sphere with smooth (per-vertex) normals.
    pub fn sphere(radius: f32, segments: u32, rings: u32) -> Self {
        let mut mesh = Self {
            name: "sphere".into(),
            ..Default::default()
        };
        for r in 0..=rings {
            let v = r as f32 / rings as f32;
            let theta = v * std::f32::consts::PI;
            for s in 0..=segments {
                let u = s as f32 / segments as f32;
                let phi = u * std::f32::consts::TAU;
                let n = Vec3::new(
                    theta.sin() * phi.cos(),
                    theta.cos(),
                    -theta.sin() * phi.sin(),
                );
                mesh.positions.push(n * radius);
                mesh.normals.push(n);
                mesh.uvs.push(Vec2::new(u, v));
            }
        }
        let row = segments + 1;
        for r in 0..rings {
            for s in 0..segments {
                let a = r * row + s;
                let b = a + row;
                // Skip the degenerate triangles at the poles.
                if r != 0 {
                    mesh.indices.extend([a, b, a + 1]);
                }
                if r != rings - 1 {
                    mesh.indices.extend([a + 1, b, b + 1]);
                }
            }
        }
        mesh
    }

    /// A cylinder standing on the origin, `height` tall, with smooth sides and flat caps.
    pub fn cylinder(radius: f32, height: f32, segments: u32) -> Self {
        let mut mesh = Self {
            name: "cylinder".into(),
            ..Default::default()
        };
        for s in 0..=segments {
            let u = s as f32 / segments as f32;
            let (sin, cos) = (u * std::f32::consts::TAU).sin_cos();
            let n = Vec3::new(cos, 0.0, -sin);
            for (y, v) in [(0.0, 1.0), (height, 0.0)] {
                mesh.positions.push(n * radius + Vec3::Y * y);
                mesh.normals.push(n);
                mesh.uvs.push(Vec2::new(u, v));
            }
        }
        for s in 0..segments {
            let (a, b) = (2 * s, 2 * s + 2);
            mesh.indices.extend([a, b, a + 1, a + 1, b, b + 1]);
        }
        for (y, normal) in [(0.0, Vec3::NEG_Y), (height, Vec3::Y)] {
            let center = mesh.positions.len() as u32;
            mesh.positions.push(Vec3::Y * y);
            mesh.normals.push(normal);
            mesh.uvs.push(Vec2::splat(0.5));
            for s in 0..=segments {
                let (sin, cos) = (s as f32 / segments as f32 * std::f32::consts::TAU).sin_cos();
                mesh.positions
                    .push(Vec3::new(cos * radius, y, -sin * radius));
                mesh.normals.push(normal);
                mesh.uvs.push(Vec2::new(0.5 + 0.5 * cos, 0.5 - 0.5 * sin));
            }
            for s in 0..segments {
                let (a, b) = (center + 1 + s, center + 2 + s);
                // Counter-clockwise seen from outside: the top cap from above, the bottom from below.
                if normal.y > 0.0 {
                    mesh.indices.extend([center, a, b]);
                } else {
                    mesh.indices.extend([center, b, a]);
                }
            }
        }
        mesh
    }

    /// The same mesh with MikkTSpace tangents (the basis normal maps are baked against), every
    /// triangle corner getting its own vertex since the algorithm may split a shared one.
    /// Expects a validated mesh with UVs.
    pub fn with_tangents(&self) -> Self {
        let corner = |values: &[Vec4]| -> Vec<Vec4> {
            self.indices
                .iter()
                .map(|&i| values.get(i as usize).copied().unwrap_or(Vec4::ONE))
                .collect()
        };
        let mut mesh = Self {
            name: self.name.clone(),
            positions: self
                .indices
                .iter()
                .map(|&i| self.positions[i as usize])
                .collect(),
            normals: self
                .indices
                .iter()
                .map(|&i| self.normals[i as usize])
                .collect(),
            uvs: self
                .indices
                .iter()
                .map(|&i| self.uvs.get(i as usize).copied().unwrap_or_default())
                .collect(),
            tangents: vec![Vec4::new(1.0, 0.0, 0.0, 1.0); self.indices.len()],
            colors: if self.colors.is_empty() {
                Vec::new()
            } else {
                corner(&self.colors)
            },
            indices: (0..self.indices.len() as u32).collect(),
        };
        // Degenerate triangles or UVs leave the default tangent in place.
        let _ = bevy_mikktspace::generate_tangents(&mut mesh);
        mesh
    }

    /// The same surface with one normal per triangle (hard shading): every triangle gets its
    /// own three vertices carrying the face normal (tangents are dropped: they belong to the
    /// smooth normals; see [`Mesh::with_tangents`]). Degenerate triangles, which cover no
    /// pixel, get +Y rather than a zero normal (which would shade as NaN). Expects indices in
    /// range ([`Mesh::validate`]).
    pub fn faceted(&self) -> Self {
        let mut mesh = Self {
            name: self.name.clone(),
            ..Default::default()
        };
        let with_uvs = !self.uvs.is_empty();
        let with_colors = !self.colors.is_empty();
        for tri in self.indices.chunks_exact(3) {
            let [a, b, c] = [0, 1, 2].map(|k| self.positions[tri[k] as usize]);
            let n = (b - a).cross(c - a).normalize_or(Vec3::Y);
            for &i in tri {
                mesh.indices.push(mesh.positions.len() as u32);
                mesh.positions.push(self.positions[i as usize]);
                mesh.normals.push(n);
                if with_uvs {
                    mesh.uvs.push(self.uvs[i as usize]);
                }
                if with_colors {
                    mesh.colors.push(self.colors[i as usize]);
                }
            }
        }
        mesh
    }
}

/// MikkTSpace reads an unwelded mesh corner by corner and writes each corner's tangent.
impl bevy_mikktspace::Geometry for Mesh {
    fn num_faces(&self) -> usize {
        self.indices.len() / 3
    }

    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }

    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.positions[self.indices[face * 3 + vert] as usize].to_array()
    }

    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.normals[self.indices[face * 3 + vert] as usize].to_array()
    }

    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        self.uvs[self.indices[face * 3 + vert] as usize].to_array()
    }

    fn set_tangent(
        &mut self,
        tangent_space: Option<bevy_mikktspace::TangentSpace>,
        face: usize,
        vert: usize,
    ) {
        if let Some(space) = tangent_space {
            let i = self.indices[face * 3 + vert] as usize;
            self.tangents[i] = Vec4::from_array(space.tangent_encoded());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_names_the_first_problem() {
        assert_eq!(Mesh::plane(1.0).validate(), Ok(()));
        let mut mesh = Mesh::plane(1.0);
        mesh.indices[4] = 7;
        assert_eq!(
            mesh.validate(),
            Err(MeshError::IndexOutOfRange {
                index: 7,
                vertices: 4
            })
        );
        let mut mesh = Mesh::plane(1.0);
        mesh.indices.pop();
        assert_eq!(mesh.validate(), Err(MeshError::NotTriangles(5)));
        let mut mesh = Mesh::plane(1.0);
        mesh.normals.pop();
        assert!(matches!(
            mesh.validate(),
            Err(MeshError::AttributeCounts { normals: 3, .. })
        ));
        let mut mesh = Mesh::plane(1.0);
        mesh.uvs[2].x = f32::INFINITY;
        assert!(matches!(mesh.validate(), Err(MeshError::NonFiniteUv(_))));
    }

    #[test]
    fn faceted_meshes_carry_face_normals_and_survive_degenerate_triangles() {
        let mut mesh = Mesh::plane(2.0);
        mesh.indices.extend([0, 0, 0]);
        let faceted = mesh.faceted();
        assert_eq!(faceted.validate(), Ok(()));
        assert_eq!(faceted.positions.len(), 9);
        assert!(faceted.normals[..6]
            .iter()
            .all(|n| (*n - Vec3::Y).length() < 1e-6));
        assert_eq!(faceted.normals[8], Vec3::Y);
        assert_eq!(faceted.uvs.len(), 9);
    }

    #[test]
    fn mikktspace_tangents_follow_the_uvs() {
        // The plane's u runs along +x and v along +z (its normal is +Y).
        let mesh = Mesh::plane(2.0).with_tangents();
        assert_eq!(mesh.validate(), Ok(()));
        assert_eq!(mesh.tangents.len(), 6);
        for t in &mesh.tangents {
            assert!((t.truncate() - Vec3::X).length() < 1e-5, "tangent {t}");
            assert!(t.w.abs() == 1.0);
        }
        // Mirrored UVs flip the handedness.
        let mut mirrored = Mesh::plane(2.0);
        for uv in &mut mirrored.uvs {
            uv.x = 1.0 - uv.x;
        }
        let mirrored = mirrored.with_tangents();
        assert!(mirrored
            .tangents
            .iter()
            .all(|t| (t.truncate() + Vec3::X).length() < 1e-5));
    }
}
