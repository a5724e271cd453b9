//! Adam over a flat parameter vector with parameter groups (spec §7; §9 item 3: the
//! termination parameters form their own group with their own learning rate).

use std::ops::Range;

use serde::{Deserialize, Serialize};

use super::error::NnError;

/// Where ε enters the bias-corrected update.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum AdamVariant {
    /// baselines `MpiAdam` (the original PPOC code): θ −= lr·√(1−β2ᵗ)/(1−β1ᵗ) · m/(√v + ε).
    #[default]
    Baselines,
    /// PyTorch `torch.optim.Adam`: θ −= lr/(1−β1ᵗ) · m/(√v/√(1−β2ᵗ) + ε).
    PyTorch,
}

/// Adam hyper-parameters (spec §7: β1 0.9, β2 0.999, ε 1e-5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AdamConfig {
    /// First-moment decay β1.
    pub beta1: f64,
    /// Second-moment decay β2.
    pub beta2: f64,
    /// Denominator ε.
    pub eps: f64,
    /// Bias-correction / ε placement.
    pub variant: AdamVariant,
}

impl Default for AdamConfig {
    fn default() -> Self {
        Self {
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-5,
            variant: AdamVariant::Baselines,
        }
    }
}

/// A set of index ranges of the flat vector sharing one learning rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParamGroup {
    /// Index ranges in the flat parameter vector.
    pub ranges: Vec<Range<usize>>,
    /// Learning rate of the group.
    pub lr: f64,
}

/// Adam state: moments for every parameter, one step counter, the groups.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Adam {
    /// Hyper-parameters.
    pub config: AdamConfig,
    /// Parameter groups (disjoint); parameters in no group are never updated.
    pub groups: Vec<ParamGroup>,
    m: Vec<f64>,
    v: Vec<f64>,
    t: u64,
}

impl Adam {
    /// Optimiser for `num_params` parameters; groups must be in bounds and disjoint.
    pub fn new(
        num_params: usize,
        groups: Vec<ParamGroup>,
        config: AdamConfig,
    ) -> Result<Self, NnError> {
        let mut owner = vec![usize::MAX; num_params];
        for (g, group) in groups.iter().enumerate() {
            for r in &group.ranges {
                if r.start > r.end || r.end > num_params {
                    return Err(NnError::InvalidParamGroup {
                        group: g,
                        reason: format!("range {r:?} outside 0..{num_params}"),
                    });
                }
                for i in r.clone() {
                    if owner[i] != usize::MAX {
                        return Err(NnError::InvalidParamGroup {
                            group: g,
                            reason: format!("index {i} already in group {}", owner[i]),
                        });
                    }
                    owner[i] = g;
                }
            }
        }
        Ok(Self {
            config,
            groups,
            m: vec![0.0; num_params],
            v: vec![0.0; num_params],
            t: 0,
        })
    }

    /// Number of steps taken.
    pub fn steps(&self) -> u64 {
        self.t
    }

    /// Sets the learning rate of group `group` (for schedules); error if no such group.
    pub fn set_lr(&mut self, group: usize, lr: f64) -> Result<(), NnError> {
        let n = self.groups.len();
        let g = self
            .groups
            .get_mut(group)
            .ok_or(NnError::InvalidParamGroup {
                group,
                reason: format!("only {n} groups"),
            })?;
        g.lr = lr;
        Ok(())
    }

    /// One Adam step θ ← θ − update(grad) on every grouped parameter.
    pub fn step(&mut self, params: &mut [f64], grad: &[f64]) -> Result<(), NnError> {
        let n = self.m.len();
        if params.len() != n || grad.len() != n {
            return Err(NnError::ShapeMismatch {
                what: "Adam params/grad length",
                expected: n,
                got: if params.len() != n {
                    params.len()
                } else {
                    grad.len()
                },
            });
        }
        self.t += 1;
        let AdamConfig {
            beta1,
            beta2,
            eps,
            variant,
        } = self.config;
        let t = self.t as i32;
        let bc1 = 1.0 - beta1.powi(t);
        let bc2 = 1.0 - beta2.powi(t);
        for group in &self.groups {
            for r in &group.ranges {
                for i in r.clone() {
                    let g = grad[i];
                    self.m[i] = beta1 * self.m[i] + (1.0 - beta1) * g;
                    self.v[i] = beta2 * self.v[i] + (1.0 - beta2) * g * g;
                    params[i] -= match variant {
                        AdamVariant::Baselines => {
                            group.lr * bc2.sqrt() / bc1 * self.m[i] / (self.v[i].sqrt() + eps)
                        }
                        AdamVariant::PyTorch => {
                            group.lr / bc1 * self.m[i] / (self.v[i].sqrt() / bc2.sqrt() + eps)
                        }
                    };
                }
            }
        }
        Ok(())
    }
}
