//! JSON schemas of Foxglove's message types, derived from the protobuf descriptors that the
//! `foxglove` crate ships.
//!
//! Foxglove reads JSON messages whose channel has a `jsonschema` schema named
//! `foxglove.<Type>`. The crate carries the canonical definitions as protobuf
//! `FileDescriptorSet`s; this module turns one into the JSON schema of the same message, with
//! the mapping Foxglove's own JSON schemas use:
//!
//! | protobuf                        | JSON schema                                       |
//! |---------------------------------|---------------------------------------------------|
//! | `double`, `float`               | `number`                                          |
//! | integer types                   | `integer` (`minimum: 0` if unsigned)              |
//! | `bool`, `string`                | `boolean`, `string`                               |
//! | `bytes`                         | `string` with `contentEncoding: base64`           |
//! | `enum`                          | `oneOf` of `{title: NAME, const: number}`         |
//! | `google.protobuf.Timestamp`     | `{sec, nsec}` (both `integer ≥ 0`)                |
//! | `google.protobuf.Duration`      | `{sec: integer, nsec: integer ≥ 0}`               |
//! | message                         | nested `object`, inlined (no `$ref`)              |
//! | `repeated T`                    | `array` of T                                      |
//!
//! Every field that is not `optional` is listed in `required`.

use std::collections::HashMap;

use prost::Message as _;
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{DescriptorProto, EnumDescriptorProto, FileDescriptorSet};
use serde_json::{json, Map, Value};

use super::RecordError;

/// The JSON schema (as JSON text) of a `foxglove` crate message type, e.g.
/// `foxglove_json_schema::<foxglove::messages::FrameTransforms>()`.
pub fn foxglove_json_schema<T: foxglove::Encode>() -> Result<(String, Vec<u8>), RecordError> {
    let schema = T::get_schema().ok_or_else(|| RecordError::Schema {
        name: std::any::type_name::<T>().to_string(),
        message: "the type has no schema".into(),
    })?;
    let err = |message: String| RecordError::Schema {
        name: schema.name.clone(),
        message,
    };
    if schema.encoding != "protobuf" {
        return Err(err(format!(
            "expected a protobuf descriptor, found '{}'",
            schema.encoding
        )));
    }
    let set = FileDescriptorSet::decode(schema.data.as_ref()).map_err(|e| err(e.to_string()))?;
    let value = json_schema_from_descriptors(&set, &schema.name).map_err(err)?;
    let text = serde_json::to_vec(&value).map_err(|e| err(e.to_string()))?;
    Ok((schema.name.clone(), text))
}

/// The JSON schema of message `name` (e.g. `foxglove.FrameTransforms`) from a descriptor set.
pub fn json_schema_from_descriptors(set: &FileDescriptorSet, name: &str) -> Result<Value, String> {
    let index = Index::new(set);
    let full = format!(".{name}");
    let mut schema = index.message(&full, 0)?;
    if let Value::Object(map) = &mut schema {
        map.insert(
            "$schema".into(),
            json!("http://json-schema.org/draft-07/schema#"),
        );
        map.insert(
            "$comment".into(),
            json!("Derived from the foxglove crate's protobuf descriptor"),
        );
    }
    Ok(schema)
}

/// Messages and enums of a descriptor set by full name (`.package.Outer.Inner`).
struct Index<'a> {
    messages: HashMap<String, &'a DescriptorProto>,
    enums: HashMap<String, &'a EnumDescriptorProto>,
}

/// Nesting deeper than this is a cycle (Foxglove's messages nest at most a few levels).
const MAX_DEPTH: usize = 16;

impl<'a> Index<'a> {
    fn new(set: &'a FileDescriptorSet) -> Self {
        let mut index = Index {
            messages: HashMap::new(),
            enums: HashMap::new(),
        };
        for file in &set.file {
            let prefix = match file.package() {
                "" => String::new(),
                p => format!(".{p}"),
            };
            for m in &file.message_type {
                index.add_message(&prefix, m);
            }
            for e in &file.enum_type {
                index.enums.insert(format!("{prefix}.{}", e.name()), e);
            }
        }
        index
    }

    fn add_message(&mut self, prefix: &str, m: &'a DescriptorProto) {
        let full = format!("{prefix}.{}", m.name());
        for nested in &m.nested_type {
            self.add_message(&full, nested);
        }
        for e in &m.enum_type {
            self.enums.insert(format!("{full}.{}", e.name()), e);
        }
        self.messages.insert(full, m);
    }

    fn message(&self, full: &str, depth: usize) -> Result<Value, String> {
        match full {
            ".google.protobuf.Timestamp" => {
                return Ok(json!({
                    "title": "time",
                    "type": "object",
                    "properties": {
                        "sec": {"type": "integer", "minimum": 0},
                        "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999},
                    },
                    "required": ["sec", "nsec"],
                }))
            }
            ".google.protobuf.Duration" => {
                return Ok(json!({
                    "title": "duration",
                    "type": "object",
                    "properties": {
                        "sec": {"type": "integer"},
                        "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999},
                    },
                    "required": ["sec", "nsec"],
                }))
            }
            _ => {}
        }
        if depth > MAX_DEPTH {
            return Err(format!("{full} nests too deeply (a cycle?)"));
        }
        let m = self
            .messages
            .get(full)
            .ok_or_else(|| format!("{full} is not in the descriptor set"))?;
        let mut properties = Map::new();
        let mut required = Vec::new();
        for f in &m.field {
            let element = match f.r#type() {
                Type::Double | Type::Float => json!({"type": "number"}),
                Type::Int32
                | Type::Int64
                | Type::Sint32
                | Type::Sint64
                | Type::Sfixed32
                | Type::Sfixed64 => json!({"type": "integer"}),
                Type::Uint32 | Type::Uint64 | Type::Fixed32 | Type::Fixed64 => {
                    json!({"type": "integer", "minimum": 0})
                }
                Type::Bool => json!({"type": "boolean"}),
                Type::String => json!({"type": "string"}),
                Type::Bytes => json!({"type": "string", "contentEncoding": "base64"}),
                Type::Enum => self.enumeration(f.type_name())?,
                Type::Message | Type::Group => self.message(f.type_name(), depth + 1)?,
            };
            let schema = if f.label() == Label::Repeated {
                json!({"type": "array", "items": element})
            } else {
                element
            };
            properties.insert(f.name().to_string(), schema);
            if !f.proto3_optional() {
                required.push(json!(f.name()));
            }
        }
        Ok(json!({
            "title": full.trim_start_matches('.'),
            "type": "object",
            "properties": properties,
            "required": required,
        }))
    }

    fn enumeration(&self, full: &str) -> Result<Value, String> {
        let e = self
            .enums
            .get(full)
            .ok_or_else(|| format!("enum {full} is not in the descriptor set"))?;
        let one_of: Vec<Value> = e
            .value
            .iter()
            .map(|v| json!({"title": v.name(), "const": v.number()}))
            .collect();
        Ok(json!({"title": full.trim_start_matches('.'), "oneOf": one_of}))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use foxglove::messages::{FrameTransforms, SceneUpdate};

    #[test]
    fn frame_transforms_schema_has_the_foxglove_fields() {
        let (name, text) = foxglove_json_schema::<FrameTransforms>().unwrap();
        assert_eq!(name, "foxglove.FrameTransforms");
        let v: Value = serde_json::from_slice(&text).unwrap();
        let t = &v["properties"]["transforms"]["items"];
        assert_eq!(t["title"], "foxglove.FrameTransform");
        assert_eq!(t["properties"]["parent_frame_id"]["type"], "string");
        assert_eq!(
            t["properties"]["timestamp"]["properties"]["nsec"]["type"],
            "integer"
        );
        assert_eq!(
            t["properties"]["rotation"]["properties"]["w"]["type"],
            "number"
        );
    }

    #[test]
    fn scene_update_schema_has_integer_enums() {
        let (_, text) = foxglove_json_schema::<SceneUpdate>().unwrap();
        let v: Value = serde_json::from_slice(&text).unwrap();
        let line = &v["properties"]["entities"]["items"]["properties"]["lines"]["items"];
        let kinds = line["properties"]["type"]["oneOf"].as_array().unwrap();
        assert!(kinds
            .iter()
            .any(|k| k["title"] == "LINE_STRIP" && k["const"] == 0));
    }
}
