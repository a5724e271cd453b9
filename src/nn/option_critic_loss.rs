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
use super::mlp::sized;
use super::option_critic::OptionCriticNet;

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
        mut grad: Option<&mut [T]>,
        mut d_obs: Option<&mut [T]>,
    ) -> Result<LossStats, NnError> {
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
        if let Some(g) = grad.as_deref() {
            if g.len() != self.params.len() {
                return Err(NnError::ShapeMismatch { what: "grad length", expected: self.params.len(), got: g.len() });
            }
        }
        if let Some(d) = d_obs.as_deref_mut() {
            if grad.is_none() || d.len() != b * self.obs_dim {
                return Err(NnError::ShapeMismatch {
                    what: "input-gradient length (B × obs_dim, with a parameter gradient)",
                    expected: b * self.obs_dim,
                    got: d.len(),
                });
            }
            d.iter_mut().for_each(|v| *v = T::ZERO);
        }
        let (k, ad, o, dist) = (self.num_options, self.act_dim, mb.option, self.dist);
        let hw = dist.head_width();
        let bf = b as f64;
        let layout = mb.table.layout();
        let (table, rows) = (mb.table, mb.rows.clone());
        let col = |i: usize, c: usize| table.get(rows.start + i, c).as_f64();
        let obs = table.block(rows.clone(), TableLayout::OBS, layout.obs_dim);
        let next_obs = table.block(rows.clone(), layout.next_obs(), layout.obs_dim);
        let log_std_o = self.log_std_range(o);
        let Self {
            params, value_trunk, q_head, policy_trunk, action_head, log_std: log_std_all, pi_omega_head, beta_head, scratch: s, ..
        } = self;
        let params: &[T] = params;
        let h = value_trunk.out_dim();
        let zero = |g: &mut [T], r: std::ops::Range<usize>| g[r].iter_mut().for_each(|v| *v = T::ZERO);
        // The trunks' forwards from row-major Wᵀ where the direct GEMM takes them (same bits).
        let value_wt = value_trunk.forward_takes_weights_t::<T>().then(|| value_trunk.refresh_weights_t(params, &mut s.value_t));
        let policy_wt = policy_trunk.forward_takes_weights_t::<T>().then(|| policy_trunk.refresh_weights_t(params, &mut s.policy_t));
        let mut stats = LossStats::default();

        // Critic: vf_coef·mean((Q(s,o) − ret)²) — value trunk + Q head.
        if coefs.terms.value {
            value_trunk.forward_with(params, value_wt, obs, &mut s.value);
            let q_o = q_head.units(o, 1);
            let q = sized(&mut s.q, b);
            q_o.forward(params, rows_of(h, b, value_trunk.features(&s.value)), q);
            let d_q = sized(&mut s.d_q, b);
            let mut sq = 0.0;
            for i in 0..b {
                let diff = q[i].as_f64() - col(i, layout.ret());
                sq += diff * diff;
                d_q[i] = T::of_f64(2.0 * coefs.vf_coef * diff / bf);
            }
            stats.value_loss = coefs.vf_coef * sq / bf;
            if let Some(g) = grad.as_deref_mut() {
                zero(g, q_head.range());
                let (hv, top) = value_trunk.features_and_top_delta(&mut s.value);
                q_o.backward_params(rows_of(h, b, hv), d_q, g);
                q_o.input_grad(params, d_q, b, top);
                value_trunk.backward_to_input(params, obs, &mut s.value, g, d_obs.as_deref_mut().map(|d| (d, true)));
            }
        } else if let Some(g) = grad.as_deref_mut() {
            zero(g, value_trunk.range());
            zero(g, q_head.range());
        }

        let need_policy_trunk = coefs.terms.policy || (coefs.terms.omega && pi_omega_head.is_some());
        if need_policy_trunk {
            policy_trunk.forward_with(params, policy_wt, obs, &mut s.policy);
        }

        // Intra-option policy: clipped surrogate (spec §6) — policy trunk, the policy head's
        // block of option o, and o's log-std (Gaussian).
        if coefs.terms.policy {
            let block = action_head.units(o * hw, hw);
            let means = sized(&mut s.means, b * hw);
            block.forward(params, rows_of(h, b, policy_trunk.features(&s.policy)), means);
            let d_means = sized(&mut s.d_means, b * hw);
            let (eps, mut surr, mut kl, mut clipped) = (coefs.clip_eps, 0.0, 0.0, 0usize);
            match dist {
                ActionDist::Gaussian { .. } => {
                    s.inv_std.clear();
                    s.inv_std.extend(params[log_std_o.clone()].iter().map(|ls| (-ls.as_f64()).exp()));
                    let log_std_sum: f64 = params[log_std_o.clone()].iter().map(|ls| ls.as_f64()).sum();
                    s.d_log_std_row.clear();
                    s.d_log_std_row.resize(ad, 0.0);
                    for i in 0..b {
                        // log N(a; μ, σ²) = −½Σz² − Σlogσ − ½·d·ln(2π), z = (a − μ)/σ
                        let mut half_z2 = 0.0;
                        for d in 0..ad {
                            let z = (col(i, layout.action() + d) - means[i * ad + d].as_f64()) * s.inv_std[d];
                            half_z2 += 0.5 * z * z;
                        }
                        let logp = -half_z2 - log_std_sum - ad as f64 * HALF_LN_2PI;
                        let old = col(i, layout.old_log_prob());
                        let (sur, d_logp, clip) = clipped_surrogate(logp, old, col(i, layout.advantage()), eps);
                        surr += sur;
                        kl += old - logp;
                        clipped += usize::from(clip);
                        let d_logp = d_logp / bf;
                        for d in 0..ad {
                            let z = (col(i, layout.action() + d) - means[i * ad + d].as_f64()) * s.inv_std[d];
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
                        let value = col(i, layout.action());
                        let a = action_index(value, n_actions).ok_or(NnError::ActionOutOfRange { value, n_actions })?;
                        let logp = s.row2[a];
                        let old = col(i, layout.old_log_prob());
                        let (sur, d_logp, clip) = clipped_surrogate(logp, old, col(i, layout.advantage()), eps);
                        surr += sur;
                        kl += old - logp;
                        clipped += usize::from(clip);
                        // H = −Σ p log p; dH/dz_j = −p_j(log p_j + H); d logp_a/dz_j = δ_aj − p_j.
                        let hh: f64 = -s.row2.iter().map(|lp| lp.exp() * lp).sum::<f64>();
                        ent += hh;
                        for j in 0..hw {
                            let (lp, p) = (s.row2[j], s.row2[j].exp());
                            let d_lp = if j == a { 1.0 } else { 0.0 } - p;
                            let d_h = -p * (lp + hh);
                            d_means[i * hw + j] = T::of_f64((d_logp * d_lp - coefs.ent_coef * d_h) / bf);
                        }
                    }
                    stats.entropy = ent / bf;
                }
            }
            stats.policy_loss = -surr / bf - coefs.ent_coef * stats.entropy;
            stats.approx_kl = kl / bf;
            stats.clip_fraction = clipped as f64 / bf;
            if let Some(g) = grad.as_deref_mut() {
                zero(g, action_head.range());
                zero(g, log_std_all.clone());
                for (gi, d) in g[log_std_o.clone()].iter_mut().zip(&s.d_log_std_row) {
                    *gi = T::of_f64(d - coefs.ent_coef);
                }
                let (hp, top) = policy_trunk.features_and_top_delta(&mut s.policy);
                block.backward_params(rows_of(h, b, hp), d_means, g);
                block.input_grad(params, d_means, b, top);
                policy_trunk.backward_to_input(params, obs, &mut s.policy, g, d_obs.map(|d| (d, true)));
            }
        } else if let Some(g) = grad.as_deref_mut() {
            zero(g, policy_trunk.range());
            zero(g, action_head.range());
            zero(g, log_std_all.clone());
        }

        // Policy over options: −mean(log π_Ω(o|s)·A) − c_Ω·mean(H) — π_Ω head only.
        if let Some(ph) = pi_omega_head.as_ref() {
            if coefs.terms.omega {
                let hp = rows_of(h, b, policy_trunk.features(&s.policy));
                let logits = sized(&mut s.omega_logits, b * k);
                ph.affine().forward(params, hp, logits);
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
                    let hh: f64 = -s.row2.iter().map(|lp| lp.exp() * lp).sum::<f64>();
                    let a = col(i, layout.advantage());
                    pg += s.row2[o] * a;
                    ent += hh;
                    for j in 0..k {
                        let (lp, p) = (s.row2[j], s.row2[j].exp());
                        let d_logp_o = if j == o { 1.0 } else { 0.0 } - p;
                        let d_h = -p * (lp + hh);
                        d_omega[i * k + j] = T::of_f64((-a * d_logp_o - c * d_h) / bf);
                    }
                }
                stats.omega_entropy = ent / bf;
                stats.omega_loss = -pg / bf - c * ent / bf;
                if let Some(g) = grad.as_deref_mut() {
                    ph.affine().backward_params(hp, d_omega, g);
                }
            } else if let Some(g) = grad.as_deref_mut() {
                zero(g, ph.range());
            }
        }

        // Termination: mean(β(s',o)·w), w constant — β head only (value features of s' stopped).
        if let Some(bh) = beta_head.as_ref() {
            if coefs.terms.termination {
                value_trunk.forward_with(params, value_wt, next_obs, &mut s.value_next);
                let hv_next = rows_of(h, b, value_trunk.features(&s.value_next));
                let beta_o = bh.units(o, 1);
                let logits = sized(&mut s.beta_logits, b);
                beta_o.forward(params, hv_next, logits);
                let from_values = match &mb.termination {
                    TerminationWeights::Column => None,
                    TerminationWeights::FromValues(f) => Some(f),
                };
                if from_values.is_some() {
                    // Q(s',·) and π_Ω(·|s') with the current weights, for V(s') = Σ π_Ω·Q.
                    q_head.affine().forward(params, hv_next, sized(&mut s.q_next, b * k));
                    if let Some(ph) = pi_omega_head.as_ref() {
                        policy_trunk.forward_with(params, policy_wt, next_obs, &mut s.policy_next);
                        ph.affine().forward(params, rows_of(h, b, policy_trunk.features(&s.policy_next)), sized(&mut s.omega_next, b * k));
                    }
                }
                let d_beta = sized(&mut s.d_beta, b);
                s.row.resize(k, 0.0);
                s.row2.resize(k, 0.0);
                let mut sum = 0.0;
                for i in 0..b {
                    let w = match from_values {
                        None => col(i, layout.termination_weight()),
                        Some(f) => {
                            for j in 0..k {
                                s.row[j] = s.omega_next[i * k + j].as_f64();
                            }
                            softmax(&s.row, &mut s.row2);
                            let v: f64 = (0..k).map(|j| s.row2[j] * s.q_next[i * k + j].as_f64()).sum();
                            f(rows.start + i, s.q_next[i * k + o].as_f64(), v)
                        }
                    };
                    let beta = sigmoid(logits[i].as_f64());
                    sum += beta * w;
                    d_beta[i] = T::of_f64(w * beta * (1.0 - beta) / bf);
                }
                stats.termination_loss = sum / bf;
                if let Some(g) = grad.as_deref_mut() {
                    zero(g, bh.range());
                    beta_o.backward_params(hv_next, d_beta, g);
                }
            } else if let Some(g) = grad {
                zero(g, bh.range());
            }
        }

        stats.total = stats.policy_loss + stats.value_loss + stats.omega_loss + stats.termination_loss;
        Ok(stats)
    }
}
