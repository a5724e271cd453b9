//! Neural-network part of the learner (spec §2, §6, §7): normc init, linear layers, tanh MLP
//! trunks, action/option distributions, Adam with parameter groups, the running observation
//! normaliser and the option-critic network with its hand-written backprop.

pub mod adam;
pub mod dist;
pub mod error;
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
pub use linear::Linear;
pub use loss::{LossCoefs, LossStats, LossTerms, Minibatch};
pub use mlp::{Mlp, MlpCache};
pub use normalizer::{ObsNormalizer, ObsNormalizerConfig};
pub use option_critic::{ActOutputs, BatchOutputs, OptionCriticNet, ParamLayout};
