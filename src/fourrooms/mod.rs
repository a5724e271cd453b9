//! Tabular four-rooms: option-critic (OC) vs TDEOC (thesis 4.1.1, Fig. 4.1–4.2; spec section 10).

pub mod agent;
pub mod bonus;
pub mod config;
pub mod env;
pub mod episode;
pub mod error;
pub mod experiment;
pub mod hallways;
pub mod outputs;
pub mod record;
pub mod recovery;
pub mod softmax;
pub mod summary;
pub mod tune;
