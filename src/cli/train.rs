//! `mujoco-train <task> [--algo ppo|oc|deoc|tdeoc] [--options K] [--seed S] [--steps N]
//! [--out DIR]` plus an override for each hyper-parameter. Defaults come from the spec's
//! tables for the task and algorithm (`TrainConfig::for_task`).
use super::CliResult;
use crate::algo::config::{Algo, SpecOrOriginal, TrainConfig};
use crate::algo::diversity::DiversityEstimator;
use crate::envs::{EnvOptions, TransferSwitch};
use crate::train::{run_request, EvalSettings, ProgressMode, Resume, RunRequest, RunSummary};
use clap::Args;
use std::io::Write;
use std::path::PathBuf;

/// Arguments of training (the task is the subcommand).
#[derive(Debug, Clone, Args)]
pub struct TrainArgs {
    /// Algorithm: ppo, oc, deoc or tdeoc.
    #[arg(long, default_value = "tdeoc", value_parser = parse_algo)]
    pub algo: Algo,
    /// Number of options K (ppo: 1; option learners: ≥ 2, default 2).
    #[arg(long)]
    pub options: Option<usize>,
    /// Root seed; every RNG of the run derives from it (the thesis used seeds 10..29).
    #[arg(long, default_value_t = 10)]
    pub seed: u64,
    /// Environment-step budget (default: 1M; transfer tasks: twice their switch point).
    #[arg(long)]
    pub steps: Option<u64>,
    /// Transfer tasks: switch after this many iterations (spec: hurdle 1000, ice wall 500, TMaze 100).
    #[arg(long)]
    pub switch_after_iterations: Option<u64>,
    /// Transfer tasks: obstacle before the switch (hurdle top height, m; ice-wall centre x, m).
    #[arg(long, requires = "obstacle_after")]
    pub obstacle_before: Option<f64>,
    /// Transfer tasks: obstacle after the switch (hurdle top height, m; ice-wall centre x, m).
    #[arg(long, requires = "obstacle_before")]
    pub obstacle_after: Option<f64>,
    /// Directory for the MCAP log and the checkpoints (created if missing).
    #[arg(long, default_value = "runs")]
    pub out: PathBuf,
    /// Continue the run whose checkpoint is in --out (same settings required); its log
    /// continues in a new part file `<run>.partN.mcap` beside the first.
    #[arg(long)]
    pub resume: bool,
    /// Iterations between checkpoints (a checkpoint is also written at the end and on SIGINT,
    /// SIGTERM and SIGUSR1, after which the run exits with code 75).
    #[arg(long, default_value_t = crate::train::DEFAULT_CHECKPOINT_EVERY)]
    pub checkpoint_every: u64,
    /// Evaluate the deterministic policy (mean action, greedy option, terminate when β > 0.5)
    /// after every N iterations and after the last, on a separate env; logged to /eval/episode.
    #[arg(long)]
    pub eval_every: Option<u64>,
    /// Episodes per evaluation.
    #[arg(long, default_value_t = 10, requires = "eval_every")]
    pub eval_episodes: usize,
    /// Log the paths (x, y, option, terminations) of the episodes that end in every K-th
    /// iteration to /train/trajectory.
    #[arg(long)]
    pub trajectory_every: Option<u64>,
    /// Progress output: auto (a bar on a terminal), lines, or quiet.
    #[arg(long, value_enum, default_value_t = ProgressMode::Auto)]
    pub progress: ProgressMode,
    /// Ant only: contact forces in the observation (obs 111) and the contact cost.
    #[arg(long)]
    pub contact_forces: bool,
    /// Load the task's model from this MJCF file instead of the built-in one.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Pixel tasks: thesis4 (turn left, turn right, forward, back; thesis 4.1.3) or miniworld3
    /// (MiniWorld's own set, no move back).
    #[arg(long, value_enum, default_value_t = crate::envs::miniworld::ActionSet::Thesis4)]
    pub actions: crate::envs::miniworld::ActionSet,
    /// Hyper-parameter overrides.
    #[command(flatten)]
    pub hp: Overrides,
}

/// Overrides of single hyper-parameters (each defaults to the spec's table value).
#[derive(Debug, Clone, Default, Args)]
pub struct Overrides {
    /// Main Adam learning rate.
    #[arg(long)]
    pub lr: Option<f64>,
    /// Learning rate of the termination (β) parameters (default 2/3 × lr).
    #[arg(long)]
    pub termination_lr: Option<f64>,
    /// Reward trade-off τ of DEOC/TDEOC: r' = (1−τ)·r + τ·R_bonus.
    #[arg(long)]
    pub tau: Option<f64>,
    /// PPO clip ε.
    #[arg(long)]
    pub clip_eps: Option<f64>,
    /// Discount γ.
    #[arg(long)]
    pub gamma: Option<f64>,
    /// GAE λ.
    #[arg(long)]
    pub gae_lambda: Option<f64>,
    /// Epochs per iteration.
    #[arg(long)]
    pub epochs: Option<usize>,
    /// Minibatch size.
    #[arg(long)]
    pub minibatch: Option<usize>,
    /// Environment steps per iteration.
    #[arg(long)]
    pub steps_per_iteration: Option<usize>,
    /// Intra-option policy entropy coefficient.
    #[arg(long)]
    pub ent_coef: Option<f64>,
    /// Critic loss weight.
    #[arg(long)]
    pub vf_coef: Option<f64>,
    /// Entropy coefficient c_Ω of the policy over options.
    #[arg(long)]
    pub omega_ent_coef: Option<f64>,
    /// Scale of the task reward entering learning.
    #[arg(long)]
    pub reward_scale: Option<f64>,
    /// Scale of the diversity bonus R_bonus.
    #[arg(long)]
    pub bonus_scale: Option<f64>,
    /// Scale of the standardised diversity signal D.
    #[arg(long)]
    pub d_scale: Option<f64>,
    /// Steps D is standardised over: batch (the thesis) or option (each option's own steps).
    #[arg(long, value_parser = |s: &str| s.parse::<crate::algo::config::DScope>().map_err(|e| e.to_string()))]
    pub d_scope: Option<crate::algo::config::DScope>,
    /// Deliberation cost subtracted at each option termination.
    #[arg(long)]
    pub deliberation_cost: Option<f64>,
    /// Diversity estimator: softmax-ce or gaussian-kl.
    #[arg(long)]
    pub diversity: Option<String>,
    /// Treat time-limit truncations as terminal (the original code's behaviour).
    #[arg(long)]
    pub no_bootstrap_truncation: bool,
    /// Clip the gradient's global norm (default: no clipping).
    #[arg(long)]
    pub max_grad_norm: Option<f64>,
    /// Hidden layer widths of each trunk, comma-separated (default 64,64).
    #[arg(long, value_delimiter = ',')]
    pub hidden: Option<Vec<usize>>,
    /// Init of the Q, β and mean heads: spec (per-unit normc) or original (normc over the option axis; §9 row 9).
    #[arg(long, value_parser = |s: &str| parse_spec_or_original("head_init", s))]
    pub head_init: Option<SpecOrOriginal>,
    /// Sample reuse when the store is short but the new batch reaches the minimum: spec (store + new) or original (new only; §9 row 10).
    #[arg(long, value_parser = |s: &str| parse_spec_or_original("reuse_rule", s))]
    pub reuse_rule: Option<SpecOrOriginal>,
    /// Float type of the networks and the optimiser: f32 (default) or f64.
    #[arg(long, value_parser = parse_precision)]
    pub precision: Option<crate::nn::Precision>,
}

fn parse_spec_or_original(setting: &'static str, s: &str) -> Result<SpecOrOriginal, String> {
    SpecOrOriginal::parse_for(setting, s).map_err(|e| e.to_string())
}

fn parse_precision(s: &str) -> Result<crate::nn::Precision, String> {
    s.parse().map_err(|e: crate::nn::float::UnknownPrecision| e.to_string())
}

fn parse_algo(s: &str) -> Result<Algo, String> {
    s.parse().map_err(|e: crate::algo::error::ConfigError| e.to_string())
}

/// Builds the configuration from the task, the algorithm and the overrides.
pub fn build_config(task: &str, args: &TrainArgs) -> Result<TrainConfig, Box<dyn std::error::Error>> {
    let mut c = TrainConfig::for_task(task, args.algo)?;
    c.seed = args.seed;
    if let Some(steps) = args.steps {
        c.total_steps = steps;
    }
    if let Some(k) = args.options {
        c.num_options = k;
    }
    let h = &args.hp;
    if let Some(v) = h.lr {
        c.lr = v;
        // Keep the documented 2/3 ratio unless the termination lr is given too.
        c.termination_lr = crate::algo::presets::default_termination_lr(v);
    }
    macro_rules! set {
        ($($field:ident <- $arg:ident),*) => { $(if let Some(v) = h.$arg.clone() { c.$field = v; })* };
    }
    set!(termination_lr <- termination_lr, tau <- tau, clip_eps <- clip_eps, gamma <- gamma, gae_lambda <- gae_lambda,
         epochs <- epochs, minibatch_size <- minibatch, steps_per_iteration <- steps_per_iteration, ent_coef <- ent_coef,
         vf_coef <- vf_coef, omega_ent_coef <- omega_ent_coef, reward_scale <- reward_scale, bonus_scale <- bonus_scale,
         d_scale <- d_scale, d_scope <- d_scope, deliberation_cost <- deliberation_cost, hidden_sizes <- hidden, head_init <- head_init,
         reuse_rule <- reuse_rule, precision <- precision);
    if let Some(d) = &h.diversity {
        c.diversity = d.parse::<DiversityEstimator>()?;
    }
    if h.no_bootstrap_truncation {
        c.bootstrap_truncation = false;
    }
    if h.max_grad_norm.is_some() {
        c.max_grad_norm = h.max_grad_norm;
    }
    c.validate()?;
    Ok(c)
}

/// The transfer switch the flags ask for (`None`: the task's own default, or not a transfer task).
fn transfer_switch(task: &str, cfg: &TrainConfig, args: &TrainArgs) -> Result<Option<TransferSwitch>, Box<dyn std::error::Error>> {
    let obstacle = args.obstacle_before.zip(args.obstacle_after);
    Ok(TransferSwitch::requested(task, cfg.steps_per_iteration, args.switch_after_iterations, obstacle)?)
}

/// Runs training for `task`.
pub fn run_task(task: &str, args: TrainArgs) -> CliResult {
    let cfg = build_config(task, &args)?;
    let stop = crate::log::install_stop_handler()?;
    let env_options = env_options(task, &cfg, &args)?;
    eprintln!(
        "training {} on {} with K = {}, seed {}, {} steps (lr {:e}, tau {}); log directory {}",
        cfg.algorithm,
        cfg.task,
        cfg.num_options,
        cfg.seed,
        cfg.total_steps,
        cfg.lr,
        cfg.tau,
        args.out.display()
    );
    let mut req = RunRequest::new(cfg, env_options, &args.out);
    req.display = args.progress;
    req.checkpoint_every = args.checkpoint_every;
    req.resume = if args.resume { Resume::Required } else { Resume::Never };
    req.eval = args.eval_every.map(|every| EvalSettings { every, episodes: args.eval_episodes });
    req.trajectory_every = args.trajectory_every;
    let summary = run_request(&req, &stop)?;
    report_summary(&summary, "--resume")
}

/// The task options the flags ask for.
pub fn env_options(task: &str, cfg: &TrainConfig, args: &TrainArgs) -> Result<EnvOptions, Box<dyn std::error::Error>> {
    let pixel_actions = args.actions;
    Ok(EnvOptions {
        contact_forces: args.contact_forces,
        model_path: args.model.clone(),
        transfer: transfer_switch(task, cfg, args)?,
        pixel_actions,
    })
}

/// Prints where the run's files are; an interrupted run is reported as [`Interrupted`] (exit
/// code 75), saying how to continue it (`how` is the flag or command that resumes).
pub fn report_summary(summary: &RunSummary, how: &str) -> CliResult {
    // Not eprintln!/println!: under a sweep they are the run's files, perhaps on a full disk.
    if summary.already_done {
        let _ =
            writeln!(std::io::stderr(), "the run {} had already finished ({} steps); nothing to do", summary.run_stem, summary.global_step);
    }
    if let Some(i) = summary.resumed_from {
        let _ = writeln!(std::io::stderr(), "resumed {} at iteration {i}", summary.run_stem);
    }
    let _ = writeln!(std::io::stdout(), "log: {}\ncheckpoint: {}", summary.log.display(), summary.checkpoint.display());
    match summary.stop_reason {
        Some(reason) => Err(Box::new(Interrupted {
            message: format!(
                "stopped by {} after {} steps; the checkpoint and the log are complete up to there (continue with {how})",
                reason.signal_name(),
                summary.global_step
            ),
        })),
        None => Ok(()),
    }
}

/// A run (or sweep) stopped by a signal after writing its checkpoint(s): not a failure, it can
/// be resumed (exit code 75).
#[derive(Debug, thiserror::Error)]
#[error("{message}")]
pub struct Interrupted {
    /// What stopped and how to continue.
    pub message: String,
}
