//! The node hierarchy as re-timing sees it ([`Asset::rig`]): each node's
//! parent, the nodes that belong to a skin's joint hierarchy, and which
//! node carries each camera and light.
//!
//! Read leniently: an index out of range, a node listed as the child of
//! two parents or a cycle is passed over (the hierarchy is the validator's
//! business; walking it here must only never loop or panic).

use super::json::as_index;
use super::Asset;
use serde_json::Value;
use std::collections::HashMap;

/// The node hierarchy of one asset.
#[derive(Debug, Clone, Default)]
pub(crate) struct Rig {
    /// `parent[n]`: the node whose `children` list `n` (the first one).
    parent: Vec<Option<usize>>,
    /// Nodes of a joint hierarchy (see [`Rig::is_joint`]).
    joint: Vec<bool>,
    /// Nodes carrying each camera index.
    cameras: HashMap<usize, Vec<usize>>,
    /// Nodes carrying each `KHR_lights_punctual` light index.
    lights: HashMap<usize, Vec<usize>>,
}

impl Rig {
    /// The parent of node `n`, if any.
    pub fn parent(&self, n: usize) -> Option<usize> {
        self.parent.get(n).copied().flatten()
    }

    /// The ancestors of `n`, nearest first (at most as many as there are
    /// nodes, so a cycle cannot loop).
    pub fn ancestors(&self, n: usize) -> impl Iterator<Item = usize> + '_ {
        let mut at = n;
        (0..self.parent.len()).map_while(move |_| {
            at = self.parent(at)?;
            Some(at)
        })
    }

    /// True when `n` belongs to a skin's joint hierarchy: a joint, a
    /// descendant of a joint (end bones a skin does not list), the skin's
    /// `skeleton` root, or the parent of a topmost joint (the armature,
    /// whose motion is the character's root motion).
    pub fn is_joint(&self, n: usize) -> bool {
        self.joint.get(n).copied().unwrap_or(false)
    }

    /// The one node that carries camera `c`; `None` when none or several do.
    pub fn camera_node(&self, c: usize) -> Option<usize> {
        match self.cameras.get(&c).map(Vec::as_slice) {
            Some(&[n]) => Some(n),
            _ => None,
        }
    }

    /// The one node that carries light `l`; `None` when none or several do.
    pub fn light_node(&self, l: usize) -> Option<usize> {
        match self.lights.get(&l).map(Vec::as_slice) {
            Some(&[n]) => Some(n),
            _ => None,
        }
    }
}

impl Asset {
    /// The node hierarchy (see [`Rig`]).
    pub(crate) fn rig(&self) -> Rig {
        let nodes = self.root_array("nodes");
        let count = nodes.len();
        let mut parent = vec![None; count];
        for (p, node) in nodes.iter().enumerate() {
            let children = node.get("children").and_then(Value::as_array);
            for c in children.into_iter().flatten().filter_map(as_index) {
                if c < count && c != p && parent[c].is_none() {
                    parent[c] = Some(p);
                }
            }
        }
        let mut rig = Rig {
            parent,
            joint: vec![false; count],
            ..Rig::default()
        };
        for (n, node) in nodes.iter().enumerate() {
            if let Some(c) = node.get("camera").and_then(as_index) {
                rig.cameras.entry(c).or_default().push(n);
            }
            let light = node
                .pointer("/extensions/KHR_lights_punctual/light")
                .and_then(as_index);
            if let Some(l) = light {
                rig.lights.entry(l).or_default().push(n);
            }
        }
        let mut listed = vec![false; count];
        let mut roots = Vec::new();
        for skin in self.root_array("skins") {
            let joints = skin.get("joints").and_then(Value::as_array);
            for j in joints.into_iter().flatten().filter_map(as_index) {
                if j < count {
                    listed[j] = true;
                }
            }
            if let Some(s) = skin.get("skeleton").and_then(as_index) {
                roots.push(s);
            }
        }
        for n in 0..count {
            // a joint, or below one
            rig.joint[n] = listed[n] || rig.ancestors(n).any(|a| listed[a]);
            // the armature above a topmost joint
            if listed[n] {
                if let Some(p) = rig.parent(n).filter(|&p| !listed[p]) {
                    roots.push(p);
                }
            }
        }
        for r in roots {
            if r < count {
                rig.joint[r] = true;
            }
        }
        rig
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rig_of(doc: &str) -> Rig {
        Asset::from_slice(doc.as_bytes(), None, "t.gltf")
            .expect("parses")
            .rig()
    }

    #[test]
    fn joint_hierarchy_takes_end_bones_and_the_armature_not_its_parent() {
        // 0 path empty → 1 armature → 2 hips (joint) → 3 end bone (unlisted)
        // 0 → 4 camera; 5 a cycle of one with 6
        let rig = rig_of(
            r#"{"asset":{"version":"2.0"},
                "nodes":[{"children":[1,4]},{"children":[2]},{"children":[3]},{},
                         {"camera":0},{"children":[6]},{"children":[5]}],
                "skins":[{"joints":[2]}],
                "cameras":[{"type":"perspective","perspective":{"yfov":1,"znear":0.1}}]}"#,
        );
        let joints: Vec<bool> = (0..7).map(|n| rig.is_joint(n)).collect();
        assert_eq!(joints, [false, true, true, true, false, false, false]);
        assert_eq!(rig.ancestors(3).collect::<Vec<_>>(), [2, 1, 0]);
        assert!(rig.ancestors(4).any(|a| a == 0) && !rig.ancestors(0).any(|a| a == 4));
        assert_eq!(rig.camera_node(0), Some(4));
        assert_eq!(rig.ancestors(5).count(), 7, "a cycle ends");
    }
}
