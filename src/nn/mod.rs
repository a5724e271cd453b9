//! Neural-network part of the learner (spec §2, §6, §7): normc init, linear layers, tanh MLP
//! trunks, action/option distributions, Adam with parameter groups, the running observation
//! normaliser and the option-critic network with its hand-written, fused backprop — in f32
//! (default) or f64 (`float.rs`), with the matrix products on views (`gemm.rs`).

pub mod adam;
pub mod dist;
pub mod error;
pub mod float;
pub mod gemm;
pub mod init;
pub mod kernels;
pub mod linear;
pub mod loss;
pub mod mlp;
pub mod normalizer;
pub mod option_critic;
mod option_critic_loss;

pub use adam::{Adam, AdamConfig, AdamVariant, ParamGroup};
pub use error::NnError;
pub use float::{Float, Precision};
pub use linear::{Affine, Linear};
pub use loss::{LossCoefs, LossStats, LossTerms, Minibatch, MinibatchRows, SampleTable, TableLayout, TerminationWeights};
pub use mlp::{Mlp, MlpCache};
pub use normalizer::{ObsNormalizer, ObsNormalizerConfig};
pub use option_critic::{ActOutputs, BatchOutputs, OptionCriticNet, ParamLayout};
