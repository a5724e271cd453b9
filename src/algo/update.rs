//! One update from a rollout (spec §5–§7): normaliser update, GAE over option values,
//! standardised advantages and D, per-option training sets with the reuse store, then
//! 10 epochs of shuffled full minibatches per option with Adam (main + termination groups).
use super::config::{LrSchedule, TerminationObjective, TrainConfig};
use super::diversity::d_signal;
use super::error::AlgoError;
use super::gae::{compute_gae, explained_variance, standardize};
use super::reuse::OptionStore;
use super::reward::augmented_reward;
use super::rollout::Rollout;
use super::sample::Sample;
use super::termination::termination_weight;
use crate::nn::{Adam, LossCoefs, LossStats, Minibatch, NnError, ObsNormalizer, OptionCriticNet};
use nalgebra::DMatrix;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

/// Errors of an update.
#[derive(Debug, thiserror::Error)]
pub enum UpdateError {
    /// Shape errors in the network or optimiser.
    #[error(transparent)]
    Nn(#[from] NnError),
    /// Shape errors in GAE or D.
    #[error(transparent)]
    Algo(#[from] AlgoError),
}

/// What an update reports (means over all minibatches of all options and epochs).
#[derive(Debug, Clone, Default)]
pub struct UpdateStats {
    /// Mean of the loss terms and diagnostics over minibatches.
    pub loss: LossStats,
    /// Number of minibatch steps taken.
    pub minibatches: usize,
    /// Explained variance of Q(s_t,o_t) for the returns (None if undefined).
    pub explained_variance: Option<f64>,
    /// Mean and std of D over the batch (TDEOC).
    pub d_mean_std: Option<(f64, f64)>,
    /// Per option: whether it was trained this iteration (reuse store decision).
    pub trained: Vec<bool>,
}

/// Mean and population std.
pub fn mean_std(x: &[f64]) -> (f64, f64) {
    let n = x.len().max(1) as f64;
    let m = x.iter().sum::<f64>() / n;
    (m, (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n).sqrt())
}

fn rows(data: &[&[f64]], dim: usize, norm: &ObsNormalizer, normalise: bool) -> Result<DMatrix<f64>, NnError> {
    let mut m = DMatrix::zeros(data.len(), dim);
    let mut buf = vec![0.0; dim];
    for (i, r) in data.iter().enumerate() {
        if normalise {
            norm.normalize_into(r, &mut buf)?;
        } else {
            buf.copy_from_slice(r);
        }
        for (j, v) in buf.iter().enumerate() {
            m[(i, j)] = *v;
        }
    }
    Ok(m)
}

/// One option's training set, with the matrices and the old log-probabilities fixed at the
/// start of the update (π_old = the weights before any gradient step of this iteration).
struct TrainingSet {
    option: usize,
    samples: Vec<Sample>,
    obs: DMatrix<f64>,
    next_obs: DMatrix<f64>,
    actions: DMatrix<f64>,
    old_log_prob: Vec<f64>,
}

/// Runs the update for one rollout; `stores` hold the reuse stores, one per option.
#[allow(clippy::too_many_arguments)]
pub fn update(
    cfg: &TrainConfig,
    net: &mut OptionCriticNet,
    norm: &mut ObsNormalizer,
    adam: &mut Adam,
    stores: &mut [OptionStore<Sample>],
    rollout: &Rollout,
    rng: &mut ChaCha8Rng,
    progress: f64,
) -> Result<UpdateStats, UpdateError> {
    let (k, obs_dim, act_dim) = (net.num_options(), net.obs_dim(), net.act_dim());
    let t = rollout.len();
    let mut stats = UpdateStats { trained: vec![false; k], ..Default::default() };

    // Targets from the rollout-time values (spec §5), before the normaliser changes.
    let tau = if cfg.algorithm.augments_reward() { cfg.tau } else { 0.0 };
    let rewards: Vec<f64> = (0..t)
        .map(|i| augmented_reward(rollout.rewards[i], cfg.reward_scale, cfg.deliberation_cost, rollout.switched[i], rollout.bonus[i], tau))
        .collect();
    let (mut adv, ret) =
        compute_gae(&rewards, &rollout.q, &rollout.next_q, &rollout.terminated, &rollout.truncated, cfg.gamma, cfg.gae_lambda, cfg.bootstrap_truncation)?;
    stats.explained_variance = explained_variance(&rollout.q, &ret).ok().filter(|v| v.is_finite());
    if cfg.standardize_advantages {
        standardize(&mut adv);
    }
    let d = if cfg.algorithm.termination_objective() == TerminationObjective::Diversity && k > 1 {
        let d = d_signal(&rollout.bonus, cfg.d_scale);
        stats.d_mean_std = Some(mean_std(&d));
        d
    } else {
        vec![0.0; t]
    };

    // Normaliser: once per iteration with the whole batch, before the gradient steps (§2, §9.8).
    norm.update(&rollout.obs)?;

    // Training sets per option through the reuse store (§7), then π_old's log-probs.
    let mut by_option: Vec<Vec<Sample>> = vec![Vec::new(); k];
    for i in 0..t {
        by_option[rollout.options[i]].push(Sample {
            obs: rollout.obs[i * obs_dim..(i + 1) * obs_dim].to_vec(),
            action: rollout.actions[i * act_dim..(i + 1) * act_dim].to_vec(),
            advantage: adv[i],
            ret: ret[i],
            next_obs: rollout.next_obs[i * obs_dim..(i + 1) * obs_dim].to_vec(),
            d: d[i],
            // No termination decision at a terminal s' (nor at a truncation treated as terminal).
            terminal: rollout.terminated[i] || (rollout.truncated[i] && !cfg.bootstrap_truncation),
        });
    }
    let mut sets = Vec::new();
    for (option, new) in by_option.into_iter().enumerate() {
        // PPO (K = 1) has no under-selected option: it trains on every batch (§7 is for options).
        let samples = if k == 1 { new } else {
            let Some(samples) = stores[option].decide(new).into_samples() else { continue };
            samples
        };
        if samples.len() < cfg.minibatch_size {
            continue;
        }
        let obs_rows: Vec<&[f64]> = samples.iter().map(|s| s.obs.as_slice()).collect();
        let next_rows: Vec<&[f64]> = samples.iter().map(|s| s.next_obs.as_slice()).collect();
        let act_rows: Vec<&[f64]> = samples.iter().map(|s| s.action.as_slice()).collect();
        let obs = rows(&obs_rows, obs_dim, norm, true)?;
        let actions = rows(&act_rows, act_dim, norm, false)?;
        let old_log_prob = net.log_probs(&obs, &actions, option)?;
        sets.push(TrainingSet {
            option,
            obs,
            next_obs: rows(&next_rows, obs_dim, norm, true)?,
            actions,
            old_log_prob,
            samples,
        });
    }

    if cfg.lr_schedule == LrSchedule::Linear {
        let frac = (1.0 - progress).max(0.0);
        adam.set_lr(0, cfg.lr * frac)?;
        if adam.groups.len() > 1 {
            adam.set_lr(1, cfg.termination_lr * frac)?;
        }
    }
    let coefs = LossCoefs { clip_eps: cfg.clip_eps, ent_coef: cfg.ent_coef, vf_coef: cfg.vf_coef, omega_ent_coef: cfg.omega_ent_coef, ..Default::default() };
    let mut grad = vec![0.0; net.num_params()];
    let mut sum = LossStats::default();
    let empty = || DMatrix::zeros(0, 0);
    let mut mb = Minibatch { option: 0, obs: empty(), actions: empty(), old_log_prob: Vec::new(), advantages: Vec::new(), returns: Vec::new(), next_obs: empty(), termination_weight: Vec::new() };
    for set in &sets {
        stats.trained[set.option] = true;
        let n = set.samples.len();
        let mut idx: Vec<usize> = (0..n).collect();
        for _ in 0..cfg.epochs {
            idx.shuffle(rng);
            for chunk in idx.chunks_exact(cfg.minibatch_size) {
                fill_minibatch(cfg, net, set, chunk, &mut mb)?;
                let l = net.loss_and_grad(&mb, &coefs, &mut grad)?;
                if let Some(max) = cfg.max_grad_norm {
                    clip_global_norm(&mut grad, max);
                }
                adam.step(net.params_mut(), &grad)?;
                accumulate(&mut sum, &l);
                stats.minibatches += 1;
            }
        }
    }
    stats.loss = scale(sum, stats.minibatches);
    Ok(stats)
}

/// Fills `mb` with one minibatch (reusing its buffers); the termination weights come from
/// [`termination_weight`], the OC advantage evaluated with the current weights (§6).
fn fill_minibatch(cfg: &TrainConfig, net: &mut OptionCriticNet, set: &TrainingSet, chunk: &[usize], mb: &mut Minibatch) -> Result<(), NnError> {
    let o = set.option;
    mb.option = o;
    select_rows_into(&set.obs, chunk, &mut mb.obs);
    select_rows_into(&set.next_obs, chunk, &mut mb.next_obs);
    select_rows_into(&set.actions, chunk, &mut mb.actions);
    let samples = || chunk.iter().map(|&i| &set.samples[i]);
    mb.old_log_prob.clear();
    mb.old_log_prob.extend(chunk.iter().map(|&i| set.old_log_prob[i]));
    mb.advantages.clear();
    mb.advantages.extend(samples().map(|s| s.advantage));
    mb.returns.clear();
    mb.returns.extend(samples().map(|s| s.ret));
    mb.termination_weight.clear();
    let objective = cfg.algorithm.termination_objective();
    let dc = cfg.deliberation_cost;
    if objective == TerminationObjective::OptionCriticAdvantage {
        // Q(s',o) − V(s') with the current weights, a constant for the gradient (§6).
        let next = net.evaluate(&mb.next_obs)?;
        let v = next.value();
        mb.termination_weight.extend(samples().enumerate().map(|(i, s)| termination_weight(objective, next.q[(i, o)], v[i], s.d, dc, s.terminal)));
    } else {
        mb.termination_weight.extend(samples().map(|s| termination_weight(objective, 0.0, 0.0, s.d, dc, s.terminal)));
    }
    Ok(())
}

/// `dst` (resized to idx.len() × cols) = the rows `idx` of `src`, reallocating only on a new shape.
fn select_rows_into(src: &DMatrix<f64>, idx: &[usize], dst: &mut DMatrix<f64>) {
    let (rows, cols) = (src.nrows(), src.ncols());
    if dst.shape() != (idx.len(), cols) {
        *dst = DMatrix::zeros(idx.len(), cols);
    }
    let n = idx.len();
    let (s, d) = (src.as_slice(), dst.as_mut_slice());
    for j in 0..cols {
        let (sc, dc) = (&s[j * rows..(j + 1) * rows], &mut d[j * n..(j + 1) * n]);
        for (x, &i) in dc.iter_mut().zip(idx) {
            *x = sc[i];
        }
    }
}

fn clip_global_norm(grad: &mut [f64], max: f64) {
    let norm = grad.iter().map(|g| g * g).sum::<f64>().sqrt();
    if norm > max {
        let s = max / norm;
        grad.iter_mut().for_each(|g| *g *= s);
    }
}

fn accumulate(sum: &mut LossStats, l: &LossStats) {
    sum.total += l.total;
    sum.policy_loss += l.policy_loss;
    sum.value_loss += l.value_loss;
    sum.omega_loss += l.omega_loss;
    sum.termination_loss += l.termination_loss;
    sum.entropy += l.entropy;
    sum.omega_entropy += l.omega_entropy;
    sum.approx_kl += l.approx_kl;
    sum.clip_fraction += l.clip_fraction;
}

fn scale(mut s: LossStats, n: usize) -> LossStats {
    if n == 0 {
        return s;
    }
    let f = 1.0 / n as f64;
    for v in [&mut s.total, &mut s.policy_loss, &mut s.value_loss, &mut s.omega_loss, &mut s.termination_loss, &mut s.entropy, &mut s.omega_entropy, &mut s.approx_kl, &mut s.clip_fraction] {
        *v *= f;
    }
    s
}
