//! Pixel-task benchmark: frames/s of rendering alone and env steps/s (random actions, resets
//! included) per task, with MiniWorld's 4 MSAA samples and without MSAA, in alternating rounds
//! of one run on one thread. Training columns come with the pixel learner.
use crate::envs::make_pixel_env;
use crate::envs::miniworld::MiniWorldConfig;
use crate::envs::{EnvError, Task};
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
pub fn run(tasks: &[String], steps: usize, rounds: usize, seed: u64) -> Result<Vec<PixelRow>, EnvError> {
    let names: Vec<String> = if tasks.is_empty() { BENCH_TASKS.iter().map(|s| s.to_string()).collect() } else { tasks.to_vec() };
    names.iter().map(|t| bench_task(t, steps, rounds, seed)).collect()
}

fn bench_task(task: &str, steps: usize, rounds: usize, seed: u64) -> Result<PixelRow, EnvError> {
    let t = Instant::now();
    let mut msaa = make_pixel_env(task, MiniWorldConfig::default())?;
    let build_s = t.elapsed().as_secs_f64();
    let mut plain = make_pixel_env(task, MiniWorldConfig { msaa_samples: 0, ..Default::default() })?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let actions: Vec<usize> = (0..steps).map(|_| rng.gen_range(0..msaa.spec().actions.head_width())).collect();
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
                let o = env.step(&[a as f64])?;
                if o.terminated || o.truncated {
                    env.reset(None)?;
                }
            }
            best[2 * k + 1] = best[2 * k + 1].max(steps as f64 / t.elapsed().as_secs_f64());
        }
    }
    Ok(PixelRow {
        task: task.to_string(),
        render_fps: best[0],
        steps_per_s: best[1],
        render_fps_no_msaa: best[2],
        steps_per_s_no_msaa: best[3],
        build_s,
    })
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

/// Where one training step's time goes on a pixel task, and training steps/s of PPO and TDEOC
/// (the harness's learner with the task's presets), measured in the same run.
#[derive(Debug, Clone, serde::Serialize)]
pub struct PixelTrainRow {
    /// "ppo", "tdeoc", or "sb3-ppo".
    pub what: String,
    /// Training steps/s over whole iterations.
    pub steps_per_s: f64,
    /// Seconds per iteration in rollouts (env steps and the network's forward per step).
    pub rollout_s_per_iteration: f64,
    /// Seconds per iteration in the update (old log-probs, epochs of minibatches).
    pub update_s_per_iteration: f64,
    /// Microseconds per env step of the env alone (movement, rules and the render).
    pub env_us_per_step: f64,
    /// Microseconds per env step inside the training rollouts (the rollout's own env timer).
    pub env_in_rollout_us_per_step: f64,
    /// Microseconds per call of the network's forward on one frame (CNN and all K heads),
    /// frames cycled with nothing in between.
    pub forward_us_per_step: f64,
    /// The same forward, each call on the frame of an env step just taken (as in the rollout:
    /// the render in between has evicted the network's weights from the core's caches).
    pub forward_after_render_us_per_step: f64,
    /// GFLOP/s of the update's products.
    pub update_gflops: f64,
    /// Training steps per CPU second of the process (what one core to itself would give on a
    /// shared machine); NaN where not measured.
    pub steps_per_cpu_s: f64,
    /// Peak RSS of the process (MiB) after this row.
    pub peak_rss_mib: f64,
}

/// Microseconds per call of the network's forward on one frame, for K options (1 = PPO's
/// network): [16 real frames of the task cycled, each call right after an env step on its frame].
pub fn forward_us(task: &str, num_options: usize, calls: usize, seed: u64) -> Result<[f64; 2], crate::bench::train::TrainBenchError> {
    use crate::nn::{ActOutputs, CnnSpec, PixelOptionCriticNet, Policy};
    let mut env = make_pixel_env(task, MiniWorldConfig::default()).map_err(crate::envs::EnvError::from)?;
    let spec = env.spec().clone();
    let n_actions = spec.actions.head_width();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut frames = Vec::new();
    env.reset(Some(seed))?;
    for _ in 0..16 {
        let o = env.step(&[rng.gen_range(0..n_actions) as f64])?;
        frames.push(env.observation().pixels().unwrap_or(&[]).to_vec());
        if o.terminated || o.truncated {
            env.reset(None)?;
        }
    }
    let frame = spec.frame().unwrap_or(crate::nn::ImageShape { height: 0, width: 0, channels: 3 });
    let mut net = PixelOptionCriticNet::<f32>::new(frame, &CnnSpec::atari(), n_actions, num_options, &[64, 64], &mut rng)
        .map_err(crate::algo::learner::TrainError::from)?;
    let mut out = ActOutputs::with_dist(num_options, net.action_dist());
    let t = Instant::now();
    for i in 0..calls {
        net.act_outputs_pixels(&frames[i % frames.len()], &mut out).map_err(crate::algo::learner::TrainError::from)?;
    }
    let alone = t.elapsed().as_secs_f64() * 1e6 / calls as f64;
    let mut after_render = 0.0;
    for _ in 0..calls {
        let o = env.step(&[rng.gen_range(0..n_actions) as f64])?;
        if o.terminated || o.truncated {
            env.reset(None)?;
        }
        let t = Instant::now();
        net.act_outputs_pixels(env.observation().pixels().unwrap_or(&[]), &mut out).map_err(crate::algo::learner::TrainError::from)?;
        after_render += t.elapsed().as_secs_f64();
    }
    Ok([alone, after_render * 1e6 / calls as f64])
}

/// Training rows for `task`: PPO and TDEOC for `iterations` iterations each, with the env's and
/// the network's per-step costs measured beside them; `label` (the GEMM backend when several
/// are compared) is appended to the learner's name.
pub fn train_rows(
    task: &str,
    iterations: u64,
    seed: u64,
    label: Option<&str>,
) -> Result<Vec<PixelTrainRow>, crate::bench::train::TrainBenchError> {
    let env_us = {
        let mut env = make_pixel_env(task, MiniWorldConfig::default()).map_err(crate::envs::EnvError::from)?;
        let n = env.spec().actions.head_width();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        env.reset(Some(seed))?;
        let steps = 2000;
        let t = Instant::now();
        for _ in 0..steps {
            let o = env.step(&[rng.gen_range(0..n) as f64])?;
            if o.terminated || o.truncated {
                env.reset(None)?;
            }
        }
        t.elapsed().as_secs_f64() * 1e6 / steps as f64
    };
    let mut rows = Vec::new();
    for algo in [crate::algo::config::Algo::Ppo, crate::algo::config::Algo::Tdeoc] {
        let k = if algo.uses_options() { 2 } else { 1 };
        let [forward, forward_after_render] = forward_us(task, k, 1000, seed)?;
        let m = crate::bench::train::training(task, algo, iterations, 10, None)?;
        let it = m.iterations.max(1) as f64;
        rows.push(PixelTrainRow {
            what: label.map_or(m.what.clone(), |l| format!("{} · {l}", m.what)),
            steps_per_s: m.steps_per_s,
            rollout_s_per_iteration: m.rollout_s / it,
            update_s_per_iteration: m.update_s / it,
            env_us_per_step: env_us,
            env_in_rollout_us_per_step: m.env_s * 1e6 / (it * 2048.0),
            forward_us_per_step: forward,
            forward_after_render_us_per_step: forward_after_render,
            update_gflops: m.update_flops / m.update_s.max(1e-12) / 1e9,
            steps_per_cpu_s: per_cpu_s(&m, m.iterations),
            peak_rss_mib: m.peak_rss_mib,
        });
    }
    Ok(rows)
}

/// Steps per CPU second of a measurement of `iterations` × 2048 steps (NaN without its CPU time).
fn per_cpu_s(m: &crate::bench::train::TrainMeasurement, iterations: u64) -> f64 {
    if m.cpu_s > 0.0 {
        iterations as f64 * 2048.0 / m.cpu_s
    } else {
        f64::NAN
    }
}

/// The script of the SB3 row (also in `scripts/`, to run by hand).
pub const SB3_SCRIPT: &str = include_str!("../../scripts/sb3_ppo_miniworld_bench.py");

/// SB3's PPO `CnnPolicy` on MiniWorld-OneRoom-v0 with `python` for `iterations` × 2048 steps;
/// `Ok(Err(why))` when it cannot run (not installed, not headless).
pub fn sb3_row(python: &str, iterations: u64) -> Result<Result<PixelTrainRow, String>, std::io::Error> {
    let out = match std::process::Command::new(python)
        .arg("-c")
        .arg(SB3_SCRIPT)
        .arg(iterations.to_string())
        .env("PYGLET_HEADLESS", "true")
        .output()
    {
        Ok(o) => o,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Err(format!("{python} not found"))),
        Err(e) => return Err(e),
    };
    if !out.status.success() {
        let why = String::from_utf8_lossy(&out.stderr).lines().last().unwrap_or("no message").to_string();
        return Ok(Err(format!("{python} could not run it ({why})")));
    }
    // pyglet prints to stdout ("Falling back to num_samples=4"): the JSON is the last line.
    let stdout = String::from_utf8_lossy(&out.stdout);
    let line = stdout.lines().rev().find(|l| l.trim_start().starts_with('{')).unwrap_or("");
    let m: crate::bench::train::TrainMeasurement =
        serde_json::from_str(line).map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, format!("SB3 script output: {e}")))?;
    let it = iterations.max(1) as f64;
    let steps_per_cpu_s = per_cpu_s(&m, iterations);
    Ok(Ok(PixelTrainRow {
        what: m.what,
        steps_per_s: m.steps_per_s,
        rollout_s_per_iteration: m.rollout_s / it,
        update_s_per_iteration: m.update_s / it,
        env_us_per_step: f64::NAN,
        env_in_rollout_us_per_step: f64::NAN,
        forward_us_per_step: f64::NAN,
        forward_after_render_us_per_step: f64::NAN,
        update_gflops: f64::NAN,
        steps_per_cpu_s,
        peak_rss_mib: m.peak_rss_mib,
    }))
}

/// Formats the training rows as a Markdown table: the ratio columns are to the first row and
/// to the SB3 row (if any); the rollout's rest is what its time per step leaves after its env
/// steps (timed in the rollout) and the forward after a render.
pub fn train_table(task: &str, rows: &[PixelTrainRow]) -> String {
    let mut s = format!(
        "\ntraining on {task}, one thread, 2048 steps per iteration:\n\n| learner | training steps/s | ÷ first | ÷ sb3 | rollout s/iter | update s/iter | env µs/step alone | env µs/step in rollout | forward µs/step alone | forward µs/step after a render | rollout rest µs/step | update GFLOP/s | steps per CPU s | ÷ sb3 per CPU s | peak RSS MiB |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n"
    );
    let base = rows.first().map_or(f64::NAN, |r| r.steps_per_s);
    let sb3_row = rows.iter().find(|r| r.what == "sb3-ppo");
    let (sb3, sb3_cpu) = sb3_row.map_or((f64::NAN, f64::NAN), |r| (r.steps_per_s, r.steps_per_cpu_s));
    for r in rows {
        let rest = r.rollout_s_per_iteration * 1e6 / 2048.0 - r.env_in_rollout_us_per_step - r.forward_after_render_us_per_step;
        let num = |v: f64, d: usize| if v.is_finite() { format!("{v:.d$}") } else { "—".into() };
        s += &format!(
            "| {} | {:.1} | {:.2} | {} | {:.2} | {:.2} | {} | {} | {} | {} | {} | {} | {} | {} | {:.0} |\n",
            r.what,
            r.steps_per_s,
            r.steps_per_s / base,
            num(r.steps_per_s / sb3, 2),
            r.rollout_s_per_iteration,
            r.update_s_per_iteration,
            num(r.env_us_per_step, 0),
            num(r.env_in_rollout_us_per_step, 0),
            num(r.forward_us_per_step, 0),
            num(r.forward_after_render_us_per_step, 0),
            num(rest, 0),
            num(r.update_gflops, 1),
            num(r.steps_per_cpu_s, 1),
            num(r.steps_per_cpu_s / sb3_cpu, 2),
            r.peak_rss_mib
        );
    }
    s
}
