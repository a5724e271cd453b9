//! `make_video`: a checkpoint's policy run for some episodes, rendered to a GIF or MP4 and a
//! filmstrip PNG of the first episode.
use super::canvas::{option_rgb, HIGHLIGHT, INK, PAPER};
use super::encode::{create_output, FrameSink, GifSink, Mp4Sink, VideoFormat};
use super::error::VideoError;
use super::filmstrip::{self, FilmstripPick, FilmstripText};
use super::load::{load_checkpoint, policy_and_env};
use super::overlay::{self, FrameInfo, FUTURE, REPICK_TICK};
use super::policy::Sampled;
use super::trace::{record_episodes, EpisodeTrace, Mark};
use super::view::{default_size, view_for};
use crate::algo::evaluate::{Deterministic, EpisodeStepper};
use crate::algo::learner::Learner;
use crate::algo::seeding::eval_seed;
use crate::envs::{kind_of, Task, TaskKind, ALL_TASK_NAMES};
use std::path::{Path, PathBuf};

/// Playback rate the default frame stride aims at (frames per second, at most).
pub const TARGET_FPS: f64 = 30.0;
/// How long the last frame of each episode stays on screen (s).
pub const END_HOLD_S: f64 = 1.0;
/// The seconds a step of a pixel task lasts in its video: these tasks have no simulated time,
/// so their videos play 10 steps per second.
pub const PIXEL_STEP_S: f64 = 0.1;

/// What to film and how.
#[derive(Debug, Clone, PartialEq)]
pub struct VideoRequest {
    /// The task (must be the checkpoint's).
    pub task: String,
    /// A checkpoint file or a run folder.
    pub checkpoint: PathBuf,
    /// The video file (.gif or .mp4).
    pub out: PathBuf,
    /// The filmstrip PNG of the first episode (`None`: none).
    pub filmstrip: Option<PathBuf>,
    /// Episodes to film.
    pub episodes: usize,
    /// Sample actions, options and terminations as in training instead of the deterministic policy.
    pub stochastic: bool,
    /// Root seed for the reset seeds and the sampling (`None`: the run's own).
    pub seed: Option<u64>,
    /// Picture size (the frame adds the band below; a pixel task's is split into the agent's
    /// view and the view from above).
    pub size: (usize, usize),
    /// Render every this many steps (`None`: the smallest stride that plays at ≤ [`TARGET_FPS`] in real time).
    pub every: Option<usize>,
    /// Stop each episode after this many steps.
    pub max_steps: Option<usize>,
    /// Panels in the filmstrip (ignored with explicit steps).
    pub filmstrip_frames: usize,
    /// Which states the filmstrip shows.
    pub filmstrip_pick: FilmstripPick,
    /// Panels per filmstrip row.
    pub filmstrip_columns: usize,
    /// The ffmpeg program (MP4 only).
    pub ffmpeg: PathBuf,
}

impl VideoRequest {
    /// The defaults: one deterministic episode at the task's [`default_size`] (480×360; pixel
    /// tasks 640×240), every step that keeps ≤ 30 fps, a filmstrip of 8 option switches in rows
    /// of 4 next to the video (`<out>.filmstrip.png`).
    pub fn new(task: &str, checkpoint: &Path, out: &Path) -> VideoRequest {
        VideoRequest {
            task: task.to_string(),
            checkpoint: checkpoint.to_path_buf(),
            out: out.to_path_buf(),
            filmstrip: Some(out.with_extension("filmstrip.png")),
            episodes: 1,
            stochastic: false,
            seed: None,
            size: default_size(task),
            every: None,
            max_steps: None,
            filmstrip_frames: 8,
            filmstrip_pick: FilmstripPick::Switches,
            filmstrip_columns: 4,
            ffmpeg: PathBuf::from("ffmpeg"),
        }
    }
}

/// What was written.
#[derive(Debug, Clone)]
pub struct VideoSummary {
    /// The checkpoint read.
    pub checkpoint: PathBuf,
    /// Why the latest checkpoint was unreadable, if the previous one was used.
    pub fell_back: Option<String>,
    /// The checkpoint's iteration and environment step.
    pub iteration: u64,
    /// Environment steps the checkpoint had trained.
    pub global_step: u64,
    /// Algorithm and number of options of the run.
    pub algorithm: String,
    /// K.
    pub num_options: usize,
    /// The root seed used and the first episode's reset seed.
    pub seed: u64,
    /// `eval_seed(seed, iteration)`.
    pub reset_seed: u64,
    /// The recorded episodes.
    pub episodes: Vec<EpisodeTrace>,
    /// The frame stride (steps per frame).
    pub every: usize,
    /// The task's seconds per step (a pixel task, which has no simulated time: [`PIXEL_STEP_S`]).
    pub dt: f64,
    /// The task has simulated time (false for the pixel tasks), so `dt` plays in real time.
    pub simulated_time: bool,
    /// Frames written (per episode), the last of each held for [`END_HOLD_S`].
    pub frames: Vec<usize>,
    /// Frame width and height.
    pub frame_size: (usize, usize),
    /// Frames per second of the video (GIF: 100 / delay in centiseconds).
    pub fps: f64,
    /// The filmstrip written and its states.
    pub filmstrip: Option<(PathBuf, Vec<usize>)>,
}

/// The tasks videos can be made of: every task a learner trains (MuJoCo and pixel tasks).
pub fn video_tasks() -> Vec<&'static str> {
    ALL_TASK_NAMES.to_vec()
}

/// The kind of a task, as errors name it.
fn kind(task: &str) -> &'static str {
    if kind_of(task).is_some_and(TaskKind::observes_pixels) {
        "pixel"
    } else {
        "MuJoCo"
    }
}

fn check_task(task: &str) -> Result<(), VideoError> {
    if !video_tasks().contains(&task) {
        return Err(VideoError::UnknownTask { task: task.to_string(), valid: video_tasks().join(", ") });
    }
    Ok(())
}

/// The default frame stride for a step of `dt` seconds: the smallest that plays at ≤ [`TARGET_FPS`].
pub fn default_every(dt: f64) -> usize {
    ((1.0 / TARGET_FPS / dt) - 1e-9).ceil().max(1.0) as usize
}

/// The states a video shows of an episode of `len` steps: every `every`-th and the last.
pub fn frame_states(len: usize, every: usize) -> Vec<usize> {
    let mut s: Vec<usize> = (0..=len).step_by(every.max(1)).collect();
    if s.last() != Some(&len) {
        s.push(len);
    }
    s
}

fn check_settings(req: &VideoRequest) -> Result<(), VideoError> {
    let bad = |name, requirement, value: String| Err(VideoError::Setting { name, requirement, value });
    if req.episodes == 0 {
        return bad("--episodes", "at least 1", "0".into());
    }
    if req.max_steps == Some(0) {
        return bad("--max-steps", "at least 1", "0".into());
    }
    if req.every == Some(0) {
        return bad("--every", "at least 1", "0".into());
    }
    if req.size.0 == 0 || req.size.1 == 0 {
        return bad("--size", "at least 1x1", format!("{}x{}", req.size.0, req.size.1));
    }
    if req.filmstrip_frames == 0 && !matches!(req.filmstrip_pick, FilmstripPick::Steps(_)) {
        return bad("--filmstrip-frames", "at least 1", "0".into());
    }
    Ok(())
}

/// Runs the checkpoint's policy and writes the video (and the filmstrip).
pub fn make_video(req: &VideoRequest) -> Result<VideoSummary, VideoError> {
    check_settings(req)?;
    let format = VideoFormat::of(&req.out)?;
    if let Some(p) = &req.filmstrip {
        let ext = p.extension().map(|e| e.to_string_lossy().to_lowercase()).unwrap_or_default();
        if ext != "png" {
            return Err(VideoError::Extension { path: p.clone(), ext });
        }
    }
    check_task(&req.task)?;
    let loaded = load_checkpoint(&req.checkpoint)?;
    let c = &loaded.checkpoint;
    let found = &c.spec.config.task;
    if kind(found) != kind(&req.task) {
        return Err(VideoError::KindMismatch {
            path: loaded.path.clone(),
            task: req.task.clone(),
            task_kind: kind(&req.task),
            found: found.clone(),
            found_kind: kind(found),
        });
    }
    if c.spec.config.task != req.task {
        return Err(VideoError::TaskMismatch { path: loaded.path.clone(), task: req.task.clone(), found: c.spec.config.task.clone() });
    }
    let file = create_output(&req.out)?;
    let result = film(req, format, file, &loaded);
    if result.is_err() {
        // A half-written video is worse than none.
        let _ = std::fs::remove_file(&req.out);
    }
    result
}

fn film(
    req: &VideoRequest,
    format: VideoFormat,
    file: std::fs::File,
    loaded: &crate::checkpoint::Loaded,
) -> Result<VideoSummary, VideoError> {
    let c = &loaded.checkpoint;
    let (mut learner, mut env) = policy_and_env(loaded)?;
    let seed = req.seed.unwrap_or(c.spec.config.seed);
    let reset_seed = eval_seed(seed, c.header.iteration);
    let k = learner.config().num_options;
    let task_dt = env.spec().dt;
    let episodes = record(req, &mut learner, env.as_mut(), seed, reset_seed)?;
    let dt = task_dt.unwrap_or(PIXEL_STEP_S);
    let every = req.every.unwrap_or_else(|| default_every(dt)).max(1);
    let (w, h) = req.size;
    let mut view = view_for(env.as_ref(), &c.spec.env_options, w, h)?;
    let frame_size = overlay::frame_size(w, h);
    // GIF delays are whole centiseconds, and browsers play delays below 2 cs slowly.
    let delay_cs = (100.0 * every as f64 * dt).round().max(2.0) as u16;
    let fps = match format {
        VideoFormat::Gif => 100.0 / f64::from(delay_cs),
        VideoFormat::Mp4 => 1.0 / (every as f64 * dt),
    };
    let mut reserved: Vec<[u8; 3]> = (0..k).map(option_rgb).collect();
    reserved.extend([PAPER, INK, HIGHLIGHT, FUTURE, REPICK_TICK]);
    let mut sink: Box<dyn FrameSink> = match format {
        VideoFormat::Gif => Box::new(GifSink::new(file, &req.out, frame_size.0, frame_size.1, delay_cs, reserved)?),
        VideoFormat::Mp4 => {
            drop(file);
            Box::new(Mp4Sink::new(&req.ffmpeg, &req.out, frame_size.0, frame_size.1, fps)?)
        }
    };
    let hold = (END_HOLD_S * fps).round().max(1.0) as usize;
    let mut picture = vec![0u8; w * h * 3];
    let mut frames = Vec::with_capacity(episodes.len());
    for (i, e) in episodes.iter().enumerate() {
        let states = frame_states(e.len(), every);
        let mut previous = 0;
        for &t in &states {
            view.render(e, t, &mut picture)?;
            let mark = (previous + 1..=t).map(|s| e.mark_at(s)).max().unwrap_or(Mark::None);
            let info = FrameInfo { episode: e, t, mark, index: (i, episodes.len()) };
            let frame = overlay::compose(&picture, w, h, &info, &view.note())?;
            sink.push(&frame, if t == e.len() { hold } else { 1 })?;
            previous = t;
        }
        frames.push(states.len());
    }
    sink.finish()?;
    let filmstrip = match &req.filmstrip {
        Some(path) => {
            let e = &episodes[0];
            let states = filmstrip::pick_states(e, req.filmstrip_frames, &req.filmstrip_pick)?;
            let policy = if req.stochastic { "sampled policy" } else { "deterministic policy" };
            let title = format!(
                "{} · {} K={} · seed {} · iteration {} ({} steps) · {policy} · return {:.2} in {} steps{}",
                req.task,
                c.spec.config.algorithm,
                k,
                c.spec.config.seed,
                c.header.iteration,
                c.header.global_step,
                e.total_return(),
                e.len(),
                if e.cut { " (cut)" } else { "" }
            );
            let text = FilmstripText { title, num_options: k, dt: task_dt };
            let canvas = filmstrip::compose(view.as_mut(), e, &states, req.filmstrip_columns, &text)?;
            filmstrip::write_png(path, &canvas)?;
            Some((path.clone(), states))
        }
        None => None,
    };
    Ok(VideoSummary {
        checkpoint: loaded.path.clone(),
        fell_back: loaded.fell_back.clone(),
        iteration: c.header.iteration,
        global_step: c.header.global_step,
        algorithm: c.spec.config.algorithm.to_string(),
        num_options: k,
        seed,
        reset_seed,
        episodes,
        every,
        dt,
        simulated_time: task_dt.is_some(),
        frames,
        frame_size,
        fps,
        filmstrip,
    })
}

/// Runs the request's episodes of the learner's policy (sampled or deterministic) on `env`.
fn record(
    req: &VideoRequest,
    learner: &mut Learner,
    env: &mut dyn Task,
    seed: u64,
    reset_seed: u64,
) -> Result<Vec<EpisodeTrace>, VideoError> {
    let norm = learner.normalizer().clone();
    let net = learner.net_mut();
    if req.stochastic {
        record_episodes(&mut EpisodeStepper::new(net, &norm, Sampled::new(seed)), env, req.episodes, reset_seed, req.max_steps)
    } else {
        record_episodes(&mut EpisodeStepper::new(net, &norm, Deterministic), env, req.episodes, reset_seed, req.max_steps)
    }
}
