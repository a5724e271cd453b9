//! PPOC's sample reuse for under-selected options (spec §7, §9 item 7).
//!
//! One [`OptionStore`] per option. Each iteration the caller passes the option's NEW samples
//! (owned copies, e.g. structs of obs/action/log-prob/advantage/return — or indices wrapped in
//! an owned type if it only ever trains on the current batch) to [`OptionStore::decide`], which
//! says whether to train the option and on what. With n = new samples, s = stored samples and
//! m = `min_samples`, the four branches are a complete partition of (s, n):
//!
//! | case | condition | action | store afterwards |
//! |---|---|---|---|
//! | [`ReuseDecision::SkipReplaced`] | s ≥ m and n < m | skip | the new samples |
//! | [`ReuseDecision::SkipAppended`] | s < m and s + n < m | skip | store ++ new |
//! | [`ReuseDecision::TrainConcatenated`] | s < m and s + n ≥ m | train on store ++ new | store ++ new |
//! | [`ReuseDecision::TrainNew`] | s ≥ m and n ≥ m | train on new only | the new samples |
//!
//! Boundaries (each "exactly m" case goes to the side that has ≥ m samples to train on):
//! - Invariant: s ≥ m exactly when the store's content has ALREADY been trained on (it is only
//!   ever left ≥ m by the two Train branches; the Skip branches leave it < m). So a store of
//!   exactly m is "used": with n < m it is replaced (the spec's "store has more"), with n ≥ m
//!   the new data alone is trained on (the spec's "both exceed min", read as ≥).
//! - s + n = m exactly with s < m: trains on the concatenation (spec "store < min ≤ store + new").
//! - n = m exactly with s < m: trains on the concatenation (it already has ≥ m samples).
//!   The original `pposgd_simple.py` used strict `<`/`>` everywhere, so at s + n = m, n = m or
//!   s = m no branch fired and it trained on the PREVIOUS option's dataset (spec §9 item 7).
//! - n = 0 (option never active): by the table — s ≥ m: store emptied, skip; s < m: unchanged,
//!   skip. (The original skipped without touching the store; both choices lead to the same
//!   training on every later iteration, because a used store is never trained on again.)
//! - First iteration (empty store, s = 0): the table applies, so an option with n < m samples is
//!   not trained but kept. (The original trained on the first batch whatever its size.)
//!
//! `reuse_rule = original` (spec §9 row 10) changes one cell: with s < m and n ≥ m the original's
//! trailing `if` (new batch and dataset both above the minimum) overwrote the concatenation it had
//! just built, so it trained on the NEW batch only and kept only that; the rule gives
//! [`ReuseDecision::TrainNew`] there and the store holds the new samples (still ≥ m, so the
//! invariant holds). With s + n ≥ m and n < m both rules train on the concatenation. The
//! boundary fix of §9 item 7 is kept under both rules ("at least m" = n ≥ m, as row 10 reads).

use super::config::SpecOrOriginal;

/// What to do with one option this iteration.
#[derive(Debug, Clone, PartialEq)]
pub enum ReuseDecision<S> {
    /// Few new samples, store already used: the store now holds the new samples; skip training.
    SkipReplaced,
    /// Store and new together are still too few: appended to the store; skip training.
    SkipAppended,
    /// Store was short but store ++ new reaches the minimum: train on these samples.
    TrainConcatenated(Vec<S>),
    /// Store already used and the new batch is large enough: train on the new samples only.
    TrainNew(Vec<S>),
}

impl<S> ReuseDecision<S> {
    /// The samples to train on, or `None` if the option is skipped this iteration.
    pub fn into_samples(self) -> Option<Vec<S>> {
        match self {
            ReuseDecision::TrainConcatenated(v) | ReuseDecision::TrainNew(v) => Some(v),
            ReuseDecision::SkipReplaced | ReuseDecision::SkipAppended => None,
        }
    }

    /// True if the option is trained this iteration.
    pub fn trains(&self) -> bool {
        matches!(self, ReuseDecision::TrainConcatenated(_) | ReuseDecision::TrainNew(_))
    }
}

/// Per-option store of owned samples carried across iterations (spec §7); serialisable for
/// checkpoints (a saved store without a rule reads back with the spec's).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OptionStore<S: Clone> {
    min_samples: usize,
    #[serde(default)]
    rule: SpecOrOriginal,
    samples: Vec<S>,
}

impl<S: Clone> OptionStore<S> {
    /// An empty store with the minimum m (160 for K < 3, 200 for K ≥ 3; `TrainConfig::reuse_min_samples`)
    /// and the spec's rule.
    pub fn new(min_samples: usize) -> Self {
        Self::with_rule(min_samples, SpecOrOriginal::Spec)
    }

    /// An empty store with the minimum m and the given `reuse_rule` (see the module doc).
    pub fn with_rule(min_samples: usize, rule: SpecOrOriginal) -> Self {
        OptionStore { min_samples, rule, samples: Vec::new() }
    }

    /// The reuse rule (`spec` or `original`).
    pub fn rule(&self) -> SpecOrOriginal {
        self.rule
    }

    /// The minimum number of samples m needed to train.
    pub fn min_samples(&self) -> usize {
        self.min_samples
    }

    /// Number of samples currently stored (s).
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// True if the store holds no samples.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// The stored samples.
    pub fn samples(&self) -> &[S] {
        &self.samples
    }

    /// Apply the reuse rule to this iteration's new samples (see the module table).
    pub fn decide(&mut self, new: Vec<S>) -> ReuseDecision<S> {
        let m = self.min_samples;
        let s = self.samples.len();
        let n = new.len();
        if s >= m || (self.rule == SpecOrOriginal::Original && n >= m) {
            self.samples = new;
            if n < m {
                ReuseDecision::SkipReplaced
            } else {
                ReuseDecision::TrainNew(self.samples.clone())
            }
        } else {
            self.samples.extend(new);
            if s + n < m {
                ReuseDecision::SkipAppended
            } else {
                ReuseDecision::TrainConcatenated(self.samples.clone())
            }
        }
    }
}
