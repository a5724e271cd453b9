//! [`TrainNet`]: what the update (`algo/update.rs`) needs of a network — the vector-observation
//! option-critic network and the pixel one (CNN under it) both provide it, so one update serves
//! both.

use super::error::NnError;
use super::float::Float;
use super::loss::{LossCoefs, LossStats, MinibatchRows, SampleTable, TableLayout};
use super::option_critic::{OptionCriticNet, Policy};
use super::pixel_net::PixelOptionCriticNet;

/// A network the update can train: its training tables, π_old's log-probs, the fused
/// minibatch loss and gradient, and its parameters.
pub trait TrainNet<T: Float>: Policy {
    /// Number of parameters.
    fn num_params(&self) -> usize;
    /// The flat parameter vector, mutable (the optimiser's step).
    fn params_mut(&mut self) -> &mut [T];
    /// The columns of its training tables.
    fn table_layout(&self) -> TableLayout;
    /// True if its tables keep u8 frames beside the rows ([`SampleTable::new_pixels`]).
    fn reads_pixels(&self) -> bool;
    /// Writes log π_old(a|s,o) into every row's old-log-prob column.
    fn write_old_log_probs(&mut self, table: &mut SampleTable<T>, option: usize) -> Result<(), NnError>;
    /// The loss of a block of table rows and, with `grad`, its gradient (overwritten).
    fn minibatch_loss(&mut self, mb: &MinibatchRows<'_, T>, coefs: &LossCoefs, grad: Option<&mut [T]>) -> Result<LossStats, NnError>;
    /// FLOPs of one minibatch sample's products.
    fn minibatch_flops_per_sample(&self, option_critic_termination: bool) -> usize;
    /// FLOPs of one sample's π_old log-prob.
    fn old_log_prob_flops_per_sample(&self) -> usize;
}

impl<T: Float> TrainNet<T> for OptionCriticNet<T> {
    fn num_params(&self) -> usize {
        OptionCriticNet::num_params(self)
    }
    fn params_mut(&mut self) -> &mut [T] {
        OptionCriticNet::params_mut(self)
    }
    fn table_layout(&self) -> TableLayout {
        OptionCriticNet::table_layout(self)
    }
    fn reads_pixels(&self) -> bool {
        false
    }
    fn write_old_log_probs(&mut self, table: &mut SampleTable<T>, option: usize) -> Result<(), NnError> {
        OptionCriticNet::write_old_log_probs(self, table, option)
    }
    fn minibatch_loss(&mut self, mb: &MinibatchRows<'_, T>, coefs: &LossCoefs, grad: Option<&mut [T]>) -> Result<LossStats, NnError> {
        OptionCriticNet::minibatch_loss(self, mb, coefs, grad)
    }
    fn minibatch_flops_per_sample(&self, oc: bool) -> usize {
        OptionCriticNet::minibatch_flops_per_sample(self, oc)
    }
    fn old_log_prob_flops_per_sample(&self) -> usize {
        OptionCriticNet::old_log_prob_flops_per_sample(self)
    }
}

impl<T: Float> TrainNet<T> for PixelOptionCriticNet<T> {
    fn num_params(&self) -> usize {
        PixelOptionCriticNet::num_params(self)
    }
    fn params_mut(&mut self) -> &mut [T] {
        PixelOptionCriticNet::params_mut(self)
    }
    fn table_layout(&self) -> TableLayout {
        PixelOptionCriticNet::table_layout(self)
    }
    fn reads_pixels(&self) -> bool {
        true
    }
    fn write_old_log_probs(&mut self, table: &mut SampleTable<T>, option: usize) -> Result<(), NnError> {
        PixelOptionCriticNet::write_old_log_probs(self, table, option)
    }
    fn minibatch_loss(&mut self, mb: &MinibatchRows<'_, T>, coefs: &LossCoefs, grad: Option<&mut [T]>) -> Result<LossStats, NnError> {
        PixelOptionCriticNet::minibatch_loss(self, mb, coefs, grad)
    }
    fn minibatch_flops_per_sample(&self, oc: bool) -> usize {
        PixelOptionCriticNet::minibatch_flops_per_sample(self, oc)
    }
    fn old_log_prob_flops_per_sample(&self) -> usize {
        PixelOptionCriticNet::old_log_prob_flops_per_sample(self)
    }
}
