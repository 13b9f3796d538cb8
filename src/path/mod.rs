//! Path-coordinate maps (method §1): `q = g(p)`, `p = [xᵀ s]ᵀ`, with the desired path the line
//! `x = x_d`, `s0 ≤ s ≤ sf`.
//!
//! Task coordinates `q ∈ Rⁿ` are the first n components of the tip position in the base frame
//! (x, y for a planar arm; x, y, z for n = 3).

mod circle;
mod cylinder;
pub mod dynamics;
mod error;
mod segment;

pub use circle::Circle;
pub use cylinder::Cylinder;
pub use dynamics::{DynamicsError, PathDynamics};
pub use error::PathError;
pub use segment::Segment;

use nalgebra::DMatrix;

/// A path-coordinate map. `p` slices have length `dim()`: `p[..dim−1]` is x, `p[dim−1]` is s.
pub trait PathMap: Send + Sync + std::fmt::Debug {
    /// n, the number of task and path coordinates.
    fn dim(&self) -> usize;
    /// `[s0, sf]`.
    fn s_range(&self) -> (f64, f64);
    /// The desired normal coordinates `x_d` (length n − 1).
    fn x_d(&self) -> &[f64];
    /// `q = g(p)`.
    fn point(&self, p: &[f64], q: &mut [f64]);
    /// `J1 = ∂g/∂p` (n × n).
    fn jacobian(&self, p: &[f64], j1: &mut DMatrix<f64>);
    /// `J̇1 ṗ` (length n).
    fn bias(&self, p: &[f64], pd: &[f64], out: &mut [f64]);
    /// The inverse map, task point → path coordinates; among the periodic copies of s it
    /// picks the one nearest `s_hint`. Fails where the map is singular (the centre of a
    /// circle).
    fn coords(&self, q: &[f64], s_hint: f64, p: &mut [f64]) -> Result<(), PathError>;
    /// Length of the desired path in task space, m.
    fn length(&self) -> f64;
    /// Arc length from s0 to `s` along the desired path, m.
    fn arc_length(&self, s: f64) -> f64;
    /// A short description for tables.
    fn describe(&self) -> String;

    /// A point of the desired path (x = x_d) at `s`.
    fn desired_point(&self, s: f64, q: &mut [f64]) {
        let n = self.dim();
        let mut p = [0.0; 4];
        p[..n - 1].copy_from_slice(self.x_d());
        p[n - 1] = s;
        self.point(&p[..n], q);
    }

    /// `λ = (s − s0)/(sf − s0)` (method §4.4).
    fn progress(&self, s: f64) -> f64 {
        let (s0, sf) = self.s_range();
        (s - s0) / (sf - s0)
    }

    /// The desired path sampled at `count + 1` points, as task points padded to 3-D with
    /// `z` for planar paths.
    fn polyline(&self, count: usize, z: f64) -> Vec<[f64; 3]> {
        let (s0, sf) = self.s_range();
        let n = self.dim();
        (0..=count)
            .map(|k| {
                let s = s0 + (sf - s0) * k as f64 / count as f64;
                let mut q = [0.0; 3];
                self.desired_point(s, &mut q[..n]);
                if n == 2 {
                    q[2] = z;
                }
                q
            })
            .collect()
    }
}

/// Unwraps an angle-like coordinate of period `period` to the copy nearest `hint`.
pub(crate) fn nearest_copy(s: f64, hint: f64, period: f64) -> f64 {
    s + period * ((hint - s) / period).round()
}
