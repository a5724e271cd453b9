//! Videos and filmstrips of trained policies (issue 10 §2b): a checkpoint's policy is run for a
//! few episodes, each state rendered offscreen (`mujoco::render`) from the task's camera, with
//! the active option as a colour bar and the option terminations marked; written as GIF (the
//! `gif` crate) or MP4 (`ffmpeg`), plus a filmstrip PNG of one episode (thesis Fig. 4.15).
//!
//! The pieces, one job each: [`trace`] runs and records episodes (the evaluation's
//! [`EpisodeStepper`](crate::algo::evaluate::EpisodeStepper), deterministic or [`policy::Sampled`]);
//! [`shot`] and [`view`] turn a recorded state into a picture; [`overlay`] and [`filmstrip`]
//! compose frames and panels on a [`canvas`]; [`encode`] writes them; [`film`] ties it together.
//! What differs between tasks is asked of the task ([`crate::envs::Task`]): what a trace keeps
//! of a state (its [`Snapshot`](crate::envs::Snapshot): `qpos`, or a pixel task's observation
//! and world state) and how it is filmed (its [`Shot`](shot::Shot), or a pixel task's
//! [`view::PixelView`]: the agent's view enlarged beside the world from above); the stepper,
//! policies, overlay, filmstrip and encoders are the same code.
//!
//! Decisions the issue left open:
//! - Pixel tasks have no simulated time: their videos play [`film::PIXEL_STEP_S`] (0.1 s) per
//!   step, every step by default. The picture's left half is the 80 × 60 observation enlarged
//!   by the largest whole factor (nearest neighbour: what the network saw, pixel for pixel),
//!   the right half MiniWorld's top view (agent triangle, goal box; Sidewalk's long street in a
//!   24 m window around the agent) with the path so far in option colours.
//! - Episodes: the first is reset with `eval_seed(seed, iteration)` and later ones continue that
//!   stream, on a task instance put in the checkpoint's env state, exactly as the evaluation
//!   after that iteration: with the run's seed, the deterministic video's episodes are the
//!   `/eval/episode` records logged there (same returns, lengths and option steps).
//! - Frames: states s_0 … s_L; every `every`-th state is a frame plus the last, held for 1 s.
//!   The default stride is the smallest that plays at ≤ 30 fps in real time (Hopper: 5 steps,
//!   0.04 s); GIF delays are whole centiseconds (at least 2), so a GIF may play slightly off
//!   real time (the command prints the rate). A frame is marked by the strongest event at any
//!   state since the previous frame; the timeline shows every step.
//! - A termination is an event of β (thresholded or drawn). The deterministic policy re-picks
//!   the same option for as long as β > 0.5 and π_Ω's argmax stays, so terminations come in
//!   runs; a *switch* (the option changed) is marked strongly (thick frame, black tick), a
//!   re-picking termination weakly (thin frame, grey tick). The filmstrip shows switches by default.
//! - Colours: option o has `plot::colours::option_colour(o)` everywhere (video, filmstrip,
//!   trajectory figures); terminations are yellow ([`canvas::HIGHLIGHT`]).
//! - The models carry no textures (materials are dropped in `mjcf/`), so the floor renders
//!   plain and the background black: [`ground`] paints a world-fixed 1 m checker on the floor's
//!   pixels and a sky behind (tracking shots), and the band prints the tracked body's x.
pub mod canvas;
pub mod encode;
pub mod error;
pub mod film;
pub mod filmstrip;
pub mod ground;
pub mod load;
pub mod overlay;
pub mod policy;
pub use crate::envs::shot;
pub mod trace;
pub mod view;

pub use error::VideoError;
pub use film::{make_video, VideoRequest, VideoSummary};
pub use filmstrip::FilmstripPick;
