//! The dynamics in path coordinates (method §2), shared by the planner and the controller.
//!
//! With `J = J1⁻¹ J2`, `H = J⁻¹ = J2⁻¹ J1` and the bias `J̇θ̇ = J1⁻¹ (J̇2 θ̇ − J̇1 ṗ)`:
//!
//! ```text
//! θ̈ = H (p̈ − J̇θ̇),   M̃ = M H = [M̃_x  m̃_s],   b̃ = b − M̃ J̇θ̇
//! M̃_x ẍ + m̃_s s̈ = τ̃ = τ − b̃                              (paper eq. 17)
//! τ_min − b̃ ≤ τ̃ ≤ τ_max − b̃                                 (the shifted box T̃)
//! ```

use nalgebra::{DMatrix, DVector};

use super::{PathError, PathMap};
use crate::model::{rnea, Chain, ModelData, MAX_DOF};

/// Why the path-coordinate dynamics could not be evaluated at a state.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DynamicsError {
    #[error("the arm is at a kinematic singularity (det J2 = {det:.3e})")]
    KinematicSingularity { det: f64 },
    #[error("the path map is singular here (det J1 = {det:.3e})")]
    PathSingularity { det: f64 },
    #[error(transparent)]
    Path(#[from] PathError),
}

/// Relative determinant below which a Jacobian counts as singular.
pub const SINGULAR_DET: f64 = 1e-9;

/// `det(A) / ‖A‖_F^n`: a scale-free measure of how close a square matrix is to singular.
pub fn relative_det(a: &DMatrix<f64>) -> f64 {
    let n = a.nrows() as i32;
    let norm = a.norm();
    if norm == 0.0 {
        return 0.0;
    }
    // n = 4 on a stack copy: nalgebra's determinant of a larger dynamic matrix factors a heap
    // copy (an allocation per control step); n ≤ 3 use their closed forms as before.
    let det = if n == 4 {
        nalgebra::Matrix4::from_fn(|r, c| a[(r, c)]).determinant()
    } else {
        a.determinant()
    };
    det / norm.powi(n)
}

/// Inverts a square matrix in place, false where it is singular: nalgebra's own for n ≤ 3 (the
/// same bits as before n = 4), and for n = 4 through a stack copy (nalgebra inverts a 4 × 4
/// dynamic matrix from a heap copy: an allocation per control step).
pub fn invert_in_place(a: &mut DMatrix<f64>) -> bool {
    if a.nrows() == 4 {
        let mut m = nalgebra::Matrix4::from_fn(|r, c| a[(r, c)]);
        if !m.try_inverse_mut() {
            return false;
        }
        for r in 0..4 {
            for c in 0..4 {
                a[(r, c)] = m[(r, c)];
            }
        }
        true
    } else {
        a.try_inverse_mut()
    }
}

/// Path-coordinate state and dynamics at one joint state; buffers allocated once.
#[derive(Debug, Clone)]
pub struct PathDynamics {
    n: usize,
    /// Path coordinates `p = [x, s]`.
    pub p: DVector<f64>,
    /// `ṗ = J θ̇`.
    pub pd: DVector<f64>,
    /// `H = J⁻¹` (n × n); its last column `h_s = ∂θ/∂s` on the path.
    pub h: DMatrix<f64>,
    /// `J̇θ̇` in path coordinates.
    pub jdot_qdot: DVector<f64>,
    /// `M̃ = M H` (n × n): the first n − 1 columns are `M̃_x`, the last `m̃_s`.
    pub m_tilde: DMatrix<f64>,
    /// `b̃ = b − M̃ J̇θ̇`.
    pub b_tilde: DVector<f64>,
    /// `det J2 / ‖J2‖_F^n` (the relative determinant of the task Jacobian) at the last evaluation: near
    /// 0 at a kinematic singularity.
    pub j2_det: f64,
    /// Shifted torque limits `τ_min − b̃`, `τ_max − b̃`.
    pub lo: DVector<f64>,
    pub hi: DVector<f64>,
    j1: DMatrix<f64>,
    j1_inv: DMatrix<f64>,
    j2_inv: DMatrix<f64>,
    task_v: DVector<f64>,
    task_a: DVector<f64>,
    bias1: DVector<f64>,
    /// Whether the configuration's terms (`J2⁻¹`, `J1`, `J1⁻¹`, `H`, `M̃`) are those of the
    /// last [`on_path_at_rest`](Self::on_path_at_rest), which
    /// [`on_path_at_unit_speed`](Self::on_path_at_unit_speed) then keeps.
    at_rest: bool,
}

impl PathDynamics {
    /// Buffers for n path coordinates (= joints).
    pub fn new(n: usize) -> Self {
        let m = DMatrix::zeros(n, n);
        let v = DVector::zeros(n);
        PathDynamics {
            n,
            p: v.clone(),
            pd: v.clone(),
            h: m.clone(),
            jdot_qdot: v.clone(),
            m_tilde: m.clone(),
            b_tilde: v.clone(),
            j2_det: f64::NAN,
            lo: v.clone(),
            hi: v.clone(),
            j1: m.clone(),
            j1_inv: m.clone(),
            j2_inv: m,
            task_v: v.clone(),
            task_a: v.clone(),
            bias1: v,
            at_rest: false,
        }
    }

    /// n.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Measures `p` from the tip in `data` (s nearest `s_hint`) and evaluates everything.
    /// `data` must hold [`ModelData::update`] at `(θ, θ̇ = qd)`; `limits` are the symmetric
    /// effort limits used for `lo`/`hi`.
    pub fn update(
        &mut self,
        path: &dyn PathMap,
        data: &ModelData,
        qd: &[f64],
        s_hint: f64,
        limits: &[f64],
    ) -> Result<(), DynamicsError> {
        let n = self.n;
        let mut task = [0.0; MAX_DOF];
        for (r, t) in task.iter_mut().enumerate().take(n) {
            *t = data.task(r);
        }
        path.coords(&task[..n], s_hint, self.p.as_mut_slice())?;
        self.evaluate(path, data, qd, limits)
    }

    /// As [`update`](Self::update) with the path coordinates `p` given (on the path, say).
    pub fn update_at(
        &mut self,
        path: &dyn PathMap,
        p: &[f64],
        data: &ModelData,
        qd: &[f64],
        limits: &[f64],
    ) -> Result<(), DynamicsError> {
        self.p.as_mut_slice().copy_from_slice(p);
        self.evaluate(path, data, qd, limits)
    }

    fn evaluate(
        &mut self,
        path: &dyn PathMap,
        data: &ModelData,
        qd: &[f64],
        limits: &[f64],
    ) -> Result<(), DynamicsError> {
        self.at_rest = false;
        self.evaluate_configuration(path, data)?;
        self.evaluate_motion(path, data, qd, limits);
        Ok(())
    }

    /// The terms of the configuration `(θ, p)` alone: `J2⁻¹` (and its conditioning), `J1`,
    /// `J1⁻¹`, `H = J2⁻¹ J1`, `M̃ = M H`.
    fn evaluate_configuration(
        &mut self,
        path: &dyn PathMap,
        data: &ModelData,
    ) -> Result<(), DynamicsError> {
        let n = self.n;
        // J2 restricted to the n task rows.
        for r in 0..n {
            for c in 0..n {
                self.j2_inv[(r, c)] = data.jacobian[(r, c)];
            }
        }
        let det2 = relative_det(&self.j2_inv);
        self.j2_det = det2;
        if det2.abs() < SINGULAR_DET {
            return Err(DynamicsError::KinematicSingularity { det: det2 });
        }
        path.jacobian(self.p.as_slice(), &mut self.j1);
        let det1 = relative_det(&self.j1);
        if det1.abs() < SINGULAR_DET {
            return Err(DynamicsError::PathSingularity { det: det1 });
        }
        // In-place inverses: no allocation for n ≤ 4.
        invert_in_place(&mut self.j2_inv);
        self.j1_inv.copy_from(&self.j1);
        invert_in_place(&mut self.j1_inv);
        // H = J2⁻¹ J1, M̃ = M H
        self.h.gemm(1.0, &self.j2_inv, &self.j1, 0.0);
        self.m_tilde.gemm(1.0, &data.mass, &self.h, 0.0);
        Ok(())
    }

    /// The terms of the motion `(θ̇ = qd, ṗ)` at the configuration of
    /// [`evaluate_configuration`](Self::evaluate_configuration): `ṗ`, `J̇θ̇`, `b̃`, `lo`, `hi`.
    fn evaluate_motion(
        &mut self,
        path: &dyn PathMap,
        data: &ModelData,
        qd: &[f64],
        limits: &[f64],
    ) {
        let n = self.n;
        // Task velocity and bias acceleration: J2 θ̇, J̇2 θ̇.
        for r in 0..n {
            let mut v = 0.0;
            for c in 0..n {
                v += data.jacobian[(r, c)] * qd[c];
            }
            self.task_v[r] = v;
            self.task_a[r] = data.task_bias(r);
        }
        // ṗ = J1⁻¹ J2 θ̇
        self.pd.gemv(1.0, &self.j1_inv, &self.task_v, 0.0);
        // J̇θ̇ = J1⁻¹ (J̇2 θ̇ − J̇1 ṗ)
        path.bias(
            self.p.as_slice(),
            self.pd.as_slice(),
            self.bias1.as_mut_slice(),
        );
        self.task_a -= &self.bias1;
        self.jdot_qdot.gemv(1.0, &self.j1_inv, &self.task_a, 0.0);
        // b̃ = b − M̃ J̇θ̇
        self.b_tilde.copy_from(&data.bias);
        self.b_tilde.gemv(-1.0, &self.m_tilde, &self.jdot_qdot, 1.0);
        for i in 0..n {
            self.lo[i] = -limits[i] - self.b_tilde[i];
            self.hi[i] = limits[i] - self.b_tilde[i];
        }
    }

    /// The arm at rest on the path at s (method §3's `θ(s)`): `data` set to `(θ, θ̇ = 0)` for
    /// the on-path configuration `theta` at s, everything evaluated at `p = (x_d, s)` (so `M̃`
    /// and `b̃`, the gravity term, are those at rest), and the path's joint velocity per unit
    /// path speed `θ' = ∂θ/∂s = h_s` written to `dtheta`. The one home of `θ'` for the planner
    /// and the controllers; [`on_path_at_unit_speed`](Self::on_path_at_unit_speed) goes on to
    /// `θ''`.
    #[allow(clippy::too_many_arguments)]
    pub fn on_path_at_rest(
        &mut self,
        path: &dyn PathMap,
        chain: &Chain,
        data: &mut ModelData,
        theta: &[f64],
        s: f64,
        limits: &[f64],
        dtheta: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let zeros = [0.0; MAX_DOF];
        data.update(chain, theta, &zeros[..self.n]);
        self.at_rest_after_update(path, data, s, limits, dtheta)
    }

    /// [`on_path_at_rest`](Self::on_path_at_rest) where `data` already holds the frames and `J2`
    /// at the on-path `θ` ([`crate::model::kinematics::tip_and_jacobian`] at θ, such as the
    /// last evaluation of the inverse kinematics that found it): the same bits, without placing
    /// the frames again ([`ModelData::update_from_frames`]).
    pub fn on_path_at_rest_from_frames(
        &mut self,
        path: &dyn PathMap,
        chain: &Chain,
        data: &mut ModelData,
        s: f64,
        limits: &[f64],
        dtheta: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let zeros = [0.0; MAX_DOF];
        data.update_from_frames(chain, &zeros[..self.n]);
        self.at_rest_after_update(path, data, s, limits, dtheta)
    }

    fn at_rest_after_update(
        &mut self,
        path: &dyn PathMap,
        data: &ModelData,
        s: f64,
        limits: &[f64],
        dtheta: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let n = self.n;
        let zeros = [0.0; MAX_DOF];
        let mut p = [0.0; MAX_DOF];
        p[..n - 1].copy_from_slice(&path.x_d()[..n - 1]);
        p[n - 1] = s;
        self.update_at(path, &p[..n], data, &zeros[..n], limits)?;
        self.at_rest = true;
        self.h_s(dtheta);
        Ok(())
    }

    /// After [`on_path_at_rest`](Self::on_path_at_rest), the arm moving along the path at unit
    /// path speed (`θ̇ = θ'`, `ẋ = 0`, `ṡ = 1`): `data`'s bias terms at that velocity, everything
    /// evaluated again at the same `p` (`b̃` is then gravity plus the velocity terms of `ṡ = 1`;
    /// the configuration's terms, `H` and `M̃`, are kept from `on_path_at_rest`: the same bits),
    /// and, where `ddtheta` is given, `θ'' = ∂²θ/∂s² = −H J̇θ̇` (the joint acceleration at
    /// `ṡ = 1`, `s̈ = 0`, `ẍ = 0`) written to it.
    pub fn on_path_at_unit_speed(
        &mut self,
        path: &dyn PathMap,
        chain: &Chain,
        data: &mut ModelData,
        dtheta: &[f64],
        limits: &[f64],
        ddtheta: Option<&mut [f64]>,
    ) -> Result<(), DynamicsError> {
        let n = self.n;
        rnea::bias(chain, data, &dtheta[..n]);
        if self.at_rest {
            // The same θ and p as on_path_at_rest: only the motion's terms change.
            self.at_rest = false;
            self.evaluate_motion(path, data, &dtheta[..n], limits);
        } else {
            self.evaluate(path, data, &dtheta[..n], limits)?;
        }
        let Some(ddtheta) = ddtheta else {
            return Ok(());
        };
        for (i, dd) in ddtheta.iter_mut().enumerate().take(n) {
            *dd = 0.0;
            for k in 0..n {
                *dd -= self.h[(i, k)] * self.jdot_qdot[k];
            }
        }
        Ok(())
    }

    /// The last (s) column of `H`: `∂θ/∂s` at `ẋ = 0`.
    pub fn h_s(&self, out: &mut [f64]) {
        let n = self.n;
        for (i, o) in out.iter_mut().enumerate().take(n) {
            *o = self.h[(i, n - 1)];
        }
    }
}
