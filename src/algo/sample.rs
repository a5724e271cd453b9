//! One training sample of one option, owned so that it can wait in the reuse store
//! (spec §7) across iterations. Observations are kept raw and normalised at training time; they
//! are shared (`Arc`) with the rollout that recorded them, s_{t+1} with the next step's s_t.
use std::sync::Arc;

/// A transition (s_t, o_t, a_t, s_{t+1}) with its learning targets.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sample {
    /// Raw observation s_t.
    pub obs: Arc<[f64]>,
    /// Executed action a_t.
    pub action: Vec<f64>,
    /// Standardised advantage A_t.
    pub advantage: f64,
    /// Critic target ret_t = A_t + Q(s_t, o_t) (unstandardised advantage).
    pub ret: f64,
    /// Raw next observation s_{t+1} (the final observation at an episode end).
    pub next_obs: Arc<[f64]>,
    /// D(s_{t+1}) (TDEOC; 0 otherwise).
    pub d: f64,
    /// s_{t+1} is terminal: no termination decision is learned there.
    pub terminal: bool,
}
