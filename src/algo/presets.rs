//! Per-task, per-algorithm defaults of `TrainConfig` (spec §8 / thesis Table A.3, A.4;
//! transfer-tasks.md).
//!
//! Termination lr = 2/3 × main lr (spec §9 item 3): the original code stepped ONE shared Adam
//! twice per minibatch — a termination step with lr 5e-7 (negligible), then the main step, whose
//! Adam moments still held the termination weights' gradients, so it moved the termination
//! weights with an effective lr of about 2/3 of the main lr. The harness makes that explicit as a
//! separate parameter group, so the thesis's nominal termination lrs (5e-7, TMaze 5e-8) are NOT used.
//!
//! Decisions the spec leaves open (documented here, all overridable):
//! - lr of PPO and DEOC on the transfer tasks and TMaze (the thesis gives only OC and TDEOC):
//!   the OC value (1e-4).
//! - reward_scale on TMaze: 1 (its sparse +1 reward is not a locomotion reward); the hurdle and
//!   ice-wall tasks are locomotion tasks, so 0.1 for K ≥ 2.
//! - Pixel tasks (pixel-tasks.md, Tables A.5/A.6): 4 epochs, intra-option entropy 0.1, linear
//!   lr decay, lr TDEOC 1e-4 and OC 3e-4 (PPO and DEOC: 3e-4, the original code's MiniWorld
//!   `optim_stepsize`), bonus scale 0.01, τ = 0 (sparse reward), reward scale 1; termination lr
//!   2/3 × lr as everywhere (Table A.5's 5e-7 is the shared-Adam leak, spec §9 item 3); budgets
//!   0.5M on OneRoom, 2M on TMaze and Sidewalk (thesis 4.1.3).
//! - total_steps: 1M on the five locomotion tasks (the thesis used 2M/4M, Humanoid 10M: set it);
//!   on the transfer tasks twice the switch point, so the switch is mid-run: hurdle 2000
//!   iterations, ice wall 1000, TMaze 200 (× 2048 steps).

use super::config::{Algo, DScope, LrSchedule, SpecOrOriginal, TrainConfig};
use super::diversity::DiversityEstimator;
use super::error::ConfigError;

/// The termination group's lr for a main lr: 2/3 × lr (see the module docs). Every place that
/// sets the main lr without an explicit termination lr (presets, `--lr`, experiment files) uses it.
pub fn default_termination_lr(lr: f64) -> f64 {
    lr * 2.0 / 3.0
}

/// Task names accepted by [`TrainConfig::for_task`]: every task of the registry
/// (`envs::registry`), each with its row below.
pub const TASK_NAMES: [&str; crate::envs::ALL_TASK_NAMES.len()] = crate::envs::ALL_TASK_NAMES;

/// Per-task table row: τ, lr per algorithm, clip ε, task kind, bonus scale and budget.
struct TaskRow {
    tau: f64,
    lr_ppo: f64,
    lr_oc: f64,
    lr_deoc: f64,
    lr_tdeoc: f64,
    clip_eps: f64,
    locomotion: bool,
    bonus_scale: f64,
    total_steps: u64,
}

/// Table A.3/A.4 and transfer-tasks.md values of one task, or `None` if unknown.
fn task_row(task: &str) -> Option<TaskRow> {
    let loco = |tau: f64| TaskRow {
        tau,
        lr_ppo: 3e-4,
        lr_oc: 3e-4,
        lr_deoc: 3e-4,
        lr_tdeoc: 1e-4,
        clip_eps: 0.2,
        locomotion: true,
        bonus_scale: 0.1,
        total_steps: 1_000_000,
    };
    let pixels = |total_steps: u64| TaskRow {
        tau: 0.0,
        lr_ppo: 3e-4,
        lr_oc: 3e-4,
        lr_deoc: 3e-4,
        lr_tdeoc: 1e-4,
        clip_eps: 0.2,
        locomotion: false,
        bonus_scale: 0.01,
        total_steps,
    };
    let transfer = |tau: f64, switch_iterations: u64| TaskRow {
        lr_ppo: 1e-4,
        lr_oc: 1e-4,
        lr_deoc: 1e-4,
        total_steps: 2 * switch_iterations * 2048,
        ..loco(tau)
    };
    Some(match task {
        "halfcheetah" => loco(0.7),
        "hopper" => loco(0.2),
        "walker2d" => loco(0.2),
        "ant" => loco(0.2),
        "humanoid" => TaskRow { lr_ppo: 1e-4, lr_oc: 1e-4, lr_deoc: 1e-4, lr_tdeoc: 3.33e-5, clip_eps: 0.1, ..loco(0.4) },
        "halfcheetah-hurdle" => transfer(0.6, 1000),
        "hopper-icewall" => transfer(0.4, 500),
        "tmaze" => TaskRow { lr_tdeoc: 3e-5, locomotion: false, bonus_scale: 0.01, ..transfer(0.0, 100) },
        "oneroom" => pixels(500_000),
        "miniworld-tmaze" | "miniworld-tmaze-left" | "miniworld-tmaze-right" | "sidewalk" => pixels(2_000_000),
        _ => return None,
    })
}

impl TrainConfig {
    /// Defaults for `task` and `algo` (spec §1, §8; transfer-tasks.md); error lists valid tasks.
    pub fn for_task(task: &str, algo: Algo) -> Result<TrainConfig, ConfigError> {
        let row = task_row(task).ok_or_else(|| ConfigError::UnknownTask { name: task.to_string(), valid: TASK_NAMES.join(", ") })?;
        // A MiniWorld pixel task (its registry kind): Table A.5's 4 epochs, entropy 0.1, linear lr schedule.
        let pixels = crate::envs::kind_of(task).is_some_and(crate::envs::TaskKind::observes_pixels);
        let num_options = if algo.uses_options() { 2 } else { 1 };
        let lr = match algo {
            Algo::Ppo => row.lr_ppo,
            Algo::Oc => row.lr_oc,
            Algo::Deoc => row.lr_deoc,
            Algo::Tdeoc => row.lr_tdeoc,
        };
        // τ only enters the reward of DEOC/TDEOC; for PPO/OC it is 0 by definition (spec §1).
        let tau = if algo.augments_reward() { row.tau } else { 0.0 };
        let reward_scale = if row.locomotion && num_options >= 2 { 0.1 } else { 1.0 };
        Ok(TrainConfig {
            task: task.to_string(),
            algorithm: algo,
            num_options,
            seed: 10,
            total_steps: row.total_steps,
            steps_per_iteration: 2048,
            epochs: if pixels { 4 } else { 10 },
            minibatch_size: if algo.uses_options() { 32 } else { 64 },
            clip_eps: row.clip_eps,
            gamma: 0.99,
            gae_lambda: 0.95,
            ent_coef: if pixels { 0.1 } else { 0.0 },
            vf_coef: 1.0,
            omega_ent_coef: 0.1,
            lr,
            termination_lr: default_termination_lr(lr),
            lr_schedule: if pixels { LrSchedule::Linear } else { LrSchedule::Constant },
            adam_beta1: 0.9,
            adam_beta2: 0.999,
            adam_eps: 1e-5,
            max_grad_norm: None,
            tau,
            reward_scale,
            bonus_scale: row.bonus_scale,
            bonus_pair_factor: 2.0,
            bonus_max_pairs: 6,
            diversity: DiversityEstimator::SoftmaxCe,
            d_scale: 10.0,
            d_scope: DScope::Batch,
            deliberation_cost: 0.0,
            reuse_min_samples_few_options: 160,
            reuse_min_samples_many_options: 200,
            bootstrap_truncation: true,
            standardize_advantages: true,
            hidden_sizes: vec![64, 64],
            hidden_init_gain: 1.0,
            head_init_gain: 1.0,
            mean_head_init_gain: 0.01,
            head_init: SpecOrOriginal::Spec,
            reuse_rule: SpecOrOriginal::Spec,
            termination_adam: SpecOrOriginal::Spec,
            log_std_init: 0.0,
            obs_clip: 5.0,
            obs_std_floor: 0.1,
            obs_norm_init_count: 1e-2,
            precision: crate::nn::Precision::F32,
        })
    }
}
