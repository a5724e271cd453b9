//! The per-option minibatch loss of the option-critic network and its hand-written backprop
//! (spec §6): clipped surrogate, critic, policy over options, termination, with the
//! stop-gradients of spec §2 — one fused pass over a block of rows of a training table:
//! both trunks forward once, only the head units the loss reads (Q(s,o), option o's means,
//! all K π_Ω logits, β(s',o)), the value trunk at s' once (and the policy trunk at s' when the
//! termination weights come from the current values), then every parameter block's gradient
//! written exactly once (blocks the minibatch does not move are zeroed), so the gradient
//! buffer needs no clearing pass.
//!
//! The element-wise parts (log-probabilities, ratios, softmax, sigmoid, the statistics) are
//! evaluated in f64 from the network's outputs; their gradients are rounded to `T`.

use super::dist::{action_index, clipped_surrogate, log_softmax, sigmoid, softmax, ActionDist, HALF_LN_2PI};
use super::error::NnError;
use super::float::Float;
use super::gemm::MatRef;
use super::loss::{LossCoefs, LossStats, Minibatch, MinibatchRows, TableLayout, TerminationWeights};
use std::ops::Range;

use super::linear::Linear;
use super::mlp::{sized, Mlp, WeightsT};
use super::option_critic::{OptionCriticNet, Scratch};

/// B×h row-major features as a view.
fn rows_of<T>(h: usize, b: usize, f: &[T]) -> MatRef<'_, T> {
    MatRef::row_major(f, b, h, h)
}

impl<T: Float> OptionCriticNet<T> {
    fn check_minibatch(&self, mb: &Minibatch, coefs: &LossCoefs) -> Result<usize, NnError> {
        let b = mb.obs.nrows();
        if b == 0 {
            return Err(NnError::EmptyMinibatch);
        }
        if mb.option >= self.num_options {
            return Err(NnError::OptionOutOfRange { option: mb.option, num_options: self.num_options });
        }
        let shape = |what, expected, got| {
            if expected == got {
                Ok(())
            } else {
                Err(NnError::ShapeMismatch { what, expected, got })
            }
        };
        shape("obs columns", self.obs_dim, mb.obs.ncols())?;
        shape("actions rows", b, mb.actions.nrows())?;
        shape("actions columns", self.act_dim, mb.actions.ncols())?;
        shape("old_log_prob length", b, mb.old_log_prob.len())?;
        shape("advantages length", b, mb.advantages.len())?;
        shape("returns length", b, mb.returns.len())?;
        if self.num_options >= 2 && coefs.terms.termination {
            shape("next_obs rows", b, mb.next_obs.nrows())?;
            shape("next_obs columns", self.obs_dim, mb.next_obs.ncols())?;
            shape("termination_weight length", b, mb.termination_weight.len())?;
        }
        Ok(b)
    }

    /// Loss of one minibatch of one option (spec §6) without gradient.
    pub fn loss(&mut self, mb: &Minibatch, coefs: &LossCoefs) -> Result<LossStats, NnError> {
        self.check_minibatch(mb, coefs)?;
        let table = mb.to_table::<T>(self.obs_dim, self.act_dim);
        let rows = MinibatchRows { option: mb.option, table: &table, rows: 0..table.rows(), termination: TerminationWeights::Column };
        self.minibatch_loss(&rows, coefs, None)
    }

    /// Loss of one minibatch of one option (spec §6) and its gradient, overwritten into `grad`
    /// (flat layout, length `num_params`). Stop-gradients: the policy term moves the policy trunk,
    /// the mean head and option o's log-std; the value term the value trunk and Q head; the
    /// omega term only the π_Ω head; the termination term only the β head.
    pub fn loss_and_grad(&mut self, mb: &Minibatch, coefs: &LossCoefs, grad: &mut [T]) -> Result<LossStats, NnError> {
        self.check_minibatch(mb, coefs)?;
        let table = mb.to_table::<T>(self.obs_dim, self.act_dim);
        let rows = MinibatchRows { option: mb.option, table: &table, rows: 0..table.rows(), termination: TerminationWeights::Column };
        self.minibatch_loss(&rows, coefs, Some(grad))
    }

    /// The loss of a block of rows of a training table (the update's path) and, with `grad`,
    /// its gradient overwritten into `grad` (see [`OptionCriticNet::loss_and_grad`]).
    pub fn minibatch_loss(&mut self, mb: &MinibatchRows<'_, T>, coefs: &LossCoefs, grad: Option<&mut [T]>) -> Result<LossStats, NnError> {
        self.minibatch_loss_to_input(mb, coefs, grad, None)
    }

    /// [`OptionCriticNet::minibatch_loss`], and with `d_obs` (B×obs_dim) also dL/ds_t, the
    /// gradient at the network's input through the value and policy trunks (the π_Ω and β
    /// terms read stopped features) — for a trunk under this network. Needs `grad`.
    pub fn minibatch_loss_to_input(
        &mut self,
        mb: &MinibatchRows<'_, T>,
        coefs: &LossCoefs,
        grad: Option<&mut [T]>,
        mut d_obs: Option<&mut [T]>,
    ) -> Result<LossStats, NnError> {
        self.check_rows(mb, grad.as_deref(), d_obs.as_deref_mut())?;
        // The trunks' Wᵀ copies are taken out of the scratch while the terms borrow it.
        let (mut value_t, mut policy_t) = (std::mem::take(&mut self.scratch.value_t), std::mem::take(&mut self.scratch.policy_t));
        let stats = self.loss_terms(mb, coefs, grad, d_obs, &mut value_t, &mut policy_t);
        (self.scratch.value_t, self.scratch.policy_t) = (value_t, policy_t);
        stats
    }

    /// The checks of a block of rows (and of the gradient buffers) before the loss; zeroes
    /// `d_obs`, which the trunks' backward passes add to.
    fn check_rows(&self, mb: &MinibatchRows<'_, T>, grad: Option<&[T]>, d_obs: Option<&mut [T]>) -> Result<(), NnError> {
        let b = mb.rows.len();
        if b == 0 {
            return Err(NnError::EmptyMinibatch);
        }
        if mb.option >= self.num_options {
            return Err(NnError::OptionOutOfRange { option: mb.option, num_options: self.num_options });
        }
        if mb.table.layout() != self.table_layout() {
            return Err(NnError::ShapeMismatch {
                what: "training table observation width",
                expected: self.obs_dim,
                got: mb.table.layout().obs_dim,
            });
        }
        if mb.rows.end > mb.table.rows() {
            return Err(NnError::ShapeMismatch { what: "minibatch rows end (table rows)", expected: mb.table.rows(), got: mb.rows.end });
        }
        if let Some(g) = grad {
            if g.len() != self.params.len() {
                return Err(NnError::ShapeMismatch { what: "grad length", expected: self.params.len(), got: g.len() });
            }
        }
        if let Some(d) = d_obs {
            if grad.is_none() || d.len() != b * self.obs_dim {
                return Err(NnError::ShapeMismatch {
                    what: "input-gradient length (B × obs_dim, with a parameter gradient)",
                    expected: b * self.obs_dim,
                    got: d.len(),
                });
            }
            d.iter_mut().for_each(|v| *v = T::ZERO);
        }
        Ok(())
    }

    /// The four terms of spec §6 in order (critic, intra-option policy, policy over options,
    /// termination), each writing its parameter blocks' gradient.
    fn loss_terms(
        &mut self,
        mb: &MinibatchRows<'_, T>,
        coefs: &LossCoefs,
        mut grad: Option<&mut [T]>,
        mut d_obs: Option<&mut [T]>,
        value_t: &mut WeightsT<T>,
        policy_t: &mut WeightsT<T>,
    ) -> Result<LossStats, NnError> {
        let layout = mb.table.layout();
        let x = Batch {
            mb,
            layout,
            obs: mb.table.block(mb.rows.clone(), TableLayout::OBS, layout.obs_dim),
            next_obs: mb.table.block(mb.rows.clone(), layout.next_obs(), layout.obs_dim),
            b: mb.rows.len(),
            bf: mb.rows.len() as f64,
            o: mb.option,
            k: self.num_options,
            ad: self.act_dim,
            hw: self.dist.head_width(),
            h: self.value_trunk.out_dim(),
            dist: self.dist,
            log_std_o: self.log_std_range(mb.option),
        };
        let Self { params, value_trunk, q_head, policy_trunk, action_head, log_std, pi_omega_head, beta_head, scratch: s, .. } = self;
        let params: &[T] = params;
        // The trunks' forwards from row-major Wᵀ where the direct GEMM takes them (same bits).
        let value_wt = value_trunk.forward_takes_weights_t::<T>().then(|| value_trunk.refresh_weights_t(params, value_t));
        let policy_wt = policy_trunk.forward_takes_weights_t::<T>().then(|| policy_trunk.refresh_weights_t(params, policy_t));
        let n = Net {
            params,
            value_trunk,
            q_head,
            policy_trunk,
            action_head,
            log_std: log_std.clone(),
            pi_omega_head: pi_omega_head.as_ref(),
            beta_head: beta_head.as_ref(),
            value_wt,
            policy_wt,
        };
        let mut stats = LossStats::default();
        critic_term(&n, &x, s, coefs, grad.as_deref_mut(), d_obs.as_deref_mut(), &mut stats);
        if coefs.terms.policy || (coefs.terms.omega && n.pi_omega_head.is_some()) {
            n.policy_trunk.forward_with(n.params, n.policy_wt, x.obs, &mut s.policy);
        }
        policy_term(&n, &x, s, coefs, grad.as_deref_mut(), d_obs, &mut stats)?;
        omega_term(&n, &x, s, coefs, grad.as_deref_mut(), &mut stats);
        termination_term(&n, &x, s, coefs, grad, &mut stats);
        stats.total = stats.policy_loss + stats.value_loss + stats.omega_loss + stats.termination_loss;
        Ok(stats)
    }
}

/// The parts of the network the loss terms read, borrowed apart from its scratch.
struct Net<'a, T> {
    params: &'a [T],
    value_trunk: &'a Mlp,
    q_head: &'a Linear,
    policy_trunk: &'a Mlp,
    action_head: &'a Linear,
    /// Every option's log-std parameters.
    log_std: Range<usize>,
    pi_omega_head: Option<&'a Linear>,
    beta_head: Option<&'a Linear>,
    /// The trunks' Wᵀ copies, where the forwards read them.
    value_wt: Option<&'a [T]>,
    policy_wt: Option<&'a [T]>,
}

/// One block of rows as the loss terms read it.
struct Batch<'a, 'm, T> {
    mb: &'m MinibatchRows<'a, T>,
    layout: TableLayout,
    obs: MatRef<'m, T>,
    next_obs: MatRef<'m, T>,
    /// Rows B (as a count and as f64), option o, options K, action width, head width per
    /// option, trunk width.
    b: usize,
    bf: f64,
    o: usize,
    k: usize,
    ad: usize,
    hw: usize,
    h: usize,
    dist: ActionDist,
    /// Option o's log-std parameters.
    log_std_o: Range<usize>,
}

impl<T: Float> Batch<'_, '_, T> {
    /// Column `c` of the block's row `i`, in f64.
    fn col(&self, i: usize, c: usize) -> f64 {
        self.mb.table.get(self.mb.rows.start + i, c).as_f64()
    }
}

/// Sets a parameter block of the gradient to zero (a term the minibatch does not move).
fn zero<T: Float>(g: &mut [T], r: Range<usize>) {
    g[r].iter_mut().for_each(|v| *v = T::ZERO);
}

/// Critic: vf_coef·mean((Q(s,o) − ret)²) — value trunk + Q head (and dL/ds_t through them).
fn critic_term<T: Float>(
    n: &Net<'_, T>,
    x: &Batch<'_, '_, T>,
    s: &mut Scratch<T>,
    coefs: &LossCoefs,
    grad: Option<&mut [T]>,
    d_obs: Option<&mut [T]>,
    stats: &mut LossStats,
) {
    let (b, bf, h) = (x.b, x.bf, x.h);
    if !coefs.terms.value {
        if let Some(g) = grad {
            zero(g, n.value_trunk.range());
            zero(g, n.q_head.range());
        }
        return;
    }
    n.value_trunk.forward_with(n.params, n.value_wt, x.obs, &mut s.value);
    let q_o = n.q_head.units(x.o, 1);
    let q = sized(&mut s.q, b);
    q_o.forward(n.params, rows_of(h, b, n.value_trunk.features(&s.value)), q);
    let d_q = sized(&mut s.d_q, b);
    let mut sq = 0.0;
    for i in 0..b {
        let diff = q[i].as_f64() - x.col(i, x.layout.ret());
        sq += diff * diff;
        d_q[i] = T::of_f64(2.0 * coefs.vf_coef * diff / bf);
    }
    stats.value_loss = coefs.vf_coef * sq / bf;
    if let Some(g) = grad {
        zero(g, n.q_head.range());
        let (hv, top) = n.value_trunk.features_and_top_delta(&mut s.value);
        q_o.backward_params(rows_of(h, b, hv), d_q, g);
        q_o.input_grad(n.params, d_q, b, top);
        n.value_trunk.backward_to_input(n.params, x.obs, &mut s.value, g, d_obs.map(|d| (d, true)));
    }
}

/// Intra-option policy: clipped surrogate (spec §6) — policy trunk, the policy head's block of
/// option o, and o's log-std (Gaussian); the policy trunk's forward is done.
fn policy_term<T: Float>(
    n: &Net<'_, T>,
    x: &Batch<'_, '_, T>,
    s: &mut Scratch<T>,
    coefs: &LossCoefs,
    grad: Option<&mut [T]>,
    d_obs: Option<&mut [T]>,
    stats: &mut LossStats,
) -> Result<(), NnError> {
    let (b, bf, h, hw, ad, layout) = (x.b, x.bf, x.h, x.hw, x.ad, x.layout);
    if !coefs.terms.policy {
        if let Some(g) = grad {
            zero(g, n.policy_trunk.range());
            zero(g, n.action_head.range());
            zero(g, n.log_std.clone());
        }
        return Ok(());
    }
    let block = n.action_head.units(x.o * hw, hw);
    let means = sized(&mut s.means, b * hw);
    block.forward(n.params, rows_of(h, b, n.policy_trunk.features(&s.policy)), means);
    let d_means = sized(&mut s.d_means, b * hw);
    let (eps, mut surr, mut kl, mut clipped) = (coefs.clip_eps, 0.0, 0.0, 0usize);
    match x.dist {
        ActionDist::Gaussian { .. } => {
            s.inv_std.clear();
            s.inv_std.extend(n.params[x.log_std_o.clone()].iter().map(|ls| (-ls.as_f64()).exp()));
            let log_std_sum: f64 = n.params[x.log_std_o.clone()].iter().map(|ls| ls.as_f64()).sum();
            s.d_log_std_row.clear();
            s.d_log_std_row.resize(ad, 0.0);
            for i in 0..b {
                // log N(a; μ, σ²) = −½Σz² − Σlogσ − ½·d·ln(2π), z = (a − μ)/σ
                let mut half_z2 = 0.0;
                for d in 0..ad {
                    let z = (x.col(i, layout.action() + d) - means[i * ad + d].as_f64()) * s.inv_std[d];
                    half_z2 += 0.5 * z * z;
                }
                let logp = -half_z2 - log_std_sum - ad as f64 * HALF_LN_2PI;
                let old = x.col(i, layout.old_log_prob());
                let (sur, d_logp, clip) = clipped_surrogate(logp, old, x.col(i, layout.advantage()), eps);
                surr += sur;
                kl += old - logp;
                clipped += usize::from(clip);
                let d_logp = d_logp / bf;
                for d in 0..ad {
                    let z = (x.col(i, layout.action() + d) - means[i * ad + d].as_f64()) * s.inv_std[d];
                    // d logp/dμ = z/σ, d logp/dlogσ = z² − 1
                    d_means[i * ad + d] = T::of_f64(d_logp * z * s.inv_std[d]);
                    s.d_log_std_row[d] += d_logp * (z * z - 1.0);
                }
            }
            // H = Σ(logσ + ½ln(2πe)); its gradient wrt each logσ is 1.
            stats.entropy = log_std_sum + ad as f64 * (HALF_LN_2PI + 0.5);
        }
        ActionDist::Categorical { n_actions } => {
            s.row.resize(hw, 0.0);
            s.row2.resize(hw, 0.0);
            let mut ent = 0.0;
            for i in 0..b {
                for j in 0..hw {
                    s.row[j] = means[i * hw + j].as_f64();
                }
                log_softmax(&s.row, &mut s.row2);
                let value = x.col(i, layout.action());
                let a = action_index(value, n_actions).ok_or(NnError::ActionOutOfRange { value, n_actions })?;
                let logp = s.row2[a];
                let old = x.col(i, layout.old_log_prob());
                let (sur, d_logp, clip) = clipped_surrogate(logp, old, x.col(i, layout.advantage()), eps);
                surr += sur;
                kl += old - logp;
                clipped += usize::from(clip);
                ent += categorical_row_grad(&s.row2, a, d_logp, coefs.ent_coef, bf, &mut d_means[i * hw..(i + 1) * hw]);
            }
            stats.entropy = ent / bf;
        }
    }
    stats.policy_loss = -surr / bf - coefs.ent_coef * stats.entropy;
    stats.approx_kl = kl / bf;
    stats.clip_fraction = clipped as f64 / bf;
    if let Some(g) = grad {
        zero(g, n.action_head.range());
        zero(g, n.log_std.clone());
        for (gi, d) in g[x.log_std_o.clone()].iter_mut().zip(&s.d_log_std_row) {
            *gi = T::of_f64(d - coefs.ent_coef);
        }
        let (hp, top) = n.policy_trunk.features_and_top_delta(&mut s.policy);
        block.backward_params(rows_of(h, b, hp), d_means, g);
        block.input_grad(n.params, d_means, b, top);
        n.policy_trunk.backward_to_input(n.params, x.obs, &mut s.policy, g, d_obs.map(|d| (d, true)));
    }
    Ok(())
}

/// The logit gradient of one row of a categorical head's loss term w·log p_a − c·H (w = the
/// term's derivative in log p_a), divided by the batch size `bf`, into `out`; returns the row's
/// entropy H. With the row's log-softmax `log_p`: H = −Σ p log p, dH/dz_j = −p_j(log p_j + H),
/// d log p_a/dz_j = δ_aj − p_j. The policy's categorical actions (w from the clipped surrogate)
/// and π_Ω (w = −A) share it.
fn categorical_row_grad<T: Float>(log_p: &[f64], a: usize, w: f64, c: f64, bf: f64, out: &mut [T]) -> f64 {
    let hh: f64 = -log_p.iter().map(|lp| lp.exp() * lp).sum::<f64>();
    for (j, d) in out.iter_mut().enumerate() {
        let (lp, p) = (log_p[j], log_p[j].exp());
        let d_lp = if j == a { 1.0 } else { 0.0 } - p;
        let d_h = -p * (lp + hh);
        *d = T::of_f64((w * d_lp - c * d_h) / bf);
    }
    hh
}

/// Policy over options: −mean(log π_Ω(o|s)·A) − c_Ω·mean(H) — π_Ω head only.
fn omega_term<T: Float>(
    n: &Net<'_, T>,
    x: &Batch<'_, '_, T>,
    s: &mut Scratch<T>,
    coefs: &LossCoefs,
    grad: Option<&mut [T]>,
    stats: &mut LossStats,
) {
    let Some(ph) = n.pi_omega_head else { return };
    if !coefs.terms.omega {
        if let Some(g) = grad {
            zero(g, ph.range());
        }
        return;
    }
    let (b, bf, h, k, o) = (x.b, x.bf, x.h, x.k, x.o);
    let hp = rows_of(h, b, n.policy_trunk.features(&s.policy));
    let logits = sized(&mut s.omega_logits, b * k);
    ph.affine().forward(n.params, hp, logits);
    let d_omega = sized(&mut s.d_omega, b * k);
    s.row.resize(k, 0.0);
    s.row2.resize(k, 0.0);
    let c = coefs.omega_ent_coef;
    let (mut pg, mut ent) = (0.0, 0.0);
    for i in 0..b {
        for j in 0..k {
            s.row[j] = logits[i * k + j].as_f64();
        }
        log_softmax(&s.row, &mut s.row2);
        let a = x.col(i, x.layout.advantage());
        pg += s.row2[o] * a;
        ent += categorical_row_grad(&s.row2, o, -a, c, bf, &mut d_omega[i * k..(i + 1) * k]);
    }
    stats.omega_entropy = ent / bf;
    stats.omega_loss = -pg / bf - c * ent / bf;
    if let Some(g) = grad {
        ph.affine().backward_params(hp, d_omega, g);
    }
}

/// Termination: mean(β(s',o)·w), w constant — β head only (value features of s' stopped).
fn termination_term<T: Float>(
    n: &Net<'_, T>,
    x: &Batch<'_, '_, T>,
    s: &mut Scratch<T>,
    coefs: &LossCoefs,
    grad: Option<&mut [T]>,
    stats: &mut LossStats,
) {
    let Some(bh) = n.beta_head else { return };
    if !coefs.terms.termination {
        if let Some(g) = grad {
            zero(g, bh.range());
        }
        return;
    }
    let (b, bf, h, k, o) = (x.b, x.bf, x.h, x.k, x.o);
    n.value_trunk.forward_with(n.params, n.value_wt, x.next_obs, &mut s.value_next);
    let hv_next = rows_of(h, b, n.value_trunk.features(&s.value_next));
    let beta_o = bh.units(o, 1);
    let logits = sized(&mut s.beta_logits, b);
    beta_o.forward(n.params, hv_next, logits);
    let from_values = match &x.mb.termination {
        TerminationWeights::Column => None,
        TerminationWeights::FromValues(f) => Some(f),
    };
    if from_values.is_some() {
        // Q(s',·) and π_Ω(·|s') with the current weights, for V(s') = Σ π_Ω·Q.
        n.q_head.affine().forward(n.params, hv_next, sized(&mut s.q_next, b * k));
        if let Some(ph) = n.pi_omega_head {
            n.policy_trunk.forward_with(n.params, n.policy_wt, x.next_obs, &mut s.policy_next);
            ph.affine().forward(n.params, rows_of(h, b, n.policy_trunk.features(&s.policy_next)), sized(&mut s.omega_next, b * k));
        }
    }
    let d_beta = sized(&mut s.d_beta, b);
    s.row.resize(k, 0.0);
    s.row2.resize(k, 0.0);
    let mut sum = 0.0;
    for i in 0..b {
        let w = match from_values {
            None => x.col(i, x.layout.termination_weight()),
            Some(f) => {
                for j in 0..k {
                    s.row[j] = s.omega_next[i * k + j].as_f64();
                }
                softmax(&s.row, &mut s.row2);
                let v: f64 = (0..k).map(|j| s.row2[j] * s.q_next[i * k + j].as_f64()).sum();
                f(x.mb.rows.start + i, s.q_next[i * k + o].as_f64(), v)
            }
        };
        let beta = sigmoid(logits[i].as_f64());
        sum += beta * w;
        d_beta[i] = T::of_f64(w * beta * (1.0 - beta) / bf);
    }
    stats.termination_loss = sum / bf;
    if let Some(g) = grad {
        zero(g, bh.range());
        beta_o.backward_params(hv_next, d_beta, g);
    }
}
