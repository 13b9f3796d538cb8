//! The distributions of a Monte Carlo study and the parameters of each run, drawn from
//! `(seed, run index)` alone so that any run can be reproduced on its own, in any order, on any
//! thread or machine.

use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::plant::{Friction, PlantOptions, DRIVE_KEYS};
use crate::scenario::{MonteCarloSpec, Range, ScenarioError};
use crate::sim::Disturbances;

/// The `[montecarlo]` table of a scenario (with `runs` and `seed` possibly overridden on the
/// command line): uniform `[min, max]` ranges; an absent range keeps the scenario's value.
/// Its rules, also against the scenario it varies, are the scenario's
/// ([`MonteCarloSpec::check`]).
pub type Distributions = MonteCarloSpec;

impl Distributions {
    /// Checks that every start point the `normal_offset_m` range can draw is reachable, as a
    /// single run with that offset requires (its ends and 15 points between them): a range
    /// that would make runs fail is refused before any run, naming the value.
    pub fn check_reachable(&self, prep: &crate::bench::Prepared) -> Result<(), ScenarioError> {
        let Some([lo, hi]) = self.normal_offset_m else {
            return Ok(());
        };
        const POINTS: usize = 17;
        for k in 0..POINTS {
            let v = lo + (hi - lo) * k as f64 / (POINTS - 1) as f64;
            let mut offset = prep.scenario.normal_offset.clone();
            if let Some(first) = offset.first_mut() {
                *first = v;
            }
            prep.initial_state(&offset).map_err(|e| {
                ScenarioError::new(
                    &prep.scenario.file,
                    "montecarlo.normal_offset_m",
                    format!(
                        "[{lo}, {hi}] can draw {v}, which a single run refuses: {}",
                        e.message
                    ),
                )
            })?;
        }
        Ok(())
    }
}

/// The parameters of one Monte Carlo run. `None`: the scenario's own value (no range given).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_scale: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub payload_kg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal_offset_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_noise_std: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensor_noise_q_std: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensor_noise_qd_std: Option<f64>,
    /// Seed of the run's torque and sensor noise (< 2⁶³, so a TOML integer holds it).
    pub disturbance_seed: u64,
    /// The drive and sensor options of the run (`None`: the scenario's).
    #[serde(flatten, default)]
    pub drive: DriveSample,
}

/// The drawn drive options of one run, in the order of [`DRIVE_KEYS`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct DriveSample {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delay_periods: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuator_bandwidth_hz: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_slew_rate: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encoder_counts_per_rev: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encoder_resolution_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_filter_hz: Option<f64>,
}

impl DriveSample {
    fn slots(&mut self) -> [(&'static str, &mut Option<f64>); 6] {
        [
            ("delay_periods", &mut self.delay_periods),
            ("actuator_bandwidth_hz", &mut self.actuator_bandwidth_hz),
            ("torque_slew_rate", &mut self.torque_slew_rate),
            ("encoder_counts_per_rev", &mut self.encoder_counts_per_rev),
            ("encoder_resolution_m", &mut self.encoder_resolution_m),
            ("velocity_filter_hz", &mut self.velocity_filter_hz),
        ]
    }

    /// `(key, value)` of each drawn option, in [`DRIVE_KEYS`] order.
    pub fn values(&self) -> Vec<(&'static str, f64)> {
        let mut copy = *self;
        copy.slots()
            .into_iter()
            .filter_map(|(k, v)| v.map(|v| (k, v)))
            .collect()
    }
}

impl Sample {
    /// The parameters of run `index`: a ChaCha8 generator keyed by `seed` on stream `index`;
    /// six uniforms in a fixed order (one per parameter, drawn whether or not it has a range, so
    /// adding a range changes no other parameter), then the noise seed.
    pub fn draw(d: &Distributions, index: usize) -> Sample {
        let mut rng = ChaCha8Rng::seed_from_u64(d.seed);
        rng.set_stream(index as u64);
        let mut uniform = |r: Option<Range>| {
            let u: f64 = rng.random();
            r.map(|[lo, hi]| lo + (hi - lo) * u)
        };
        let friction_scale = uniform(d.friction_scale);
        let payload_kg = uniform(d.payload_kg);
        let normal_offset_m = uniform(d.normal_offset_m);
        let torque_noise_std = uniform(d.torque_noise_std);
        let sensor_noise_q_std = uniform(d.sensor_noise_q_std);
        let sensor_noise_qd_std = uniform(d.sensor_noise_qd_std);
        let disturbance_seed = rng.next_u64() >> 1;
        // The drive options after the noise seed (so studies without them draw as before):
        // one uniform each, in DRIVE_KEYS order, drawn whether or not it has a range; an
        // integer key takes each whole number of [min, max] with equal probability.
        let mut drive = DriveSample::default();
        for ((key, slot), (_, integer)) in drive.slots().into_iter().zip(DRIVE_KEYS) {
            let u: f64 = rng.random();
            *slot = d.drive.get(key).map(|[lo, hi]| {
                if integer {
                    (lo + (hi - lo + 1.0) * u).floor().min(hi)
                } else {
                    lo + (hi - lo) * u
                }
            });
        }
        Sample {
            friction_scale,
            payload_kg,
            normal_offset_m,
            torque_noise_std,
            sensor_noise_q_std,
            sensor_noise_qd_std,
            disturbance_seed,
            drive,
        }
    }

    /// The plant options of the run.
    pub fn plant(&self, base: &PlantOptions) -> PlantOptions {
        let mut p = *base;
        if let Some(scale) = self.friction_scale {
            p.friction = Friction::Urdf { scale };
        }
        if let Some(m) = self.payload_kg {
            p.payload_kg = m;
        }
        for (key, v) in self.drive.values() {
            // The range ends were checked with the same rule at load: any draw is valid.
            let _ = p.drive.set(key, v);
        }
        p
    }

    /// The initial normal offset of the run (the sampled value replaces the first component).
    pub fn offset(&self, base: &[f64]) -> Vec<f64> {
        let mut o = base.to_vec();
        if let (Some(v), Some(first)) = (self.normal_offset_m, o.first_mut()) {
            *first = v;
        }
        o
    }

    /// The disturbances of the run.
    pub fn disturbances(&self, base: &Disturbances) -> Disturbances {
        Disturbances {
            torque_noise_std: self.torque_noise_std.unwrap_or(base.torque_noise_std),
            sensor_noise_q_std: self.sensor_noise_q_std.unwrap_or(base.sensor_noise_q_std),
            sensor_noise_qd_std: self.sensor_noise_qd_std.unwrap_or(base.sensor_noise_qd_std),
            seed: self.disturbance_seed,
        }
    }

    /// The scenario overrides that replay this run (dotted key → value).
    pub fn overrides(&self, base_offset: &[f64]) -> Vec<(String, toml::Value)> {
        let mut out = Vec::new();
        let mut put = |k: &str, v: Option<f64>| {
            if let Some(v) = v {
                out.push((k.to_string(), toml::Value::Float(v)));
            }
        };
        put("plant.friction_scale", self.friction_scale);
        put("plant.payload_kg", self.payload_kg);
        put("disturbance.torque_noise_std", self.torque_noise_std);
        put("disturbance.sensor_noise_q_std", self.sensor_noise_q_std);
        put("disturbance.sensor_noise_qd_std", self.sensor_noise_qd_std);
        for (key, v) in self.drive.values() {
            out.push((format!("plant.{key}"), crate::study::toml_number(v)));
        }
        if self.normal_offset_m.is_some() {
            let o = self.offset(base_offset);
            let v = if o.len() == 1 {
                toml::Value::Float(o[0])
            } else {
                toml::Value::Array(o.into_iter().map(toml::Value::Float).collect())
            };
            out.push(("initial.normal_offset_m".into(), v));
        }
        out.push((
            "disturbance.seed".into(),
            toml::Value::Integer(self.disturbance_seed as i64),
        ));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dist() -> Distributions {
        Distributions {
            runs: 10,
            seed: 7,
            friction_scale: Some([0.5, 1.5]),
            payload_kg: Some([0.0, 0.5]),
            normal_offset_m: None,
            torque_noise_std: None,
            sensor_noise_q_std: None,
            sensor_noise_qd_std: None,
            drive: Default::default(),
            mismatch: Default::default(),
        }
    }

    #[test]
    fn a_run_depends_on_seed_and_index_only() {
        let d = dist();
        assert_eq!(Sample::draw(&d, 3), Sample::draw(&d, 3));
        assert_ne!(Sample::draw(&d, 3), Sample::draw(&d, 4));
        let s = Sample::draw(&d, 3);
        let f = s.friction_scale.unwrap();
        assert!((0.5..1.5).contains(&f));
        assert!(s.normal_offset_m.is_none());
        // Adding a range leaves the other parameters as they were.
        let mut wider = d.clone();
        wider.torque_noise_std = Some([0.0, 0.01]);
        let t = Sample::draw(&wider, 3);
        assert_eq!(t.friction_scale, s.friction_scale);
        assert_eq!(t.disturbance_seed, s.disturbance_seed);
    }
}
