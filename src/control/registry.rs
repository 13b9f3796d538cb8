//! The registry of controller kinds: what a scenario's `kind = "…"` names.
//!
//! A kind parses its `[controller.<name>]` table (every key but `kind`) into a config, checked
//! once at load, and builds a [`Controller`] from that config and a [`ControllerContext`] for
//! each run. The built-in kinds (`arai-tachi`, `computed-torque`, `time-scaling`, `process`)
//! enter the registry on first use by the same insertion as [`register`], and are looked up
//! like any user kind: there is no other path from a scenario to a controller. A user's
//! binary registers its own kinds before loading scenarios, then calls [`crate::cli::main`]
//! for the whole command line (`examples/custom_controller.rs`).

use std::fmt::Debug;
use std::path::Path;
use std::sync::{Arc, OnceLock, RwLock};

use super::kind::{ErasedConfig, ErasedKind};
use super::{builtin_kinds, process};
use super::{
    BuildError, ConfigError, Controller, ControllerContext, ControllerKind, ControllerTable,
};

/// A controller of a scenario: its kind and its parsed config (and the table it came from).
#[derive(Clone)]
pub struct ControllerSpec {
    kind: Arc<dyn ErasedKind>,
    config: Arc<dyn ErasedConfig>,
    table: toml::Table,
}

impl ControllerSpec {
    /// Parses controller `name`'s table with the registered kind its `kind` key (default: the
    /// name) names.
    pub fn parse(name: &str, table: &toml::Table, base: &Path) -> Result<Self, ConfigError> {
        let kind_name = match table.get("kind") {
            None => name.to_string(),
            Some(toml::Value::String(s)) => s.clone(),
            Some(other) => {
                return Err(ConfigError::new("kind", format!("{other} is not a string")))
            }
        };
        let Some(kind) = lookup(&kind_name) else {
            return Err(ConfigError::new(
                "kind",
                format!("'{kind_name}' is not a controller ({})", kinds().join(", ")),
            ));
        };
        let mut t = ControllerTable::new(name, kind.kind(), table, base);
        let config = kind.parse(&mut t)?;
        Ok(ControllerSpec {
            kind,
            config,
            table: table.clone(),
        })
    }
    /// The kind's name.
    pub fn kind(&self) -> &'static str {
        self.kind.kind()
    }
    /// The parsed config, if it is a `T` (e.g. [`super::AraiTachiGains`]).
    pub fn config<T: 'static>(&self) -> Option<&T> {
        // Through the trait object, not the blanket impl on the `Arc` itself.
        (*self.config).as_any().downcast_ref()
    }
    /// The table as written.
    pub fn table(&self) -> &toml::Table {
        &self.table
    }
    /// A fresh controller for one run.
    pub fn build(
        &self,
        name: &str,
        ctx: &ControllerContext,
    ) -> Result<Box<dyn Controller>, BuildError> {
        self.kind.build(name, self.config.as_ref(), ctx)
    }
}

impl Debug for ControllerSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ControllerSpec")
            .field("kind", &self.kind())
            .field("config", &self.config)
            .finish()
    }
}

/// Two specs are equal when they are of the same kind and written the same.
impl PartialEq for ControllerSpec {
    fn eq(&self, other: &Self) -> bool {
        self.kind() == other.kind() && self.table == other.table
    }
}

fn global() -> &'static RwLock<Vec<Arc<dyn ErasedKind>>> {
    static REGISTRY: OnceLock<RwLock<Vec<Arc<dyn ErasedKind>>>> = OnceLock::new();
    REGISTRY.get_or_init(|| {
        let lock = RwLock::new(Vec::new());
        insert(&lock, Arc::new(builtin_kinds::AraiTachiKind));
        insert(&lock, Arc::new(builtin_kinds::ComputedTorqueKind));
        insert(&lock, Arc::new(builtin_kinds::TimeScalingKind));
        insert(&lock, Arc::new(builtin_kinds::ControllableSetKind));
        insert(&lock, Arc::new(builtin_kinds::AraiTachiRobustKind));
        insert(&lock, Arc::new(process::ProcessKind));
        lock
    })
}

fn insert(lock: &RwLock<Vec<Arc<dyn ErasedKind>>>, kind: Arc<dyn ErasedKind>) {
    let mut kinds = lock.write().unwrap_or_else(|e| e.into_inner());
    match kinds.iter_mut().find(|k| k.kind() == kind.kind()) {
        Some(slot) => *slot = kind,
        None => kinds.push(kind),
    }
}

/// Registers a kind for every scenario loaded afterwards in this process (a kind of the same
/// name is replaced). The built-in kinds are registered this way on first use. A scenario's
/// `[controller.<name>]` table with `kind = "my-kind"` is then parsed by it (at load) and its
/// controllers built by it (each run); a binary that calls [`crate::cli::main`] afterwards has
/// every command with the kind (`examples/custom_controller.rs`).
///
/// ```
/// use pathtrack::control::{kinds, register, ConfigError, ControllerKind, ControllerTable};
/// # use pathtrack::control::{BuildError, Controller, ControllerContext};
/// #[derive(Debug, Clone)]
/// struct Gains { kp: f64 }
/// struct MyKind;
/// impl ControllerKind for MyKind {
///     type Config = Gains;
///     fn kind(&self) -> &'static str { "my-kind" }
///     fn parse(&self, t: &mut ControllerTable) -> Result<Gains, ConfigError> {
///         let kp = t.positive("kp")?.ok_or_else(|| t.error("kp", "is required"))?;
///         Ok(Gains { kp })
///     }
///     fn build(&self, _name: &str, _g: &Gains, _ctx: &ControllerContext)
///         -> Result<Box<dyn Controller>, BuildError> { unimplemented!() }
/// }
/// register(MyKind);
/// assert!(kinds().contains(&"my-kind"));
/// ```
pub fn register<K: ControllerKind>(kind: K) {
    insert(global(), Arc::new(kind));
}

/// The registered kinds' names, in registration order.
pub fn kinds() -> Vec<&'static str> {
    let kinds = global().read().unwrap_or_else(|e| e.into_inner());
    kinds.iter().map(|k| k.kind()).collect()
}

fn lookup(name: &str) -> Option<Arc<dyn ErasedKind>> {
    let kinds = global().read().unwrap_or_else(|e| e.into_inner());
    kinds.iter().find(|k| k.kind() == name).cloned()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> toml::Table {
        toml::from_str(text).unwrap()
    }

    #[test]
    fn the_table_reads_numbers_as_written_and_rejects_unread_keys() {
        let t =
            table("kind = \"x\"\na = 2\nb = 1.5\nc = -1.0\nd = \"s\"\ne = [\"p\", \"q\"]\nf = 1\n");
        let mut ct = ControllerTable::new("ctl", "x", &t, Path::new("."));
        assert_eq!(ct.number("a").unwrap(), Some(2.0));
        assert_eq!(ct.positive("b").unwrap(), Some(1.5));
        assert_eq!(ct.positive("c").unwrap_err().message, "-1 must be > 0");
        assert_eq!(ct.number("d").unwrap_err().message, "\"s\" is not a number");
        assert_eq!(ct.number("missing").unwrap(), None);
        assert_eq!(
            ct.strings("e").unwrap(),
            Some(vec!["p".to_string(), "q".to_string()])
        );
        assert_eq!(ct.finish().unwrap_err().key, "f");
        assert_eq!(ct.unread().len(), 1);
        let _ = ct.value("f");
        ct.finish().unwrap();
    }

    #[test]
    fn built_in_kinds_are_registered_and_specs_compare_as_written() {
        for k in ["arai-tachi", "computed-torque", "time-scaling", "process"] {
            assert!(kinds().contains(&k), "{k}");
        }
        let base = Path::new(".");
        let a = ControllerSpec::parse("arai-tachi", &table("omega = 60"), base).unwrap();
        let b = ControllerSpec::parse("x", &table("kind = \"arai-tachi\"\nomega = 60"), base);
        assert_eq!(a.kind(), "arai-tachi");
        assert_eq!(
            a.config::<super::super::AraiTachiGains>().unwrap().kp,
            3.0 * 3600.0
        );
        assert!(a.config::<super::super::ComputedTorqueGains>().is_none());
        assert_ne!(a, b.unwrap());
        let e = ControllerSpec::parse("pid", &table(""), base).unwrap_err();
        assert_eq!(e.key, "kind");
        assert!(e.message.contains("'pid' is not a controller") && e.message.contains("process"));
        let e = ControllerSpec::parse("arai-tachi", &table("omgea = 1"), base).unwrap_err();
        assert_eq!(e.key, "omgea");
        assert!(
            e.message.starts_with("unknown field `omgea`"),
            "{}",
            e.message
        );
    }
}
