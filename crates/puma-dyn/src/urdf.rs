//! URDF → [`Model`] conversion (kept at the edge: the rest of the crate never sees `urdf_rs`).

use std::collections::HashMap;

use nalgebra::{Matrix3, Vector3};

use crate::error::{Error, Result};
use crate::model::{
    check_body, check_finite, Actuator, JointKind, JointLimits, JointSpec, Model, ModelBuilder,
};
use crate::spatial::{Inertia, Se3};

/// The name of the document's root element, skipping the XML declaration, comments and
/// doctype.
fn root_element(text: &str) -> Option<&str> {
    let mut rest = text;
    loop {
        let start = rest.find('<')?;
        rest = &rest[start..];
        if let Some(after) = rest.strip_prefix("<!--") {
            rest = &after[after.find("-->")? + 3..];
        } else if rest.starts_with("<?") || rest.starts_with("<!") {
            rest = &rest[rest.find('>')? + 1..];
        } else {
            let name = &rest[1..];
            let end = name
                .find(|c: char| c.is_whitespace() || c == '>' || c == '/')
                .unwrap_or(name.len());
            return Some(&name[..end]);
        }
    }
}

fn parse(text: &str) -> Result<urdf_rs::Robot> {
    match root_element(text) {
        Some("robot") => {}
        Some(other) => {
            return Err(Error::Parse {
                reason: format!("root element is <{other}>, expected <robot>"),
            })
        }
        None => {
            return Err(Error::Parse {
                reason: "no XML element found".to_string(),
            })
        }
    }
    let text = crate::xml::prepare(text)?;
    // The XML stack below urdf-rs is not ours; keep a panic inside it from escaping.
    let parsed = std::panic::catch_unwind(|| urdf_rs::read_from_string(&text));
    match parsed {
        Ok(Ok(robot)) => Ok(robot),
        Ok(Err(e)) => Err(Error::Parse {
            reason: e.to_string(),
        }),
        Err(_) => Err(Error::Parse {
            reason: "the URDF parser failed on this input".to_string(),
        }),
    }
}

/// The largest URDF file read (bytes): far above any real robot's (the PUMA 560's is 6 KiB).
pub const MAX_URDF_BYTES: u64 = 64 << 20;

/// The text of the URDF file at `path`: a regular file (a FIFO, a device or a directory is an
/// error, never opened: a FIFO would block and `/dev/zero` never ends) of at most
/// [`MAX_URDF_BYTES`].
pub fn read_urdf_text(path: impl AsRef<std::path::Path>) -> Result<String> {
    use std::io::Read as _;
    let path = path.as_ref();
    let io = |reason: String| Error::Io {
        path: path.display().to_string(),
        reason,
    };
    let meta = std::fs::metadata(path).map_err(|e| io(e.to_string()))?;
    if !meta.is_file() {
        return Err(io("not a regular file".into()));
    }
    if meta.len() > MAX_URDF_BYTES {
        return Err(io(format!(
            "{} bytes; the limit is {MAX_URDF_BYTES}",
            meta.len()
        )));
    }
    let file = std::fs::File::open(path).map_err(|e| io(e.to_string()))?;
    let mut text = String::new();
    // `take`: a file that grows after the check is still read only up to the limit.
    file.take(MAX_URDF_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(|e| io(e.to_string()))?;
    if text.len() as u64 > MAX_URDF_BYTES {
        return Err(io(format!("more than {MAX_URDF_BYTES} bytes")));
    }
    Ok(text)
}

/// Loads a model from a URDF file (see [`read_urdf_text`] and [`model_from_urdf_str`]).
pub fn model_from_urdf_file(path: impl AsRef<std::path::Path>) -> Result<Model> {
    model_from_urdf_str(&read_urdf_text(path)?)
}

fn pose(what: impl Fn() -> String, p: &urdf_rs::Pose) -> Result<Se3> {
    check_finite(&what, &p.xyz.0)?;
    check_finite(&what, &p.rpy.0)?;
    Ok(Se3::from_xyz_rpy(p.xyz.0, p.rpy.0))
}

fn link_inertia(link: &urdf_rs::Link) -> Result<Inertia> {
    let inertial = &link.inertial;
    let name = &link.name;
    let frame = pose(
        || format!("link {name:?} inertial origin"),
        &inertial.origin,
    )?;
    let mass = inertial.mass.value;
    let i = &inertial.inertia;
    let ic = Matrix3::new(
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    );
    check_body(name, mass, &ic)?;
    Ok(Inertia::from_com(mass, Vector3::zeros(), ic).transformed(&frame))
}

/// How indefinite (kg m², the most negative principal moment) the inertia of a link welded to
/// the fixed base may be: such a link never moves, so its inertia is never used.
pub const WELDED_INERTIA_TOLERANCE: f64 = 1e-6;

/// Builds a [`Model`] from URDF text.
///
/// - Revolute, continuous and prismatic joints become model joints (continuous: no position
///   limit); fixed joints are merged, their child link's inertia added to the parent body.
/// - Planar, floating and spherical joints are rejected ([`Error::UnsupportedJoint`]).
/// - `<limit>` gives position, velocity and effort limits; `<dynamics damping friction>` gives
///   viscous and (symmetric) Coulomb friction as the joint's [`Actuator`] terms.
/// - `<mimic>` is ignored: a mimic joint is an independent joint (as in Pinocchio by default).
/// - `<visual>`, `<collision>`, `<material>`, `<gazebo>` and `<transmission>` are never read
///   (an oddity there, a texture without a file name or a missing mesh, refuses nothing);
///   elements nested deeper than 256 levels are an error, not a stack overflow.
/// - A link welded to the fixed base never moves: an inertia indefinite by at most
///   [`WELDED_INERTIA_TOLERANCE`] is accepted there; on a moving body it is an error.
/// - One frame per link, named after it. Joints are numbered depth-first from the root link,
///   children in document order.
pub fn model_from_urdf_str(text: &str) -> Result<Model> {
    let robot = parse(text)?;
    if robot.links.is_empty() {
        return Err(Error::NoLinks);
    }
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    for (k, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), k).is_some() {
            return Err(Error::DuplicateLink {
                name: l.name.clone(),
            });
        }
    }
    let mut joint_names: HashMap<&str, ()> = HashMap::new();
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (k, j) in robot.joints.iter().enumerate() {
        if joint_names.insert(j.name.as_str(), ()).is_some() {
            return Err(Error::DuplicateJoint {
                name: j.name.clone(),
            });
        }
        let find = |role: &'static str, name: &str| {
            link_index
                .get(name)
                .copied()
                .ok_or_else(|| Error::UnknownLink {
                    joint: j.name.clone(),
                    role,
                    link: name.to_string(),
                })
        };
        let p = find("parent", &j.parent.link)?;
        let c = find("child", &j.child.link)?;
        if let Some(prev) = parent_joint[c] {
            return Err(Error::MultipleParents {
                link: j.child.link.clone(),
                first: robot.joints[prev].name.clone(),
                second: j.name.clone(),
            });
        }
        parent_joint[c] = Some(k);
        children[p].push(k);
        match j.joint_type {
            urdf_rs::JointType::Revolute
            | urdf_rs::JointType::Continuous
            | urdf_rs::JointType::Prismatic
            | urdf_rs::JointType::Fixed => {}
            ref other => {
                return Err(Error::UnsupportedJoint {
                    joint: j.name.clone(),
                    kind: format!("{other:?}").to_lowercase(),
                });
            }
        }
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&k| parent_joint[k].is_none())
        .collect();
    let root = match roots.as_slice() {
        [] => return Err(Error::NoRoot),
        [r] => *r,
        _ => {
            return Err(Error::MultipleRoots {
                roots: roots.iter().map(|&k| robot.links[k].name.clone()).collect(),
            })
        }
    };

    let mut builder = ModelBuilder::new(robot.name.clone());
    let mut visited = vec![false; robot.links.len()];
    let mut stack: Vec<(usize, Incoming)> = vec![(
        root,
        Incoming::Fixed {
            carrier: None,
            offset: Se3::identity(),
        },
    )];
    while let Some((link, incoming)) = stack.pop() {
        visited[link] = true;
        let l = &robot.links[link];
        let (carrier, offset) = match incoming {
            Incoming::Fixed { carrier, offset } => {
                match carrier {
                    Some(j) => builder.add_inertia(j, link_inertia(l)?.transformed(&offset))?,
                    // Welded to the fixed base: it never moves and its inertia is never used,
                    // so a slightly indefinite one (rounding in a CAD export) is accepted.
                    None => match link_inertia(l) {
                        Err(Error::BadInertia { eigenvalue, .. })
                            if eigenvalue >= -WELDED_INERTIA_TOLERANCE => {}
                        r => {
                            r?;
                        }
                    },
                }
                (carrier, offset)
            }
            Incoming::Moving {
                joint,
                parent,
                placement,
            } => {
                let body = link_inertia(l)?;
                let spec = moving_joint(
                    &robot.joints[joint],
                    parent,
                    placement,
                    body,
                    l.name.clone(),
                )?;
                (Some(builder.add_joint(spec)?), Se3::identity())
            }
        };
        builder.add_frame(l.name.clone(), carrier, offset)?;
        for &k in children[link].iter().rev() {
            let j = &robot.joints[k];
            let jname = &j.name;
            let placement = offset.compose(&pose(|| format!("joint {jname:?} origin"), &j.origin)?);
            let child = link_index[j.child.link.as_str()];
            let next = match j.joint_type {
                urdf_rs::JointType::Fixed => Incoming::Fixed {
                    carrier,
                    offset: placement,
                },
                _ => Incoming::Moving {
                    joint: k,
                    parent: carrier,
                    placement,
                },
            };
            stack.push((child, next));
        }
    }
    if let Some(k) = visited.iter().position(|v| !v) {
        return Err(Error::Cycle {
            link: robot.links[k].name.clone(),
        });
    }
    Ok(builder.build())
}

enum Incoming {
    Fixed {
        carrier: Option<usize>,
        offset: Se3,
    },
    Moving {
        joint: usize,
        parent: Option<usize>,
        placement: Se3,
    },
}

fn moving_joint(
    j: &urdf_rs::Joint,
    parent: Option<usize>,
    placement: Se3,
    inertia: Inertia,
    body_name: String,
) -> Result<JointSpec> {
    let name = &j.name;
    let axis = Vector3::from(j.axis.xyz.0);
    check_finite(|| format!("joint {name:?} axis"), axis.as_slice())?;
    let kind = match j.joint_type {
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        _ => JointKind::Revolute,
    };
    let lim = &j.limit;
    for (field, v) in [
        ("lower", lim.lower),
        ("upper", lim.upper),
        ("velocity", lim.velocity),
        ("effort", lim.effort),
    ] {
        if v.is_nan() {
            return Err(Error::NonFinite {
                what: format!("joint {name:?} limit {field}"),
                value: v,
            });
        }
    }
    let mut limits = JointLimits::default();
    if j.joint_type != urdf_rs::JointType::Continuous {
        limits.lower = lim.lower;
        limits.upper = lim.upper;
    }
    // urdf-rs reads a missing <limit> as zeros: zero velocity and effort together mean "none".
    if !(lim.velocity == 0.0 && lim.effort == 0.0) {
        limits.velocity = lim.velocity;
        limits.effort = lim.effort;
    }
    let actuator = match &j.dynamics {
        Some(d) => {
            check_finite(
                || format!("joint {name:?} dynamics"),
                &[d.damping, d.friction],
            )?;
            if d.friction < 0.0 {
                return Err(Error::BadActuator {
                    joint: name.clone(),
                    field: "friction",
                    value: d.friction,
                });
            }
            Actuator {
                armature: 0.0,
                viscous: d.damping,
                coulomb_positive: d.friction,
                coulomb_negative: -d.friction,
            }
        }
        None => Actuator::default(),
    };
    Ok(JointSpec {
        name: name.clone(),
        parent,
        placement,
        kind,
        axis,
        inertia,
        body_name,
        limits,
        actuator,
    })
}
