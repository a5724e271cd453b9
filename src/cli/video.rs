//! `mujoco-train video <task> --checkpoint CKPT [--episodes N] --out run.gif|run.mp4`: renders
//! episodes of a trained policy (MuJoCo or pixel task) with the active option as a colour bar,
//! and a filmstrip PNG of the first episode with the option terminations marked.
use super::CliResult;
use crate::video::{make_video, FilmstripPick, VideoRequest};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `video`.
#[derive(Debug, Args)]
#[command(after_help = "Formats: .gif is written by the `gif` crate (always available); .mp4 (H.264) is encoded by ffmpeg, \
which must be installed (Debian package `ffmpeg`: apt-get install ffmpeg). Frames are rendered offscreen by MuJoCo on \
Mesa's llvmpipe (EGL, no display needed). With the run's seed, the deterministic video's episodes are the /eval/episode \
episodes logged after the checkpoint's iteration.\n\nTasks: the MuJoCo tasks (halfcheetah, hopper, walker2d, ant, humanoid, \
halfcheetah-hurdle, hopper-icewall, tmaze), filmed by a camera beside the robot (above the TMaze); and the pixel tasks \
(oneroom, miniworld-tmaze, sidewalk), each frame showing the agent's own 80x60 view (what the network sees, enlarged) \
beside the world from above with the agent's path in option colours; they play 10 steps per second.")]
pub struct VideoArgs {
    /// Task of the checkpoint: halfcheetah, hopper, walker2d, ant, humanoid, halfcheetah-hurdle,
    /// hopper-icewall, tmaze, or a pixel task: oneroom, miniworld-tmaze, sidewalk.
    pub task: String,
    /// A checkpoint file (RUN.ckpt) or a run folder (its latest checkpoint, as --resume finds it).
    #[arg(long)]
    pub checkpoint: PathBuf,
    /// The video: .gif (gif crate) or .mp4 (needs ffmpeg, Debian package `ffmpeg`).
    #[arg(long)]
    pub out: PathBuf,
    /// Episodes to film, one after the other.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub episodes: u32,
    /// Sample actions, options and terminations as in training (streams `actions` and `options`
    /// of the root seed) instead of the deterministic policy (mean action, greedy option,
    /// terminate when β > 0.5).
    #[arg(long)]
    pub stochastic: bool,
    /// Root seed of the episodes' reset seeds (eval_seed(seed, iteration)) and of --stochastic's
    /// sampling (default: the run's seed).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Picture size WIDTHxHEIGHT (a 40-pixel band is added below; MP4 needs even sides; MuJoCo
    /// tasks at most 640x480, the models' offscreen buffer). Default 480x360; pixel tasks
    /// 640x240 (the agent's view x4 in the left half, the view from above in the right).
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(usize, usize)>,
    /// Render every N-th step (default: the smallest N that plays at ≤ 30 frames/s in real time).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub every: Option<u32>,
    /// Stop each episode after this many steps.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub max_steps: Option<u32>,
    /// The filmstrip PNG of the first episode (default: beside the video, NAME.filmstrip.png for NAME.gif).
    #[arg(long)]
    pub filmstrip: Option<PathBuf>,
    /// Write no filmstrip.
    #[arg(long, conflicts_with = "filmstrip")]
    pub no_filmstrip: bool,
    /// Panels of the filmstrip.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub filmstrip_frames: u32,
    /// Which states the filmstrip shows: switches (the first states where the option changed),
    /// terminations (where an option terminated, re-picked or not), each filled up with evenly
    /// spaced states if there are fewer; or even (evenly spaced over the episode).
    #[arg(long, default_value = "switches", value_parser = ["switches", "terminations", "even"])]
    pub filmstrip_at: String,
    /// Show exactly these states (steps) in the filmstrip, comma-separated.
    #[arg(long, value_delimiter = ',', conflicts_with_all = ["filmstrip_at", "filmstrip_frames"])]
    pub filmstrip_steps: Vec<usize>,
    /// Panels per filmstrip row.
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub filmstrip_columns: u32,
    /// The ffmpeg program used for .mp4.
    #[arg(long, default_value = "ffmpeg")]
    pub ffmpeg: PathBuf,
}

fn parse_size(s: &str) -> Result<(usize, usize), String> {
    super::parse_size(s, 16, "480x360")
}

/// The request the arguments describe.
pub fn request(args: &VideoArgs) -> VideoRequest {
    let mut r = VideoRequest::new(&args.task, &args.checkpoint, &args.out);
    if args.no_filmstrip {
        r.filmstrip = None;
    } else if let Some(p) = &args.filmstrip {
        r.filmstrip = Some(p.clone());
    }
    r.episodes = args.episodes as usize;
    r.stochastic = args.stochastic;
    r.seed = args.seed;
    if let Some(size) = args.size {
        r.size = size;
    }
    r.every = args.every.map(|n| n as usize);
    r.max_steps = args.max_steps.map(|n| n as usize);
    r.filmstrip_frames = args.filmstrip_frames as usize;
    r.filmstrip_pick = match (args.filmstrip_steps.is_empty(), args.filmstrip_at.as_str()) {
        (false, _) => FilmstripPick::Steps(args.filmstrip_steps.clone()),
        (true, "even") => FilmstripPick::Even,
        (true, "terminations") => FilmstripPick::Terminations,
        _ => FilmstripPick::Switches,
    };
    r.filmstrip_columns = args.filmstrip_columns as usize;
    r.ffmpeg = args.ffmpeg.clone();
    r
}

/// The first `n` numbers of `v`, and how many more.
fn list_start(v: &[usize], n: usize) -> String {
    let head: Vec<String> = v.iter().take(n).map(usize::to_string).collect();
    match v.len().saturating_sub(n) {
        0 => format!("[{}]", head.join(", ")),
        more => format!("[{}, … {more} more]", head.join(", ")),
    }
}

/// Runs `video`.
pub fn run(args: VideoArgs) -> CliResult {
    let s = make_video(&request(&args))?;
    if let Some(why) = &s.fell_back {
        eprintln!("the latest checkpoint was unreadable ({why}); used the previous one");
    }
    println!(
        "{} · {} K={} · checkpoint {} (iteration {}, {} steps) · {} policy · root seed {} -> first reset seed {}",
        args.task,
        s.algorithm,
        s.num_options,
        s.checkpoint.display(),
        s.iteration,
        s.global_step,
        if args.stochastic { "sampled" } else { "deterministic" },
        s.seed,
        s.reset_seed
    );
    for (i, e) in s.episodes.iter().enumerate() {
        let switches = e.switch_states();
        println!(
            "episode {}: return {:.2}, {} steps{}, option steps {:?}, {} terminations, {} switches at states {}",
            i + 1,
            e.total_return(),
            e.len(),
            if e.cut { " (cut at --max-steps)" } else { "" },
            e.option_steps(s.num_options),
            e.termination_states().len(),
            switches.len(),
            list_start(&switches, 12)
        );
    }
    let total: usize = s.frames.iter().sum();
    let speed = s.fps * s.every as f64 * s.dt;
    let pace = if s.simulated_time { format!("{speed:.2}x real time") } else { format!("{:.1} steps/s", s.fps * s.every as f64) };
    println!(
        "wrote {} ({} frames of {}x{}, every {} steps, {:.2} frames/s = {pace})",
        args.out.display(),
        total,
        s.frame_size.0,
        s.frame_size.1,
        s.every,
        s.fps
    );
    if let Some((path, states)) = &s.filmstrip {
        println!("wrote {} (states {:?} of episode 1)", path.display(), states);
    }
    Ok(())
}
