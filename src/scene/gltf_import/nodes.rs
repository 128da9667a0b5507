//! The node hierarchy: strict trees of bounded depth, walked with an explicit stack, placing
//! meshes, cameras and lights; and the choice of camera.

use glam::{Mat4, Vec3};

use crate::error::GltfError;
use crate::scene::camera::Camera;
use crate::scene::gltf_import::importer::{display_name, Importer};

impl Importer<'_> {
    /// Checks the hierarchy and adds every node of the scene with its world transform.
    pub(super) fn add_nodes(&mut self) -> Result<(), GltfError> {
        let nodes: Vec<gltf::Node> = self.document.nodes().collect();
        if nodes.is_empty() {
            return Err(GltfError::Empty);
        }
        if let Some(node) = find_cycle(&nodes) {
            return Err(GltfError::Cycle(node_name(&node)));
        }
        // glTF requires strict trees: a node shared by two parents would be drawn once per
        // path to it, which grows exponentially with depth.
        let mut parent: Vec<Option<usize>> = vec![None; nodes.len()];
        for node in &nodes {
            for child in node.children() {
                if parent[child.index()].replace(node.index()).is_some() {
                    return Err(GltfError::SharedNode(node_name(&child)));
                }
            }
        }
        let roots: Vec<gltf::Node> = match self
            .document
            .default_scene()
            .or_else(|| self.document.scenes().next())
        {
            Some(scene) => {
                let roots: Vec<gltf::Node> = scene.nodes().collect();
                let mut listed = vec![false; nodes.len()];
                for root in &roots {
                    if parent[root.index()].is_some()
                        || std::mem::replace(&mut listed[root.index()], true)
                    {
                        return Err(GltfError::SharedNode(node_name(root)));
                    }
                }
                roots
            }
            // No scene: draw the nodes nobody lists as a child.
            None => nodes
                .iter()
                .filter(|n| parent[n.index()].is_none())
                .cloned()
                .collect(),
        };
        let limit = self.options.budget.node_depth;
        let mut stack: Vec<(gltf::Node, Mat4, usize)> = roots
            .into_iter()
            .rev()
            .map(|n| (n, Mat4::IDENTITY, 1))
            .collect();
        while let Some((node, parent_world, depth)) = stack.pop() {
            if depth > limit {
                return Err(GltfError::TooDeep {
                    node: node_name(&node),
                    limit,
                });
            }
            let world = parent_world * Mat4::from_cols_array_2d(&node.transform().matrix());
            self.add_node(&node, world)?;
            // Reversed, so children are visited in document order.
            let children: Vec<gltf::Node> = node.children().collect();
            stack.extend(children.into_iter().rev().map(|c| (c, world, depth + 1)));
        }
        Ok(())
    }

    /// Adds what one node carries: mesh instances, a camera, a light.
    fn add_node(&mut self, node: &gltf::Node, world: Mat4) -> Result<(), GltfError> {
        if let Some(mesh) = node.mesh() {
            let mut drawn = false;
            for primitive in mesh.primitives() {
                if let Some((mesh_index, material)) = self.primitive(&mesh, &primitive)? {
                    let budget = self.options.budget.instances;
                    if self.scene.instances.len() as u64 >= budget {
                        return Err(GltfError::OverBudget {
                            element: format!("node '{}'", node_name(node)),
                            what: "instances",
                            count: self.scene.instances.len() as u64 + 1,
                            limit: budget,
                        });
                    }
                    self.scene.add_instance(mesh_index, material, world);
                    drawn = true;
                }
            }
            if !drawn {
                return Err(GltfError::NoTriangles(display_name(
                    mesh.name(),
                    mesh.index(),
                )));
            }
        }
        if let Some(camera) = node.camera() {
            self.cameras.push((camera.index(), world));
        }
        if let Some(light) = node.light() {
            let converted = self.light(&light, world);
            converted.validate().map_err(|reason| GltfError::BadLight {
                name: display_name(light.name(), light.index()),
                reason,
            })?;
            self.scene.lights.push(converted);
        }
        Ok(())
    }

    /// The camera the file asks for (or the first perspective one), else a view of the
    /// whole scene.
    pub(super) fn choose_camera(&self) -> Result<Camera, GltfError> {
        let count = self.document.cameras().len();
        let perspective = |camera: &gltf::Camera| {
            matches!(
                camera.projection(),
                gltf::camera::Projection::Perspective(_)
            )
        };
        let chosen = match self.options.camera {
            Some(n) => {
                let camera = self
                    .document
                    .cameras()
                    .nth(n)
                    .ok_or(GltfError::NoSuchCamera(n, count))?;
                if !perspective(&camera) {
                    return Err(GltfError::UnusableCamera(
                        n,
                        "orthographic; only perspective cameras are supported",
                    ));
                }
                let &(_, world) = self.cameras.iter().find(|(index, _)| *index == n).ok_or(
                    GltfError::UnusableCamera(n, "not placed by any node of the scene"),
                )?;
                Some((camera, world))
            }
            None => self.cameras.iter().find_map(|&(index, world)| {
                let camera = self.document.cameras().nth(index)?;
                perspective(&camera).then_some((camera, world))
            }),
        };
        let bounds = self.scene.bounds();
        let Some((camera, world)) = chosen else {
            return Ok(Camera::framing(bounds));
        };
        let gltf::camera::Projection::Perspective(p) = camera.projection() else {
            return Ok(Camera::framing(bounds));
        };
        let (_, rotation, eye) = world.to_scale_rotation_translation();
        let forward = (rotation * Vec3::NEG_Z).normalize_or(Vec3::NEG_Z);
        let near = p.znear();
        if !(near.is_finite() && near > 0.0)
            || p.zfar().is_some_and(|far| far.is_nan() || far <= near)
        {
            return Err(GltfError::UnusableCamera(
                camera.index(),
                "given planes that are not 0 < znear < zfar",
            ));
        }
        // An infinite far plane: reach past the farthest corner of the scene.
        let far = p.zfar().unwrap_or_else(|| {
            bounds.map_or(1000.0, |(lo, hi)| {
                (eye.distance(0.5 * (lo + hi)) + 0.5 * lo.distance(hi)) * 1.5
            })
        });
        Ok(Camera {
            eye,
            target: eye + forward,
            up: (rotation * Vec3::Y).normalize_or(Vec3::Y),
            fov_y: p.yfov(),
            near,
            far: far.max(near * 2.0),
        })
    }
}

/// A node on a cycle of the child graph, if there is one (depth-first, iterative, so a deep
/// but valid hierarchy cannot overflow the stack).
fn find_cycle<'a>(nodes: &[gltf::Node<'a>]) -> Option<gltf::Node<'a>> {
    const NEW: u8 = 0;
    const OPEN: u8 = 1;
    const DONE: u8 = 2;
    let mut state = vec![NEW; nodes.len()];
    for start in 0..nodes.len() {
        if state[start] != NEW {
            continue;
        }
        // (node, the children it has left to look at)
        let mut stack = vec![(start, nodes[start].children())];
        state[start] = OPEN;
        while let Some((node, children)) = stack.last_mut() {
            match children.next() {
                Some(child) => match state[child.index()] {
                    OPEN => return Some(child),
                    NEW => {
                        state[child.index()] = OPEN;
                        stack.push((child.index(), nodes[child.index()].children()));
                    }
                    _ => {}
                },
                None => {
                    state[*node] = DONE;
                    stack.pop();
                }
            }
        }
    }
    None
}

fn node_name(node: &gltf::Node) -> String {
    display_name(node.name(), node.index())
}
