//! Run names: plain grid values keep exactly the names they had before the encoding existed (so
//! old sweep folders resume), every other value is encoded injectively (`a/b` and `a_b` are two
//! folders), every name is a safe folder name and bash word whatever the experiment file holds,
//! a value listed twice or a name too long for a folder is refused with its line; and the ETA of
//! the sweep's progress lines.
use deoc::sweep::local::eta_text;
use deoc::sweep::naming::{axis_texts, run_name, MAX_NAME_BYTES};
use deoc::sweep::{plan, Experiment};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value as Json};
use std::collections::HashSet;
use std::path::Path;

fn names(text: &str) -> Vec<String> {
    let e = Experiment::parse(Path::new("exp.toml"), text).unwrap_or_else(|err| panic!("{err}"));
    plan(&e).unwrap_or_else(|err| panic!("{err}")).into_iter().map(|r| r.name).collect()
}

fn refused(text: &str) -> String {
    let e = Experiment::parse(Path::new("exp.toml"), text);
    match e.and_then(|e| plan(&e)) {
        Ok(runs) => panic!("accepted: {:?}", runs.iter().map(|r| &r.name).collect::<Vec<_>>()),
        Err(err) => err.to_string(),
    }
}

const HEAD: &str = "name = \"n\"\ntasks = [\"hopper\"]\nalgos = [\"tdeoc\"]\nseeds = [10]\nsteps = 4096\n";

/// The value text of run names before this encoding (`plan.rs` at e10c616), for comparison.
fn old_name_text(v: &Json) -> String {
    let raw = match v {
        Json::String(s) => s.clone(),
        Json::Array(a) => a.iter().map(old_name_text).collect::<Vec<_>>().join("x"),
        other => other.to_string(),
    };
    raw.chars().map(|c| if c.is_ascii_alphanumeric() || "-_.+".contains(c) { c } else { '_' }).collect()
}

#[test]
fn plain_values_keep_the_names_existing_sweep_folders_have() {
    assert_eq!(names(HEAD), ["hopper-tdeoc-s10"]);
    let grid = format!("{HEAD}[grid]\nlr = [0.0001, 3e-4, 1e-5]\nhidden_sizes = [[64, 64], [32]]\nstandardize_advantages = [true]\n");
    assert_eq!(
        names(&grid),
        [
            "hopper-tdeoc-lr=0.0001-hidden_sizes=64x64-standardize_advantages=true-s10",
            "hopper-tdeoc-lr=0.0001-hidden_sizes=32-standardize_advantages=true-s10",
            "hopper-tdeoc-lr=0.0003-hidden_sizes=64x64-standardize_advantages=true-s10",
            "hopper-tdeoc-lr=0.0003-hidden_sizes=32-standardize_advantages=true-s10",
            "hopper-tdeoc-lr=0.00001-hidden_sizes=64x64-standardize_advantages=true-s10",
            "hopper-tdeoc-lr=0.00001-hidden_sizes=32-standardize_advantages=true-s10",
        ]
    );
    assert_eq!(names(&format!("{HEAD}[grid]\nlr = [0.0001]\n")), ["hopper-tdeoc-lr=0.0001-s10"]);
    // Random plain values (safe characters, numbers, booleans, arrays of numbers) whose texts
    // differ within their axis: the same text as before.
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let safe: Vec<char> = ('a'..='z').chain('A'..='Z').chain('0'..='9').chain("-_.+".chars()).collect();
    for _ in 0..5000 {
        let v = match rng.gen_range(0..4) {
            0 => Json::String((0..rng.gen_range(1..20)).map(|_| safe[rng.gen_range(0..safe.len())]).collect()),
            1 => json!(rng.gen_range(-1e6..1e6)),
            2 => json!(rng.gen_range(-1000i64..1000)),
            _ => Json::Array((0..rng.gen_range(1..4)).map(|_| json!(rng.gen_range(1u64..512))).collect()),
        };
        assert_eq!(axis_texts(std::slice::from_ref(&v)), [old_name_text(&v)], "{v}");
    }
}

#[test]
fn values_that_collided_or_were_unsafe_get_distinct_encoded_names() {
    // The case: `m/hopper.xml` and `m_hopper.xml` were one folder.
    assert_eq!(axis_texts(&[json!("m/hopper.xml"), json!("m_hopper.xml")]), ["@m%2Fhopper.xml", "m_hopper.xml"]);
    // Same text, different values: both encoded, and told apart.
    assert_eq!(axis_texts(&[json!("1"), json!(1)]), ["@1", "@@1"]);
    assert_eq!(axis_texts(&[json!("64x64"), json!([64, 64])]), ["@64x64", "@@%5B64%2C64%5D"]);
    assert_eq!(axis_texts(&[json!(""), json!([]), json!(null)]), ["@", "@@%5B%5D", "@@null"]);
    assert_eq!(run_name("hopper", "ppo", &[("model", "@m%2Fhopper.xml")], 3), "hopper-ppo-model=@m%2Fhopper.xml-s3");
}

/// A random JSON value from a hostile alphabet (separators, quotes, shell and HTML syntax, the
/// encoding's own `@` and `%`, non-ASCII), nested up to `depth`.
fn hostile(rng: &mut ChaCha8Rng, depth: u32) -> Json {
    const PIECES: [&str; 24] =
        ["a", "b", "x", "1", "/", "\\", ".", "..", "_", "-", "@", "%", "%2F", " ", "'", "\"", "$(", "`", "<", ">", "\n", "é", "~", "="];
    match rng.gen_range(0..if depth == 0 { 3 } else { 5 }) {
        0 | 1 => Json::String((0..rng.gen_range(0..6)).map(|_| PIECES[rng.gen_range(0..PIECES.len())]).collect()),
        2 => [json!(rng.gen_range(0..3)), json!(rng.gen_bool(0.5)), json!(0.5), Json::Null][rng.gen_range(0..4)].clone(),
        3 => Json::Array((0..rng.gen_range(0..3)).map(|_| hostile(rng, depth - 1)).collect()),
        _ => json!({ "k": hostile(rng, depth - 1) }),
    }
}

#[test]
fn any_values_give_distinct_safe_folder_names() {
    let mut rng = ChaCha8Rng::seed_from_u64(19);
    let mut values_tried = 0;
    for _ in 0..20_000 {
        let mut values: Vec<Json> = Vec::new();
        for _ in 0..rng.gen_range(1..6) {
            let v = hostile(&mut rng, 2);
            if !values.contains(&v) {
                values.push(v);
            }
        }
        values_tried += values.len();
        let texts = axis_texts(&values);
        let distinct: HashSet<&String> = texts.iter().collect();
        assert_eq!(distinct.len(), values.len(), "two values, one text: {values:?} -> {texts:?}");
        for t in &texts {
            let name = run_name("hopper", "ppo", &[("model", t)], 1);
            assert!(name.chars().all(|c| c.is_ascii_alphanumeric() || "-_.+=%@".contains(c)), "unsafe character in {name:?}");
            assert!(!name.contains('/') && name != "." && name != "..");
        }
    }
    assert!(values_tried > 50_000, "{values_tried}");
}

#[test]
fn a_value_listed_twice_or_a_name_too_long_is_refused_with_its_line() {
    let msg = refused(&format!("{HEAD}[grid]\nclip_eps = [0.1, 0.2, 0.10]\n"));
    assert!(msg.contains("exp.toml:7:") && msg.contains("clip_eps") && msg.contains("0.1 is listed twice"), "{msg}");
    let long = "m/".repeat(100) + "hopper.xml";
    let msg = refused(&format!("{HEAD}[grid]\nlr = [1e-4]\nmodel = [\"{long}\"]\n"));
    assert!(msg.contains("exp.toml:8:") && msg.contains("model") && msg.contains(&format!("at most {MAX_NAME_BYTES}")), "{msg}");
}

#[test]
fn the_eta_has_no_absurd_values() {
    assert_eq!(eta_text(3600, 3600, 60.0), "ETA 0:01:00");
    assert_eq!(eta_text(1_000_000, 2048, 1.5), "ETA 0:12:12");
    // Nothing done yet (e.g. every run finished so far was another sweep's): no rate, no ETA.
    assert_eq!(eta_text(1_000_000, 0, 30.0), "ETA —");
    assert_eq!(eta_text(1_000_000, 10, 0.0), "ETA —");
    assert_eq!(eta_text(u64::MAX, 1, 10.0), "ETA > 99 days");
    assert_eq!(eta_text(0, 0, 0.0), "ETA 0:00:00");
}

#[test]
fn an_experiment_name_that_is_not_one_plain_folder_name_is_refused() {
    let body = "tasks = [\"hopper\"]\nalgos = [\"tdeoc\"]\nseeds = [10]\nsteps = 4096\n";
    for name in ["..", ".", "../up", "a/b", "/abs", ".hidden", "", "a b", "$(x)", "a\\nb"] {
        let msg = refused(&format!("name = \"{name}\"\n{body}"));
        assert!(msg.contains("exp.toml:1:") && msg.contains("it names the sweep folder"), "{name:?}: {msg}");
    }
    // The sweep folder is then always a child of --out.
    let e = Experiment::parse(Path::new("exp.toml"), &format!("name = \"ok-1.2_x\"\n{body}")).unwrap();
    let out = Path::new("/o");
    assert_eq!(deoc::sweep::exec::sweep_dir(out, &e).parent(), Some(out));
}
