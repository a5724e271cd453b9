//! The five locomotion models, compiled from mjcf/ through the wrapper exactly as the tasks load
//! them, are identical bit for bit to Gymnasium 1.4.0's own files compiled by the `mujoco` 2.2.2
//! wheel: every physics array (sizes, body, jnt, dof, geom, site, actuator, tendon, wrap, pair,
//! exclude, eq, sensor, qpos0, qpos_spring, every `opt` and `stat` field; see
//! src/mujoco/arrays.rs) and the object names, against tests/reference/models/ (made by
//! scripts/exactness/dump_models.py). Tolerance 0: doubles are compared by their bits.
use deoc::envs::{make, EnvOptions};
use deoc::mujoco::{ArrayValues, Model, ModelArray, ObjKind};
use serde_json::Value;
use std::collections::BTreeSet;
use std::path::PathBuf;

fn dump(file: &str) -> Value {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/reference/models").join(format!("{file}.json"));
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))).unwrap()
}

/// The first index where `ours` and the reference differ, with both values as text.
fn first_difference(ours: &ArrayValues, reference: &[Value]) -> Option<(usize, String, String)> {
    let n = ours.len().max(reference.len());
    (0..n).find_map(|i| {
        let r = reference.get(i);
        let (same, a) = match ours {
            ArrayValues::Num(v) => {
                let x = v.get(i).copied();
                (x.zip(r.and_then(Value::as_f64)).is_some_and(|(x, y)| x.to_bits() == y.to_bits()), format!("{x:?}"))
            }
            ArrayValues::Int(v) => (v.get(i).map(|&x| i64::from(x)) == r.and_then(Value::as_i64), format!("{:?}", v.get(i))),
            ArrayValues::Byte(v) => (v.get(i).map(|&x| i64::from(x)) == r.and_then(Value::as_i64), format!("{:?}", v.get(i))),
        };
        (!same).then(|| (i, a, format!("{r:?}")))
    })
}

/// Every difference between a model and a reference dump, one line each (empty = identical).
fn differences(model: &Model, reference: &Value) -> Vec<String> {
    let arrays = model.physics_arrays();
    let wanted = reference["arrays"].as_object().expect("arrays object");
    let mut out = Vec::new();
    let ours: BTreeSet<&str> = arrays.iter().map(|a| a.name).collect();
    let theirs: BTreeSet<&str> = wanted.keys().map(String::as_str).collect();
    for missing in theirs.difference(&ours) {
        out.push(format!("{missing}: in the reference dump but not in Model::physics_arrays"));
    }
    for extra in ours.difference(&theirs) {
        out.push(format!("{extra}: in Model::physics_arrays but not in the reference dump"));
    }
    for ModelArray { name, rows, cols, values } in &arrays {
        let Some(r) = wanted.get(*name) else { continue };
        let shape = [r["shape"][0].as_u64().unwrap() as usize, r["shape"][1].as_u64().unwrap() as usize];
        if shape != [*rows, *cols] || r["dtype"] != values.dtype() {
            out.push(format!("{name}: shape {rows}x{cols} {} vs reference {}x{} {}", values.dtype(), shape[0], shape[1], r["dtype"]));
        } else if let Some((i, a, b)) = first_difference(values, r["values"].as_array().unwrap()) {
            out.push(format!("{name}[{i}]: {a} vs reference {b}"));
        }
    }
    for (kind, key, count) in [
        (ObjKind::Body, "body", model.nbody()),
        (ObjKind::Joint, "joint", model.njnt()),
        (ObjKind::Geom, "geom", model.ngeom()),
        (ObjKind::Actuator, "actuator", model.nu()),
    ] {
        let names: Vec<String> = (0..count).map(|i| model.name(kind, i).unwrap_or_default()).collect();
        let want: Vec<&str> = reference["names"][key].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
        if names != want {
            out.push(format!("{key} names: {names:?} vs reference {want:?}"));
        }
    }
    out
}

fn check(task: &str, file: &str) {
    let env = make(task, &EnvOptions::default()).unwrap();
    let reference = dump(file);
    let diffs = differences(env.physics().unwrap().model(), &reference);
    assert!(diffs.is_empty(), "{task}: the built-in model differs from Gymnasium's {file}.xml:\n  {}", diffs.join("\n  "));
    let n = env.physics().unwrap().model().physics_arrays().len();
    assert!(n > 200, "{task}: only {n} arrays compared");
}

#[test]
fn halfcheetah_model_is_gymnasiums_bit_for_bit() {
    check("halfcheetah", "half_cheetah");
}
#[test]
fn hopper_model_is_gymnasiums_bit_for_bit() {
    check("hopper", "hopper");
}
#[test]
fn walker2d_model_is_gymnasiums_bit_for_bit() {
    check("walker2d", "walker2d");
}
#[test]
fn ant_model_is_gymnasiums_bit_for_bit() {
    check("ant", "ant");
}
#[test]
fn humanoid_model_is_gymnasiums_bit_for_bit() {
    check("humanoid", "humanoid");
}

/// The comparison can fail: a literal rounded the way the old mjcf/hopper.xml rounded it
/// (0.2 for Gymnasium's 0.19999999999999996) is caught in the arrays it feeds.
#[test]
fn a_rounded_literal_is_detected() {
    let text = std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("mjcf/hopper.xml")).unwrap();
    assert!(text.contains(r#"<body name="thigh" pos="0 0 -0.19999999999999996">"#));
    let rounded = text.replace(r#"<body name="thigh" pos="0 0 -0.19999999999999996">"#, r#"<body name="thigh" pos="0 0 -0.2">"#);
    let model = Model::from_xml_str(&rounded).unwrap();
    let diffs = differences(&model, &dump("hopper"));
    assert!(diffs.iter().any(|d| d.starts_with("body_pos[8]: Some(-0.2) vs reference Some(Number(-0.19999999999999996))")), "{diffs:#?}");
    // And an exact copy passes (the test is not vacuous in the other direction either).
    assert!(differences(&Model::from_xml_str(&text).unwrap(), &dump("hopper")).is_empty());
}
