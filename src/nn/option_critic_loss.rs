//! The per-option minibatch loss of the option-critic network and its hand-written backprop
//! (spec §6): clipped surrogate, critic, policy over options, termination, with the
//! stop-gradients of spec §2.

use super::dist::{gaussian_entropy, gaussian_log_prob_grad, log_softmax, sigmoid};
use super::error::NnError;
use super::linear::ensure_shape;
use super::loss::{LossCoefs, LossStats, Minibatch};
use super::option_critic::OptionCriticNet;

impl OptionCriticNet {
    fn check_minibatch(&self, mb: &Minibatch, coefs: &LossCoefs) -> Result<usize, NnError> {
        let b = mb.obs.nrows();
        if b == 0 {
            return Err(NnError::EmptyMinibatch);
        }
        if mb.option >= self.num_options {
            return Err(NnError::OptionOutOfRange {
                option: mb.option,
                num_options: self.num_options,
            });
        }
        let shape = |what, expected, got| {
            if expected == got {
                Ok(())
            } else {
                Err(NnError::ShapeMismatch {
                    what,
                    expected,
                    got,
                })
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
        self.loss_impl(mb, coefs, None)
    }

    /// Loss of one minibatch of one option (spec §6) and its gradient, overwritten into `grad`
    /// (flat layout, length `num_params`). Stop-gradients: the policy term moves the policy trunk,
    /// the mean head and option o's log-std; the value term the value trunk and Q head; the
    /// omega term only the π_Ω head; the termination term only the β head.
    pub fn loss_and_grad(
        &mut self,
        mb: &Minibatch,
        coefs: &LossCoefs,
        grad: &mut [f64],
    ) -> Result<LossStats, NnError> {
        if grad.len() != self.params.len() {
            return Err(NnError::ShapeMismatch {
                what: "grad length",
                expected: self.params.len(),
                got: grad.len(),
            });
        }
        grad.iter_mut().for_each(|g| *g = 0.0);
        self.loss_impl(mb, coefs, Some(grad))
    }

    fn loss_impl(
        &mut self,
        mb: &Minibatch,
        coefs: &LossCoefs,
        mut grad: Option<&mut [f64]>,
    ) -> Result<LossStats, NnError> {
        let b = self.check_minibatch(mb, coefs)?;
        let (k, ad, o) = (self.num_options, self.act_dim, mb.option);
        let bf = b as f64;
        let log_std_o = self.log_std_range(o);
        let Self {
            params,
            value_trunk,
            q_head,
            policy_trunk,
            mean_head,
            pi_omega_head,
            beta_head,
            scratch,
            ..
        } = self;
        let params: &[f64] = params;
        let mut stats = LossStats::default();

        // Critic: vf_coef·mean((Q(s,o) − ret)²) — value trunk + Q head.
        if coefs.terms.value {
            value_trunk.forward(params, &mb.obs, &mut scratch.value);
            q_head.forward(params, value_trunk.features(&scratch.value), &mut scratch.q);
            ensure_shape(&mut scratch.d_q, b, k);
            scratch.d_q.fill(0.0);
            let mut sq = 0.0;
            for i in 0..b {
                let diff = scratch.q[(i, o)] - mb.returns[i];
                sq += diff * diff;
                scratch.d_q[(i, o)] = 2.0 * coefs.vf_coef * diff / bf;
            }
            stats.value_loss = coefs.vf_coef * sq / bf;
            if let Some(g) = grad.as_deref_mut() {
                value_trunk.backward_from_head(
                    params,
                    &mb.obs,
                    &mut scratch.value,
                    q_head,
                    &scratch.d_q,
                    g,
                );
            }
        }

        let need_policy_trunk =
            coefs.terms.policy || (coefs.terms.omega && pi_omega_head.is_some());
        if need_policy_trunk {
            policy_trunk.forward(params, &mb.obs, &mut scratch.policy);
        }

        // Intra-option policy: clipped surrogate (spec §6) — policy trunk, mean head, log-std of o.
        if coefs.terms.policy {
            mean_head.forward(
                params,
                policy_trunk.features(&scratch.policy),
                &mut scratch.means,
            );
            ensure_shape(&mut scratch.d_means, b, k * ad);
            scratch.d_means.fill(0.0);
            let log_std = &params[log_std_o.clone()];
            scratch.row.resize(ad, 0.0);
            scratch.row2.resize(ad, 0.0);
            scratch.d_mean_row.resize(ad, 0.0);
            scratch.d_ls_sample.resize(ad, 0.0);
            scratch.d_log_std_row.resize(ad, 0.0);
            scratch.d_log_std_row.iter_mut().for_each(|v| *v = 0.0);
            let (eps, mut surr, mut kl, mut clipped) = (coefs.clip_eps, 0.0, 0.0, 0usize);
            for i in 0..b {
                for d in 0..ad {
                    scratch.row[d] = mb.actions[(i, d)];
                    scratch.row2[d] = scratch.means[(i, o * ad + d)];
                }
                let logp = gaussian_log_prob_grad(
                    &scratch.row,
                    &scratch.row2,
                    log_std,
                    &mut scratch.d_mean_row,
                    &mut scratch.d_ls_sample,
                );
                let ratio = (logp - mb.old_log_prob[i]).exp();
                let a = mb.advantages[i];
                let unclipped = ratio * a;
                let clipped_term = ratio.clamp(1.0 - eps, 1.0 + eps) * a;
                surr += unclipped.min(clipped_term);
                kl += mb.old_log_prob[i] - logp;
                if (ratio - 1.0).abs() > eps {
                    clipped += 1;
                }
                // d(−min)/dρ = −A where the unclipped term is the minimum, else 0.
                let d_logp = if unclipped <= clipped_term {
                    -a * ratio / bf
                } else {
                    0.0
                };
                if d_logp != 0.0 {
                    for d in 0..ad {
                        scratch.d_means[(i, o * ad + d)] = d_logp * scratch.d_mean_row[d];
                        scratch.d_log_std_row[d] += d_logp * scratch.d_ls_sample[d];
                    }
                }
            }
            let entropy = gaussian_entropy(log_std);
            stats.entropy = entropy;
            stats.policy_loss = -surr / bf - coefs.ent_coef * entropy;
            stats.approx_kl = kl / bf;
            stats.clip_fraction = clipped as f64 / bf;
            if let Some(g) = grad.as_deref_mut() {
                for (gi, d) in g[log_std_o.clone()].iter_mut().zip(&scratch.d_log_std_row) {
                    *gi += d - coefs.ent_coef;
                }
                policy_trunk.backward_from_head(
                    params,
                    &mb.obs,
                    &mut scratch.policy,
                    mean_head,
                    &scratch.d_means,
                    g,
                );
            }
        }

        // Policy over options: −mean(log π_Ω(o|s)·A) − c_Ω·mean(H) — π_Ω head only.
        if let (true, Some(ph)) = (coefs.terms.omega, pi_omega_head.as_ref()) {
            let feats = policy_trunk.features(&scratch.policy);
            ph.forward(params, feats, &mut scratch.omega_logits);
            ensure_shape(&mut scratch.d_omega, b, k);
            scratch.row.resize(k, 0.0);
            scratch.row2.resize(k, 0.0);
            let c = coefs.omega_ent_coef;
            let (mut pg, mut ent) = (0.0, 0.0);
            for i in 0..b {
                for j in 0..k {
                    scratch.row[j] = scratch.omega_logits[(i, j)];
                }
                log_softmax(&scratch.row, &mut scratch.row2);
                let h: f64 = -scratch.row2.iter().map(|lp| lp.exp() * lp).sum::<f64>();
                let a = mb.advantages[i];
                pg += scratch.row2[o] * a;
                ent += h;
                for j in 0..k {
                    let (lp, p) = (scratch.row2[j], scratch.row2[j].exp());
                    let d_logp_o = if j == o { 1.0 } else { 0.0 } - p;
                    let d_h = -p * (lp + h);
                    scratch.d_omega[(i, j)] = (-a * d_logp_o - c * d_h) / bf;
                }
            }
            stats.omega_entropy = ent / bf;
            stats.omega_loss = -pg / bf - c * ent / bf;
            if let Some(g) = grad.as_deref_mut() {
                ph.backward(params, feats, &scratch.d_omega, g, None);
            }
        }

        // Termination: mean(β(s',o)·w), w constant — β head only (value features of s' stopped).
        if let (true, Some(bh)) = (coefs.terms.termination, beta_head.as_ref()) {
            value_trunk.forward(params, &mb.next_obs, &mut scratch.value_next);
            let feats = value_trunk.features(&scratch.value_next);
            bh.forward(params, feats, &mut scratch.beta_logits);
            ensure_shape(&mut scratch.d_beta, b, k);
            scratch.d_beta.fill(0.0);
            let mut sum = 0.0;
            for i in 0..b {
                let beta = sigmoid(scratch.beta_logits[(i, o)]);
                let w = mb.termination_weight[i];
                sum += beta * w;
                scratch.d_beta[(i, o)] = w * beta * (1.0 - beta) / bf;
            }
            stats.termination_loss = sum / bf;
            if let Some(g) = grad {
                bh.backward(params, feats, &scratch.d_beta, g, None);
            }
        }

        stats.total =
            stats.policy_loss + stats.value_loss + stats.omega_loss + stats.termination_loss;
        Ok(stats)
    }
}
