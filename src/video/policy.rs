//! The policy a video shows: the deterministic evaluation policy (`algo::evaluate`), or the
//! policy as training samples it ([`Sampled`]).
use crate::algo::evaluate::OptionRule;
use crate::algo::rollout::draw;
use crate::algo::seeding::{stream_rng, RngStream};
use crate::nn::ActOutputs;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Acting as in training (spec §2–§3): a ~ π(·|s,o) Gaussian, the option drawn from π_Ω at an
/// episode start and after a termination, termination drawn with probability β(s', o).
///
/// Seeding: actions from `stream_rng(seed, Actions)`, options and terminations from
/// `stream_rng(seed, Options)`, both from the start of their streams: the training streams'
/// ids under the given root seed, so a video is reproducible from the seed alone and does not
/// depend on how far training got.
#[derive(Debug, Clone)]
pub struct Sampled {
    actions: ChaCha8Rng,
    options: ChaCha8Rng,
}

impl Sampled {
    /// The sampling policy seeded from root seed `seed`.
    pub fn new(seed: u64) -> Sampled {
        Sampled { actions: stream_rng(seed, RngStream::Actions), options: stream_rng(seed, RngStream::Options) }
    }
}

impl OptionRule for Sampled {
    fn pick_option(&mut self, out: &ActOutputs) -> usize {
        draw(&out.pi_omega, &mut self.options)
    }
    fn terminates(&mut self, out: &ActOutputs, option: usize) -> bool {
        self.options.gen::<f64>() < out.beta[option]
    }
    fn action(&mut self, out: &ActOutputs, option: usize, action: &mut [f64]) {
        out.sample_action(option, &mut self.actions, action);
    }
}
