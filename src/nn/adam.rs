//! Adam over a flat parameter vector with parameter groups (spec §7; §9 item 3: the
//! termination parameters form their own group with their own learning rate). The moments are
//! kept in the network's float type `T`; one step is one fused, vectorised pass per group range
//! (moments, bias-corrected update and an optional gradient scale, e.g. a norm clip, together).

use std::ops::Range;

use pulp::{Arch, Simd, WithSimd};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::error::NnError;
use super::float::Float;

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
        Self { beta1: 0.9, beta2: 0.999, eps: 1e-5, variant: AdamVariant::Baselines }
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

/// Adam state: moments for every parameter (in `T`), one step counter, the groups.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(bound(serialize = "T: Serialize", deserialize = "T: DeserializeOwned"))]
pub struct Adam<T = f64> {
    /// Hyper-parameters.
    pub config: AdamConfig,
    /// Parameter groups (disjoint); parameters in no group are never updated.
    pub groups: Vec<ParamGroup>,
    m: Vec<T>,
    v: Vec<T>,
    t: u64,
}

impl<T: Float> Adam<T> {
    /// Optimiser for `num_params` parameters; groups must be in bounds and disjoint.
    pub fn new(num_params: usize, groups: Vec<ParamGroup>, config: AdamConfig) -> Result<Self, NnError> {
        let mut owner = vec![usize::MAX; num_params];
        for (g, group) in groups.iter().enumerate() {
            for r in &group.ranges {
                if r.start > r.end || r.end > num_params {
                    return Err(NnError::InvalidParamGroup { group: g, reason: format!("range {r:?} outside 0..{num_params}") });
                }
                for i in r.clone() {
                    if owner[i] != usize::MAX {
                        return Err(NnError::InvalidParamGroup { group: g, reason: format!("index {i} already in group {}", owner[i]) });
                    }
                    owner[i] = g;
                }
            }
        }
        Ok(Self { config, groups, m: vec![T::ZERO; num_params], v: vec![T::ZERO; num_params], t: 0 })
    }

    /// Number of parameters it updates (the length of its moment vectors).
    pub fn len(&self) -> usize {
        self.m.len()
    }

    /// True if it updates no parameters.
    pub fn is_empty(&self) -> bool {
        self.m.is_empty()
    }

    /// Number of steps taken.
    pub fn steps(&self) -> u64 {
        self.t
    }

    /// Sets the learning rate of group `group` (for schedules); error if no such group.
    pub fn set_lr(&mut self, group: usize, lr: f64) -> Result<(), NnError> {
        let n = self.groups.len();
        let g = self.groups.get_mut(group).ok_or(NnError::InvalidParamGroup { group, reason: format!("only {n} groups") })?;
        g.lr = lr;
        Ok(())
    }

    /// One Adam step θ ← θ − update(grad) on every grouped parameter.
    pub fn step(&mut self, params: &mut [T], grad: &[T]) -> Result<(), NnError> {
        self.step_scaled(params, grad, 1.0)
    }

    /// One Adam step with the gradient `grad_scale`·grad (a global-norm clip), in the same pass.
    pub fn step_scaled(&mut self, params: &mut [T], grad: &[T], grad_scale: f64) -> Result<(), NnError> {
        let n = self.m.len();
        if params.len() != n || grad.len() != n {
            return Err(NnError::ShapeMismatch {
                what: "Adam params/grad length",
                expected: n,
                got: if params.len() != n { params.len() } else { grad.len() },
            });
        }
        self.t += 1;
        let AdamConfig { beta1, beta2, eps, variant } = self.config;
        let t = self.t as i32;
        let bc1 = 1.0 - beta1.powi(t);
        let bc2 = 1.0 - beta2.powi(t);
        let arch = Arch::new();
        for group in &self.groups {
            // The same operations in the same order as the per-element formulas of the
            // variants, with the per-step constants hoisted (so the result is unchanged).
            let (scale, sqrt_bc2) = match variant {
                AdamVariant::Baselines => (group.lr * bc2.sqrt() / bc1, 1.0),
                AdamVariant::PyTorch => (group.lr / bc1, bc2.sqrt()),
            };
            for r in &group.ranges {
                arch.dispatch(AdamKernel {
                    params: &mut params[r.clone()],
                    grad: &grad[r.clone()],
                    m: &mut self.m[r.clone()],
                    v: &mut self.v[r.clone()],
                    beta1: T::of_f64(beta1),
                    beta2: T::of_f64(beta2),
                    one_minus_beta1: T::of_f64(1.0 - beta1),
                    one_minus_beta2: T::of_f64(1.0 - beta2),
                    eps: T::of_f64(eps),
                    scale: T::of_f64(scale),
                    sqrt_bc2: T::of_f64(sqrt_bc2),
                    grad_scale: (grad_scale != 1.0).then(|| T::of_f64(grad_scale)),
                    pytorch: variant == AdamVariant::PyTorch,
                });
            }
        }
        Ok(())
    }
}

/// The element-wise Adam update over one range, compiled once per instruction set by `pulp`.
struct AdamKernel<'a, T> {
    params: &'a mut [T],
    grad: &'a [T],
    m: &'a mut [T],
    v: &'a mut [T],
    beta1: T,
    beta2: T,
    one_minus_beta1: T,
    one_minus_beta2: T,
    eps: T,
    /// Baselines: lr·√(1−β2ᵗ)/(1−β1ᵗ); PyTorch: lr/(1−β1ᵗ).
    scale: T,
    /// PyTorch: √(1−β2ᵗ) (unused for Baselines).
    sqrt_bc2: T,
    /// Factor on the gradient (None: 1, no multiplication).
    grad_scale: Option<T>,
    pytorch: bool,
}

impl<T: Float> WithSimd for AdamKernel<'_, T> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, _simd: S) {
        let Self { params, grad, m, v, beta1, beta2, one_minus_beta1, one_minus_beta2, eps, scale, sqrt_bc2, grad_scale, pytorch } = self;
        let it = params.iter_mut().zip(grad).zip(m.iter_mut()).zip(v.iter_mut());
        // Four loops with the branches outside (each one vectorises).
        match (pytorch, grad_scale) {
            (false, None) => {
                for (((p, &g), m), v) in it {
                    *m = beta1 * *m + one_minus_beta1 * g;
                    *v = beta2 * *v + one_minus_beta2 * g * g;
                    *p -= scale * *m / (v.root() + eps);
                }
            }
            (false, Some(c)) => {
                for (((p, &g), m), v) in it {
                    let g = g * c;
                    *m = beta1 * *m + one_minus_beta1 * g;
                    *v = beta2 * *v + one_minus_beta2 * g * g;
                    *p -= scale * *m / (v.root() + eps);
                }
            }
            (true, None) => {
                for (((p, &g), m), v) in it {
                    *m = beta1 * *m + one_minus_beta1 * g;
                    *v = beta2 * *v + one_minus_beta2 * g * g;
                    *p -= scale * *m / (v.root() / sqrt_bc2 + eps);
                }
            }
            (true, Some(c)) => {
                for (((p, &g), m), v) in it {
                    let g = g * c;
                    *m = beta1 * *m + one_minus_beta1 * g;
                    *v = beta2 * *v + one_minus_beta2 * g * g;
                    *p -= scale * *m / (v.root() / sqrt_bc2 + eps);
                }
            }
        }
    }
}
