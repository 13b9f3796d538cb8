//! Sweep axes (`--set KEY=V1,V2,..`) and their cartesian product.

use serde::{Deserialize, Serialize};

use super::StudyError;

/// First components of the keys that change the plan: a sweep re-plans only when one of these
/// changes (URDF, tip, IK seed, path, planner options).
pub const PLAN_SECTIONS: [&str; 3] = ["plan", "path", "robot"];

/// One swept scenario key and its values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// The key as given, dotted (`controller.arai-tachi.omega`); a `*` component stands for
    /// every table at that level (`controller.*.omega`: the ω of every controller).
    pub key: String,
    /// The scenario keys it sets, `*` expanded against the scenario, in file order.
    pub keys: Vec<String>,
    /// The values, in the order given.
    pub values: Vec<f64>,
}

impl Axis {
    /// Parses `KEY=V1,V2,..` against the scenario document `doc` (to expand `*`). Whether the
    /// key names a numeric field is checked when the overrides are applied.
    pub fn parse(arg: &str, doc: &toml::Table) -> Result<Axis, StudyError> {
        let err = |message: String| StudyError::Axis {
            arg: arg.to_string(),
            message,
        };
        let (key, list) = arg.split_once('=').ok_or_else(|| {
            err("must be KEY=V1,V2,.. (e.g. controller.arai-tachi.omega=15,30,60)".into())
        })?;
        let key = key.trim();
        if key.is_empty() || key.split('.').any(|p| p.trim().is_empty()) {
            return Err(err(format!("'{key}' is not a dotted scenario key")));
        }
        let values = parse_values(list).map_err(err)?;
        if values.is_empty() {
            return Err(err("needs at least one value".into()));
        }
        for (i, v) in values.iter().enumerate() {
            if values[..i].contains(v) {
                return Err(err(format!("{v} is given twice")));
            }
        }
        let parts: Vec<&str> = key.split('.').collect();
        let mut keys = Vec::new();
        expand(doc, &parts, String::new(), &mut keys);
        if keys.is_empty() {
            return Err(err(format!("'{key}': no scenario table matches the '*'")));
        }
        Ok(Axis {
            key: key.to_string(),
            keys,
            values,
        })
    }

    /// Whether the axis changes the plan.
    pub fn is_plan_axis(&self) -> bool {
        self.keys.iter().any(|k| {
            let first = k.split('.').next().unwrap_or_default();
            PLAN_SECTIONS.contains(&first)
        })
    }
}

/// Parses `V1,V2,..`: finite numbers (also the command line's `--q θ1,θ2,..`).
pub fn parse_values(list: &str) -> Result<Vec<f64>, String> {
    list.split(',')
        .map(|v| {
            let v = v.trim();
            v.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("'{v}' is not a finite number"))
        })
        .collect()
}

/// Expands `*` components of `parts` against the tables of `doc`.
fn expand(doc: &toml::Table, parts: &[&str], prefix: String, out: &mut Vec<String>) {
    let join = |p: &str| {
        if prefix.is_empty() {
            p.to_string()
        } else {
            format!("{prefix}.{p}")
        }
    };
    match parts {
        [] => {}
        [last] if *last != "*" => out.push(join(last)),
        [first, rest @ ..] if *first == "*" => {
            for (name, v) in doc {
                if let toml::Value::Table(t) = v {
                    if rest.is_empty() {
                        out.push(join(name));
                    } else {
                        expand(t, rest, join(name), out);
                    }
                }
            }
        }
        [first, rest @ ..] => match doc.get(*first) {
            Some(toml::Value::Table(t)) => expand(t, rest, join(first), out),
            // Absent or not a table: let the override report it with the full key (a `*`
            // below it matches nothing).
            _ if rest.contains(&"*") => {}
            _ => out.push(join(&parts.join("."))),
        },
    }
}

/// A TOML value for a swept number: an integer when it is whole (so integer fields such as
/// `plan.resolution` take it; float fields accept integers too), else a float.
pub fn toml_number(v: f64) -> toml::Value {
    if v.fract() == 0.0 && v.abs() < 9.0e15 {
        toml::Value::Integer(v as i64)
    } else {
        toml::Value::Float(v)
    }
}

/// The cartesian product of sweep axes; point `i` in row-major order (the last axis varies
/// fastest).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepGrid {
    pub axes: Vec<Axis>,
}

impl SweepGrid {
    /// Number of combinations.
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// Whether the grid has no points.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The axis values of combination `i`, one per axis.
    pub fn values(&self, i: usize) -> Vec<f64> {
        let mut rest = i;
        let mut out = vec![0.0; self.axes.len()];
        for (a, axis) in self.axes.iter().enumerate().rev() {
            let n = axis.values.len();
            out[a] = axis.values[rest % n];
            rest /= n;
        }
        out
    }

    /// The scenario overrides of combination `i`.
    pub fn overrides(&self, i: usize) -> Vec<(String, toml::Value)> {
        self.axes
            .iter()
            .zip(self.values(i))
            .flat_map(|(axis, v)| axis.keys.iter().map(move |k| (k.clone(), toml_number(v))))
            .collect()
    }

    /// The part of combination `i` that decides its plan (the values of the plan axes).
    pub fn plan_key(&self, i: usize) -> Vec<u64> {
        self.axes
            .iter()
            .zip(self.values(i))
            .filter(|(a, _)| a.is_plan_axis())
            .map(|(_, v)| v.to_bits())
            .collect()
    }

    /// Whether any axis changes the plan.
    pub fn has_plan_axis(&self) -> bool {
        self.axes.iter().any(Axis::is_plan_axis)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc() -> toml::Table {
        toml::from_str(
            "[plan]\nresolution = 500\n[controller.a]\nomega = 1.0\n[controller.b]\nomega = 2.0\n",
        )
        .unwrap()
    }

    #[test]
    fn wildcards_expand_over_tables() {
        let a = Axis::parse("controller.*.omega=10,20", &doc()).unwrap();
        assert_eq!(a.keys, ["controller.a.omega", "controller.b.omega"]);
        assert!(!a.is_plan_axis());
        assert!(Axis::parse("plan.resolution=100", &doc())
            .unwrap()
            .is_plan_axis());
    }

    #[test]
    fn grid_is_row_major() {
        let d = doc();
        let g = SweepGrid {
            axes: vec![
                Axis::parse("plan.resolution=100,200", &d).unwrap(),
                Axis::parse("controller.a.omega=1,2,3", &d).unwrap(),
            ],
        };
        assert_eq!(g.len(), 6);
        assert_eq!(g.values(0), [100.0, 1.0]);
        assert_eq!(g.values(4), [200.0, 2.0]);
        assert_eq!(g.plan_key(4), g.plan_key(5));
        assert_ne!(g.plan_key(0), g.plan_key(5));
    }

    #[test]
    fn bad_axes_are_rejected() {
        let d = doc();
        for arg in [
            "controller.a.omega",
            "=1",
            "controller.a.omega=x",
            "controller.a.omega=1,1",
            "nothing.*.x=1",
        ] {
            assert!(Axis::parse(arg, &d).is_err(), "{arg}");
        }
    }
}
