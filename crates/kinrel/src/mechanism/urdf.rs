//! Chains from URDF files (urdf-rs): revolute, continuous, prismatic and fixed joints between a
//! named base link and a named tip link.
//!
//! The URDF is in metres and radians, as its specification says; lengths are scaled into the
//! study's length unit. Each movable joint's motion is put about the local z axis: its fixed
//! transform is `origin · A`, where `A` is the smallest rotation taking z onto the joint axis
//! (a half turn about x for an axis along −z), and `A⁻¹` starts the next fixed transform. The
//! joint frame — where a clearance screw acts — is therefore the child frame turned by `A`: its
//! z is the joint axis and its x (γ = 0 of the clearance model) is `A · e_x`.
//!
//! Every joint on the base→tip path, moving or fixed, gives six link parameters, the coordinates
//! of its `<origin>`: `<joint>.xyz.x`, `.xyz.y`, `.xyz.z` (lengths) and `<joint>.rpy.yaw`,
//! `.rpy.pitch`, `.rpy.roll` (angles; in this order, see [`ORIGIN_COORDINATES`]). With
//! `O = Tr(t) · R`, `R = Rz(y) Ry(p) Rx(r)`, a deviation `δ` of one of them is the exact
//! displacement `O · exp(δ ξ)` with `ξ = [0; Rᵀ e_k]` for `xyz`, `[e_x; 0]` for roll,
//! `[Rx(r)ᵀ e_y; 0]` for pitch and `[(Ry(p) Rx(r))ᵀ e_z; 0]` for yaw; it is moved to the end of the
//! fixed transform the origin lies in (the next moving joint's, or the tool) by the adjoint of the
//! rest of that transform, as the DH parameters are (see [`super::dh`]).
//!
//! A joint with `<mimic joint="m" multiplier="k" offset="c"/>` stays a joint of the chain (its
//! frame, clearance and origin parameters are physical) and is recorded as coupled
//! ([`super::chain::Mimic`], `q = k · q_m + c` in metres and radians, converted into the study's
//! units; a mimic of a mimic resolved to the independent master): configurations give the
//! independent joints only. A master that is not a movable joint on the path, the joint itself,
//! a cycle, a non-finite or zero multiplier or a non-finite offset is refused, naming the joint
//! and its line.
//!
//! Before the XML parser (which recurses) sees a file, a flat scan bounds its element nesting to
//! [`MAX_URDF_DEPTH`] and blanks the elements that do not matter for kinematics (`<visual>`,
//! `<collision>`, `<material>`: people write them in many dialects, e.g. an empty `<texture/>`),
//! keeping every newline so that the parser's line numbers stay those of the file.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Translation3, UnitQuaternion, Vector3};

use super::chain::{Chain, Dimension, Joint, JointKind, LinkParameter, Site};
use crate::error::{Error, Result};
use crate::se3::{Iso3, Twist, adjoint, rpy};
use crate::units::Units;

fn urdf_error(path: &Path, message: impl Into<String>) -> Error {
    Error::Urdf { path: path.to_owned(), message: message.into() }
}

/// The deepest element nesting a URDF may have (a URDF nests 5 levels: robot, link, inertial,
/// origin…; the bound keeps the recursive XML parser's stack bounded).
pub const MAX_URDF_DEPTH: usize = 100;

/// Elements that carry no kinematics; they are blanked before parsing.
const VISUAL_ONLY: [&[u8]; 3] = [b"visual", b"collision", b"material"];

/// Where the `<link>` and `<joint>` elements of a file start (1-based lines), by name.
#[derive(Debug, Default)]
struct Lines {
    joints: HashMap<String, usize>,
    links: HashMap<String, usize>,
}

impl Lines {
    fn joint(&self, name: &str) -> String {
        self.joints.get(name).map_or_else(String::new, |l| format!(" (line {l})"))
    }

    /// `line N: ` of joint `name`, to start a message with (empty if unknown).
    fn at(&self, name: &str) -> String {
        self.joints.get(name).map_or_else(String::new, |l| format!("line {l}: "))
    }

    fn link(&self, name: &str) -> String {
        self.links.get(name).map_or_else(String::new, |l| format!(" (line {l})"))
    }
}

/// The end of `needle` in `s` at or after `from` (or `s.len()` if it is not there).
fn skip_past(s: &[u8], from: usize, needle: &[u8]) -> usize {
    s[from.min(s.len())..].windows(needle.len()).position(|w| w == needle).map_or(s.len(), |k| from + k + needle.len())
}

/// The value of attribute `name` in the text of one start tag.
fn attribute(tag: &[u8], name: &[u8]) -> Option<String> {
    let mut i = 0;
    while i + name.len() < tag.len() {
        let before_ok = i == 0 || tag[i - 1].is_ascii_whitespace();
        if before_ok && tag[i..].starts_with(name) {
            let mut k = i + name.len();
            while k < tag.len() && tag[k].is_ascii_whitespace() {
                k += 1;
            }
            if k < tag.len() && tag[k] == b'=' {
                k += 1;
                while k < tag.len() && tag[k].is_ascii_whitespace() {
                    k += 1;
                }
                if k < tag.len() && (tag[k] == b'"' || tag[k] == b'\'') {
                    let q = tag[k];
                    let end = tag[k + 1..].iter().position(|&c| c == q).map_or(tag.len(), |e| k + 1 + e);
                    return Some(String::from_utf8_lossy(&tag[k + 1..end]).into_owned());
                }
            }
        }
        i += 1;
    }
    None
}

/// The flat pre-scan: bounds the nesting, blanks the visual-only elements (newlines kept) and
/// records the lines of links and joints. Malformed XML is left for the parser to report.
fn prepare(path: &Path, text: &str) -> Result<(String, Lines)> {
    let s = text.as_bytes();
    let mut out = s.to_vec();
    let mut lines = Lines::default();
    let mut depth = 0usize;
    // The depth at which a blanked element opened (everything below it is blanked too).
    let mut blank_from: Option<usize> = None;
    let mut line = 1usize;
    let mut counted = 0usize;
    let mut i = 0;
    while i < s.len() {
        if s[i] != b'<' {
            i += 1;
            continue;
        }
        let start = i;
        line += s[counted..start].iter().fold(0, |n, &c| n + usize::from(c == b'\n'));
        counted = start;
        let end = if s[i..].starts_with(b"<!--") {
            skip_past(s, i + 4, b"-->")
        } else if s[i..].starts_with(b"<![CDATA[") {
            skip_past(s, i + 9, b"]]>")
        } else if s[i..].starts_with(b"<?") {
            skip_past(s, i + 2, b"?>")
        } else {
            // A tag: up to the first `>` outside quotes.
            let mut k = i + 1;
            let mut quote = None;
            while k < s.len() {
                match (quote, s[k]) {
                    (None, b'"' | b'\'') => quote = Some(s[k]),
                    (Some(q), c) if c == q => quote = None,
                    (None, b'>') => break,
                    _ => {}
                }
                k += 1;
            }
            let tag = &s[i + 1..k.min(s.len())];
            let end = (k + 1).min(s.len());
            if tag.first() == Some(&b'/') {
                depth = depth.saturating_sub(1);
                if blank_from.is_some_and(|d| depth <= d) {
                    out[start..end].iter_mut().filter(|c| **c != b'\n').for_each(|c| *c = b' ');
                    blank_from = None;
                    i = end;
                    continue;
                }
            } else if tag.first() != Some(&b'!') {
                let name_len = tag.iter().position(|c| c.is_ascii_whitespace() || *c == b'/').unwrap_or(tag.len());
                let name = &tag[..name_len];
                let self_closing = tag.last() == Some(&b'/');
                if blank_from.is_none() && VISUAL_ONLY.contains(&name) {
                    blank_from = Some(depth);
                    if self_closing {
                        out[start..end].iter_mut().filter(|c| **c != b'\n').for_each(|c| *c = b' ');
                        blank_from = None;
                        i = end;
                        continue;
                    }
                }
                if depth == 1
                    && (name == b"joint" || name == b"link")
                    && let Some(n) = attribute(tag, b"name")
                {
                    let map = if name == b"joint" { &mut lines.joints } else { &mut lines.links };
                    map.entry(n).or_insert(line);
                }
                if !self_closing {
                    depth += 1;
                    if depth > MAX_URDF_DEPTH {
                        return Err(urdf_error(
                            path,
                            format!(
                                "line {line}: element <{}> nests more than {MAX_URDF_DEPTH} levels deep; a URDF \
                                 nests a few levels (robot, link, inertial, …): check the file is the robot description",
                                String::from_utf8_lossy(name)
                            ),
                        ));
                    }
                }
            }
            end
        };
        if blank_from.is_some() {
            out[start..end].iter_mut().filter(|c| **c != b'\n').for_each(|c| *c = b' ');
        }
        i = end;
    }
    // Only ASCII bytes were written over whole tags, so the text is still UTF-8.
    Ok((String::from_utf8(out).unwrap_or_else(|_| text.to_owned()), lines))
}

/// The smallest rotation taking `e_z` onto the unit vector `axis`.
fn align_z(axis: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(&Vector3::z(), axis)
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI))
}

/// The six coordinates of a joint origin, in the order of a joint's link parameters.
///
/// The order is that of the factors of `O(c + δ) = O · exp(δ_xyz ξ_xyz) · exp(δ_yaw ξ_yaw) ·
/// exp(δ_pitch ξ_pitch) · exp(δ_roll ξ_roll)` (module docs), so that a site whose terms are applied
/// as a product in parameter order (the tool site of the exact model) reproduces simultaneous
/// deviations of one origin exactly.
pub const ORIGIN_COORDINATES: [&str; 6] = ["xyz.x", "xyz.y", "xyz.z", "rpy.yaw", "rpy.pitch", "rpy.roll"];

/// The six parameters of one joint origin `O = Tr(xyz) · Rz(yaw) Ry(pitch) Rx(roll)` (internal
/// units), each with the unit twist of its deviation acting right after `O` (module docs).
fn origin_parameters(joint: &str, xyz: [f64; 3], [roll, pitch, yaw]: [f64; 3]) -> Vec<(String, Twist, f64, Dimension)> {
    let r = rpy(roll, pitch, yaw);
    let rx = rpy(roll, 0.0, 0.0);
    let ryx = rpy(roll, pitch, 0.0);
    let trans = |k: usize| {
        let v = r.inverse() * Vector3::ith(k, 1.0);
        Twist::new(0.0, 0.0, 0.0, v.x, v.y, v.z)
    };
    let turn = |w: Vector3<f64>| Twist::new(w.x, w.y, w.z, 0.0, 0.0, 0.0);
    let twists = [
        (trans(0), xyz[0], Dimension::Length),
        (trans(1), xyz[1], Dimension::Length),
        (trans(2), xyz[2], Dimension::Length),
        (turn(ryx.inverse() * Vector3::z()), yaw, Dimension::Angle),
        (turn(rx.inverse() * Vector3::y()), pitch, Dimension::Angle),
        (turn(Vector3::x()), roll, Dimension::Angle),
    ];
    ORIGIN_COORDINATES
        .iter()
        .zip(twists)
        .map(|(c, (t, nominal, dim))| (format!("{joint}.{c}"), t, nominal, dim))
        .collect()
}

/// Origin parameters whose fixed transform is still open: each with its twist right after its
/// origin and the product `right` of the transforms after it so far.
#[derive(Debug, Default)]
struct OpenParameters(Vec<(String, Twist, f64, Dimension, Iso3)>);

impl OpenParameters {
    /// The transform `t` follows every open parameter's origin.
    fn then(&mut self, t: &Iso3) {
        for p in &mut self.0 {
            p.4 *= t;
        }
    }

    /// Closes the transform at `site`: each twist moved to its end by `adj(right⁻¹)`.
    fn close(&mut self, site: Site, out: &mut Vec<LinkParameter>) {
        for (name, twist, nominal, dimension, right) in self.0.drain(..) {
            out.push(LinkParameter { name, site, twist: adjoint(&right.inverse()) * twist, nominal, dimension });
        }
    }
}

/// Reads a URDF file and builds the chain from `base_link` to `tip_link`.
pub fn chain_from_urdf(path: &Path, base_link: &str, tip_link: &str, units: Units) -> Result<Chain> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_owned(), source })?;
    chain_from_urdf_text(&text, path, base_link, tip_link, units)
}

/// [`chain_from_urdf`] of the text of a URDF file; `path` names it in errors.
pub fn chain_from_urdf_text(text: &str, path: &Path, base_link: &str, tip_link: &str, units: Units) -> Result<Chain> {
    chain_between(text, path, Some(base_link), Some(tip_link), units)
}

/// Reads a URDF file and builds the chain from `base_link` to `tip_link`, where a link not given
/// defaults to the tree's root (the one link that is no joint's child) and its single leaf (the
/// one link that is no joint's parent); a tree with several leaves needs `tip_link`.
pub fn chain_from_urdf_defaults(
    path: &Path,
    base_link: Option<&str>,
    tip_link: Option<&str>,
    units: Units,
) -> Result<Chain> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io { path: path.to_owned(), source })?;
    chain_between(&text, path, base_link, tip_link, units)
}

fn chain_between(
    text: &str,
    path: &Path,
    base_link: Option<&str>,
    tip_link: Option<&str>,
    units: Units,
) -> Result<Chain> {
    let (prepared, lines) = prepare(path, text)?;
    let robot = urdf_rs::read_from_string(&prepared).map_err(|e| urdf_error(path, e.to_string()))?;
    let pick = |what: &str, given: Option<&str>, candidates: Vec<&str>| -> Result<String> {
        if let Some(name) = given {
            return Ok(name.to_owned());
        }
        match candidates.as_slice() {
            [one] => Ok((*one).to_owned()),
            _ => Err(urdf_error(
                path,
                format!(
                    "`{what}` is not given and the tree has {} candidates {candidates:?}: name the link with \
                     `{what} = \"…\"`",
                    candidates.len()
                ),
            )),
        }
    };
    let is_child = |l: &str| robot.joints.iter().any(|j| j.child.link == l);
    let is_parent = |l: &str| robot.joints.iter().any(|j| j.parent.link == l);
    let roots = robot.links.iter().map(|l| l.name.as_str()).filter(|l| !is_child(l)).collect();
    let leaves = robot.links.iter().map(|l| l.name.as_str()).filter(|l| !is_parent(l)).collect();
    let base = pick("base_link", base_link, roots)?;
    let tip = pick("tip_link", tip_link, leaves)?;
    chain_with_lines(&robot, path, &base, &tip, units, &lines)
}

/// Builds the chain from `base_link` to `tip_link` of a parsed URDF robot.
pub fn chain_from_urdf_robot(
    robot: &urdf_rs::Robot,
    path: &Path,
    base_link: &str,
    tip_link: &str,
    units: Units,
) -> Result<Chain> {
    chain_with_lines(robot, path, base_link, tip_link, units, &Lines::default())
}

/// [`chain_from_urdf_robot`], naming the line of each joint an error is about.
fn chain_with_lines(
    robot: &urdf_rs::Robot,
    path: &Path,
    base_link: &str,
    tip_link: &str,
    units: Units,
    lines: &Lines,
) -> Result<Chain> {
    let has_link = |name: &str| robot.links.iter().any(|l| l.name == name);
    for (what, name) in [("base_link", base_link), ("tip_link", tip_link)] {
        if !has_link(name) {
            let names: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
            return Err(urdf_error(
                path,
                format!("{what} `{name}` is not a link of the file; its links are {names:?}"),
            ));
        }
    }
    let mut by_child: HashMap<&str, &urdf_rs::Joint> = HashMap::with_capacity(robot.joints.len());
    for j in &robot.joints {
        if let Some(first) = by_child.insert(j.child.link.as_str(), j) {
            return Err(urdf_error(
                path,
                format!(
                    "link `{}`{} has two parents: joints `{}`{} and `{}`{} both name it as their child; a URDF is a \
                     tree, so give each link one parent joint (a closed loop cannot be written in URDF)",
                    j.child.link,
                    lines.link(&j.child.link),
                    first.name,
                    lines.joint(&first.name),
                    j.name,
                    lines.joint(&j.name)
                ),
            ));
        }
    }
    // Walk up from the tip to the base.
    let mut path_joints = Vec::new();
    let mut link = tip_link;
    while link != base_link {
        let Some(j) = by_child.get(link) else {
            return Err(urdf_error(
                path,
                format!("link `{tip_link}` does not descend from `{base_link}`: pick a base link above the tip"),
            ));
        };
        path_joints.push(*j);
        link = j.parent.link.as_str();
        if path_joints.len() > robot.joints.len() {
            return Err(urdf_error(path, "the joints form a loop"));
        }
    }
    path_joints.reverse();
    let scale = units.length.per_metre();
    let mut pending = Iso3::identity();
    let mut joints = Vec::new();
    let mut params = Vec::new();
    let mut open = OpenParameters::default();
    let mut coupled: Vec<(usize, &urdf_rs::Joint)> = Vec::new();
    for j in path_joints.iter().copied() {
        let o = &j.origin;
        if o.xyz.iter().chain(o.rpy.iter()).any(|v| !v.is_finite())
            || o.xyz.iter().any(|v| !(v * scale).is_finite() || (v * scale).abs() > super::chain::MAX_LENGTH)
        {
            return Err(urdf_error(
                path,
                format!(
                    "{}joint `{}` has a non-finite origin, or an offset larger than {:e} in the length unit \
                     (poses and their errors would overflow)",
                    lines.at(&j.name),
                    j.name,
                    super::chain::MAX_LENGTH
                ),
            ));
        }
        let scaled = [o.xyz[0] * scale, o.xyz[1] * scale, o.xyz[2] * scale];
        let origin =
            Iso3::from_parts(Translation3::new(scaled[0], scaled[1], scaled[2]), rpy(o.rpy[0], o.rpy[1], o.rpy[2]));
        // the origin's six link parameters (module docs)
        let own = origin_parameters(&j.name, scaled, [o.rpy[0], o.rpy[1], o.rpy[2]]);
        let kind = match j.joint_type {
            urdf_rs::JointType::Fixed => {
                pending *= origin;
                open.then(&origin);
                open.0.extend(own.into_iter().map(|(n, t, v, d)| (n, t, v, d, Iso3::identity())));
                continue;
            }
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => JointKind::Revolute,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            ref other => {
                return Err(urdf_error(
                    path,
                    format!(
                        "{}joint `{}` is of type {other:?}; kinrel takes revolute, continuous, prismatic and fixed joints",
                        lines.at(&j.name),
                        j.name
                    ),
                ));
            }
        };
        if j.mimic.is_some() {
            coupled.push((joints.len(), j));
        }
        let axis = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
        let norm = axis.norm();
        if !norm.is_finite() || norm < 1e-12 {
            return Err(urdf_error(
                path,
                format!("{}joint `{}` has a zero or non-finite axis", lines.at(&j.name), j.name),
            ));
        }
        let align = align_z(&(axis / norm));
        let limits = if j.joint_type == urdf_rs::JointType::Continuous {
            None
        } else {
            let (lo, hi) = (j.limit.lower, j.limit.upper);
            if lo.is_nan() || hi.is_nan() || lo > hi {
                return Err(urdf_error(
                    path,
                    format!("{}joint `{}` has limits [{lo}, {hi}]: write lower ≤ upper", lines.at(&j.name), j.name),
                ));
            }
            if lo == hi {
                return Err(urdf_error(
                    path,
                    format!(
                        "{}joint `{}` is {:?} but its limits are [{lo}, {hi}] (no <limit lower=… upper=…> given?): \
                         give its limits, or make it `continuous` or `fixed`",
                        lines.at(&j.name),
                        j.name,
                        j.joint_type
                    ),
                ));
            }
            let s = if kind == JointKind::Prismatic { scale } else { 1.0 };
            // URDF 1.2: an omitted lower/upper is no limit on that side (read as ∓∞). kinrel's
            // limits are two-sided: a joint open on either side is taken as unlimited.
            if lo.is_infinite() || hi.is_infinite() { None } else { Some((lo * s, hi * s)) }
        };
        let aligned = Iso3::from_parts(Translation3::identity(), align);
        open.then(&(origin * aligned));
        open.0.extend(own.into_iter().map(|(n, t, v, d)| (n, t, v, d, aligned)));
        open.close(Site::BeforeMotion(joints.len()), &mut params);
        joints.push(Joint { name: j.name.clone(), kind, fixed: pending * origin * aligned, limits });
        pending = Iso3::from_parts(Translation3::identity(), align.inverse());
    }
    open.close(Site::Tool, &mut params);
    if joints.is_empty() {
        return Err(urdf_error(path, format!("no movable joint between `{base_link}` and `{tip_link}`")));
    }
    if joints.len() > super::chain::MAX_JOINTS {
        return Err(urdf_error(
            path,
            format!(
                "{} movable joints between `{base_link}` and `{tip_link}`, more than the {} kinrel analyses: pick \
                 a base and a tip closer together",
                joints.len(),
                super::chain::MAX_JOINTS
            ),
        ));
    }
    let mut chain = Chain {
        name: robot.name.clone(),
        units,
        base: Iso3::identity(),
        joints,
        tool: pending,
        link_parameters: params,
        mimics: Vec::new(),
    };
    chain.mimics = mimics(robot, path, &chain, &path_joints, &coupled, scale, lines)?;
    Ok(chain)
}

/// The couplings of the joints on the path that carry a `<mimic joint= multiplier= offset=>`
/// (`q = multiplier · q_master + offset` in the URDF's metres and radians; multiplier 1 and
/// offset 0 when not given), in internal units, each resolved to an independent master: a mimic
/// of a mimic follows the last one's master, multipliers multiplied and offsets carried through.
///
/// # Errors
/// A master the file does not have, that is not a movable joint on the base→tip path, the joint
/// itself or a cycle of mimics; a non-finite or zero multiplier, a non-finite offset; a master
/// no value of which keeps it and its mimics within their limits. Each names the joint and its
/// line.
fn mimics(
    robot: &urdf_rs::Robot,
    path: &Path,
    chain: &Chain,
    on_path: &[&urdf_rs::Joint],
    coupled: &[(usize, &urdf_rs::Joint)],
    scale: f64,
    lines: &Lines,
) -> Result<Vec<super::chain::Mimic>> {
    use super::chain::Mimic;
    let n = chain.joints.len();
    let index: HashMap<&str, usize> = chain.joints.iter().enumerate().map(|(k, j)| (j.name.as_str(), k)).collect();
    let unit = |k: usize| if chain.joints[k].kind == JointKind::Prismatic { scale } else { 1.0 };
    let mut direct: Vec<Option<Mimic>> = vec![None; n];
    for &(k, j) in coupled {
        let Some(m) = &j.mimic else { continue };
        let at = lines.at(&j.name);
        let (multiplier, offset) = (m.multiplier.unwrap_or(1.0), m.offset.unwrap_or(0.0));
        if !multiplier.is_finite() || !offset.is_finite() {
            return Err(urdf_error(
                path,
                format!(
                    "{at}joint `{}` mimics joint `{}` with multiplier {multiplier} and offset {offset}: both must be \
                     finite numbers (q = multiplier · q_master + offset)",
                    j.name, m.joint
                ),
            ));
        }
        if multiplier == 0.0 {
            return Err(urdf_error(
                path,
                format!(
                    "{at}joint `{}` mimics joint `{}` with multiplier 0: it never moves; make it `fixed` at its offset \
                     {offset}",
                    j.name, m.joint
                ),
            ));
        }
        if m.joint == j.name {
            return Err(urdf_error(
                path,
                format!("{at}joint `{}` mimics itself: name the joint it follows in <mimic joint=\"…\">", j.name),
            ));
        }
        let Some(&master) = index.get(m.joint.as_str()) else {
            let why = if on_path.iter().any(|p| p.name == m.joint) {
                "a fixed joint, which has no value to follow".to_owned()
            } else if robot.joints.iter().any(|p| p.name == m.joint) {
                format!(
                    "not on the path from the base to the tip link{}: kinrel models only that path, so nothing \
                     would drive it; pick a base and tip whose path holds both joints, or remove the <mimic>",
                    lines.joint(&m.joint)
                )
            } else {
                "not a joint of the file".to_owned()
            };
            return Err(urdf_error(path, format!("{at}joint `{}` mimics joint `{}`, which is {why}", j.name, m.joint)));
        };
        let (mu, mm) = (unit(k), unit(master));
        direct[k] = Some(Mimic { joint: k, master, multiplier: multiplier * mu / mm, offset: offset * mu });
    }
    let mut out = Vec::new();
    for k in 0..n {
        let Some(mut m) = direct[k] else { continue };
        let mut steps = 0;
        while let Some(up) = direct[m.master] {
            steps += 1;
            if steps > n {
                let name = &chain.joints[k].name;
                return Err(urdf_error(
                    path,
                    format!(
                        "{}joint `{name}` is on a cycle of <mimic> joints (each follows the next): one joint of the \
                         cycle must be independent",
                        lines.at(name)
                    ),
                ));
            }
            // q = a·(b·q_up + c) + d
            m = Mimic {
                joint: k,
                master: up.master,
                multiplier: m.multiplier * up.multiplier,
                offset: m.multiplier * up.offset + m.offset,
            };
        }
        if !m.multiplier.is_finite() || !m.offset.is_finite() || m.multiplier == 0.0 {
            let name = &chain.joints[k].name;
            return Err(urdf_error(
                path,
                format!(
                    "{}joint `{name}` follows joint `{}` through a chain of <mimic> whose combined multiplier {} or \
                     offset {} is not a finite non-zero number",
                    lines.at(name),
                    chain.joints[m.master].name,
                    m.multiplier,
                    m.offset
                ),
            ));
        }
        out.push(m);
    }
    let coupled_chain = Chain { mimics: out, ..chain.clone() };
    for k in coupled_chain.independent_joints() {
        if let Some((lo, hi)) = coupled_chain.independent_limits(k)
            && lo > hi
        {
            let name = &chain.joints[k].name;
            let followers: Vec<&str> = coupled_chain
                .mimics
                .iter()
                .filter(|m| m.master == k)
                .map(|m| chain.joints[m.joint].name.as_str())
                .collect();
            return Err(urdf_error(
                path,
                format!(
                    "{}no value of joint `{name}` keeps it and the joints that mimic it {followers:?} within their \
                     limits: check the limits, multipliers and offsets",
                    lines.at(name)
                ),
            ));
        }
    }
    Ok(coupled_chain.mimics)
}
