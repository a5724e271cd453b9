//! One training sample of one option, owned so that it can wait in the reuse store
//! (spec §7) across iterations. Observations are kept raw and normalised at training time; they
//! are shared (`Arc`) with the rollout that recorded them, s_{t+1} with the next step's s_t.
use std::sync::Arc;

use crate::envs::ObsRef;

/// A stored observation: a vector of f64 (locomotion) or a u8 frame (pixel tasks, never
/// widened to f64 in storage), shared between the rollout, the reuse store and the tables.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Obs {
    /// A raw vector observation.
    Vector(Arc<[f64]>),
    /// An RGB frame, height × width × 3.
    Pixels(Arc<[u8]>),
}

impl Obs {
    /// A stored copy of a task's observation.
    pub fn copy_of(obs: ObsRef<'_>) -> Obs {
        match obs {
            ObsRef::Vector(v) => Obs::Vector(Arc::from(v)),
            ObsRef::Pixels(p) => Obs::Pixels(Arc::from(p)),
        }
    }

    /// Borrowed.
    pub fn as_ref(&self) -> ObsRef<'_> {
        match self {
            Obs::Vector(v) => ObsRef::Vector(v),
            Obs::Pixels(p) => ObsRef::Pixels(p),
        }
    }

    /// The vector, if it is one.
    pub fn vector(&self) -> Option<&[f64]> {
        match self {
            Obs::Vector(v) => Some(v),
            Obs::Pixels(_) => None,
        }
    }
}

/// A transition (s_t, o_t, a_t, s_{t+1}) with its learning targets.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sample {
    /// Raw observation s_t.
    pub obs: Obs,
    /// Executed action a_t.
    pub action: Vec<f64>,
    /// Standardised advantage A_t.
    pub advantage: f64,
    /// Critic target ret_t = A_t + Q(s_t, o_t) (unstandardised advantage).
    pub ret: f64,
    /// Raw next observation s_{t+1} (the final observation at an episode end).
    pub next_obs: Obs,
    /// D(s_{t+1}) (TDEOC; 0 otherwise).
    pub d: f64,
    /// s_{t+1} is terminal: no termination decision is learned there.
    pub terminal: bool,
}
