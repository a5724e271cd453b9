//! `mujoco-train render <task> --seed S --out frame.png [--steps N | --actions a,b,...]
//! [--top top.png]`: runs a pixel task and writes what the agent sees (and a top-down view) as
//! PNG, for a person to look at.
use super::CliResult;
use crate::algo::seeding::{env_seed, stream_rng, RngStream};
use crate::envs::miniworld::{Action, ActionSet, MiniWorldConfig, PlacementVersion};
use crate::envs::{make_pixel_env, Task, PIXEL_TASK_NAMES};
use crate::video::canvas::Canvas;
use clap::Args;
use rand::Rng;
use std::path::{Path, PathBuf};

/// Arguments of `render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Pixel task: oneroom, miniworld-tmaze, sidewalk (also miniworld-tmaze-left / -right).
    pub task: String,
    /// Root seed; the episode's reset seed derives from it as in training (`env_seed`), random
    /// actions from its action stream.
    #[arg(long, default_value_t = 10)]
    pub seed: u64,
    /// PNG file for the agent's view after the last step.
    #[arg(long)]
    pub out: PathBuf,
    /// Take this many uniformly random actions (from the seed's action stream).
    #[arg(long, conflicts_with = "actions")]
    pub steps: Option<usize>,
    /// Take these actions, comma-separated: names (left, right, forward, back) or indices 0–3.
    #[arg(long, value_delimiter = ',')]
    pub actions: Vec<String>,
    /// Also write the top-down view (whole floor plan, agent as a red triangle) to this PNG.
    #[arg(long)]
    pub top: Option<PathBuf>,
    /// Size of the top-down view, WIDTHxHEIGHT.
    #[arg(long, default_value = "320x240", value_parser = parse_size)]
    pub top_size: (usize, usize),
    /// Enlarge the agent's view by this integer factor (nearest neighbour) in the PNG; 1 writes the
    /// observation's exact pixels.
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u16).range(1..=64))]
    pub scale: u16,
    /// Action set: 4 (the thesis's: left, right, forward, back) or 3 (MiniWorld's: no back).
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u8).range(3..=4))]
    pub action_set: u8,
    /// Placement regions: 2020 (gym-miniworld, the thesis's) or 2.1 (miniworld 2.1.0).
    #[arg(long, default_value = "2020", value_parser = ["2020", "2.1"])]
    pub placement: String,
}

fn parse_size(s: &str) -> Result<(usize, usize), String> {
    super::parse_size(s, 1, "320x240")
}

/// Parses one action: a name or an index below `n`.
pub fn parse_action(s: &str, n: usize) -> Result<usize, String> {
    let t = s.trim();
    let index = Action::ALL.iter().find(|a| a.name() == t).map(|&a| a as usize).or_else(|| t.parse::<usize>().ok());
    match index {
        Some(i) if i < n => Ok(i),
        _ => {
            let valid: Vec<String> = Action::ALL[..n].iter().map(|a| format!("{} ({})", a.name(), *a as usize)).collect();
            Err(format!("action {t:?} is not one of {}", valid.join(", ")))
        }
    }
}

/// Writes an RGB image (rows top-down) as PNG, each pixel enlarged `scale` × `scale`.
pub fn write_png(path: &Path, width: usize, height: usize, rgb: &[u8], scale: usize) -> CliResult {
    let scale = scale.max(1);
    let mut big = Canvas::new(width * scale, height * scale, [0, 0, 0]);
    big.paste_scaled(0, 0, width, height, rgb, scale);
    crate::video::filmstrip::write_png(path, &big)?;
    Ok(())
}

/// Runs `render`.
pub fn run(args: RenderArgs) -> CliResult {
    if !PIXEL_TASK_NAMES.contains(&args.task.as_str()) {
        return Err(format!("unknown pixel task {:?}; valid tasks: {}", args.task, PIXEL_TASK_NAMES.join(", ")).into());
    }
    let config = MiniWorldConfig {
        actions: if args.action_set == 3 { ActionSet::Miniworld3 } else { ActionSet::Thesis4 },
        placement: if args.placement == "2.1" { PlacementVersion::Miniworld2_1 } else { PlacementVersion::Miniworld2020 },
        top_view_size: if args.top.is_some() { args.top_size } else { (0, 0) },
        ..MiniWorldConfig::default()
    };
    let mut env = make_pixel_env(&args.task, config)?;
    let n = env.spec().actions.head_width();
    let actions: Vec<usize> = match args.steps {
        Some(steps) => {
            let mut rng = stream_rng(args.seed, RngStream::Actions);
            (0..steps).map(|_| rng.gen_range(0..n)).collect()
        }
        None => args.actions.iter().map(|a| parse_action(a, n)).collect::<Result<_, _>>()?,
    };
    let reset_seed = env_seed(args.seed);
    env.reset(Some(reset_seed))?;
    let mut total = 0.0;
    let mut ended = None;
    for (i, &a) in actions.iter().enumerate() {
        let out = env.step(&[a as f64])?;
        total += out.reward;
        if out.terminated || out.truncated {
            ended = Some((i + 1, out.terminated, out.truncated));
            break;
        }
    }
    let spec = env.spec().clone();
    let (width, height) = spec.frame().map_or((0, 0), |f| (f.width, f.height));
    write_png(&args.out, width, height, env.observation().pixels().unwrap_or(&[]), usize::from(args.scale))?;
    let s = env.state();
    println!("task {} | root seed {} -> reset seed {} | {}", spec.name, args.seed, reset_seed, env.renderer_description());
    println!(
        "steps {} | agent at ({:.3}, {:.3}) yaw {:.1} deg | goal at ({:.3}, {:.3}) | return {:.4}",
        s.step_count,
        s.agent_pos[0],
        s.agent_pos[1],
        s.agent_dir.to_degrees(),
        s.goal_pos[0],
        s.goal_pos[1],
        total
    );
    if let Some((at, terminated, truncated)) = ended {
        println!("the episode ended at step {at} (terminated {terminated}, truncated {truncated}); later actions were not taken");
    }
    println!("wrote {} ({}x{} observation, scale {})", args.out.display(), width, height, args.scale);
    if let Some(top) = &args.top {
        let rgb = env.top_view()?;
        write_png(top, args.top_size.0, args.top_size.1, &rgb, 1)?;
        println!("wrote {} (top view {}x{})", top.display(), args.top_size.0, args.top_size.1);
    }
    Ok(())
}
