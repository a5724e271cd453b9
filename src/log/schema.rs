//! A small description table from which each message's jsonschema is generated, so a struct and
//! its schema are declared side by side in `messages.rs`.

use serde_json::{json, Map, Value};

/// JSON type of one message field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldType {
    /// Non-negative integer (`u64`).
    Integer,
    /// Finite number (`f64`).
    Number,
    /// Number or `null` when undefined this iteration (`Option<f64>`).
    NullableNumber,
    /// String.
    String,
    /// Array of non-negative integers (`Vec<u64>`), one entry per option.
    IntegerArray,
    /// Array of numbers (`Vec<f64>`), one entry per option.
    NumberArray,
    /// Free JSON object.
    Object,
    /// Boolean.
    Boolean,
    /// Array of booleans (`Vec<bool>`).
    BooleanArray,
    /// Always `null` (a field a compact record does not keep).
    Null,
}

/// One field of a message: name, type, whether it must be present, one-line description.
#[derive(Debug, Clone, Copy)]
pub struct FieldSpec {
    /// JSON key (the Rust field name).
    pub name: &'static str,
    /// JSON type.
    pub ty: FieldType,
    /// Whether the key must be present in every message.
    pub required: bool,
    /// Human-readable description (shown in Foxglove's schema view).
    pub description: &'static str,
}

impl FieldSpec {
    /// A field that is always present.
    pub const fn req(name: &'static str, ty: FieldType, description: &'static str) -> Self {
        Self { name, ty, required: true, description }
    }

    /// A field that may be omitted.
    pub const fn opt(name: &'static str, ty: FieldType, description: &'static str) -> Self {
        Self { name, ty, required: false, description }
    }
}

impl FieldType {
    /// The jsonschema fragment for this type.
    pub fn schema(self) -> Value {
        match self {
            FieldType::Integer => json!({"type": "integer", "minimum": 0}),
            FieldType::Number => json!({"type": "number"}),
            FieldType::NullableNumber => json!({"type": ["number", "null"]}),
            FieldType::String => json!({"type": "string"}),
            FieldType::IntegerArray => {
                json!({"type": "array", "items": {"type": "integer", "minimum": 0}})
            }
            FieldType::NumberArray => json!({"type": "array", "items": {"type": "number"}}),
            FieldType::Object => json!({"type": "object"}),
            FieldType::Boolean => json!({"type": "boolean"}),
            FieldType::BooleanArray => json!({"type": "array", "items": {"type": "boolean"}}),
            FieldType::Null => json!({"type": "null"}),
        }
    }
}

/// Builds a draft-07 jsonschema object schema from a field table.
pub fn object_schema(title: &str, description: &str, fields: &[FieldSpec]) -> Value {
    let mut properties = Map::new();
    for f in fields {
        let mut p = f.ty.schema();
        if let Value::Object(m) = &mut p {
            m.insert("description".into(), Value::String(f.description.into()));
        }
        properties.insert(f.name.into(), p);
    }
    let required: Vec<Value> = fields.iter().filter(|f| f.required).map(|f| Value::String(f.name.into())).collect();
    json!({
        "$schema": "http://json-schema.org/draft-07/schema#",
        "title": title,
        "description": description,
        "type": "object",
        "properties": properties,
        "required": required,
    })
}
