//! Reset-noise distributions of the tasks (locomotion-tasks.md §2 table, "reset noise").
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

/// Noise added to every qpos or qvel component at reset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Noise {
    /// Uniform on [−scale, scale].
    Uniform(f64),
    /// scale · N(0, 1).
    Normal(f64),
}

impl Noise {
    /// Adds one draw per element to `values`, in order.
    pub fn apply(self, values: &mut [f64], rng: &mut impl Rng) {
        for v in values {
            *v += match self {
                Noise::Uniform(s) => rng.gen_range(-s..s),
                Noise::Normal(s) => {
                    let z: f64 = StandardNormal.sample(rng);
                    s * z
                }
            };
        }
    }
}
