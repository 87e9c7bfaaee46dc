//! Reading, checking and simplifying a URDF robot before rapier3d-urdf turns it into bodies.
//!
//! The checks turn what would otherwise be a panic or a silently massless body into an error
//! that names the link or joint. The simplification merges every link hanging on a fixed joint
//! into its parent ("lumping", as URDF-to-SDF converters do): a rigid assembly becomes one rigid
//! body with the summed mass and inertia instead of several bodies held together by stiff
//! joints, which is both more accurate and much cheaper to simulate.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use rapier3d::glamx::{DMat3, DQuat, DVec3, EulerRot};
use rapier3d_urdf::urdf_rs::{self, Geometry, Inertial, JointType, Robot};

use crate::error::SimError;

/// A URDF robot with its fixed joints merged, and for every link the name of the original link
/// each of its collision elements came from (in the order of `link.collision`).
#[derive(Debug, Clone)]
pub(crate) struct LumpedRobot {
    /// The robot after merging; only movable joints remain.
    pub robot: Robot,
    /// Per link (same order as `robot.links`), the source link of each collision element.
    pub collision_sources: Vec<Vec<String>>,
}

/// Reads and parses a URDF file.
pub(crate) fn read(path: &Path) -> Result<Robot, SimError> {
    let text = std::fs::read_to_string(path).map_err(|source| SimError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(&text, path)
}

/// Parses URDF text; `path` names it in errors.
pub(crate) fn parse(text: &str, path: &Path) -> Result<Robot, SimError> {
    urdf_rs::read_from_string(text).map_err(|source| SimError::UrdfParse {
        path: path.to_path_buf(),
        source,
    })
}

fn invalid(path: &Path, reason: String) -> SimError {
    SimError::UrdfInvalid {
        path: path.to_path_buf(),
        reason,
    }
}

/// Checks that a robot is a tree of links with mass, joined by joints naming existing links, with
/// collision shapes rapier can build; returns the root link's name.
pub(crate) fn validate(robot: &Robot, path: &Path) -> Result<String, SimError> {
    if robot.links.is_empty() {
        return Err(invalid(path, "the robot has no <link>".into()));
    }
    let mut names = BTreeSet::new();
    for link in &robot.links {
        if !names.insert(link.name.as_str()) {
            return Err(invalid(
                path,
                format!("link `{}` is defined twice", link.name),
            ));
        }
        let m = link.inertial.mass.value;
        if !(m.is_finite() && m > 0.0) {
            return Err(invalid(
                path,
                format!(
                    "link `{}` has no <inertial> with a positive mass (found {m} kg); rapier \
                     takes a body's mass only from <inertial>",
                    link.name
                ),
            ));
        }
        let i = &link.inertial.inertia;
        let diag = [i.ixx, i.iyy, i.izz];
        let all = [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz];
        if all.iter().any(|v| !v.is_finite()) || diag.iter().any(|&v| v <= 0.0) {
            return Err(invalid(
                path,
                format!(
                    "link `{}` has an inertia tensor without positive diagonal \
                     (ixx {}, iyy {}, izz {})",
                    link.name, i.ixx, i.iyy, i.izz
                ),
            ));
        }
        for (k, c) in link.collision.iter().enumerate() {
            let what = c.name.as_deref().map_or_else(
                || format!("collision element {}", k + 1),
                |n| format!("collision `{n}`"),
            );
            match &c.geometry {
                Geometry::Mesh { filename, .. } => {
                    return Err(invalid(
                        path,
                        format!(
                            "link `{}` {what} uses the mesh `{filename}`; only box, cylinder, \
                             capsule and sphere collision shapes are supported",
                            link.name
                        ),
                    ));
                }
                Geometry::Box { size } if size.0.iter().any(|&s| !(s.is_finite() && s > 0.0)) => {
                    return Err(invalid(
                        path,
                        format!("link `{}` {what} is a box of size {:?}", link.name, size.0),
                    ));
                }
                Geometry::Cylinder { radius, length } | Geometry::Capsule { radius, length }
                    if !(radius.is_finite() && *radius > 0.0 && length.is_finite()) =>
                {
                    return Err(invalid(
                        path,
                        format!(
                            "link `{}` {what} has radius {radius} and length {length}",
                            link.name
                        ),
                    ));
                }
                Geometry::Sphere { radius } if !(radius.is_finite() && *radius > 0.0) => {
                    return Err(invalid(
                        path,
                        format!("link `{}` {what} is a sphere of radius {radius}", link.name),
                    ));
                }
                _ => {}
            }
        }
    }
    let link_list = || {
        robot
            .links
            .iter()
            .map(|l| format!("`{}`", l.name))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut joint_names = BTreeSet::new();
    let mut parent_of: BTreeMap<&str, &str> = BTreeMap::new();
    for joint in &robot.joints {
        if !joint_names.insert(joint.name.as_str()) {
            return Err(invalid(
                path,
                format!("joint `{}` is defined twice", joint.name),
            ));
        }
        for (role, link) in [("parent", &joint.parent.link), ("child", &joint.child.link)] {
            if !names.contains(link.as_str()) {
                return Err(invalid(
                    path,
                    format!(
                        "joint `{}` names the {role} link `{link}`, which is not defined (links: {})",
                        joint.name,
                        link_list()
                    ),
                ));
            }
        }
        if parent_of
            .insert(joint.child.link.as_str(), joint.parent.link.as_str())
            .is_some()
        {
            return Err(invalid(
                path,
                format!(
                    "link `{}` is the child of more than one joint; a URDF robot is a tree",
                    joint.child.link
                ),
            ));
        }
        let pose_ok = joint
            .origin
            .xyz
            .0
            .iter()
            .chain(joint.origin.rpy.0.iter())
            .chain(joint.axis.xyz.0.iter())
            .all(|v| v.is_finite());
        if !pose_ok {
            return Err(invalid(
                path,
                format!("joint `{}` has a non-finite origin or axis", joint.name),
            ));
        }
    }
    let roots: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|n| !parent_of.contains_key(n))
        .collect();
    if roots.len() != 1 {
        return Err(invalid(
            path,
            format!(
                "expected one root link (a link that is no joint's child), found {}: {}",
                roots.len(),
                roots.join(", ")
            ),
        ));
    }
    // Walking up from every link must reach the root, or the joints form a cycle.
    for link in &robot.links {
        let mut at = link.name.as_str();
        for _ in 0..=robot.links.len() {
            match parent_of.get(at) {
                Some(p) => at = p,
                None => break,
            }
        }
        if at != roots[0] {
            return Err(invalid(
                path,
                format!("the joints above link `{}` form a cycle", link.name),
            ));
        }
    }
    Ok(roots[0].to_string())
}

/// A rigid transform in f64: rotation then translation.
#[derive(Debug, Clone, Copy)]
struct Xf {
    rot: DQuat,
    pos: DVec3,
}

impl Xf {
    fn from_urdf(p: &urdf_rs::Pose) -> Self {
        Xf {
            rot: DQuat::from_euler(EulerRot::ZYX, p.rpy.0[2], p.rpy.0[1], p.rpy.0[0]),
            pos: DVec3::from_array(p.xyz.0),
        }
    }

    fn to_urdf(self) -> urdf_rs::Pose {
        let (yaw, pitch, roll) = self.rot.to_euler(EulerRot::ZYX);
        urdf_rs::Pose {
            xyz: urdf_rs::Vec3(self.pos.to_array()),
            rpy: urdf_rs::Vec3([roll, pitch, yaw]),
        }
    }

    /// `self * other`: `other` expressed in the frame `self` is expressed in.
    fn then(self, other: Xf) -> Xf {
        Xf {
            rot: (self.rot * other.rot).normalize(),
            pos: self.pos + self.rot * other.pos,
        }
    }
}

/// An inertial in the link frame: mass, centre of mass and inertia tensor about it.
fn inertial_parts(inertial: &Inertial, link_to_parent: Xf) -> (f64, DVec3, DMat3) {
    let frame = link_to_parent.then(Xf::from_urdf(&inertial.origin));
    let i = &inertial.inertia;
    let local = DMat3::from_cols_array(&[
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    ]);
    let r = DMat3::from_quat(frame.rot);
    (inertial.mass.value, frame.pos, r * local * r.transpose())
}

/// The sum of two inertials given as (mass, centre, tensor about the centre), by the parallel
/// axis theorem.
fn combine(a: (f64, DVec3, DMat3), b: (f64, DVec3, DMat3)) -> (f64, DVec3, DMat3) {
    let m = a.0 + b.0;
    let c = (a.1 * a.0 + b.1 * b.0) / m;
    let shift = |mass: f64, d: DVec3| {
        (DMat3::IDENTITY * d.length_squared() - DMat3::from_cols(d * d.x, d * d.y, d * d.z)) * mass
    };
    let i = a.2 + shift(a.0, a.1 - c) + b.2 + shift(b.0, b.1 - c);
    (m, c, i)
}

fn to_inertial((m, c, i): (f64, DVec3, DMat3)) -> Inertial {
    let a = i.to_cols_array();
    Inertial {
        origin: urdf_rs::Pose {
            xyz: urdf_rs::Vec3(c.to_array()),
            rpy: urdf_rs::Vec3([0.0; 3]),
        },
        mass: urdf_rs::Mass { value: m },
        inertia: urdf_rs::Inertia {
            ixx: a[0],
            ixy: a[3],
            ixz: a[6],
            iyy: a[4],
            iyz: a[7],
            izz: a[8],
        },
    }
}

/// Merges every link on a fixed joint into its parent: its collision and visual elements move
/// into the parent's frame, its inertial is added to the parent's, and the joints below it are
/// re-attached to the parent. The robot must have passed [`validate`].
pub(crate) fn lump_fixed_joints(robot: &Robot) -> LumpedRobot {
    let mut robot = robot.clone();
    let mut sources: BTreeMap<String, Vec<String>> = robot
        .links
        .iter()
        .map(|l| (l.name.clone(), vec![l.name.clone(); l.collision.len()]))
        .collect();
    while let Some(ji) = robot
        .joints
        .iter()
        .position(|j| j.joint_type == JointType::Fixed)
    {
        let joint = robot.joints.remove(ji);
        let to_parent = Xf::from_urdf(&joint.origin);
        let Some(ci) = robot.links.iter().position(|l| l.name == joint.child.link) else {
            continue;
        };
        let child = robot.links.remove(ci);
        let Some(parent) = robot.links.iter_mut().find(|l| l.name == joint.parent.link) else {
            continue;
        };
        let merged = combine(
            inertial_parts(&parent.inertial, Xf::from_urdf(&urdf_rs::Pose::default())),
            inertial_parts(&child.inertial, to_parent),
        );
        parent.inertial = to_inertial(merged);
        for mut c in child.collision {
            c.origin = to_parent.then(Xf::from_urdf(&c.origin)).to_urdf();
            parent.collision.push(c);
        }
        for mut v in child.visual {
            v.origin = to_parent.then(Xf::from_urdf(&v.origin)).to_urdf();
            parent.visual.push(v);
        }
        let child_sources = sources.remove(&child.name).unwrap_or_default();
        sources
            .entry(parent.name.clone())
            .or_default()
            .extend(child_sources);
        for j in robot.joints.iter_mut() {
            if j.parent.link == child.name {
                j.parent.link = parent.name.clone();
                j.origin = to_parent.then(Xf::from_urdf(&j.origin)).to_urdf();
            }
        }
    }
    let collision_sources = robot
        .links
        .iter()
        .map(|l| sources.get(&l.name).cloned().unwrap_or_default())
        .collect();
    LumpedRobot {
        robot,
        collision_sources,
    }
}

/// One collision element of a lumped robot with its extent in the base link's frame.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PartExtent {
    /// The link of the lumped robot the element belongs to.
    pub link: String,
    /// The element's index in that link's `collision` list.
    pub index: usize,
    /// `<source link>` or `<source link>/<collision name>`.
    pub name: String,
    /// The low corner of the element's axis-aligned box in the base frame, metres.
    pub min_m: [f64; 3],
    /// The high corner, metres.
    pub max_m: [f64; 3],
}

/// The axis-aligned box, in the frame `frame` is expressed in, of a collision geometry placed
/// at `frame`; `None` for a mesh (refused by [`validate`]).
fn geometry_extent(geometry: &Geometry, frame: Xf) -> Option<([f64; 3], [f64; 3])> {
    let c = frame.pos;
    let reach: DVec3 = match geometry {
        Geometry::Box { size } => {
            let h = DVec3::from_array(size.0) * 0.5;
            let r = DMat3::from_quat(frame.rot);
            DVec3::new(
                r.row(0).abs().dot(h),
                r.row(1).abs().dot(h),
                r.row(2).abs().dot(h),
            )
        }
        Geometry::Cylinder { radius, length } | Geometry::Capsule { radius, length } => {
            // The axis is the shape's local z. Along a world axis, the flat ends of a cylinder
            // reach r * sqrt(1 - a^2) beyond the axis segment, a capsule's caps reach r.
            let a = frame.rot * DVec3::Z;
            let half = 0.5 * length;
            let capsule = matches!(geometry, Geometry::Capsule { .. });
            let side = |ai: f64| {
                if capsule {
                    *radius
                } else {
                    radius * (1.0 - ai * ai).max(0.0).sqrt()
                }
            };
            DVec3::new(
                a.x.abs() * half + side(a.x),
                a.y.abs() * half + side(a.y),
                a.z.abs() * half + side(a.z),
            )
        }
        Geometry::Sphere { radius } => DVec3::splat(*radius),
        Geometry::Mesh { .. } => return None,
    };
    Some(((c - reach).to_array(), (c + reach).to_array()))
}

/// Every collision element of a lumped robot whose links hang on `base` directly (the base and
/// the drive wheels), with its box in the base frame at the joints' zero positions.
pub(crate) fn part_extents(lumped: &LumpedRobot, base: &str) -> Vec<PartExtent> {
    let mut out = Vec::new();
    for (li, link) in lumped.robot.links.iter().enumerate() {
        let to_base = if link.name == base {
            Xf::from_urdf(&urdf_rs::Pose::default())
        } else {
            match lumped
                .robot
                .joints
                .iter()
                .find(|j| j.child.link == link.name && j.parent.link == base)
            {
                Some(j) => Xf::from_urdf(&j.origin),
                None => continue,
            }
        };
        for (k, c) in link.collision.iter().enumerate() {
            let Some((min_m, max_m)) =
                geometry_extent(&c.geometry, to_base.then(Xf::from_urdf(&c.origin)))
            else {
                continue;
            };
            let source = lumped.collision_sources[li]
                .get(k)
                .cloned()
                .unwrap_or_else(|| link.name.clone());
            let name = match &c.name {
                Some(n) if !n.is_empty() => format!("{source}/{n}"),
                _ => source,
            };
            out.push(PartExtent {
                link: link.name.clone(),
                index: k,
                name,
                min_m,
                max_m,
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> Robot {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/wheelchair.urdf");
        read(&path).unwrap()
    }

    #[test]
    fn the_bundled_chair_is_valid_and_weighs_200_kg() {
        let robot = model();
        let root = validate(&robot, Path::new("wheelchair.urdf")).unwrap();
        assert_eq!(root, "base_link");
        let total: f64 = robot.links.iter().map(|l| l.inertial.mass.value).sum();
        assert!((total - 200.0).abs() < 1e-9, "{total}");
        let chair: f64 = robot
            .links
            .iter()
            .filter(|l| l.name != "occupant")
            .map(|l| l.inertial.mass.value)
            .sum();
        assert!((chair - 120.0).abs() < 1e-9, "{chair}");
    }

    #[test]
    fn lumping_keeps_mass_and_centre_of_mass() {
        let robot = model();
        let lumped = lump_fixed_joints(&robot);
        let names: Vec<&str> = lumped.robot.links.iter().map(|l| l.name.as_str()).collect();
        assert_eq!(names, ["base_link", "left_wheel", "right_wheel"]);
        assert_eq!(lumped.robot.joints.len(), 2);
        let base = &lumped.robot.links[0];
        // 100 + 4 x 2 + 80 kg.
        assert!((base.inertial.mass.value - 188.0).abs() < 1e-9);
        let cx = (100.0 * 0.10 + 2.0 * (0.42 + 0.42 - 0.43 - 0.43) + 80.0 * 0.05) / 188.0;
        let cz = (100.0 * 0.30 + 2.0 * (0.075 * 2.0 + 0.06 * 2.0) + 80.0 * 0.80) / 188.0;
        assert!((base.inertial.origin.xyz.0[0] - cx).abs() < 1e-9);
        assert!((base.inertial.origin.xyz.0[2] - cz).abs() < 1e-9);
        // The tensor is symmetric and larger than the chassis's own.
        let i = &base.inertial.inertia;
        assert!(i.izz > 7.42 + 3.02 && i.ixx > 3.77 + 5.62);
        assert_eq!(lumped.collision_sources[0].len(), base.collision.len());
        assert!(lumped.collision_sources[0].iter().any(|s| s == "occupant"));
        // The occupant's torso sits on the seat: its box centre is 0.53 + 0.375 m up.
        let k = lumped.collision_sources[0]
            .iter()
            .position(|s| s == "occupant")
            .unwrap();
        assert!((base.collision[k].origin.xyz.0[2] - 0.905).abs() < 1e-9);
    }

    #[test]
    fn parallel_axis_theorem_for_two_points() {
        let z = DMat3::ZERO;
        let (m, c, i) = combine(
            (1.0, DVec3::new(-1.0, 0.0, 0.0), z),
            (1.0, DVec3::new(1.0, 0.0, 0.0), z),
        );
        assert_eq!(m, 2.0);
        assert!(c.length() < 1e-12);
        // Two unit masses 1 m from the centre on x: Iyy = Izz = 2, Ixx = 0.
        assert!((i.x_axis.x).abs() < 1e-12);
        assert!((i.y_axis.y - 2.0).abs() < 1e-12 && (i.z_axis.z - 2.0).abs() < 1e-12);
    }

    #[test]
    fn a_joint_naming_a_missing_link_is_an_error() {
        let text = r#"<robot name="r">
            <link name="a"><inertial><mass value="1"/>
              <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
            <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>
        </robot>"#;
        let robot = parse(text, Path::new("bad.urdf")).unwrap();
        let err = validate(&robot, Path::new("bad.urdf"))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("bad.urdf") && err.contains("`b`") && err.contains("`j`"),
            "{err}"
        );
    }

    #[test]
    fn a_link_without_inertial_is_an_error() {
        let text = r#"<robot name="r"><link name="a"/></robot>"#;
        let robot = parse(text, Path::new("m.urdf")).unwrap();
        let err = validate(&robot, Path::new("m.urdf"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("`a`") && err.contains("inertial"), "{err}");
    }

    #[test]
    fn malformed_xml_is_an_error() {
        let err = parse("<robot name=\"r\"><link name=", Path::new("x.urdf"))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("x.urdf") && err.contains("not a valid URDF"),
            "{err}"
        );
    }
}
