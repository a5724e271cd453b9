//! A topic: channel name plus the schema its messages follow. Other modules (e.g. four-rooms)
//! build their own `Topic`s and log through [`crate::log::RunLog::log`] without touching `log/`.

use super::schema::{object_schema, FieldSpec};

/// Channel name, schema name and jsonschema text of one kind of message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Topic {
    /// Channel topic, e.g. `/train/iteration`.
    pub name: String,
    /// Schema name, e.g. `deoc.IterationMetrics`.
    pub schema_name: String,
    /// The jsonschema (JSON text) every message validates against.
    pub schema_json: String,
}

impl Topic {
    /// A topic with a hand-written schema.
    pub fn new(name: &str, schema_name: &str, schema_json: &str) -> Self {
        Self { name: name.into(), schema_name: schema_name.into(), schema_json: schema_json.into() }
    }

    /// A topic whose object schema is generated from a field table.
    pub fn from_fields(name: &str, schema_name: &str, description: &str, fields: &[FieldSpec]) -> Self {
        let schema = object_schema(schema_name, description, fields);
        Self::new(name, schema_name, &schema.to_string())
    }
}
