//! Settings of the MiniWorld tasks, with the spec's defaults (pixel-tasks.md).
use super::params::Params;
use std::path::PathBuf;

/// Which actions the agent has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum ActionSet {
    /// Turn left, turn right, move forward, move back (thesis 4.1.3): 4 actions.
    #[default]
    Thesis4,
    /// MiniWorld's own `Discrete(3)` for these tasks: turn left, turn right, move forward.
    Miniworld3,
}

impl ActionSet {
    /// Number of actions.
    pub fn len(self) -> usize {
        match self {
            ActionSet::Thesis4 => 4,
            ActionSet::Miniworld3 => 3,
        }
    }

    /// CLI / config name (`thesis4`, `miniworld3`).
    pub fn as_str(self) -> &'static str {
        match self {
            ActionSet::Thesis4 => "thesis4",
            ActionSet::Miniworld3 => "miniworld3",
        }
    }

    /// Parses `thesis4` or `miniworld3`.
    pub fn parse(s: &str) -> Option<ActionSet> {
        [ActionSet::Thesis4, ActionSet::Miniworld3].into_iter().find(|a| a.as_str() == s)
    }

    /// Never empty (for clippy's `len_without_is_empty`).
    pub fn is_empty(self) -> bool {
        false
    }
}

/// Which MiniWorld release's placement regions to use (pixel-tasks.md §9 item 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlacementVersion {
    /// 2020-era `gym-miniworld` (the thesis's): sample over the bounds shrunk by the entity's radius.
    #[default]
    Miniworld2020,
    /// `miniworld` 2.1.0: sample over the bounds grown by the radius.
    Miniworld2_1,
}

/// Settings shared by the three tasks.
#[derive(Debug, Clone, PartialEq)]
pub struct MiniWorldConfig {
    /// The action set (default: the thesis's 4 actions).
    pub actions: ActionSet,
    /// Placement regions (default: 2020, as the thesis ran).
    pub placement: PlacementVersion,
    /// Domain randomisation of movement (per step) and camera (per reset); off by default, as in
    /// all three tasks. Lighting, sky, colour and texture randomisation are not implemented.
    pub domain_rand: bool,
    /// The parameters and their randomisation ranges (MiniWorld's defaults).
    pub params: Params,
    /// Observation width (pixels), 80.
    pub obs_width: usize,
    /// Observation height (pixels), 60.
    pub obs_height: usize,
    /// MSAA samples of the observation (MiniWorld asks for 8; Mesa gave it 4).
    pub msaa_samples: usize,
    /// Size of the largest top-down view that will be asked for (it sizes MuJoCo's offscreen
    /// buffer, so keep it (0, 0) when no top view is needed).
    pub top_view_size: (usize, usize),
    /// Directory holding MiniWorld's `textures/` and `meshes/` (default: the crate's `mjcf/miniworld/`).
    pub assets_dir: Option<PathBuf>,
}

impl Default for MiniWorldConfig {
    fn default() -> Self {
        MiniWorldConfig {
            actions: ActionSet::default(),
            placement: PlacementVersion::default(),
            domain_rand: false,
            params: Params::default(),
            obs_width: 80,
            obs_height: 60,
            msaa_samples: 4,
            top_view_size: (0, 0),
            assets_dir: None,
        }
    }
}
