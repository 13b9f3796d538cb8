//! The controller's analytic model: URDF → validated serial chain, and the algorithms on it
//! (forward kinematics, tip Jacobian `J2` and bias `J̇2θ̇`, inverse kinematics, mass matrix by
//! CRBA, bias force and inverse dynamics by RNEA). f64, nalgebra; no allocation per evaluation.

pub(crate) mod chain;
pub mod crba;
mod data;
mod error;
pub mod ik;
pub mod kinematics;
pub mod rnea;
mod urdf;

pub use chain::{Body, Chain, Joint, JointKind, SingularMass, Tip, GRAVITY, SINGULAR_MASS};
pub use data::ModelData;
pub use error::ModelError;
pub(crate) use urdf::MAX_XML_DEPTH;
pub use urdf::{LockError, UrdfSource, ENGINE_RANGE, WORLD_LINK};

/// Most joints a controlled and planned chain may have: the path maps have n ≤ 4 (the SCARA
/// task: tip position and tool yaw), and the
/// planner's samples and the controllers' stack buffers are sized by it.
pub const MAX_DOF: usize = 4;
