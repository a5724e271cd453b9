//! Pixel-task benchmark: frames/s of rendering alone and env steps/s (random actions, resets
//! included) per task, with MiniWorld's 4 MSAA samples and without MSAA, in alternating rounds
//! of one run on one thread. Training columns come with the pixel learner.
use crate::envs::miniworld::{make_pixel_env, MiniWorldConfig, MiniWorldError, PixelEnv};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

/// The tasks measured by default.
pub const BENCH_TASKS: [&str; 3] = ["oneroom", "miniworld-tmaze", "sidewalk"];

/// One row of the table.
#[derive(Debug, Clone, serde::Serialize)]
pub struct PixelRow {
    /// Task name.
    pub task: String,
    /// Frames/s re-rendering the current state (4× MSAA; best round).
    pub render_fps: f64,
    /// Env steps/s with random actions, resets included (4× MSAA; best round).
    pub steps_per_s: f64,
    /// Frames/s of rendering alone without MSAA (best round).
    pub render_fps_no_msaa: f64,
    /// Env steps/s without MSAA (best round).
    pub steps_per_s_no_msaa: f64,
    /// Seconds to build the task (MJCF, model, GL context, textures; first of the two builds).
    pub build_s: f64,
}

/// Measures `tasks` (default: the three) for `steps` steps and as many frames per round.
pub fn run(tasks: &[String], steps: usize, rounds: usize, seed: u64) -> Result<Vec<PixelRow>, MiniWorldError> {
    let names: Vec<String> = if tasks.is_empty() { BENCH_TASKS.iter().map(|s| s.to_string()).collect() } else { tasks.to_vec() };
    names.iter().map(|t| bench_task(t, steps, rounds, seed)).collect()
}

fn bench_task(task: &str, steps: usize, rounds: usize, seed: u64) -> Result<PixelRow, MiniWorldError> {
    let t = Instant::now();
    let mut msaa = make_pixel_env(task, MiniWorldConfig::default())?;
    let build_s = t.elapsed().as_secs_f64();
    let mut plain = make_pixel_env(task, MiniWorldConfig { msaa_samples: 0, ..Default::default() })?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let actions: Vec<usize> = (0..steps).map(|_| rng.gen_range(0..msaa.spec().n_actions)).collect();
    let mut best = [0.0f64; 4];
    for _ in 0..rounds {
        for (k, env) in [&mut msaa, &mut plain].into_iter().enumerate() {
            env.reset(Some(seed))?;
            let t = Instant::now();
            for _ in 0..steps {
                env.rerender()?;
            }
            best[2 * k] = best[2 * k].max(steps as f64 / t.elapsed().as_secs_f64());
            let t = Instant::now();
            for &a in &actions {
                let o = env.step(a)?;
                if o.terminated || o.truncated {
                    env.reset(None)?;
                }
            }
            best[2 * k + 1] = best[2 * k + 1].max(steps as f64 / t.elapsed().as_secs_f64());
        }
    }
    Ok(PixelRow { task: task.to_string(), render_fps: best[0], steps_per_s: best[1], render_fps_no_msaa: best[2], steps_per_s_no_msaa: best[3], build_s })
}

/// Formats the rows as a Markdown table.
pub fn table(rows: &[PixelRow]) -> String {
    let mut s = String::from(
        "| task | render frames/s (MSAA 4) | env steps/s (MSAA 4) | steps/s ÷ frames/s | render frames/s (no MSAA) | env steps/s (no MSAA) | MSAA 4 ÷ none (render) | build s |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        s += &format!(
            "| {} | {:.0} | {:.0} | {:.3} | {:.0} | {:.0} | {:.3} | {:.2} |\n",
            r.task,
            r.render_fps,
            r.steps_per_s,
            r.steps_per_s / r.render_fps,
            r.render_fps_no_msaa,
            r.steps_per_s_no_msaa,
            r.render_fps / r.render_fps_no_msaa,
            r.build_s
        );
    }
    s
}
