//! Every RNG of a run derives from the one root seed: one ChaCha8 stream per purpose
//! (same key = root seed, different stream ids), so adding draws to one purpose never shifts
//! another's. The stream ids are recorded in the run's provenance.
use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The purposes that draw random numbers during training.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RngStream {
    /// Seeds of the task's reset noise.
    Env = 1,
    /// Network initialisation (normc).
    Init = 2,
    /// Action sampling a ~ π(·|s,o).
    Actions = 3,
    /// Option selection o ~ π_Ω and termination draws ~ β.
    Options = 4,
    /// The diversity bonus's fresh action draws and pair sampling.
    Bonus = 5,
    /// Minibatch shuffling.
    Minibatch = 6,
    /// Reset seeds of the evaluation episodes (a separate environment; see `evaluate.rs`).
    Eval = 7,
}

impl RngStream {
    /// All streams with their names, for the provenance record.
    pub const ALL: [(RngStream, &'static str); 7] = [
        (RngStream::Env, "env"),
        (RngStream::Init, "init"),
        (RngStream::Actions, "actions"),
        (RngStream::Options, "options"),
        (RngStream::Bonus, "bonus"),
        (RngStream::Minibatch, "minibatch"),
        (RngStream::Eval, "eval"),
    ];
}

/// The RNG of one purpose: ChaCha8 keyed by the root seed, on the purpose's stream.
pub fn stream_rng(root_seed: u64, stream: RngStream) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(root_seed);
    rng.set_stream(stream as u64);
    rng
}

/// The seed given to the task's first reset (drawn from the `Env` stream).
pub fn env_seed(root_seed: u64) -> u64 {
    stream_rng(root_seed, RngStream::Env).next_u64()
}

/// The reset seed of the evaluation round that follows iteration `iteration`: the `Eval`
/// stream at a position fixed by the iteration, so a round depends on nothing but the root seed
/// and the iteration (no state to checkpoint, the same after a resume).
pub fn eval_seed(root_seed: u64, iteration: u64) -> u64 {
    let mut rng = stream_rng(root_seed, RngStream::Eval);
    // 16 words per round: one is used.
    rng.set_word_pos(u128::from(iteration) * 16);
    rng.next_u64()
}
