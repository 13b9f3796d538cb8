//! The keys a scenario file may hold, read from the loader's own serde structs (`raw.rs`): the
//! field lists their `#[serde(deny_unknown_fields)]` checks a file against, so the list cannot
//! miss a key the loader accepts nor name one it refuses. The user guide's key reference
//! (`docs/guide/scenario-keys.md`) is tested against it.

use std::fmt;

use serde::de::{self, Deserialize, Deserializer, Visitor};

use super::raw::{
    RawDisturbance, RawEvent, RawInitial, RawMonteCarlo, RawPath, RawPlan, RawPlant, RawRobot,
    RawScenario, RawSim,
};
use crate::plant::{Mismatch, MismatchRanges};

/// What the probe deserializer hands back: the field list of the struct it was asked for.
#[derive(Debug)]
struct Probed(Option<&'static [&'static str]>);

impl fmt::Display for Probed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "field probe")
    }
}

impl std::error::Error for Probed {}

impl de::Error for Probed {
    fn custom<T: fmt::Display>(_: T) -> Self {
        Probed(None)
    }
}

/// A deserializer that answers every request with an error, and a struct's request with the
/// struct's own field names (serde's derive passes them to `deserialize_struct`).
struct FieldProbe;

impl<'de> Deserializer<'de> for FieldProbe {
    type Error = Probed;

    fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Probed> {
        Err(Probed(None))
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        fields: &'static [&'static str],
        _visitor: V,
    ) -> Result<V::Value, Probed> {
        Err(Probed(Some(fields)))
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        option unit unit_struct newtype_struct seq tuple tuple_struct map enum identifier
        ignored_any
    }
}

/// The field names serde's derive gave `T` (renames applied).
fn fields<'de, T: Deserialize<'de>>() -> &'static [&'static str] {
    match T::deserialize(FieldProbe) {
        Err(Probed(Some(fields))) => fields,
        _ => unreachable!("a derived struct asks for its fields"),
    }
}

/// Every key a scenario file may hold, dotted, in the order the loader's structs declare them:
/// `name`, `robot.urdf`, …, `plant.events[].time` (a key of each `[[plant.events]]` entry),
/// `plant.mismatch.mass_scale` (a table by link or joint name), `controller.<name>` (a table
/// per controller, its keys the kind's: [`crate::control::ControllerKind`]) and
/// `expect.<controller>.<metric>` (a bound per metric).
///
/// ```
/// let keys = pathtrack::scenario::keys();
/// assert!(keys.iter().any(|k| k == "path.blend_radius"));
/// assert!(keys.iter().any(|k| k == "plant.events[].force"));
/// assert!(!keys.iter().any(|k| k == "path.radius_m"));
/// ```
pub fn keys() -> Vec<String> {
    let mut out = Vec::new();
    for &top in fields::<RawScenario>() {
        let section: Option<&'static [&'static str]> = match top {
            "robot" => Some(fields::<RawRobot>()),
            "path" => Some(fields::<RawPath>()),
            "plan" => Some(fields::<RawPlan>()),
            "plant" => Some(fields::<RawPlant>()),
            "initial" => Some(fields::<RawInitial>()),
            "sim" => Some(fields::<RawSim>()),
            "disturbance" => Some(fields::<RawDisturbance>()),
            "montecarlo" => Some(fields::<RawMonteCarlo>()),
            _ => None,
        };
        match (top, section) {
            ("controller", _) => out.push("controller.<name>".to_string()),
            ("expect", _) => out.push("expect.<controller>.<metric>".to_string()),
            (_, None) => out.push(top.to_string()),
            (_, Some(keys)) => {
                for &key in keys {
                    let sub: Option<&'static [&'static str]> = match (top, key) {
                        ("plant", "mismatch") => Some(fields::<Mismatch>()),
                        ("plant", "events") => Some(fields::<RawEvent>()),
                        ("montecarlo", "mismatch") => Some(fields::<MismatchRanges>()),
                        _ => None,
                    };
                    match sub {
                        None => out.push(format!("{top}.{key}")),
                        Some(subkeys) => {
                            let list = if key == "events" { "[]" } else { "" };
                            for &k in subkeys {
                                out.push(format!("{top}.{key}{list}.{k}"));
                            }
                        }
                    }
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_listed_is_accepted_and_a_neighbour_is_refused() {
        let keys = keys();
        // The list is the loader's: a key of the list in its section is accepted by serde, the
        // same key misspelt is refused.
        let robot = fields::<RawRobot>();
        assert!(robot.contains(&"urdf") && robot.contains(&"locked_joints"));
        assert!(
            keys.contains(&"path.type".to_string()),
            "the rename of `kind` applies"
        );
        assert!(!keys.iter().any(|k| k == "path.kind"));
        let ok: Result<RawSim, _> = toml::from_str("tail_s = 0.1");
        assert!(ok.is_ok());
        let bad: Result<RawSim, _> = toml::from_str("tail = 0.1");
        assert!(bad.is_err());
        for k in &keys {
            assert_eq!(
                keys.iter().filter(|o| *o == k).count(),
                1,
                "{k} listed once"
            );
        }
    }
}
