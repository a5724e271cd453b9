//! One update from a rollout (spec §5–§7): normaliser update, GAE over option values,
//! standardised advantages and D, per-option training sets with the reuse store, then
//! 10 epochs of shuffled full minibatches per option with Adam (main + termination groups).
//!
//! Each option's training set is a row-major table of the network's float type (normalised
//! s_t and s_{t+1}, a_t, π_old's log-prob, A, ret, termination weight, terminal flag), kept in
//! [`UpdateBuffers`] across iterations. An epoch's shuffle permutes the table's rows in place;
//! a minibatch is then a block of consecutive rows, read by the network without a copy. PPO
//! (K = 1) builds its table straight from the rollout; options go through the reuse store.
use super::config::{DScope, LrSchedule, SpecOrOriginal, TerminationObjective, TrainConfig};
use super::diversity::{d_signal, d_signal_by_option};
use super::error::AlgoError;
use super::gae::{compute_gae, explained_variance, mean_std, standardize};
use super::reuse::OptionStore;
use super::reward::augmented_reward;
use super::rollout::Rollout;
use super::sample::{Obs, Sample};
use super::termination::termination_weight;
use crate::nn::{
    Adam, Float, LossCoefs, LossStats, LossTerms, MinibatchRows, NnError, ObsNormalizer, SampleTable, TerminationWeights, TrainNet,
};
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
    /// Pearson correlation of the rollout's β(s′, o) with D(s′) over its termination decisions
    /// (TDEOC; `None` when either is constant).
    pub beta_d_correlation: Option<f64>,
    /// Per option, the mean of D(s′) over its termination decisions in the rollout (TDEOC).
    pub d_mean_by_option: Vec<f64>,
    /// Per option: whether it was trained this iteration (reuse store decision).
    pub trained: Vec<bool>,
    /// Floating-point operations of the update's matrix products (for GFLOP/s).
    pub flops: f64,
}

/// Per option, the mean of the values paired with it (0 for an option with none).
pub fn mean_by_option(k: usize, values: impl Iterator<Item = (usize, f64)>) -> Vec<f64> {
    let mut sum_count = vec![(0.0, 0usize); k];
    for (o, v) in values {
        sum_count[o] = (sum_count[o].0 + v, sum_count[o].1 + 1);
    }
    sum_count.iter().map(|&(sum, n)| if n > 0 { sum / n as f64 } else { 0.0 }).collect()
}

/// Buffers of the update kept across iterations: one training table per option, the gradient,
/// the permutation and the normalisation row (no allocation once they have grown).
#[derive(Debug, Clone, Default)]
pub struct UpdateBuffers<T> {
    tables: Vec<SampleTable<T>>,
    grad: Vec<T>,
    perm: Vec<usize>,
    spare: Vec<T>,
    seen: Vec<bool>,
    obs_buf: Vec<f64>,
}

/// Normalised `obs` and `next_obs` (vector observations; frames go beside the table, as they
/// are), the action and the targets of one sample, as table row `i`.
#[allow(clippy::too_many_arguments)]
fn write_row<T: Float>(
    table: &mut SampleTable<T>,
    i: usize,
    norm: &ObsNormalizer,
    buf: &mut Vec<f64>,
    obs: &Obs,
    next_obs: &Obs,
    action: &[f64],
    adv: f64,
    ret: f64,
    weight: f64,
    terminal: bool,
) -> Result<(), NnError> {
    let layout = table.layout();
    let od = layout.obs_dim;
    match (obs, next_obs) {
        (Obs::Vector(o), Obs::Vector(n)) if !table.is_pixels() => {
            let row = table.row_mut(i);
            buf.resize(od, 0.0);
            norm.normalize_into(o, buf)?;
            crate::nn::float::convert_into(buf, &mut row[..od]);
            norm.normalize_into(n, buf)?;
            crate::nn::float::convert_into(buf, &mut row[layout.next_obs()..layout.next_obs() + od]);
        }
        (Obs::Pixels(o), Obs::Pixels(n)) if table.is_pixels() => table.set_frames(i, o.clone(), n.clone()),
        _ => {
            return Err(NnError::ShapeMismatch {
                what: "observation kind of a sample (vector vs pixels) for the network",
                expected: od,
                got: 0,
            })
        }
    }
    let row = table.row_mut(i);
    crate::nn::float::convert_into(action, &mut row[layout.action()..layout.action() + layout.act_dim]);
    row[layout.advantage()] = T::of_f64(adv);
    row[layout.ret()] = T::of_f64(ret);
    row[layout.termination_weight()] = T::of_f64(weight);
    row[layout.terminal()] = if terminal { T::ONE } else { T::ZERO };
    Ok(())
}

/// Runs the update for one rollout; `stores` hold the reuse stores, one per option.
#[allow(clippy::too_many_arguments)]
pub fn update<T: Float, N: TrainNet<T>>(
    cfg: &TrainConfig,
    net: &mut N,
    norm: &mut ObsNormalizer,
    adam: &mut Adam<T>,
    stores: &mut [OptionStore<Sample>],
    rollout: &Rollout,
    rng: &mut ChaCha8Rng,
    progress: f64,
    buffers: &mut UpdateBuffers<T>,
) -> Result<UpdateStats, UpdateError> {
    let (k, act_dim) = (net.num_options(), net.act_dim());
    let t = rollout.len();
    let mut stats = UpdateStats { trained: vec![false; k], ..Default::default() };

    // Targets from the rollout-time values (spec §5), before the normaliser changes.
    let tau = if cfg.algorithm.augments_reward() { cfg.tau } else { 0.0 };
    let rewards: Vec<f64> = (0..t)
        .map(|i| augmented_reward(rollout.rewards[i], cfg.reward_scale, cfg.deliberation_cost, rollout.switched[i], rollout.bonus[i], tau))
        .collect();
    let (mut adv, ret) = compute_gae(
        &rewards,
        &rollout.q,
        &rollout.next_q,
        &rollout.terminated,
        &rollout.truncated,
        cfg.gamma,
        cfg.gae_lambda,
        cfg.bootstrap_truncation,
    )?;
    stats.explained_variance = explained_variance(&rollout.q, &ret).ok().filter(|v| v.is_finite());
    if cfg.standardize_advantages {
        standardize(&mut adv);
    }
    let objective = cfg.algorithm.termination_objective();
    let d = if objective == TerminationObjective::Diversity && k > 1 {
        let d = match cfg.d_scope {
            DScope::Batch => d_signal(&rollout.bonus, cfg.d_scale),
            DScope::Option => d_signal_by_option(&rollout.bonus, &rollout.options, k, cfg.d_scale),
        };
        stats.d_mean_std = Some(mean_std(&d));
        let decisions: Vec<usize> = (0..t).filter(|&i| rollout.takes_termination_decision(i)).collect();
        let beta: Vec<f64> = decisions.iter().map(|&i| rollout.beta_next[i]).collect();
        let d_at: Vec<f64> = decisions.iter().map(|&i| d[i]).collect();
        stats.beta_d_correlation = crate::results::stats::pearson(&beta, &d_at);
        stats.d_mean_by_option = mean_by_option(k, decisions.iter().map(|&i| (rollout.options[i], d[i])));
        d
    } else {
        vec![0.0; t]
    };

    // Normaliser: once per iteration with the whole batch, before the gradient steps (§2, §9.8);
    // pixel networks scale their frames themselves.
    if !net.reads_pixels() {
        norm.update_rows(rollout.obs_rows())?;
    }

    // Training tables per option (PPO: the whole rollout; options: through the reuse store, §7),
    // then π_old's log-probs.
    let layout = net.table_layout();
    let dc = cfg.deliberation_cost;
    // No termination decision at a terminal s' (nor at a truncation treated as terminal).
    let terminal = |i: usize| rollout.terminated[i] || (rollout.truncated[i] && !cfg.bootstrap_truncation);
    let UpdateBuffers { tables, grad, perm, spare, seen, obs_buf } = buffers;
    let pixels = net.reads_pixels();
    tables.resize_with(k, || if pixels { SampleTable::new_pixels(layout) } else { SampleTable::new(layout) });
    let mut train = Vec::new();
    if k == 1 {
        // PPO (K = 1) has no under-selected option: it trains on every batch (§7 is for options).
        let table = &mut tables[0];
        table.resize(t);
        for i in 0..t {
            let w = termination_weight(objective, 0.0, 0.0, d[i], dc, terminal(i));
            write_row(
                table,
                i,
                norm,
                obs_buf,
                &rollout.obs[i],
                &rollout.next_obs[i],
                &rollout.actions[i * act_dim..(i + 1) * act_dim],
                adv[i],
                ret[i],
                w,
                terminal(i),
            )?;
        }
        if t >= cfg.minibatch_size {
            train.push(0);
        }
    } else {
        let mut by_option: Vec<Vec<Sample>> = vec![Vec::new(); k];
        for i in 0..t {
            by_option[rollout.options[i]].push(Sample {
                obs: rollout.obs[i].clone(),
                action: rollout.actions[i * act_dim..(i + 1) * act_dim].to_vec(),
                advantage: adv[i],
                ret: ret[i],
                next_obs: rollout.next_obs[i].clone(),
                d: d[i],
                terminal: terminal(i),
            });
        }
        for (option, new) in by_option.into_iter().enumerate() {
            let Some(samples) = stores[option].decide(new).into_samples() else { continue };
            if samples.len() < cfg.minibatch_size {
                continue;
            }
            let table = &mut tables[option];
            table.resize(samples.len());
            for (i, s) in samples.iter().enumerate() {
                let w = termination_weight(objective, 0.0, 0.0, s.d, dc, s.terminal);
                write_row(table, i, norm, obs_buf, &s.obs, &s.next_obs, &s.action, s.advantage, s.ret, w, s.terminal)?;
            }
            train.push(option);
        }
    }
    for &option in &train {
        net.write_old_log_probs(&mut tables[option], option)?;
        // π_old's forward: the policy trunk and option o's mean block per sample.
        stats.flops += (tables[option].rows() * net.old_log_prob_flops_per_sample()) as f64;
    }

    let lr_frac = if cfg.lr_schedule == LrSchedule::Linear { (1.0 - progress).max(0.0) } else { 1.0 };
    let shared_adam = cfg.termination_adam == SpecOrOriginal::Original && k > 1;
    if cfg.lr_schedule == LrSchedule::Linear {
        let frac = lr_frac;
        adam.set_lr(0, cfg.lr * frac)?;
        if adam.groups.len() > 1 {
            adam.set_lr(1, cfg.termination_lr * frac)?;
        }
    }
    let coefs = LossCoefs {
        clip_eps: cfg.clip_eps,
        ent_coef: cfg.ent_coef,
        vf_coef: cfg.vf_coef,
        omega_ent_coef: cfg.omega_ent_coef,
        ..Default::default()
    };
    grad.resize(net.num_params(), T::ZERO);
    let oc_weights = objective == TerminationObjective::OptionCriticAdvantage && k > 1;
    let flops_per_sample = net.minibatch_flops_per_sample(oc_weights) as f64;
    let mut sum = LossStats::default();
    let mb = cfg.minibatch_size;
    for &option in &train {
        stats.trained[option] = true;
        let table = &mut tables[option];
        let n = table.rows();
        for _ in 0..cfg.epochs {
            perm.clear();
            perm.extend(0..n);
            perm.shuffle(rng);
            table.permute_rows(perm, spare, seen)?;
            let table = &*table;
            // OC/DEOC: Q(s',o) − V(s') + dc from the current weights, a constant for the gradient (§6).
            let live_weight = |row: usize, q_next: f64, v_next: f64| {
                termination_weight(objective, q_next, v_next, 0.0, dc, table.get(row, layout.terminal()) != T::ZERO)
            };
            for start in (0..n / mb * mb).step_by(mb) {
                let termination = if oc_weights { TerminationWeights::FromValues(&live_weight) } else { TerminationWeights::Column };
                let rows = MinibatchRows { option, table, rows: start..start + mb, termination };
                let l = if shared_adam {
                    original_termination_steps(cfg, net, adam, &rows, &coefs, grad, lr_frac)?
                } else {
                    let l = net.minibatch_loss(&rows, &coefs, Some(grad))?;
                    let scale = cfg.max_grad_norm.map_or(1.0, |max| clip_scale(grad, max));
                    adam.step_scaled(net.params_mut(), grad, scale)?;
                    l
                };
                accumulate(&mut sum, &l);
                stats.minibatches += 1;
                stats.flops += flops_per_sample * mb as f64 * if shared_adam { 2.0 } else { 1.0 };
            }
        }
    }
    stats.loss = scale(sum, stats.minibatches);
    Ok(stats)
}

/// `termination_adam = original` (spec §9 row 3): the original code's one Adam stepped twice per
/// minibatch, first on the termination loss alone with every parameter group at
/// `termination_lr`, then on the other terms with every group at `lr` (each scaled by the lr
/// schedule's `lr_frac`). The moments are shared, so the second step keeps moving the β
/// weights along the first step's momentum. Returns the minibatch's loss statistics (both).
fn original_termination_steps<T: Float, N: TrainNet<T>>(
    cfg: &TrainConfig,
    net: &mut N,
    adam: &mut Adam<T>,
    rows: &MinibatchRows<'_, T>,
    coefs: &LossCoefs,
    grad: &mut [T],
    lr_frac: f64,
) -> Result<LossStats, UpdateError> {
    let mut step = |terms: LossTerms, lr: f64, net: &mut N| -> Result<LossStats, UpdateError> {
        for g in 0..adam.groups.len() {
            adam.set_lr(g, lr * lr_frac)?;
        }
        let l = net.minibatch_loss(rows, &LossCoefs { terms, ..*coefs }, Some(&mut *grad))?;
        let scale = cfg.max_grad_norm.map_or(1.0, |max| clip_scale(grad, max));
        adam.step_scaled(net.params_mut(), grad, scale)?;
        Ok(l)
    };
    let termination = step(LossTerms { termination: true, ..LossTerms::NONE }, cfg.termination_lr, net)?;
    let mut rest = step(LossTerms { termination: false, ..LossTerms::ALL }, cfg.lr, net)?;
    rest.termination_loss = termination.termination_loss;
    rest.total += termination.total;
    Ok(rest)
}

/// The factor that brings the gradient's global norm down to `max` (1 if it is below).
fn clip_scale<T: Float>(grad: &[T], max: f64) -> f64 {
    let norm = grad.iter().map(|g| g.as_f64() * g.as_f64()).sum::<f64>().sqrt();
    if norm > max {
        max / norm
    } else {
        1.0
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
    for v in [
        &mut s.total,
        &mut s.policy_loss,
        &mut s.value_loss,
        &mut s.omega_loss,
        &mut s.termination_loss,
        &mut s.entropy,
        &mut s.omega_entropy,
        &mut s.approx_kl,
        &mut s.clip_fraction,
    ] {
        *v *= f;
    }
    s
}
