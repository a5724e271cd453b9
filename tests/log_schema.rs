//! Every struct field appears in its generated jsonschema (and nothing else), with a JSON type
//! that accepts the serialized value; plus file naming and NaN handling.

use std::time::{Duration, UNIX_EPOCH};

use deoc::log::messages::{EventKind, LogMessage};
use deoc::log::{run_file_stem, utc_iso8601, EpisodeRecord, Event, IterationMetrics};
use serde::Serialize;
use serde_json::Value;

/// Checks struct keys == schema properties, `required` ⊆ keys, and each value's JSON type.
fn check<M: LogMessage + Serialize>(sample: &M) {
    let topic = M::topic();
    let schema: Value = serde_json::from_str(&topic.schema_json).expect("schema is JSON");
    let props = schema["properties"].as_object().expect("properties");
    let msg = serde_json::to_value(sample).unwrap();
    let msg = msg.as_object().expect("message is an object");
    let mut keys: Vec<_> = msg.keys().collect();
    let mut names: Vec<_> = props.keys().collect();
    keys.sort();
    names.sort();
    assert_eq!(keys, names, "struct fields vs schema properties of {}", topic.name);
    for r in schema["required"].as_array().unwrap() {
        assert!(msg.contains_key(r.as_str().unwrap()), "{r} required but not serialized");
    }
    for (k, v) in msg {
        let ty = &props[k]["type"];
        let types: Vec<&str> = match ty {
            Value::String(s) => vec![s.as_str()],
            Value::Array(a) => a.iter().map(|t| t.as_str().unwrap()).collect(),
            other => panic!("{k}: bad type {other}"),
        };
        let actual = match v {
            Value::Null => "null",
            Value::Number(n) if n.is_u64() => "integer",
            Value::Number(_) => "number",
            Value::String(_) => "string",
            Value::Array(_) => "array",
            Value::Object(_) => "object",
            Value::Bool(_) => "boolean",
        };
        let ok = types.contains(&actual) || (actual == "integer" && types.contains(&"number"));
        assert!(ok, "{}.{k}: value {v} not of schema type {types:?}", topic.name);
        assert!(props[k]["description"].as_str().is_some_and(|d| !d.is_empty()), "{k} lacks a description");
    }
}

#[test]
fn iteration_schema_matches_struct() {
    let m = IterationMetrics {
        option_steps: vec![1, 2],
        log_std_mean: vec![0.5, 0.25],
        wall_time_s: 0.5,
        episode_return_mean: Some(1.5),
        ..Default::default()
    };
    check(&m);
    assert_eq!(IterationMetrics::FIELDS.len(), 35);
}

#[test]
fn an_iteration_logged_before_the_option_statistics_reads_back_without_them() {
    let mut v =
        serde_json::to_value(IterationMetrics { option_duration_quantiles: vec![1.0, 2.0, 3.0, 4.0], ..Default::default() }).unwrap();
    let o = v.as_object_mut().unwrap();
    for key in ["option_duration_quantiles", "action_mean_by_option", "action_std_by_option", "action_share_by_option", "airborne_counts"] {
        assert!(o.remove(key).is_some(), "{key}");
    }
    let back: IterationMetrics = serde_json::from_value(v).unwrap();
    assert!(back.option_duration_quantiles.is_empty() && back.action_mean_by_option.is_empty());
}

#[test]
fn an_iteration_logged_before_the_beta_statistics_reads_back_without_them() {
    let mut v = serde_json::to_value(IterationMetrics {
        beta_quantiles: vec![0.25, 0.5, 0.75],
        beta_d_correlation: Some(0.5),
        ..Default::default()
    })
    .unwrap();
    let o = v.as_object_mut().unwrap();
    assert_eq!(
        (o.remove("beta_quantiles"), o.remove("beta_d_correlation")),
        (Some(serde_json::json!([0.25, 0.5, 0.75])), Some(serde_json::json!(0.5)))
    );
    let back: IterationMetrics = serde_json::from_value(v).unwrap();
    assert!(back.beta_quantiles.is_empty() && back.beta_d_correlation.is_none());
}

#[test]
fn episode_and_event_schemas_match_structs() {
    check(&EpisodeRecord { global_step: 1, r#return: 2.5, length: 3, option_steps: Some(vec![1, 2]) });
    check(&Event::new(EventKind::RunStart, 0, 0, "hi"));
}

#[test]
fn episode_without_option_steps_omits_the_optional_key() {
    let v = serde_json::to_value(EpisodeRecord { global_step: 1, r#return: 2.0, length: 3, option_steps: None }).unwrap();
    assert_eq!(v.as_object().unwrap().len(), 3);
    assert_eq!(v["return"], 2.0);
}

#[test]
fn nan_loss_is_written_as_null_and_read_back_as_nan() {
    let m = IterationMetrics { policy_loss: f64::NAN, ..Default::default() };
    let text = serde_json::to_string(&m).unwrap();
    assert!(text.contains("\"policy_loss\":null"), "{text}");
    let back: IterationMetrics = serde_json::from_str(&text).unwrap();
    assert!(back.policy_loss.is_nan());
}

#[test]
fn file_stem_and_utc_formatting() {
    // 1797176580 s = 2026-12-13 15:43:00 UTC (Python datetime).
    let t = UNIX_EPOCH + Duration::from_secs(1_797_176_580);
    assert_eq!(run_file_stem("hopper", "tdeoc", 7, t), "hopper-tdeoc-s7-20261213T154300Z");
    // 951868799 s = 2000-02-29 23:59:59 UTC (leap day, end of day).
    assert_eq!(utc_iso8601(UNIX_EPOCH + Duration::from_secs(951_868_799)), "2000-02-29T23:59:59Z");
    assert_eq!(utc_iso8601(UNIX_EPOCH), "1970-01-01T00:00:00Z");
}

#[test]
fn event_kinds_have_the_names_the_logs_hold() {
    let names: Vec<&str> = EventKind::ALL.iter().map(|k| k.as_str()).collect();
    assert_eq!(names, ["run_start", "run_end", "task_switch", "interrupted", "resumed", "physics_warning", "error"]);
    for k in EventKind::ALL {
        assert_eq!(EventKind::parse(k.as_str()), Some(k));
        assert!(Event::new(k, 1, 2, "m").is(k));
    }
    assert_eq!(EventKind::parse("something_else"), None);
}
