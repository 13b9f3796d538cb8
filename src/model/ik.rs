//! Inverse kinematics of the tip: joint positions `θ` that put the first n task coordinates at a
//! task point (n = the chain's joints, at most [`super::MAX_DOF`] = 4: the tip's x, y, z, then
//! the tool yaw ψ), by iterations on the residual `e = x_target − x(θ)` (its yaw row wrapped
//! to (−π, π]) with the task Jacobian `J2` (its n × n block). The loop runs on 3 × 3 matrices
//! for n ≤ 3 (their bits as before the fourth coordinate) and on 4 × 4 ones for n = 4.
//!
//! Both users share the residual, the Jacobian and the loop; each keeps its own step, so that
//! its figures stay what they are:
//!
//! - [`damped_least_squares`], the planner's ([`crate::plan::sampler::Sampler`]): from a
//!   neighbour's `θ`, robust where the seed is far or the arm near a singularity;
//! - [`newton`], the time-scaling baselines' (`time-scaling`, `controllable-set`): a few plain
//!   Newton steps from the previous reference.

use nalgebra::{Const, DimMin, SMatrix, SVector};

use super::{kinematics, Chain, ModelData};

/// The iterations did not reach the target: the smallest residual `|e|` they saw, m (∞ where
/// none was finite).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkMiss {
    pub miss: f64,
}

/// The residual at one `θ`, on D × D matrices (D = 3 for n ≤ 3, 4 for n = 4).
struct Residual<const D: usize> {
    /// `x_target − x(θ)` on the n task rows (0 below).
    e: SVector<f64, D>,
    /// `|e|`.
    norm: f64,
    /// The n × n block of `J2`, the identity outside it.
    j: SMatrix<f64, D, D>,
}

/// An angle wrapped to (−π, π].
fn wrap(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if a > -PI && a <= PI {
        a
    } else {
        a - TAU * ((a + PI) / TAU).floor()
    }
}

/// Evaluates the tip and `J2` at `q` (n entries) into `data` and the residual from `target`.
fn residual<const D: usize>(
    chain: &Chain,
    data: &mut ModelData,
    q: &[f64],
    target: &[f64],
) -> Residual<D> {
    let n = q.len();
    kinematics::tip_and_jacobian(chain, data, q);
    let mut e = SVector::<f64, D>::zeros();
    let mut j = SMatrix::<f64, D, D>::identity();
    for r in 0..n {
        e[r] = if r < 3 {
            target[r] - data.tip[r]
        } else {
            wrap(target[r] - data.tip_yaw)
        };
        for c in 0..n {
            j[(r, c)] = data.jacobian[(r, c)];
        }
    }
    Residual {
        norm: e.norm(),
        e,
        j,
    }
}

/// The loop both methods share: at most `iterations` times, the residual at `q` (n entries,
/// updated); done when `|e| < tol`; stopped by a non-finite residual or a step that cannot be
/// taken (`step` gives `None`); else `q += step` (its n first entries). `Err` carries the
/// smallest `|e|` seen.
fn iterate<const D: usize>(
    chain: &Chain,
    data: &mut ModelData,
    target: &[f64],
    q: &mut [f64],
    (iterations, tol): (usize, f64),
    mut step: impl FnMut(&Residual<D>) -> Option<SVector<f64, D>>,
) -> Result<(), f64> {
    let n = q.len();
    let mut best = f64::INFINITY;
    for _ in 0..iterations {
        let r = residual::<D>(chain, data, q, target);
        if !r.norm.is_finite() {
            break;
        }
        best = best.min(r.norm);
        if r.norm < tol {
            return Ok(());
        }
        let Some(d) = step(&r) else { break };
        for k in 0..n {
            q[k] += d[k];
        }
    }
    Err(best)
}

/// Damped least squares from `q` (n entries, updated to the solution): up to 200 steps
/// `Δ = Jᵀ (J Jᵀ + μ² I)⁻¹ e` with `μ = 10⁻⁶ |e|`, each at most 0.3 (rad or m) long, until
/// `|e| < 10⁻¹³`; a run that ends otherwise is accepted where it came within `10⁻¹⁰` m.
pub fn damped_least_squares(
    chain: &Chain,
    data: &mut ModelData,
    target: &[f64],
    q: &mut [f64],
) -> Result<(), IkMiss> {
    damped_least_squares_placed(chain, data, target, q).map(|_| ())
}

/// [`damped_least_squares`], saying whether `data` holds the frames and `J2` at the returned
/// `q` ([`kinematics::tip_and_jacobian`]'s: true where the residual there fell below the
/// tolerance, the loop's last evaluation; false where a run came within `10⁻¹⁰` m otherwise),
/// so that a caller can skip evaluating them again.
pub fn damped_least_squares_placed(
    chain: &Chain,
    data: &mut ModelData,
    target: &[f64],
    q: &mut [f64],
) -> Result<bool, IkMiss> {
    if q.len() <= 3 {
        dls::<3>(chain, data, target, q)
    } else {
        dls::<4>(chain, data, target, q)
    }
}

/// [`damped_least_squares_placed`] on D × D matrices.
fn dls<const D: usize>(
    chain: &Chain,
    data: &mut ModelData,
    target: &[f64],
    q: &mut [f64],
) -> Result<bool, IkMiss>
where
    Const<D>: DimMin<Const<D>, Output = Const<D>>,
{
    let n = q.len();
    let solved = iterate::<D>(chain, data, target, q, (200, 1e-13), |r| {
        let mut jj = SMatrix::<f64, D, D>::identity();
        let mut jt = SMatrix::<f64, D, D>::zeros();
        for row in 0..n {
            for c in 0..n {
                jt[(c, row)] = r.j[(row, c)];
            }
        }
        let j = jt.transpose();
        let mu2 = (1e-6 * r.norm).powi(2).max(1e-30);
        let jjt = j * jt;
        for row in 0..n {
            for c in 0..n {
                jj[(row, c)] = jjt[(row, c)] + if row == c { mu2 } else { 0.0 };
            }
        }
        let inv = jj.try_inverse()?;
        let mut d = jt * (inv * r.e);
        for k in n..D {
            d[k] = 0.0;
        }
        let norm = d.norm();
        if norm > 0.3 {
            d *= 0.3 / norm;
        }
        Some(d)
    });
    match solved {
        Ok(()) => Ok(true),
        Err(best) if best < 1e-10 => Ok(false),
        Err(best) => Err(IkMiss { miss: best }),
    }
}

/// Newton from `q` (n entries, updated to the solution): up to 20 steps `Δ = J⁻¹ e` until
/// `|e| < 10⁻¹²`; a singular `J` or a non-finite residual fails.
pub fn newton(
    chain: &Chain,
    data: &mut ModelData,
    target: &[f64],
    q: &mut [f64],
) -> Result<(), IkMiss> {
    if q.len() <= 3 {
        newton_in::<3>(chain, data, target, q)
    } else {
        newton_in::<4>(chain, data, target, q)
    }
}

/// [`newton`] on D × D matrices.
fn newton_in<const D: usize>(
    chain: &Chain,
    data: &mut ModelData,
    target: &[f64],
    q: &mut [f64],
) -> Result<(), IkMiss>
where
    Const<D>: DimMin<Const<D>, Output = Const<D>>,
{
    iterate::<D>(chain, data, target, q, (20, 1e-12), |r| {
        r.j.try_inverse().map(|inv| inv * r.e)
    })
    .map_err(|best| IkMiss { miss: best })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arm() -> Chain {
        Chain::from_file("models/scara.urdf", None).expect("the SCARA model")
    }

    #[test]
    fn both_methods_put_the_tip_on_the_target() {
        let chain = arm();
        let n = chain.dof();
        let mut data = ModelData::new(&chain);
        let goal = [0.4, 0.9][..n].to_vec();
        kinematics::tip_and_jacobian(&chain, &mut data, &goal);
        let target: Vec<f64> = (0..n).map(|r| data.tip[r]).collect();
        for method in [damped_least_squares, newton] {
            let mut q = vec![0.3, 1.0][..n].to_vec();
            method(&chain, &mut data, &target, &mut q).unwrap();
            kinematics::tip_and_jacobian(&chain, &mut data, &q);
            for r in 0..n {
                assert!((data.tip[r] - target[r]).abs() < 1e-10, "{q:?}");
            }
        }
    }

    #[test]
    fn an_unreachable_target_is_a_miss_with_its_distance() {
        let chain = arm();
        let n = chain.dof();
        let mut data = ModelData::new(&chain);
        let target = vec![10.0; n];
        let mut q = vec![0.3; n];
        let miss = damped_least_squares(&chain, &mut data, &target, &mut q).unwrap_err();
        assert!(miss.miss > 1.0 && miss.miss.is_finite(), "{miss:?}");
    }
}
