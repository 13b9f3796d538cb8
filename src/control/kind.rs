//! What a controller kind is: the trait a kind implements ([`ControllerKind`]: parse a
//! `[controller.<name>]` table into a config at load, build a controller from it for every
//! run), the table it parses ([`ControllerTable`]) and its errors. The [`super::registry`]
//! holds the kinds; the built-in ones implement this trait like any user kind.

use std::any::Any;
use std::fmt::Debug;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::{Controller, ControllerContext};
use crate::model::ModelError;

/// A bad value in a controller table: the key (relative to `[controller.<name>]`) and a
/// message. The scenario reports it as `file: controller.<name>.<key>: message`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key}: {message}")]
pub struct ConfigError {
    pub key: String,
    pub message: String,
}

impl ConfigError {
    /// An error on the table's `key` (the message says what is wrong with its value).
    pub fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        ConfigError {
            key: key.into(),
            message: message.into(),
        }
    }
}

/// Why a controller could not be built for a run.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// Its analytic model could not be built (reported on `robot.urdf`).
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A key of its table (reported on `controller.<name>.<key>`), e.g. a command that does
    /// not start.
    #[error(transparent)]
    Config(#[from] ConfigError),
}

/// A controller table as written, minus `kind`: typed getters that record which keys were
/// read, so [`ControllerTable::finish`] can reject the others. Numbers may be written as
/// integers or floats.
pub struct ControllerTable<'a> {
    name: &'a str,
    kind: &'a str,
    table: &'a toml::Table,
    base: &'a Path,
    read: Vec<String>,
}

impl<'a> ControllerTable<'a> {
    /// The table of controller `name` of kind `kind`; relative paths resolve against `base`
    /// (the scenario file's folder).
    pub fn new(name: &'a str, kind: &'a str, table: &'a toml::Table, base: &'a Path) -> Self {
        ControllerTable {
            name,
            kind,
            table,
            base,
            read: vec!["kind".into()],
        }
    }
    /// The controller's name in the scenario.
    pub fn name(&self) -> &str {
        self.name
    }
    /// The kind being parsed.
    pub fn kind(&self) -> &str {
        self.kind
    }
    /// The scenario file's folder.
    pub fn base_dir(&self) -> &Path {
        self.base
    }
    /// A path relative to the scenario file's folder.
    pub fn resolve(&self, p: impl AsRef<Path>) -> PathBuf {
        self.base.join(p)
    }
    /// An error on `key`.
    pub fn error(&self, key: &str, message: impl Into<String>) -> ConfigError {
        ConfigError::new(key, message)
    }
    /// The raw value of `key`, marked as read.
    pub fn value(&mut self, key: &str) -> Option<&'a toml::Value> {
        if !self.read.iter().any(|k| k == key) {
            self.read.push(key.to_string());
        }
        self.table.get(key)
    }
    /// A finite number (an integer or a float).
    pub fn number(&mut self, key: &str) -> Result<Option<f64>, ConfigError> {
        match self.value(key) {
            None => Ok(None),
            Some(toml::Value::Float(x)) if x.is_finite() => Ok(Some(*x)),
            Some(toml::Value::Float(x)) => {
                Err(self.error(key, format!("{x} is not a finite number")))
            }
            Some(toml::Value::Integer(i)) => Ok(Some(*i as f64)),
            Some(other) => Err(self.error(key, format!("{other} is not a number"))),
        }
    }
    /// A finite number > 0.
    pub fn positive(&mut self, key: &str) -> Result<Option<f64>, ConfigError> {
        match self.number(key)? {
            Some(v) if v <= 0.0 => Err(self.error(key, format!("{v} must be > 0"))),
            v => Ok(v),
        }
    }
    /// A string.
    pub fn string(&mut self, key: &str) -> Result<Option<String>, ConfigError> {
        match self.value(key) {
            None => Ok(None),
            Some(toml::Value::String(s)) => Ok(Some(s.clone())),
            Some(other) => Err(self.error(key, format!("{other} is not a string"))),
        }
    }
    /// An array of strings.
    pub fn strings(&mut self, key: &str) -> Result<Option<Vec<String>>, ConfigError> {
        match self.value(key) {
            None => Ok(None),
            Some(toml::Value::Array(a)) => a
                .iter()
                .map(|v| match v {
                    toml::Value::String(s) => Ok(s.clone()),
                    other => Err(self.error(key, format!("{other} is not a string"))),
                })
                .collect::<Result<Vec<_>, _>>()
                .map(Some),
            Some(other) => Err(self.error(key, format!("{other} is not an array of strings"))),
        }
    }
    /// The keys not read so far (without `kind`), in file order.
    pub fn unread(&self) -> toml::Table {
        self.table
            .iter()
            .filter(|(k, _)| !self.read.iter().any(|r| r == *k))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect()
    }
    /// Rejects any key not read: `unknown field `x`, expected one of `kind`, …`.
    pub fn finish(&self) -> Result<(), ConfigError> {
        if let Some((key, _)) = self.unread().iter().next() {
            let expected: Vec<String> = self.read.iter().map(|k| format!("`{k}`")).collect();
            return Err(self.error(
                key,
                format!(
                    "unknown field `{key}`, expected one of {} (kind {})",
                    expected.join(", "),
                    self.kind
                ),
            ));
        }
        Ok(())
    }
}

/// A kind of controller a scenario can name: parses its table into a config at load, builds
/// a controller from it for every run.
pub trait ControllerKind: Send + Sync + 'static {
    /// The parsed, validated gains (or whatever the kind needs).
    type Config: Debug + Send + Sync + 'static;
    /// The name scenario files give as `kind = "…"`.
    fn kind(&self) -> &'static str;
    /// Validates the table (every key but `kind`). Errors name the key; call
    /// [`ControllerTable::finish`] to reject unknown keys.
    fn parse(&self, table: &mut ControllerTable) -> Result<Self::Config, ConfigError>;
    /// A fresh controller for one run, with its own model built from the context.
    fn build(
        &self,
        name: &str,
        config: &Self::Config,
        ctx: &ControllerContext,
    ) -> Result<Box<dyn Controller>, BuildError>;
}

/// The object-safe form of a kind, for the registry.
pub(super) trait ErasedKind: Send + Sync {
    fn kind(&self) -> &'static str;
    fn parse(&self, table: &mut ControllerTable) -> Result<Arc<dyn ErasedConfig>, ConfigError>;
    fn build(
        &self,
        name: &str,
        config: &dyn ErasedConfig,
        ctx: &ControllerContext,
    ) -> Result<Box<dyn Controller>, BuildError>;
}

pub(super) trait ErasedConfig: Debug + Send + Sync {
    fn as_any(&self) -> &dyn Any;
}

impl<T: Debug + Send + Sync + 'static> ErasedConfig for T {
    fn as_any(&self) -> &dyn Any {
        self
    }
}

impl<K: ControllerKind> ErasedKind for K {
    fn kind(&self) -> &'static str {
        ControllerKind::kind(self)
    }
    fn parse(&self, table: &mut ControllerTable) -> Result<Arc<dyn ErasedConfig>, ConfigError> {
        Ok(Arc::new(ControllerKind::parse(self, table)?))
    }
    fn build(
        &self,
        name: &str,
        config: &dyn ErasedConfig,
        ctx: &ControllerContext,
    ) -> Result<Box<dyn Controller>, BuildError> {
        let config = config
            .as_any()
            .downcast_ref::<K::Config>()
            .expect("a spec's config is of its kind's type");
        ControllerKind::build(self, name, config, ctx)
    }
}
