//! Typed errors of making videos and filmstrips; each names the file, task or package concerned.
use crate::algo::learner::TrainError;
use crate::algo::rollout::RolloutError;
use crate::checkpoint::CheckpointError;
use crate::envs::EnvError;
use crate::mujoco::render::RenderError;
use crate::mujoco::MjError;
use crate::plot::PlotError;
use std::path::PathBuf;

/// Everything that can stop a video or a filmstrip from being written.
#[derive(Debug, thiserror::Error)]
pub enum VideoError {
    /// The task is not one `video` knows.
    #[error("unknown task {task:?}; videos can be made of {valid}")]
    UnknownTask {
        /// The name given.
        task: String,
        /// The tasks with videos.
        valid: String,
    },
    /// The checkpoint is of the other kind of task (a MuJoCo run given for a pixel task, or the
    /// reverse).
    #[error("{path} is a checkpoint of a {found} run, a {found_kind} task, but {task} is a {task_kind} task: film this checkpoint with `mujoco-train video {found} --checkpoint {}`, or film {task} from a checkpoint of a {task} run (`mujoco-train {task} --out DIR` writes one)", path.display(), path = path.display())]
    KindMismatch {
        /// The checkpoint file.
        path: PathBuf,
        /// The task asked for.
        task: String,
        /// Its kind ("pixel" or "MuJoCo").
        task_kind: &'static str,
        /// The checkpoint's task.
        found: String,
        /// Its kind.
        found_kind: &'static str,
    },
    /// A view was given a recorded episode of another kind of task (a bug, not bad input).
    #[error("a {view} view cannot draw an episode of a {scene} task")]
    SceneKind {
        /// The view's kind.
        view: &'static str,
        /// The episode's kind.
        scene: &'static str,
    },
    /// The task cannot be filmed: no camera is set up for it, or it keeps no record of a state
    /// (`Task::shot`, `Task::snapshot`).
    #[error("no camera is set up for task {task}, or it keeps no record of its states to film")]
    NoShot {
        /// The task.
        task: String,
    },
    /// The checkpoint was trained on another task.
    #[error("{path} is a checkpoint of a {found} run, not {task}; run `mujoco-train video {found} --checkpoint {}`", path.display())]
    TaskMismatch {
        /// The checkpoint file.
        path: PathBuf,
        /// The task asked for.
        task: String,
        /// The checkpoint's task.
        found: String,
    },
    /// `--checkpoint` names nothing.
    #[error("no checkpoint at {path}: it is neither a checkpoint file (<run>.ckpt) nor a run folder; pass the file or the --out folder of the training run")]
    NoCheckpoint {
        /// The path given.
        path: PathBuf,
    },
    /// Reading the checkpoint failed (missing, corrupt, another format version, …).
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// The checkpoint's learner state does not build a learner.
    #[error("the checkpoint's learner does not load: {0}")]
    Learner(#[from] TrainError),
    /// The task could not be made or put in the checkpoint's state.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// An episode failed.
    #[error(transparent)]
    Rollout(#[from] RolloutError),
    /// Rendering failed (EGL, the offscreen buffer, …).
    #[error(transparent)]
    Render(#[from] RenderError),
    /// MuJoCo failed while positioning a state.
    #[error(transparent)]
    Mujoco(#[from] MjError),
    /// The model lacks the body the camera tracks.
    #[error("model {model} has no body named {body:?} for the tracking camera to follow")]
    NoBody {
        /// The body's name.
        body: &'static str,
        /// The model's origin.
        model: String,
    },
    /// The output's extension names no format this command writes.
    #[error("{path}: unsupported extension {ext:?}; write a video to .gif or .mp4 (MP4 needs ffmpeg) and a filmstrip to .png", path = path.display())]
    Extension {
        /// The path given.
        path: PathBuf,
        /// Its extension (lower case, "" if none).
        ext: String,
    },
    /// An output file cannot be created or written.
    #[error("cannot write {path}: {source} (check that its folder exists and is writable)", path = path.display())]
    Output {
        /// The file.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// The encoder refused a frame.
    #[error("encoding {path} failed: {reason}", path = path.display())]
    Encode {
        /// The file.
        path: PathBuf,
        /// The encoder's message.
        reason: String,
    },
    /// `ffmpeg` is not installed.
    #[error("writing MP4 needs ffmpeg, but {program} was not found; install the Debian package ffmpeg (`apt-get install ffmpeg`) or write a .gif instead", program = program.display())]
    NoFfmpeg {
        /// The program looked for.
        program: PathBuf,
    },
    /// `ffmpeg` could not be started.
    #[error("cannot start {program}: {source}", program = program.display())]
    FfmpegStart {
        /// The program.
        program: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// `ffmpeg` failed.
    #[error("{program} failed writing {path} ({status}): {stderr}", program = program.display(), path = path.display())]
    Ffmpeg {
        /// The program.
        program: PathBuf,
        /// The output.
        path: PathBuf,
        /// Its exit status.
        status: String,
        /// What it printed.
        stderr: String,
    },
    /// H.264 with 4:2:0 chroma needs even frame sides.
    #[error("an MP4 frame must have an even width and height, not {width}x{height}; choose an even --size")]
    OddSize {
        /// Frame width.
        width: usize,
        /// Frame height.
        height: usize,
    },
    /// A filmstrip step beyond the episode.
    #[error("filmstrip step {step} is beyond the episode, which has states 0 to {length}")]
    FilmstripStep {
        /// The step asked for.
        step: usize,
        /// The episode's length.
        length: usize,
    },
    /// A setting of the request is out of range.
    #[error("{name} must be {requirement}, not {value}")]
    Setting {
        /// The setting (as on the command line).
        name: &'static str,
        /// What it must be.
        requirement: &'static str,
        /// What it was.
        value: String,
    },
    /// The caption font could not be loaded.
    #[error(transparent)]
    Font(#[from] PlotError),
    /// Drawing text failed.
    #[error("drawing a caption failed: {0}")]
    Draw(String),
}
