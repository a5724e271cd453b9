//! PPOC sample-reuse store (spec §7, §9 item 7): every branch and every boundary, with numbers.
//! Samples are `u32` tags: 1xxx = iteration 1's samples, 2xxx = iteration 2's, and so on, so we
//! can check WHICH samples are trained on, not only how many.

use deoc::algo::reuse::{OptionStore, ReuseDecision};

/// `n` samples tagged with the iteration number.
fn batch(iteration: u32, n: usize) -> Vec<u32> {
    (0..n as u32).map(|k| iteration * 1000 + k).collect()
}

/// A store of minimum `m` already holding `s` samples from iteration 1 (reached via the Skip
/// branch if s < m, or via TrainNew/TrainConcatenated if s ≥ m).
fn store_with(m: usize, s: usize) -> OptionStore<u32> {
    let mut st = OptionStore::new(m);
    let d = st.decide(batch(1, s));
    assert_eq!(d.trains(), s >= m);
    assert_eq!(st.len(), s);
    st
}

#[test]
fn skip_append_when_store_plus_new_below_min() {
    // m = 160: s = 50, n = 100 → 150 < 160: append and skip.
    let mut st = store_with(160, 50);
    assert_eq!(st.decide(batch(2, 100)), ReuseDecision::SkipAppended);
    assert_eq!(st.len(), 150);
    assert_eq!(st.samples()[..50], batch(1, 50)[..]);
    assert_eq!(st.samples()[50..], batch(2, 100)[..]);
    // s + n = m − 1 = 159 still skips.
    let mut st = store_with(160, 59);
    assert_eq!(st.decide(batch(2, 100)), ReuseDecision::SkipAppended);
    assert_eq!(st.len(), 159);
}

#[test]
fn first_iteration_with_few_samples_is_kept_not_trained() {
    // Empty store, n = 40 < 160: appended, skipped; n = 0: nothing changes.
    let mut st: OptionStore<u32> = OptionStore::new(160);
    assert!(st.is_empty());
    assert_eq!(st.decide(batch(1, 40)), ReuseDecision::SkipAppended);
    assert_eq!(st.len(), 40);
    assert_eq!(st.decide(Vec::new()), ReuseDecision::SkipAppended);
    assert_eq!(st.len(), 40);
}

#[test]
fn train_on_concatenation_when_store_short_and_sum_reaches_min() {
    // s = 100, n = 80: 180 ≥ 160: train on the 180 (old first, then new); store keeps them.
    let mut st = store_with(160, 100);
    let d = st.decide(batch(2, 80));
    let want: Vec<u32> = batch(1, 100).into_iter().chain(batch(2, 80)).collect();
    assert_eq!(d, ReuseDecision::TrainConcatenated(want.clone()));
    assert_eq!(st.samples(), &want[..]);
    // Boundary s + n = m exactly (the original's bug): 100 + 60 = 160 trains on the 160.
    let mut st = store_with(160, 100);
    let d = st.decide(batch(2, 60));
    assert_eq!(d.into_samples().map(|v| v.len()), Some(160));
}

#[test]
fn new_batch_at_or_above_min_with_short_store_trains_on_concatenation() {
    // s = 30 < m, n = 160 = m exactly: concatenation of 190.
    let mut st = store_with(160, 30);
    match st.decide(batch(2, 160)) {
        ReuseDecision::TrainConcatenated(v) => {
            assert_eq!(v.len(), 190);
            assert_eq!(v[0], 1000);
            assert_eq!(v[30], 2000);
        }
        other => panic!("expected TrainConcatenated, got {other:?}"),
    }
    // Empty store, n = 500: trains on exactly the new data (concatenation with nothing).
    let mut st: OptionStore<u32> = OptionStore::new(200);
    assert_eq!(st.decide(batch(1, 500)), ReuseDecision::TrainConcatenated(batch(1, 500)));
}

#[test]
fn replace_and_skip_when_store_used_and_new_below_min() {
    // s = 300 ≥ m (already trained on), n = 20 < 160: store := the 20 new, skip.
    let mut st = store_with(160, 300);
    assert_eq!(st.decide(batch(2, 20)), ReuseDecision::SkipReplaced);
    assert_eq!(st.samples(), &batch(2, 20)[..]);
    // Boundary s = m exactly counts as "used": replaced, skip.
    let mut st = store_with(160, 160);
    assert_eq!(st.decide(batch(2, 159)), ReuseDecision::SkipReplaced);
    assert_eq!(st.samples(), &batch(2, 159)[..]);
    // n = 0 with a used store: emptied, skip.
    let mut st = store_with(160, 200);
    assert_eq!(st.decide(Vec::new()), ReuseDecision::SkipReplaced);
    assert!(st.is_empty());
}

#[test]
fn train_on_new_only_when_both_at_or_above_min() {
    // s = 300, n = 250 (m = 200, K ≥ 3): train on the 250 new only; store := new.
    let mut st = store_with(200, 300);
    assert_eq!(st.decide(batch(2, 250)), ReuseDecision::TrainNew(batch(2, 250)));
    assert_eq!(st.samples(), &batch(2, 250)[..]);
    // Boundaries: n = m exactly and s = m exactly both count as "enough".
    let mut st = store_with(200, 200);
    assert_eq!(st.decide(batch(2, 200)), ReuseDecision::TrainNew(batch(2, 200)));
}

#[test]
fn multi_iteration_sequence() {
    // m = 160, n per iteration: 70, 70, 30, 200, 10, 155.
    let mut st: OptionStore<u32> = OptionStore::new(160);
    assert_eq!(st.min_samples(), 160);
    let mut trained = Vec::new();
    for (it, n) in [70usize, 70, 30, 200, 10, 155].into_iter().enumerate() {
        let d = st.decide(batch(it as u32 + 1, n));
        trained.push((d.trains(), d.into_samples().map_or(0, |v| v.len()), st.len()));
    }
    assert_eq!(
        trained,
        vec![
            (false, 0, 70),   // 0 + 70 < 160: append
            (false, 0, 140),  // 70 + 70 < 160: append
            (true, 170, 170), // 140 < 160 ≤ 170: concatenation
            (true, 200, 200), // store used (170 ≥ 160), new 200 ≥ 160: new only
            (false, 0, 10),   // store used, new 10 < 160: replace, skip
            (true, 165, 165), // 10 < 160 ≤ 165: concatenation
        ]
    );
}

/// `reuse_rule = original` (spec §9 row 10): a short store (s < m) with a new batch of at least m
/// trains on the NEW batch only and keeps only it; every other cell is the spec's.
#[test]
fn original_rule_trains_on_the_new_batch_when_it_alone_reaches_min() {
    use deoc::algo::config::SpecOrOriginal;
    let original = |s: usize| {
        let mut st = OptionStore::with_rule(160, SpecOrOriginal::Original);
        st.decide(batch(1, s));
        assert_eq!(st.len(), s);
        st
    };
    // s = 30 < m, n = 200 ≥ m: the spec trains on 230, the original on the 200 new.
    let mut st = original(30);
    assert_eq!(st.rule(), SpecOrOriginal::Original);
    assert_eq!(st.decide(batch(2, 200)), ReuseDecision::TrainNew(batch(2, 200)));
    assert_eq!(st.samples(), &batch(2, 200)[..]);
    assert_eq!(store_with(160, 30).decide(batch(2, 200)).into_samples().map(|v| v.len()), Some(230));
    // Boundary n = m exactly is "at least m": new only (the spec: 30 + 160 = 190).
    assert_eq!(original(30).decide(batch(2, 160)), ReuseDecision::TrainNew(batch(2, 160)));
    // n = m − 1 with s + n ≥ m: both rules concatenate.
    let want: Vec<u32> = batch(1, 30).into_iter().chain(batch(2, 159)).collect();
    assert_eq!(original(30).decide(batch(2, 159)), ReuseDecision::TrainConcatenated(want));
    // First iteration with a large batch: the same samples either way (the store was empty).
    assert_eq!(original(0).decide(batch(2, 500)), ReuseDecision::TrainNew(batch(2, 500)));
    // The other branches are unchanged.
    assert_eq!(original(50).decide(batch(2, 100)), ReuseDecision::SkipAppended);
    assert_eq!(original(300).decide(batch(2, 20)), ReuseDecision::SkipReplaced);
    assert_eq!(original(300).decide(batch(2, 250)), ReuseDecision::TrainNew(batch(2, 250)));
    // The default constructor is the spec's rule.
    assert_eq!(OptionStore::<u32>::new(160).rule(), SpecOrOriginal::Spec);
}

#[test]
fn reuse_rule_is_a_config_setting_with_the_spec_default() {
    use deoc::algo::config::{Algo, SpecOrOriginal, TrainConfig};
    let cfg = TrainConfig::for_task("hopper", Algo::Oc).unwrap();
    assert_eq!((cfg.reuse_rule, cfg.head_init), (SpecOrOriginal::Spec, SpecOrOriginal::Spec));
    let json = serde_json::to_value(&cfg).unwrap();
    assert_eq!((json["reuse_rule"].as_str(), json["head_init"].as_str()), (Some("spec"), Some("spec")));
    // A logged config without the fields (older logs) reads back with the defaults.
    let mut obj = json.as_object().unwrap().clone();
    obj.remove("reuse_rule");
    obj.remove("head_init");
    let back: TrainConfig = serde_json::from_value(serde_json::Value::Object(obj)).unwrap();
    assert_eq!(back, cfg);
    let mut orig = cfg.clone();
    orig.reuse_rule = SpecOrOriginal::Original;
    assert_eq!(serde_json::from_value::<TrainConfig>(serde_json::to_value(&orig).unwrap()).unwrap().reuse_rule, SpecOrOriginal::Original);
}

#[test]
fn the_rule_is_saved_with_the_store() {
    use deoc::algo::config::SpecOrOriginal;
    let mut st = OptionStore::with_rule(160, SpecOrOriginal::Original);
    st.decide(batch(1, 30));
    let json = serde_json::to_value(&st).unwrap();
    assert_eq!(json["rule"], "original");
    assert_eq!(serde_json::from_value::<OptionStore<u32>>(json.clone()).unwrap(), st);
    let mut old = json;
    old.as_object_mut().unwrap().remove("rule");
    assert_eq!(
        serde_json::from_value::<OptionStore<u32>>(old).unwrap().rule(),
        SpecOrOriginal::Spec,
        "a store saved before the setting existed"
    );
}
