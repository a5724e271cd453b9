//! Neural-network part of the learner (spec §2, §6, §7): normc init, linear layers, tanh MLP
//! trunks, action/option distributions, Adam with parameter groups, the running observation
//! normaliser and the option-critic network with its hand-written, fused backprop — in f32
//! (default) or f64 (`float.rs`), with the matrix products on views (`gemm/`).
//!
//! Decisions the spec leaves open:
//! - Precision: the parameters, Adam moments, activations and gradients are `T` (f32 default);
//!   init draws are made in f64 and rounded once; the element-wise loss parts run in f64.
//! - The update's minibatch pass is fused (`option_critic_loss.rs`): only the head units the
//!   loss reads are computed (Q(s,o), option o's means, β(s',o)); the value trunk at s' runs once
//!   for β and, for OC/DEOC, for the termination weights, which used to need a second pass.
//! - The epoch's shuffle permutes the training table's rows in place (a fresh uniform permutation
//!   per epoch, the same number of draws from the minibatch stream as before); a minibatch is a
//!   block of rows, the products read it through strides.
//! - GEMM: the `direct` AVX-512 kernel for the trunks' f32 products (the same bits as
//!   matrixmultiply, 13–14 % less update time on HalfCheetah), matrixmultiply (through nalgebra)
//!   for the rest; faer (feature `faer`) measured no faster at these shapes (`scripts/bench-gemm`).

pub mod adam;
pub mod cnn;
pub mod conv;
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
pub mod pixel_net;
pub mod train_net;

pub use adam::{Adam, AdamConfig, AdamVariant, ParamGroup};
pub use cnn::{Cnn, CnnCache, CnnSpec, ConvSpec};
pub use conv::{Conv2d, ImageShape};
pub use dist::ActionDist;
pub use error::NnError;
pub use float::{Float, Precision};
pub use linear::{Affine, Linear};
pub use loss::{LossCoefs, LossStats, LossTerms, Minibatch, MinibatchRows, SampleTable, TableLayout, TerminationWeights};
pub use mlp::{Mlp, MlpCache};
pub use normalizer::{ObsNormalizer, ObsNormalizerConfig};
pub use option_critic::{ActOutputs, BatchOutputs, OptionCriticNet, ParamLayout, Policy};
pub use pixel_net::PixelOptionCriticNet;
pub use train_net::TrainNet;
