//! Evaluation buffers of a [`Chain`]: everything an algorithm writes, allocated once.

use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Vector3};

use super::Chain;

/// Scratch and results of the model algorithms for one chain (Pinocchio's *Data*).
///
/// All vectors are sized at construction; [`ModelData::update`] and the algorithms in
/// [`kinematics`](super::kinematics), [`rnea`](super::rnea) and [`crba`](super::crba) never
/// allocate.
#[derive(Debug, Clone)]
pub struct ModelData {
    // Per body, world frame.
    /// Pose of each body frame.
    pub pose: Vec<Isometry3<f64>>,
    /// Joint axis (unit) of each body's joint.
    pub axis: Vec<Vector3<f64>>,
    /// Body-frame origin (on the joint axis), m.
    pub origin: Vec<Vector3<f64>>,
    /// Centre of mass, m.
    pub com: Vec<Vector3<f64>>,
    /// Rotational inertia about the centre of mass, kg·m².
    pub inertia: Vec<Matrix3<f64>>,
    /// Angular velocity, rad/s.
    pub omega: Vec<Vector3<f64>>,
    /// Angular acceleration, rad/s².
    pub alpha: Vec<Vector3<f64>>,
    /// Linear acceleration of the body origin, m/s².
    pub acc: Vec<Vector3<f64>>,
    /// Force and moment (about the body origin) transmitted through each joint.
    pub(crate) force: Vec<Vector3<f64>>,
    pub(crate) moment: Vec<Vector3<f64>>,
    // Composite bodies of the CRBA.
    pub(crate) comp_mass: Vec<f64>,
    pub(crate) comp_com: Vec<Vector3<f64>>,
    pub(crate) comp_inertia: Vec<Matrix3<f64>>,

    // Results.
    /// World pose of the tip frame.
    pub tip_pose: Isometry3<f64>,
    /// Tip position (world), m.
    pub tip: Vector3<f64>,
    /// Tip linear velocity `J2 θ̇`, m/s.
    pub tip_velocity: Vector3<f64>,
    /// Task Jacobian `J2`, 3 × n for n ≤ 3 (the tip position's, `∂tip/∂θ`) and 4 × n for
    /// n = 4, whose fourth row is the tool yaw's `∂ψ/∂θ` (the vertical component of the tip
    /// frame's angular velocity per joint rate: `a_j,z` for a rotary joint, 0 for a prismatic
    /// one; ψ is the integral of ω_z where the tool's z axis stays vertical, as on a SCARA).
    pub jacobian: DMatrix<f64>,
    /// Tip bias acceleration `J̇2 θ̇`, m/s².
    pub jdot_qdot: Vector3<f64>,
    /// The tool yaw ψ (n = 4 only, else 0): the tip frame's x axis's angle about the world's
    /// vertical, `atan2(R₁₀, R₀₀)`, rad in (−π, π].
    pub tip_yaw: f64,
    /// The yaw row of `J̇2 θ̇` (n = 4 only, else 0): the tip frame's vertical angular
    /// acceleration at `θ̈ = 0`, rad/s².
    pub jdot_qdot_yaw: f64,
    /// Joint-space mass matrix `M(θ)`, n × n.
    pub mass: DMatrix<f64>,
    /// Bias force `b(θ, θ̇)` (Coriolis, centrifugal and gravity), N·m or N.
    pub bias: DVector<f64>,
    /// Output of [`rnea::inverse_dynamics`](super::rnea::inverse_dynamics).
    pub tau: DVector<f64>,
}

impl ModelData {
    /// Buffers sized for `chain`.
    pub fn new(chain: &Chain) -> Self {
        let n = chain.dof();
        let v = vec![Vector3::zeros(); n];
        ModelData {
            pose: vec![Isometry3::identity(); n],
            axis: v.clone(),
            origin: v.clone(),
            com: v.clone(),
            inertia: vec![Matrix3::zeros(); n],
            omega: v.clone(),
            alpha: v.clone(),
            acc: v.clone(),
            force: v.clone(),
            moment: v.clone(),
            comp_mass: vec![0.0; n],
            comp_com: v.clone(),
            comp_inertia: vec![Matrix3::zeros(); n],
            tip_pose: Isometry3::identity(),
            tip: Vector3::zeros(),
            tip_velocity: Vector3::zeros(),
            jacobian: DMatrix::zeros(task_rows(n), n),
            jdot_qdot: Vector3::zeros(),
            tip_yaw: 0.0,
            jdot_qdot_yaw: 0.0,
            mass: DMatrix::zeros(n, n),
            bias: DVector::zeros(n),
            tau: DVector::zeros(n),
        }
    }

    /// Task coordinate `r` of the tip (the task point's n coordinates: x, y, z of the tip,
    /// then the tool yaw ψ for n = 4).
    #[inline]
    pub fn task(&self, r: usize) -> f64 {
        if r < 3 {
            self.tip[r]
        } else {
            self.tip_yaw
        }
    }

    /// Row `r` of the task bias acceleration `J̇2 θ̇` (the yaw's for `r = 3`).
    #[inline]
    pub fn task_bias(&self, r: usize) -> f64 {
        if r < 3 {
            self.jdot_qdot[r]
        } else {
            self.jdot_qdot_yaw
        }
    }

    /// Whether the task holds the tool yaw (n = 4: `J2` has four rows).
    #[inline]
    pub fn has_yaw(&self) -> bool {
        self.jacobian.nrows() == 4
    }

    /// Everything a controller needs at `(θ, θ̇)`: tip, `J2`, `J̇2θ̇`, `M` and `b`.
    ///
    /// One kinematic pass, one velocity-product pass shared by `J̇2θ̇` and the Newton–Euler
    /// bias, and the composite-rigid-body mass matrix.
    pub fn update(&mut self, chain: &Chain, q: &[f64], qd: &[f64]) {
        super::kinematics::forward_kinematics(chain, self, q);
        super::kinematics::jacobian(chain, self);
        super::rnea::bias(chain, self, qd);
        super::crba::mass_matrix(chain, self);
    }

    /// [`update`](Self::update) where the frames and `J2` at `θ` are already in place
    /// ([`kinematics::tip_and_jacobian`](super::kinematics::tip_and_jacobian) at θ): the
    /// bodies' masses placed ([`place_masses`](super::kinematics::place_masses)), then the
    /// same passes; the same bits as `update` at that θ.
    pub fn update_from_frames(&mut self, chain: &Chain, qd: &[f64]) {
        super::kinematics::place_masses(chain, self);
        super::rnea::bias(chain, self, qd);
        super::crba::mass_matrix(chain, self);
    }
}

/// Rows of the task Jacobian for an n-joint chain: the tip position's three, and the tool yaw
/// for n = 4.
pub(crate) fn task_rows(n: usize) -> usize {
    if n >= 4 {
        4
    } else {
        3
    }
}
