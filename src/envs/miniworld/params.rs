//! MiniWorld's simulation parameters with their domain-randomisation ranges
//! (pixel-tasks.md §2 "Params"; MiniWorld's `DEFAULT_PARAMS`).
use rand::Rng;

/// One parameter: the value used without randomisation, and the range drawn from with it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Param {
    /// Value without domain randomisation.
    pub default: f64,
    /// Lower end of the randomisation range.
    pub min: f64,
    /// Upper end of the randomisation range.
    pub max: f64,
}

impl Param {
    const fn new(default: f64, min: f64, max: f64) -> Param {
        Param { default, min, max }
    }

    /// The default, or a uniform draw over [min, max] (one draw) when `rng` is given.
    pub fn sample(&self, rng: Option<&mut impl Rng>) -> f64 {
        match rng {
            Some(r) => self.min + r.gen::<f64>() * (self.max - self.min),
            None => self.default,
        }
    }
}

/// The parameters these tasks use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// Forward (and back) step length (m), sampled every step.
    pub forward_step: Param,
    /// Sideways drift of a move (m, to the right), sampled every step.
    pub forward_drift: Param,
    /// Turn step (degrees), sampled every step.
    pub turn_step: Param,
    /// Camera height above the floor (m), sampled per reset.
    pub cam_height: Param,
    /// Camera displacement along the agent's forward direction (m), sampled per reset.
    pub cam_fwd_disp: Param,
    /// Camera pitch (degrees, up positive), sampled per reset.
    pub cam_pitch: Param,
    /// Vertical field of view (degrees), sampled per reset.
    pub cam_fov_y: Param,
}

impl Default for Params {
    /// MiniWorld's `DEFAULT_PARAMS`.
    fn default() -> Self {
        Params {
            forward_step: Param::new(0.15, 0.12, 0.17),
            forward_drift: Param::new(0.0, -0.05, 0.05),
            turn_step: Param::new(15.0, 10.0, 20.0),
            cam_height: Param::new(1.5, 1.45, 1.55),
            cam_fwd_disp: Param::new(0.0, -0.05, 0.10),
            cam_pitch: Param::new(0.0, -5.0, 5.0),
            cam_fov_y: Param::new(60.0, 55.0, 65.0),
        }
    }
}

impl Params {
    /// MiniWorld's `max_forward_step`: the range maximum of `forward_step` (0.17), used by the
    /// goal test whether or not randomisation is on.
    pub fn max_forward_step(&self) -> f64 {
        self.forward_step.max
    }
}
