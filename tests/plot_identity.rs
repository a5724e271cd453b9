//! Run identity (task, algo, seed) from config metadata, with file-name and provenance fallbacks.

use std::path::Path;

use deoc::log::{Provenance, RunRecord};
use deoc::results::runs::RunSeries;
use serde_json::json;

#[test]
fn identity_comes_from_config_first() {
    let config = json!({"task": "ant", "algorithm": "tdeoc", "seed": 4}).as_object().unwrap().clone();
    let rec = RunRecord { config, ..Default::default() };
    let run = RunSeries::from_record(Path::new("/x/hopper-ppo-s1-20261213T154300Z.mcap"), rec);
    assert_eq!((run.task.as_str(), run.algo.as_str(), run.seed.as_str()), ("ant", "tdeoc", "4"));
    assert_eq!(run.name, "hopper-ppo-s1-20261213T154300Z");
}

#[test]
fn identity_falls_back_to_the_file_name_and_provenance() {
    let run = RunSeries::from_record(Path::new("half-cheetah-oc-s12-20261213T154300Z.mcap"), RunRecord::default());
    assert_eq!((run.task.as_str(), run.algo.as_str(), run.seed.as_str()), ("half-cheetah", "oc", "12"));
    let provenance = Some(Provenance::from_metadata(&[("seed".to_string(), "77".to_string())].into()));
    let rec = RunRecord { provenance, ..Default::default() };
    let run = RunSeries::from_record(Path::new("whatever.mcap"), rec);
    assert_eq!((run.task.as_str(), run.algo.as_str(), run.seed.as_str()), ("unknown", "unknown", "77"));
}
