//! The learners (spec: algorithms.md §1–§9): one option-critic learner whose settings give PPO
//! (K = 1), OC (PPOC), DEOC and TDEOC — `learner.rs` drives `rollout.rs` (§3) and `update.rs`
//! (§5–§7); the pure pieces (GAE, the diversity bonus and D, the reuse store, the termination
//! weight, the reward) are in their own files and tested against hand computations.
//!
//! Decisions the spec leaves open, and where the harness differs from the original code
//! (besides §9, which the code follows):
//! - Terminal next states carry no termination decision: their termination weight is 0 (§6).
//! - At a time-limit truncation no termination is drawn; the bootstrap value is the expected
//!   continuation (1 − β(s',o))·Q(s',o) + β(s',o)·V(s') at the final observation.
//! - With `bootstrap_truncation = false` a truncated s' counts as terminal for the termination
//!   loss too.
//! - Reuse store (§7): an option with fewer than `min` samples in the first iteration waits in
//!   the store (the original trained on whatever the first batch held). PPO (K = 1) has no
//!   store: it trains on each batch.
//! - The PPO ratio's π_old is the network at the start of the update with the normaliser
//!   already updated (baselines ppo1 copies the obs filter into oldpi), so old log-probs are
//!   recomputed then, not stored during the rollout.
//! - A MuJoCo physics warning ends the episode as terminal with reward 0 and is logged as an
//!   event (MuJoCo has reset the state itself).
//! - For K > 4 the 6 pairs of the diversity bonus are drawn without replacement.
//! - Budgets: the CLI default is 1M steps; the thesis used 2M (Ch. 3), 4M (Ch. 4) and 10M on
//!   Humanoid — pass `--steps`. A budget is rounded up to whole iterations.
//! - Checkpoints (`crate::checkpoint`) hold the [`learner::LearnerState`]: everything that
//!   changes during training, the task mid-episode included.
//! - Pixel tasks (MiniWorld) run through the same learner: the task is a [`crate::envs::Task`]
//!   (vector or pixel observations), observations are stored as [`sample::Obs`] (f64 vectors or
//!   u8 frames, never widened in storage), the network follows the task (`nn::OptionCriticNet`
//!   on vectors, `nn::PixelOptionCriticNet` — a shared CNN under it — on frames, both
//!   `nn::TrainNet` for the update), and a discrete action is stored as one value, its index.
//!   Frames are not normalised (the network scales them by 1/255).

pub mod config;
pub mod diversity;
pub mod error;
pub mod evaluate;
pub mod gae;
pub mod learner;
pub mod option_stats;
pub mod presets;
pub mod reuse;
pub mod reward;
pub mod rollout;
pub mod sample;
pub mod seeding;
pub mod termination;
pub mod update;
pub mod validate;
