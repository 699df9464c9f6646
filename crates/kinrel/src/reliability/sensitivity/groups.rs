//! Groups of inputs for group sensitivity indices: per joint (the clearance parameters of a joint
//! and its joint error together) and per kind (every clearance, every joint error, every link
//! error).

use crate::propagation::inputs::{InputParameter, Role};

/// A named set of inputs (indices into `x`), in `x` order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputGroup {
    /// `joint 2` (`joint elbow_joint` on a URDF chain, `limb 1 joint 2` for an independent
    /// limb's clearances), or `clearance`, `joint_error`, `link_error`.
    pub name: String,
    /// The inputs, in `x` order.
    pub members: Vec<usize>,
}

/// The joint label of an input acting on a joint (a clearance parameter or a joint error): its
/// name without the last word (`joint 2` of `joint 2 b_xy`, `joint elbow_joint` of `joint
/// elbow_joint error`, `limb 1 joint 2` of `limb 1 joint 2 gamma`); `limb L joint J` for a
/// parallel limb's `limb L actuator error`; none for a link error.
pub fn joint_label(p: &InputParameter) -> Option<String> {
    let joint = match p.role {
        Role::Clearance { joint, .. } | Role::JointError { joint } => joint,
        Role::LinkError { .. } => return None,
    };
    // Names are `{prefix}{joint label} {parameter}` or `limb L actuator error`.
    if let Some(prefix) = p.name.strip_suffix("actuator error") {
        return Some(format!("{prefix}joint {}", joint + 1));
    }
    Some(p.name.rsplit_once(' ').map_or_else(|| format!("joint {}", joint + 1), |(label, _)| label.to_owned()))
}

/// The inputs grouped by joint, in the order joints first appear in `x`: each joint's clearance
/// parameters and its joint error. Link errors belong to no joint.
pub fn by_joint(parameters: &[InputParameter]) -> Vec<InputGroup> {
    let mut groups: Vec<InputGroup> = Vec::new();
    for (k, p) in parameters.iter().enumerate() {
        let Some(name) = joint_label(p) else { continue };
        match groups.iter_mut().find(|g| g.name == name) {
            Some(g) => g.members.push(k),
            None => groups.push(InputGroup { name, members: vec![k] }),
        }
    }
    groups
}

/// The inputs grouped by kind — `clearance`, `joint_error`, `link_error` — leaving out kinds
/// without inputs.
pub fn by_kind(parameters: &[InputParameter]) -> Vec<InputGroup> {
    let kind = |r: Role| match r {
        Role::Clearance { .. } => 0,
        Role::JointError { .. } => 1,
        Role::LinkError { .. } => 2,
    };
    ["clearance", "joint_error", "link_error"]
        .iter()
        .enumerate()
        .map(|(i, name)| InputGroup {
            name: (*name).to_owned(),
            members: parameters.iter().enumerate().filter(|(_, p)| kind(p.role) == i).map(|(k, _)| k).collect(),
        })
        .filter(|g| !g.members.is_empty())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::uncertainty::Uncertain;
    use crate::units::Dimension;

    fn p(name: &str, role: Role) -> InputParameter {
        InputParameter { name: name.into(), value: Uncertain::Crisp(0.0), dimension: Dimension::Angle, role }
    }

    #[test]
    fn joints_and_kinds() {
        let params = [
            p("joint 1 beta_xy", Role::Clearance { joint: 0, component: 1 }),
            p("joint 2 b_z", Role::Clearance { joint: 1, component: 4 }),
            p("joint 1 error", Role::JointError { joint: 0 }),
            p("link a2", Role::LinkError { parameter: 3 }),
            p("limb 2 joint 1 gamma", Role::Clearance { joint: 0, component: 2 }),
            p("limb 2 actuator error", Role::JointError { joint: 0 }),
            p("joint elbow_joint beta_z", Role::Clearance { joint: 2, component: 0 }),
            p("joint elbow_joint error", Role::JointError { joint: 2 }),
        ];
        let j = by_joint(&params);
        let names: Vec<&str> = j.iter().map(|g| g.name.as_str()).collect();
        assert_eq!(names, ["joint 1", "joint 2", "limb 2 joint 1", "joint elbow_joint"]);
        assert_eq!(j[0].members, [0, 2]);
        assert_eq!(j[2].members, [4, 5]);
        assert_eq!(j[3].members, [6, 7]);
        let k = by_kind(&params);
        assert_eq!(
            k.iter().map(|g| (g.name.as_str(), g.members.clone())).collect::<Vec<_>>(),
            [("clearance", vec![0, 1, 4, 6]), ("joint_error", vec![2, 5, 7]), ("link_error", vec![3])]
        );
    }
}
