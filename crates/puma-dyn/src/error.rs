//! The one error type of this crate.

/// Everything that can go wrong building a [`crate::Model`] or calling an algorithm.
///
/// Each variant carries the offending link, joint, field and value so that the message alone
/// says what to fix.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The URDF file could not be read.
    #[error("cannot read URDF file {path:?}: {reason}")]
    Io {
        /// The path given.
        path: String,
        /// What the operating system said.
        reason: String,
    },
    /// The text is not well-formed XML or not a URDF document the parser accepts.
    #[error("URDF parse error: {reason}")]
    Parse {
        /// What the parser said.
        reason: String,
    },
    /// The document has no links at all.
    #[error("URDF has no links")]
    NoLinks,
    /// Every link is some joint's child, so there is no root.
    #[error("URDF has no root link (every link is a child of some joint)")]
    NoRoot,
    /// More than one link is nobody's child.
    #[error("URDF has several root links: {roots:?}")]
    MultipleRoots {
        /// The names of the parentless links.
        roots: Vec<String>,
    },
    /// The joint graph contains a loop.
    #[error("URDF kinematic graph has a cycle through link {link:?}")]
    Cycle {
        /// A link on the cycle.
        link: String,
    },
    /// Two links share a name.
    #[error("URDF declares link {name:?} twice")]
    DuplicateLink {
        /// The repeated name.
        name: String,
    },
    /// Two joints share a name.
    #[error("URDF declares joint {name:?} twice")]
    DuplicateJoint {
        /// The repeated name.
        name: String,
    },
    /// A link is the child of more than one joint.
    #[error("link {link:?} is the child of both joint {first:?} and joint {second:?}")]
    MultipleParents {
        /// The link.
        link: String,
        /// One joint.
        first: String,
        /// The other joint.
        second: String,
    },
    /// A joint names a parent or child link that does not exist.
    #[error("joint {joint:?} names unknown {role} link {link:?}")]
    UnknownLink {
        /// The joint.
        joint: String,
        /// `"parent"` or `"child"`.
        role: &'static str,
        /// The missing link's name.
        link: String,
    },
    /// A joint type this library does not model (floating, planar, spherical).
    #[error("joint {joint:?} has unsupported type {kind:?} (supported: revolute, continuous, prismatic, fixed)")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its URDF type.
        kind: String,
    },
    /// A moving joint whose axis has (near) zero length.
    #[error("joint {joint:?} has a zero-length axis {axis:?}")]
    ZeroAxis {
        /// The joint.
        joint: String,
        /// The axis as written.
        axis: [f64; 3],
    },
    /// A negative or non-finite mass.
    #[error("link {link:?} has invalid mass {value}")]
    BadMass {
        /// The link.
        link: String,
        /// The mass.
        value: f64,
    },
    /// An inertia tensor that is not positive semi-definite.
    #[error("link {link:?} has an inertia tensor with negative eigenvalue {eigenvalue}")]
    BadInertia {
        /// The link.
        link: String,
        /// The most negative eigenvalue (kg m²).
        eigenvalue: f64,
    },
    /// A NaN or infinity where a finite number is required.
    #[error("{what} is not finite: {value}")]
    NonFinite {
        /// Which field (e.g. `joint "elbow" origin xyz`, or `q[2]`).
        what: String,
        /// The value.
        value: f64,
    },
    /// A joint limit with lower > upper, or a negative velocity/effort limit.
    #[error("joint {joint:?} has invalid limit {field} = {value}")]
    BadLimit {
        /// The joint.
        joint: String,
        /// `lower/upper`, `velocity` or `effort`.
        field: &'static str,
        /// The value.
        value: f64,
    },
    /// An input vector or matrix of the wrong size.
    #[error("{what} has length {got}, expected {expected}")]
    SizeMismatch {
        /// The argument (`q`, `v`, `a`, `tau`, ...).
        what: &'static str,
        /// The size the model needs.
        expected: usize,
        /// The size given.
        got: usize,
    },
    /// A joint name that is not in the model.
    #[error("no joint named {name:?} in the model")]
    UnknownJoint {
        /// The name.
        name: String,
    },
    /// A frame name that is not in the model.
    #[error("no frame named {name:?} in the model")]
    UnknownFrame {
        /// The name.
        name: String,
    },
    /// The end-effector frame is on the fixed base, so nothing can carry a payload.
    #[error("end-effector frame {frame:?} is attached to the fixed base")]
    EndEffectorOnBase {
        /// The frame's name.
        frame: String,
    },
    /// A joint or frame index out of range.
    #[error("{what} index {index} out of range (model has {len})")]
    IndexOutOfRange {
        /// Which kind of index.
        what: &'static str,
        /// The index.
        index: usize,
        /// How many there are.
        len: usize,
    },
    /// The mass matrix (with armature) is not positive definite at this configuration, so
    /// forward dynamics has no unique answer (e.g. a massless chain end with no armature).
    #[error("mass matrix is not positive definite (pivot {pivot} = {value})")]
    SingularMassMatrix {
        /// The failing pivot's index.
        pivot: usize,
        /// The pivot's value.
        value: f64,
    },
    /// An actuator parameter outside its domain (negative armature, viscous friction,
    /// positive Coulomb value on the negative side, ...).
    #[error("joint {joint:?} has invalid actuator parameter {field} = {value}")]
    BadActuator {
        /// The joint.
        joint: String,
        /// The field.
        field: &'static str,
        /// The value.
        value: f64,
    },
    /// A scale factor outside its domain (`body scale` must be > 0, the actuator scales ≥ 0).
    #[error("{what} must be finite and {domain}, got {value}")]
    BadScale {
        /// Which factor.
        what: &'static str,
        /// `> 0` or `>= 0`.
        domain: &'static str,
        /// The value.
        value: f64,
    },
    /// The `FVSC_ISA` environment variable names no instruction set, or one this CPU lacks.
    #[error("FVSC_ISA = {value:?}: {reason}")]
    BadIsa {
        /// The variable's value.
        value: String,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// A generated kernel attached to a model whose parameters it was not generated from.
    #[error("kernel {kernel:?} was not generated from the parameters of model {model:?} (regenerate it with `fvsc codegen`)")]
    KernelMismatch {
        /// The kernel's label.
        kernel: String,
        /// The model's name.
        model: String,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T> = core::result::Result<T, Error>;
