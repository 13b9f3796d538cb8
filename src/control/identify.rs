//! Identifying what the arm carries, online (method §9): the inertial parameters of the body
//! that carries the tip (a payload changes exactly those) and each joint's Coulomb and viscous
//! friction, from what a controller may see — its own model at the measured state and the
//! torque it commanded.
//!
//! The dynamics are linear in a body's ten inertial parameters
//! `π = [m, h_x, h_y, h_z, I_xx, I_xy, I_xz, I_yy, I_yz, I_zz]` (mass, first moment `h = m c`
//! and the inertia about the body's origin, body-frame axes). With the body's origin velocity
//! `v`, angular velocity `ω` and the world-frame `h_w = R h`, `I_w = R I Rᵀ`, the kinetic energy
//! is `T = ½ m v·v + v·(ω × h_w) + ½ ωᵀ I_w ω`; with `J_v,i`, `J_ω,i` the joint-i columns of the
//! body origin's Jacobian, column `j` of
//!
//! ```text
//! ΔM_j (n × n):  m: J_v,i·J_v,k    h: J_v,i·(J_ω,k × R e) + J_v,k·(J_ω,i × R e)
//!                I: J_ω,iᵀ (R E Rᵀ) J_ω,k
//! Δb_j (n):      τ_i = J_v,i·F + J_ω,i·N at q̈ = 0 with gravity, F = m a₀ + α₀ × h_w + ω × (ω × h_w),
//!                N = I_w α₀ + ω × (I_w ω) + h_w × a₀   (a₀, α₀: the origin's accelerations at q̈ = 0)
//! ```
//!
//! is the change of `M` and of the bias `b = C θ̇ + g` per unit of parameter `j`. Through the
//! generalised-momentum observer (method §8) of the model, a parameter error `Δπ` and the
//! friction `φ` show as `r ≈ Σ_j r_j Δπ_j + Σ_i f_i φ_i`, where each column is filtered as the
//! observer filters a torque, without `θ̈` (a "regressor observer"):
//!
//! ```text
//! r_j = −K_O [ Y_p,j(t) − Y_p,j(0) − ∫ (ΔṀ_j θ̇ − Δb_j − r_j) dt ],   Y_p,j = ΔM_j θ̇
//! f:    ḟ = K_O (c − f),   c = −sgn θ̇ e_i (Coulomb level), −θ̇_i e_i (viscous coefficient)
//! ```
//!
//! discretised exactly as the observer is (`∫ Ṁ θ̇ dt` by differencing `M` along the motion).
//! Recursive least squares without forgetting, from a prior of no change (its variances are
//! the prior's scales), gives the estimate; the directions the motion does not excite (on a
//! planar arm with vertical axes: `h_z` and the inertia about horizontal axes) stay at the
//! prior. After each update the estimate is kept physical: the body's mass stays in
//! `[0, m + max_payload]`, its inertia about the centre of mass positive semi-definite, each
//! friction parameter non-negative (an update that would break one is clipped there). Nothing
//! allocates after [`PayloadEstimator::new`].

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use super::momentum::{friction_sign, MomentumObserver};
use super::MAX_N;
use crate::model::{Body, Chain, ModelData, GRAVITY};

/// Inertial parameters of one body.
pub const BODY_PARAMS: usize = 10;
/// The most joints the estimator identifies on (the n ≤ 3 arms; its fixed-size normal
/// equations keep their size, and their bits, as `MAX_N` grows).
pub const MAX_IDENTIFIED: usize = 3;
/// The most parameters the estimator carries: one body's ten and two per joint.
pub const MAX_PARAMS: usize = BODY_PARAMS + 2 * MAX_IDENTIFIED;

type Info = SMatrix<f64, MAX_PARAMS, MAX_PARAMS>;
type Vector<const D: usize> = SVector<f64, D>;

/// Options of the [`PayloadEstimator`]. Start from `Default::default()` and set fields (the
/// struct is `#[non_exhaustive]`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct IdentifyOptions {
    /// The observer gain K_O, 1/s.
    pub observer_gain: f64,
    /// Prior standard deviations: of the mass (kg), the first moment (kg·m), the inertia about
    /// the origin (kg·m²), the Coulomb level (N·m or N) and the viscous coefficient.
    pub prior_mass: f64,
    pub prior_moment: f64,
    pub prior_inertia: f64,
    /// Prior standard deviations along two directions of change (0: none), on top of the
    /// per-parameter ones above: a point payload at the tip, kg (`π` of a point mass at the
    /// tip frame's origin), and a uniform scale of the body, as a fraction of its nominal `π`
    /// (a link heavier or lighter than its model). A change along them is cheap for the
    /// estimate, one across them (friction taken for inertia while the motion has not yet told
    /// them apart) dear.
    pub prior_payload_kg: f64,
    pub prior_scale: f64,
    pub prior_coulomb: f64,
    pub prior_viscous: f64,
    /// The standard deviation of the observer residual's noise, N·m or N.
    pub residual_noise: f64,
    /// Identify the friction too (otherwise only the body's parameters).
    pub friction: bool,
    /// The largest mass the body may gain, kg (the estimate's physical bound).
    pub max_payload_kg: f64,
    /// Per joint, the width of the Coulomb column's sign model, rad/s or m/s
    /// ([`friction_sign`]: linear within `±width`).
    pub sign_width: [f64; MAX_N],
    /// Per joint, an excitation check (0: none), rad/s or m/s: no update while a joint moves
    /// slower than this, nor for three observer time constants `3 / K_O` after. About a
    /// reversal dry friction sticks and breaks away, which no column explains; the residual
    /// then would teach the estimate friction and inertia that are not there.
    pub sign_band: [f64; MAX_N],
}

impl Default for IdentifyOptions {
    fn default() -> Self {
        IdentifyOptions {
            observer_gain: 150.0,
            prior_mass: 1.0,
            prior_moment: 0.1,
            prior_inertia: 0.01,
            prior_payload_kg: 0.0,
            prior_scale: 0.0,
            prior_coulomb: 1.0,
            prior_viscous: 1.0,
            residual_noise: 0.01,
            friction: true,
            max_payload_kg: 5.0,
            sign_width: [0.01; MAX_N],
            sign_band: [0.0; MAX_N],
        }
    }
}

/// What the estimator believes has changed from the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PayloadEstimate {
    /// Added mass, kg.
    pub mass: f64,
    /// Added first moment `m c`, body frame, kg·m.
    pub first_moment: Vector3<f64>,
    /// Added inertia about the body's origin, body-frame axes, kg·m².
    pub inertia_origin: Matrix3<f64>,
    /// Coulomb level and viscous coefficient per joint (zero when friction is off).
    pub coulomb: [f64; MAX_N],
    pub viscous: [f64; MAX_N],
    /// The posterior standard deviation of the added mass, kg.
    pub mass_sd: f64,
}

/// The symmetric unit matrix of inertia parameter `k` (0..6: xx, xy, xz, yy, yz, zz).
fn unit_inertia(k: usize) -> Matrix3<f64> {
    let (r, c) = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)][k];
    let mut e = Matrix3::zeros();
    e[(r, c)] = 1.0;
    e[(c, r)] = 1.0;
    e
}

fn skew_square(h: &Vector3<f64>) -> Matrix3<f64> {
    // [h]×[h]× = h hᵀ − |h|² 1
    h * h.transpose() - Matrix3::identity() * h.norm_squared()
}

/// A body's parameters in π order.
fn to_pi(b: &Body) -> [f64; BODY_PARAMS] {
    let io = b.inertia - b.mass * skew_square(&b.com);
    let h = b.com * b.mass;
    [
        b.mass,
        h.x,
        h.y,
        h.z,
        io[(0, 0)],
        io[(0, 1)],
        io[(0, 2)],
        io[(1, 1)],
        io[(1, 2)],
        io[(2, 2)],
    ]
}

/// The body with parameters `v` (π order; the mass must be positive).
fn from_pi(v: &[f64; BODY_PARAMS], links: &[String]) -> Body {
    let m = v[0];
    let com = Vector3::new(v[1], v[2], v[3]) / m;
    let io = Matrix3::new(v[4], v[5], v[6], v[5], v[7], v[8], v[6], v[8], v[9]);
    Body {
        mass: m,
        com,
        inertia: io + m * skew_square(&com),
        links: links.to_vec(),
    }
}

/// Online estimate of the tip body's inertial parameters and the joints' friction.
#[derive(Debug, Clone)]
pub struct PayloadEstimator {
    opts: IdentifyOptions,
    n: usize,
    /// The body carrying the tip.
    body: usize,
    /// Its nominal parameters (the model's), in π order.
    nominal: [f64; BODY_PARAMS],
    params: usize,
    started: bool,
    /// The model's momentum observer (its residual is what the columns explain).
    observer: MomentumObserver,
    // The regressor observer, per parameter column.
    yp0: [[f64; MAX_N]; BODY_PARAMS],
    q_int: [[f64; MAX_N]; BODY_PARAMS],
    rj: [[f64; MAX_N]; BODY_PARAMS],
    prev_dm: [[[f64; MAX_N]; MAX_N]; BODY_PARAMS],
    prev_db: [[f64; MAX_N]; BODY_PARAMS],
    /// Filtered friction columns (Coulomb, viscous) per joint.
    fc: [f64; MAX_N],
    fv: [f64; MAX_N],
    // Least squares in information form (`A θ = c`, `A = P₀⁻¹ + Σ φ φᵀ / σ²`): stable where
    // the covariance form loses definiteness between excited and unexcited directions.
    info: Info,
    /// The prior's information of the body's parameters.
    prior_body: SMatrix<f64, BODY_PARAMS, BODY_PARAMS>,
    rhs: Vector<MAX_PARAMS>,
    theta: [f64; MAX_PARAMS],
    updates: u64,
    /// Periods left before the excitation check lets an update through.
    quiet: u32,
}

impl PayloadEstimator {
    /// An estimator for `chain` (its tip body's parameters); `None` when the tip sits on the
    /// fixed base, the chain has more than `MAX_IDENTIFIED` joints or the prior is singular (every
    /// per-parameter deviation zero).
    pub fn new(chain: &Chain, opts: IdentifyOptions) -> Option<Self> {
        let n = chain.dof();
        let body = chain.tip.body?;
        if n > MAX_IDENTIFIED {
            return None;
        }
        let nominal = to_pi(&chain.bodies[body]);
        // The prior covariance of the body's change: per parameter, along a point payload at
        // the tip, along the body's own π.
        let o = &opts;
        let mut cov = SMatrix::<f64, BODY_PARAMS, BODY_PARAMS>::zeros();
        for k in 0..BODY_PARAMS {
            let sd = match k {
                0 => o.prior_mass,
                1..=3 => o.prior_moment,
                _ => o.prior_inertia,
            };
            cov[(k, k)] = sd * sd;
        }
        let c = chain.tip.offset.translation.vector;
        let point = Vector::<BODY_PARAMS>::from([
            1.0,
            c.x,
            c.y,
            c.z,
            c.y * c.y + c.z * c.z,
            -c.x * c.y,
            -c.x * c.z,
            c.x * c.x + c.z * c.z,
            -c.y * c.z,
            c.x * c.x + c.y * c.y,
        ]);
        let own = Vector::<BODY_PARAMS>::from(nominal);
        cov += point * point.transpose() * (o.prior_payload_kg * o.prior_payload_kg);
        cov += own * own.transpose() * (o.prior_scale * o.prior_scale);
        let prior_body = cov.try_inverse()?;
        let params = if opts.friction {
            BODY_PARAMS + 2 * n
        } else {
            BODY_PARAMS
        };
        let mut est = PayloadEstimator {
            opts,
            n,
            body,
            nominal,
            params,
            started: false,
            observer: MomentumObserver::default(),
            yp0: [[0.0; MAX_N]; BODY_PARAMS],
            q_int: [[0.0; MAX_N]; BODY_PARAMS],
            rj: [[0.0; MAX_N]; BODY_PARAMS],
            prev_dm: [[[0.0; MAX_N]; MAX_N]; BODY_PARAMS],
            prev_db: [[0.0; MAX_N]; BODY_PARAMS],
            fc: [0.0; MAX_N],
            fv: [0.0; MAX_N],
            info: Info::zeros(),
            prior_body,
            rhs: Vector::zeros(),
            theta: [0.0; MAX_PARAMS],
            updates: 0,
            quiet: 0,
        };
        est.reset();
        Some(est)
    }

    /// Back to the prior (no change from the model), the observers restarted.
    pub fn reset(&mut self) {
        let o = self.opts;
        self.started = false;
        self.observer = MomentumObserver::default();
        self.q_int = [[0.0; MAX_N]; BODY_PARAMS];
        self.rj = [[0.0; MAX_N]; BODY_PARAMS];
        self.fc = [0.0; MAX_N];
        self.fv = [0.0; MAX_N];
        self.theta = [0.0; MAX_PARAMS];
        self.info = Info::identity();
        self.rhs = Vector::zeros();
        self.updates = 0;
        self.quiet = 0;
        for a in 0..BODY_PARAMS {
            for b in 0..BODY_PARAMS {
                self.info[(a, b)] = self.prior_body[(a, b)];
            }
        }
        for k in BODY_PARAMS..self.params {
            let sd = if (k - BODY_PARAMS).is_multiple_of(2) {
                o.prior_coulomb
            } else {
                o.prior_viscous
            };
            self.info[(k, k)] = 1.0 / (sd * sd);
        }
    }

    /// The columns `ΔM_j` and `Δb_j` of the tip body's parameters at the state in `data`
    /// (after `ModelData::update` at the measured θ, θ̇).
    fn columns(
        &self,
        data: &ModelData,
        dm: &mut [[[f64; MAX_N]; MAX_N]; BODY_PARAMS],
        db: &mut [[f64; MAX_N]; BODY_PARAMS],
        chain: &Chain,
    ) {
        let n = self.n;
        let b = self.body;
        let o = data.origin[b];
        let rot = *data.pose[b].rotation.to_rotation_matrix().matrix();
        let mut jv = [Vector3::zeros(); MAX_N];
        let mut jw = [Vector3::zeros(); MAX_N];
        for i in 0..=b {
            if chain.joints[i].kind.is_rotary() {
                jv[i] = data.axis[i].cross(&(o - data.origin[i]));
                jw[i] = data.axis[i];
            } else {
                jv[i] = data.axis[i];
            }
        }
        let w = data.omega[b];
        let a0 = data.acc[b] - GRAVITY;
        let al = data.alpha[b];
        for j in 0..BODY_PARAMS {
            // The parameter's world-frame first moment `h_w` or inertia `I_w`, once per column.
            let h = if (1..=3).contains(&j) {
                rot.column(j - 1).into_owned()
            } else {
                Vector3::zeros()
            };
            let iw = if j >= 4 {
                rot * unit_inertia(j - 4) * rot.transpose()
            } else {
                Matrix3::zeros()
            };
            let (f, nm) = match j {
                0 => (a0, Vector3::zeros()),
                1..=3 => (al.cross(&h) + w.cross(&w.cross(&h)), h.cross(&a0)),
                _ => (Vector3::zeros(), iw * al + w.cross(&(iw * w))),
            };
            for i in 0..n {
                db[j][i] = if i <= b {
                    jv[i].dot(&f) + jw[i].dot(&nm)
                } else {
                    0.0
                };
                for k in 0..n {
                    dm[j][i][k] = if i > b || k > b {
                        0.0
                    } else {
                        match j {
                            0 => jv[i].dot(&jv[k]),
                            1..=3 => jv[i].dot(&jw[k].cross(&h)) + jv[k].dot(&jw[i].cross(&h)),
                            _ => jw[i].dot(&(iw * jw[k])),
                        }
                    };
                }
            }
        }
    }

    /// One control period: `data` holds the model at the measured state (`ModelData::update`
    /// at q, q̇), `qd` the measured velocity, `tau` the torque applied over the period that
    /// just ended, `dt` the period.
    pub fn update(&mut self, chain: &Chain, data: &ModelData, qd: &[f64], tau: &[f64], dt: f64) {
        let n = self.n;
        let k_o = self.opts.observer_gain;
        let mut dm = [[[0.0; MAX_N]; MAX_N]; BODY_PARAMS];
        let mut db = [[0.0; MAX_N]; BODY_PARAMS];
        self.columns(data, &mut dm, &mut db, chain);
        let mut yp = [[0.0; MAX_N]; BODY_PARAMS];
        for j in 0..BODY_PARAMS {
            for i in 0..n {
                for k in 0..n {
                    yp[j][i] += dm[j][i][k] * qd[k];
                }
            }
        }
        // The previous period's velocity (held over it), before the observer moves on.
        let prev_qd = *self.observer.last_velocity();
        self.observer.update(n, data, qd, tau, k_o, dt);
        if !self.started {
            self.started = true;
            self.yp0 = yp;
        } else {
            for i in 0..n {
                for j in 0..BODY_PARAMS {
                    let mut dmdot_qd = 0.0;
                    for k in 0..n {
                        dmdot_qd +=
                            (dm[j][i][k] - self.prev_dm[j][i][k]) * 0.5 * (qd[k] + prev_qd[k]);
                    }
                    self.q_int[j][i] +=
                        dmdot_qd - dt * (0.5 * (db[j][i] + self.prev_db[j][i]) + self.rj[j][i]);
                }
                // The friction columns at the previous period's velocity (held over it).
                let c = -friction_sign(prev_qd[i], self.opts.sign_width[i]);
                let v = -prev_qd[i];
                self.fc[i] += dt * k_o * (c - self.fc[i]);
                self.fv[i] += dt * k_o * (v - self.fv[i]);
            }
            for i in 0..n {
                for j in 0..BODY_PARAMS {
                    self.rj[j][i] = -k_o * (yp[j][i] - self.yp0[j][i] - self.q_int[j][i]);
                }
            }
            // The excitation check.
            let band = &self.opts.sign_band;
            let slow = (0..n).any(|i| band[i] > 0.0 && qd[i].abs() < band[i]);
            if slow {
                self.quiet = (3.0 / (k_o * dt)).ceil() as u32;
            }
            if self.quiet == 0 {
                self.least_squares();
            } else if !slow {
                self.quiet -= 1;
            }
        }
        self.prev_dm = dm;
        self.prev_db = db;
    }

    /// The normal equations gain each joint row's measurement; the estimate is solved again
    /// (Cholesky, fixed size), then kept physical.
    fn least_squares(&mut self) {
        let np = self.params;
        let w = 1.0 / (self.opts.residual_noise * self.opts.residual_noise);
        let before = self.theta;
        for i in 0..self.n {
            let mut phi = Vector::<MAX_PARAMS>::zeros();
            for (j, col) in self.rj.iter().enumerate() {
                phi[j] = col[i];
            }
            if self.opts.friction {
                phi[BODY_PARAMS + 2 * i] = self.fc[i];
                phi[BODY_PARAMS + 2 * i + 1] = self.fv[i];
            }
            for a in 0..np {
                for b in 0..np {
                    self.info[(a, b)] += w * phi[a] * phi[b];
                }
                self.rhs[a] += w * phi[a] * self.observer.residual()[i];
            }
        }
        if let Some(ch) = self.info.cholesky() {
            let sol = ch.solve(&self.rhs);
            self.theta[..np].copy_from_slice(&sol.as_slice()[..np]);
        }
        self.updates += 1;
        self.project(&before);
    }

    /// Keeps the estimate physical: the body's mass in `[0, m + max_payload]` (else the body's
    /// part stays as it was), its inertia about the centre of mass positive semi-definite (its
    /// negative eigenvalues raised to zero: on a planar arm that is the inertia about the
    /// horizontal axes, which the motion cannot show), each friction parameter non-negative.
    fn project(&mut self, before: &[f64; MAX_PARAMS]) {
        let m0 = self.nominal[0];
        if !(self.theta[0] > -m0 && self.theta[0] <= self.opts.max_payload_kg) {
            self.theta[..BODY_PARAMS].copy_from_slice(&before[..BODY_PARAMS]);
        }
        let e = self.body_estimate();
        let m = m0 + e.mass;
        if m > 0.0 {
            let h =
                Vector3::new(self.nominal[1], self.nominal[2], self.nominal[3]) + e.first_moment;
            let io = self.nominal_inertia_origin() + e.inertia_origin;
            let ic = io + skew_square(&h) / m;
            let eig = ic.symmetric_eigen();
            if eig.eigenvalues.min() < 0.0 {
                let clipped = eig.eigenvalues.map(|v| v.max(0.0));
                let ic = eig.eigenvectors
                    * Matrix3::from_diagonal(&clipped)
                    * eig.eigenvectors.transpose();
                let d = ic - skew_square(&h) / m - self.nominal_inertia_origin();
                self.theta[4] = d[(0, 0)];
                self.theta[5] = 0.5 * (d[(0, 1)] + d[(1, 0)]);
                self.theta[6] = 0.5 * (d[(0, 2)] + d[(2, 0)]);
                self.theta[7] = d[(1, 1)];
                self.theta[8] = 0.5 * (d[(1, 2)] + d[(2, 1)]);
                self.theta[9] = d[(2, 2)];
            }
        }
        if self.opts.friction {
            for k in BODY_PARAMS..self.params {
                self.theta[k] = self.theta[k].max(0.0);
            }
        }
    }

    fn nominal_inertia_origin(&self) -> Matrix3<f64> {
        let v = &self.nominal;
        Matrix3::new(v[4], v[5], v[6], v[5], v[7], v[8], v[6], v[8], v[9])
    }

    /// The current estimate.
    pub fn estimate(&self) -> PayloadEstimate {
        PayloadEstimate {
            mass_sd: self.mass_sd(),
            ..self.body_estimate()
        }
    }

    /// The estimate without its posterior deviation (no factorisation: for the projection).
    fn body_estimate(&self) -> PayloadEstimate {
        let t = &self.theta;
        let mut coulomb = [0.0; MAX_N];
        let mut viscous = [0.0; MAX_N];
        if self.opts.friction {
            for i in 0..self.n {
                coulomb[i] = t[BODY_PARAMS + 2 * i];
                viscous[i] = t[BODY_PARAMS + 2 * i + 1];
            }
        }
        PayloadEstimate {
            mass: t[0],
            first_moment: Vector3::new(t[1], t[2], t[3]),
            inertia_origin: Matrix3::new(t[4], t[5], t[6], t[5], t[7], t[8], t[6], t[8], t[9]),
            coulomb,
            viscous,
            mass_sd: f64::NAN,
        }
    }

    /// The posterior standard deviation of the added mass, `√(A⁻¹)₀₀` (the prior's before the
    /// first update). One factorisation per call, none in the update.
    pub fn mass_sd(&self) -> f64 {
        let mut e0 = Vector::<MAX_PARAMS>::zeros();
        e0[0] = 1.0;
        self.info
            .cholesky()
            .map_or(f64::NAN, |ch| ch.solve(&e0)[0].max(0.0).sqrt())
    }

    /// The residual that a change `e` from the model would make the observer see now (the
    /// regressor observer's columns times `e`), per joint: with the true change, the observer's
    /// [`residual`](Self::residual) up to discretisation.
    pub fn predicted_residual(&self, e: &PayloadEstimate) -> [f64; MAX_N] {
        let io = e.inertia_origin;
        let pi = [
            e.mass,
            e.first_moment.x,
            e.first_moment.y,
            e.first_moment.z,
            io[(0, 0)],
            io[(0, 1)],
            io[(0, 2)],
            io[(1, 1)],
            io[(1, 2)],
            io[(2, 2)],
        ];
        let mut out = [0.0; MAX_N];
        for (i, o) in out.iter_mut().enumerate().take(self.n) {
            for j in 0..BODY_PARAMS {
                *o += self.rj[j][i] * pi[j];
            }
            if self.opts.friction {
                *o += self.fc[i] * e.coulomb[i] + self.fv[i] * e.viscous[i];
            }
        }
        out
    }

    /// The model residual the estimate explains (the observer's `r`), per joint.
    pub fn residual(&self) -> &[f64] {
        &self.observer.residual()[..self.n]
    }

    /// The tip body with the estimated change applied (mass, centre of mass, inertia about it),
    /// or `None` while the estimated body has no mass.
    pub fn corrected_body(&self, nominal: &Body) -> Option<Body> {
        let e = self.body_estimate();
        let m = nominal.mass + e.mass;
        if m <= 0.0 {
            return None;
        }
        let h = nominal.com * nominal.mass + e.first_moment;
        let io = nominal.inertia - nominal.mass * skew_square(&nominal.com) + e.inertia_origin;
        let com = h / m;
        Some(Body {
            mass: m,
            com,
            inertia: io + m * skew_square(&com),
            links: nominal.links.clone(),
        })
    }

    /// Applies the estimated change of the tip body to the model at the state of the last
    /// [`update`](Self::update): `M += Σ_j π̂_j ΔM_j`, `b += Σ_j π̂_j Δb_j` with that state's
    /// columns. Exact for the estimate (the dynamics are linear in π): the model with the
    /// corrected body, without a second evaluation. No allocation.
    pub fn correct(&self, data: &mut ModelData) {
        let n = self.n;
        for j in 0..BODY_PARAMS {
            let p = self.theta[j];
            if p == 0.0 {
                continue;
            }
            for i in 0..n {
                data.bias[i] += p * self.prev_db[j][i];
                for k in 0..n {
                    data.mass[(i, k)] += p * self.prev_dm[j][i][k];
                }
            }
        }
    }

    /// The torque acting on each joint beyond the corrected model, as the estimate sees it at
    /// velocity `qd`: with `friction`, the identified friction `−F̂ σ(θ̇) − D̂ θ̇` (σ: [`friction_sign`]) (zero when
    /// the estimator does not identify friction) plus, with `residual`, what the estimate leaves
    /// unexplained of the observer's residual (`r − Σ r_j π̂_j − Σ f φ̂`: a first-order filtered
    /// disturbance, the momentum observer's estimate for whatever the parameters cannot
    /// express); without `friction`, the residual beyond the body alone (`r − Σ r_j π̂_j`: the
    /// friction too, filtered, as the momentum observer on its own sees it).
    pub fn disturbance(&self, qd: &[f64], residual: bool, friction: bool, out: &mut [f64]) {
        let n = self.n;
        let mut e = self.body_estimate();
        if !friction {
            e.coulomb = [0.0; MAX_N];
            e.viscous = [0.0; MAX_N];
        }
        let predicted = if residual {
            self.predicted_residual(&e)
        } else {
            [0.0; MAX_N]
        };
        let r = self.observer.residual();
        for i in 0..n {
            let f = -e.coulomb[i] * friction_sign(qd[i], self.opts.sign_width[i])
                - e.viscous[i] * qd[i];
            let rest = if residual { r[i] - predicted[i] } else { 0.0 };
            out[i] = f + rest;
        }
    }

    /// What the estimate leaves unexplained of the observer's residual, per joint (N·m or N):
    /// `r − Σ r_j π̂_j − Σ f φ̂` (the residual part of [`disturbance`](Self::disturbance) with
    /// the friction among the columns).
    pub fn unexplained(&self, out: &mut [f64]) {
        let predicted = self.predicted_residual(&self.body_estimate());
        let r = self.observer.residual();
        for (i, o) in out.iter_mut().enumerate().take(self.n) {
            *o = r[i] - predicted[i];
        }
    }

    /// The estimated change of the tip body's parameters, in π order (added mass, first
    /// moment, inertia about the origin: xx, xy, xz, yy, yz, zz).
    pub fn body_change(&self) -> [f64; BODY_PARAMS] {
        let mut v = [0.0; BODY_PARAMS];
        v.copy_from_slice(&self.theta[..BODY_PARAMS]);
        v
    }

    /// The index of the body whose parameters are estimated (the one carrying the tip).
    pub fn body(&self) -> usize {
        self.body
    }

    /// `nominal` with parameter `j` (π order) changed by `delta`: for the coefficient columns
    /// of other evaluations (e.g. a controller's controllable sets), by difference.
    pub fn body_with_change(nominal: &Body, j: usize, delta: f64) -> Body {
        let mut pi = to_pi(nominal);
        pi[j] += delta;
        from_pi(&pi, &nominal.links)
    }

    /// The options it was built with.
    pub fn options(&self) -> &IdentifyOptions {
        &self.opts
    }

    /// Periods since the start (or the last reset) that updated the estimate.
    pub fn updates(&self) -> u64 {
        self.updates
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arm() -> Chain {
        Chain::from_file("models/scara_rrp.urdf", None).unwrap()
    }

    /// `ΔM_j` and `Δb_j` against the model's own CRBA and Newton–Euler with parameter `j`
    /// moved by ±δ (both are linear in π: the central difference is exact up to rounding).
    #[test]
    fn the_columns_are_the_model_s_derivatives_in_each_parameter() {
        let chain = arm();
        let est = PayloadEstimator::new(&chain, IdentifyOptions::default()).unwrap();
        let n = chain.dof();
        let q = [0.3, -1.1, 0.05][..n].to_vec();
        let qd = [0.9, -1.7, 0.2][..n].to_vec();
        let mut data = ModelData::new(&chain);
        data.update(&chain, &q, &qd);
        let mut dm = [[[0.0; MAX_N]; MAX_N]; BODY_PARAMS];
        let mut db = [[0.0; MAX_N]; BODY_PARAMS];
        est.columns(&data, &mut dm, &mut db, &chain);
        let b = est.body;
        let pi = to_pi(&chain.bodies[b]);
        let mut worst = 0.0f64;
        for j in 0..BODY_PARAMS {
            let delta = 1e-3 * pi[j].abs().max(1e-3);
            let eval = |sign: f64| {
                let mut c = chain.clone();
                let mut v = pi;
                v[j] += sign * delta;
                c.bodies[b] = from_pi(&v, &chain.bodies[b].links);
                let mut d = ModelData::new(&c);
                d.update(&c, &q, &qd);
                (d.mass.clone(), d.bias.clone())
            };
            let (mp, bp) = eval(1.0);
            let (mm, bm) = eval(-1.0);
            for i in 0..n {
                let fd = (bp[i] - bm[i]) / (2.0 * delta);
                worst = worst.max((fd - db[j][i]).abs() / (1.0 + fd.abs()));
                for k in 0..n {
                    let fd = (mp[(i, k)] - mm[(i, k)]) / (2.0 * delta);
                    worst = worst.max((fd - dm[j][i][k]).abs() / (1.0 + fd.abs()));
                }
            }
        }
        eprintln!("largest relative difference {worst:e}");
        assert!(worst < 1e-8, "largest relative difference {worst:e}");
    }

    /// `correct` adds the estimate's change to M and b: the model of the chain whose tip body
    /// is [`PayloadEstimator::corrected_body`], up to rounding (the dynamics are linear in π).
    #[test]
    fn the_correction_is_the_model_with_the_corrected_body() {
        let chain = arm();
        let mut est = PayloadEstimator::new(&chain, IdentifyOptions::default()).unwrap();
        let n = chain.dof();
        let (q, qd) = (vec![0.3, -1.1, 0.05], vec![0.9, -1.7, 0.2]);
        let mut data = ModelData::new(&chain);
        data.update(&chain, &q[..n], &qd[..n]);
        est.update(&chain, &data, &qd[..n], &[0.0; 3][..n], 1e-3);
        // A change: 0.3 kg at (0.02, −0.01, 0.03) in the body frame and some inertia.
        let c = Vector3::new(0.02, -0.01, 0.03);
        let change = [
            0.3,
            0.3 * c.x,
            0.3 * c.y,
            0.3 * c.z,
            0.001,
            0.0002,
            -0.0001,
            0.0015,
            0.0003,
            0.002,
        ];
        est.theta[..BODY_PARAMS].copy_from_slice(&change);
        let mut corrected = data.clone();
        est.correct(&mut corrected);
        let b = est.body;
        let mut other = chain.clone();
        other.bodies[b] = est.corrected_body(&chain.bodies[b]).unwrap();
        let mut truth = ModelData::new(&other);
        truth.update(&other, &q[..n], &qd[..n]);
        let mut worst = 0.0f64;
        for i in 0..n {
            worst =
                worst.max((corrected.bias[i] - truth.bias[i]).abs() / (1.0 + truth.bias[i].abs()));
            for k in 0..n {
                let t = truth.mass[(i, k)];
                worst = worst.max((corrected.mass[(i, k)] - t).abs() / (1.0 + t.abs()));
            }
        }
        eprintln!("largest relative difference {worst:e}");
        assert!(worst < 1e-12, "largest relative difference {worst:e}");
    }

    /// The prior's two directions add their variances to the mass's: √(σ_m² + σ_p² + (σ_s m)²).
    #[test]
    fn the_structured_prior_widens_the_directions_it_names() {
        let chain = arm();
        let o = IdentifyOptions {
            prior_mass: 0.05,
            prior_payload_kg: 0.5,
            prior_scale: 0.3,
            ..IdentifyOptions::default()
        };
        let est = PayloadEstimator::new(&chain, o).unwrap();
        let m0 = chain.bodies[est.body].mass;
        let want = (0.05f64.powi(2) + 0.25 + (0.3 * m0).powi(2)).sqrt();
        let got = est.mass_sd();
        eprintln!("prior mass sd {got} against {want}");
        assert!(
            (got - want).abs() < 1e-9 * want,
            "prior mass sd {got} against {want}"
        );
    }

    /// The excitation check: no update while a joint is slower than the band, nor for 3 / K_O
    /// after.
    #[test]
    fn the_excitation_check_skips_the_reversals() {
        let chain = arm();
        let o = IdentifyOptions {
            sign_band: [0.05; MAX_N],
            ..IdentifyOptions::default()
        };
        let mut est = PayloadEstimator::new(&chain, o).unwrap();
        let n = chain.dof();
        let mut data = ModelData::new(&chain);
        let q = [0.3, -1.1, 0.05];
        let dt = 1e-3;
        let hold = (3.0 / (o.observer_gain * dt)).ceil() as u64;
        let mut step = |qd: [f64; 3]| {
            data.update(&chain, &q[..n], &qd[..n]);
            est.update(&chain, &data, &qd[..n], &[0.1; 3][..n], dt);
            est.updates()
        };
        for _ in 0..50 {
            assert_eq!(step([0.9, 0.01, 0.2]), 0, "an update while joint 2 is slow");
        }
        let mut first = None;
        for k in 1..=100u64 {
            if step([0.9, -0.7, 0.2]) > 0 && first.is_none() {
                first = Some(k);
            }
        }
        assert_eq!(
            first,
            Some(hold + 1),
            "the first update after the band (hold {hold})"
        );
    }
}
