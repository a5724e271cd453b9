//! `mujoco-train bench physics|pixels|train|checkpoint|parallel`: benchmark tables (ratios measured in one run).
use super::CliResult;
use clap::{Args, Subcommand};

/// Arguments of `bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Which benchmark.
    #[command(subcommand)]
    pub which: BenchKind,
}

/// Benchmarks.
#[derive(Debug, Subcommand)]
pub enum BenchKind {
    /// Env steps/s through the task interface vs a bare mj_step loop, per task.
    Physics {
        /// Tasks to measure (default: all five).
        tasks: Vec<String>,
        /// Env steps per round.
        #[arg(long, default_value_t = 20_000)]
        steps: usize,
        /// Alternating rounds (best of each is reported).
        #[arg(long, default_value_t = 5)]
        rounds: usize,
        /// Seed of the random actions and resets.
        #[arg(long, default_value_t = 0)]
        seed: u64,
    },
    /// Pixel tasks: frames/s of rendering alone and env steps/s, with and without MSAA; then
    /// training steps/s of PPO and TDEOC on OneRoom with where the time goes (env, network
    /// forward, update), and SB3's PPO CnnPolicy on MiniWorld-OneRoom-v0 when it can run.
    Pixels {
        /// Tasks to measure (default: oneroom, miniworld-tmaze, sidewalk).
        tasks: Vec<String>,
        /// Training iterations (2048 steps) per learner on OneRoom; 0 skips the training rows.
        #[arg(long, default_value_t = 2)]
        train_iterations: u64,
        /// Python with `miniworld` and Stable-Baselines3 for the SB3 row.
        #[arg(long, default_value = "python3")]
        sb3_python: String,
        /// Skip the SB3 row.
        #[arg(long)]
        no_sb3: bool,
        /// Frames and env steps per round.
        #[arg(long, default_value_t = 2000)]
        steps: usize,
        /// Alternating rounds (best of each is reported).
        #[arg(long, default_value_t = 3)]
        rounds: usize,
        /// Seed of the random actions and resets.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// GEMM backends of the training rows, comma-separated (rows for each, the first one's
        /// PPO the ratio base): direct (default), direct-tables (`direct` with im2col's patch
        /// tables, as before it read the patches in the images), matrixmultiply (the packing
        /// kernel the pixel learner used before `direct` took the CNN's products), or faer (a
        /// `--features faer` build).
        #[arg(long, default_value = "direct", value_delimiter = ',')]
        gemm: Vec<String>,
    },
    /// Training steps/s of PPO and TDEOC vs pure physics, update vs rollout time, peak RSS.
    Train {
        /// Task.
        #[arg(default_value = "hopper")]
        task: String,
        /// Training iterations (2048 steps each) per algorithm.
        #[arg(long, default_value_t = 10)]
        iterations: u64,
        /// Algorithms to measure, comma-separated.
        #[arg(long, default_value = "ppo,tdeoc", value_delimiter = ',')]
        algos: Vec<String>,
        /// Float type of the networks (default: the configuration's, f32).
        #[arg(long)]
        precision: Option<String>,
        /// GEMM backend: direct (default), matrixmultiply, or faer (needs a build with `--features faer`).
        #[arg(long, default_value = "direct")]
        gemm: String,
        /// Python with Stable-Baselines3 for the sb3-ppo row (skipped with a message if it has none).
        #[arg(long, default_value = "python3")]
        sb3_python: String,
        /// Leave out the sb3-ppo row.
        #[arg(long)]
        no_sb3: bool,
        /// Rounds of (physics, algorithms…) in turn; each row shows its fastest round (a shared
        /// machine's load only ever slows a run down).
        #[arg(long, default_value_t = 1)]
        rounds: usize,
    },
    /// Checkpoint cost per task: bytes, write time, iteration time, share of a run.
    Checkpoint {
        /// Tasks (default: the five locomotion tasks).
        tasks: Vec<String>,
        /// Algorithm.
        #[arg(long, default_value = "tdeoc")]
        algo: String,
        /// Iterations before checkpointing (fills the reuse stores) and timing.
        #[arg(long, default_value_t = 3)]
        iterations: u64,
        /// Checkpoint writes per task (median reported).
        #[arg(long, default_value_t = 5)]
        saves: usize,
        /// Iterations between checkpoints for the share column.
        #[arg(long, default_value_t = crate::train::DEFAULT_CHECKPOINT_EVERY)]
        every: u64,
    },
    /// Training steps/s of one run alone vs N identical runs at once (each its own process).
    Parallel {
        /// Task.
        #[arg(default_value = "hopper")]
        task: String,
        /// Algorithm.
        #[arg(long, default_value = "ppo")]
        algo: String,
        /// Iterations per run.
        #[arg(long, default_value_t = 10)]
        iterations: u64,
        /// Runs at once.
        #[arg(long, default_value_t = 2)]
        runs: usize,
        /// Alternating rounds.
        #[arg(long, default_value_t = 3)]
        rounds: usize,
    },
    /// The network's kernels alone: the pixel CNN's update products (GFLOP/s with
    /// matrixmultiply and with the `direct` kernel, beside this core's FMA peak) and tanh.
    Kernels {
        /// Frames per minibatch (PPO's 64; OC and TDEOC use 32).
        #[arg(long, default_value_t = 64, value_parser = clap::value_parser!(u64).range(1..=4096))]
        batch: u64,
        /// Alternating rounds (best of each is reported).
        #[arg(long, default_value_t = 5)]
        rounds: usize,
        /// Calls per product and round.
        #[arg(long, default_value_t = 3)]
        reps: usize,
    },
    /// One measurement of `bench train`, run in a child process (prints one JSON line).
    #[command(hide = true)]
    TrainOne {
        /// Task.
        task: String,
        /// "physics" or an algorithm.
        what: String,
        /// Iterations (training) or iterations' worth of steps (physics).
        iterations: u64,
        /// Float type of the networks.
        #[arg(long)]
        precision: Option<String>,
        /// GEMM backend.
        #[arg(long, default_value = "direct")]
        gemm: String,
    },
}

/// Runs `bench`.
pub fn run(args: BenchArgs) -> CliResult {
    match args.which {
        BenchKind::Physics { tasks, steps, rounds, seed } => {
            let rows = crate::bench::physics::run(&tasks, steps, rounds, seed)?;
            print!("{}", crate::bench::physics::table(&rows));
        }
        BenchKind::Pixels { tasks, steps, rounds, seed, train_iterations, sb3_python, no_sb3, gemm } => {
            // "direct-tables": `direct` with im2col's tables (the "before" of its patches in the images).
            let backends = gemm
                .iter()
                .map(|g| match g.as_str() {
                    "direct-tables" => Ok((crate::nn::gemm::Backend::Direct, true, g.as_str())),
                    _ => g.parse::<crate::nn::gemm::Backend>().map(|b| (b, false, b.as_str())),
                })
                .collect::<Result<Vec<_>, _>>()?;
            let rows = crate::bench::pixels::run(&tasks, steps, rounds, seed)?;
            print!("{}", crate::bench::pixels::table(&rows));
            if train_iterations > 0 {
                let mut train = Vec::new();
                for &(b, tables, name) in &backends {
                    crate::nn::gemm::set_backend(b)?;
                    crate::nn::gemm::set_patch_tables(tables);
                    let label = (backends.len() > 1).then_some(name);
                    train.extend(crate::bench::pixels::train_rows("oneroom", train_iterations, seed, label)?);
                }
                let mut note = String::new();
                if !no_sb3 {
                    match crate::bench::pixels::sb3_row(&sb3_python, train_iterations)? {
                        Ok(r) => train.push(r),
                        Err(why) => note = format!("\nsb3-ppo row skipped: {why}. It needs a venv with `pip install miniworld stable-baselines3`, passed as --sb3-python VENV/bin/python.\n"),
                    }
                }
                print!("{}\nGEMM backend of our rows: {}\n{note}", crate::bench::pixels::train_table("oneroom", &train), gemm.join(", "));
            }
        }
        BenchKind::Train { task, iterations, algos, precision, gemm, sb3_python, no_sb3, rounds } => {
            let precision = precision.as_deref().map(str::parse::<crate::nn::Precision>).transpose()?;
            gemm.parse::<crate::nn::gemm::Backend>().and_then(crate::nn::gemm::set_backend)?;
            let exe = std::env::current_exe()?;
            let whats: Vec<String> = std::iter::once("physics".to_string()).chain(algos).collect();
            let mut rows: Vec<crate::bench::train::TrainMeasurement> = Vec::new();
            for _ in 0..rounds.max(1) {
                for (i, what) in whats.iter().enumerate() {
                    let mut cmd = std::process::Command::new(&exe);
                    cmd.args(["bench", "train-one", &task, what, &iterations.to_string(), "--gemm", &gemm]);
                    if let Some(p) = precision {
                        cmd.args(["--precision", p.as_str()]);
                    }
                    let out = cmd.output()?;
                    if !out.status.success() {
                        return Err(format!("bench train-one {task} {what} failed: {}", String::from_utf8_lossy(&out.stderr)).into());
                    }
                    let m = serde_json::from_slice::<crate::bench::train::TrainMeasurement>(&out.stdout)?;
                    match rows.get_mut(i) {
                        Some(best) if best.steps_per_s >= m.steps_per_s => {}
                        Some(best) => *best = m,
                        None => rows.push(m),
                    }
                }
            }
            let p = precision.unwrap_or_default();
            let mut note = format!(
                "networks in {p}, GEMM: {gemm}, fastest of {} round(s), load average {}",
                rounds.max(1),
                std::fs::read_to_string("/proc/loadavg").unwrap_or_default().split_whitespace().take(3).collect::<Vec<_>>().join(" ")
            );
            if !no_sb3 {
                match crate::bench::train::sb3(&sb3_python, &task, iterations)? {
                    Ok(m) => rows.push(m),
                    Err(why) => note += &format!("\nsb3-ppo row skipped: Stable-Baselines3 is not available: {why}. Install it with `python3.10 -m venv sb3 && sb3/bin/pip install mujoco==2.2.2 stable-baselines3 imageio packaging`, then pass --sb3-python sb3/bin/python."),
                }
            }
            print!("{}", crate::bench::train::table(&task, &rows, &note));
        }
        BenchKind::Checkpoint { tasks, algo, iterations, saves, every } => {
            let tasks =
                if tasks.is_empty() { ["halfcheetah", "hopper", "walker2d", "ant", "humanoid"].map(String::from).to_vec() } else { tasks };
            let algo = algo.parse()?;
            let mut rows = Vec::new();
            for t in &tasks {
                rows.push(crate::bench::checkpoint::measure(t, algo, iterations, saves)?);
            }
            print!("{}", crate::bench::checkpoint::table(&rows, every));
        }
        BenchKind::Parallel { task, algo, iterations, runs, rounds } => {
            let rows = crate::bench::parallel::measure(&std::env::current_exe()?, &task, &algo, iterations, runs, rounds)?;
            print!("{}", crate::bench::parallel::table(&task, &algo, runs, &rows));
        }
        BenchKind::Kernels { batch, rounds, reps } => {
            let batch = batch as usize;
            let mut rows = crate::bench::kernels::run(batch, rounds, reps);
            rows.extend(crate::bench::kernels::run_patches(batch, rounds, reps));
            print!("{}", crate::bench::kernels::table(batch, &rows, crate::bench::kernels::fma_peak_gflops(3)));
            print!("{}", crate::bench::kernels::PATCHES_NOTE);
            print!("{}", crate::bench::kernels::tanh_line(crate::bench::kernels::tanh_ns(20)));
        }
        BenchKind::TrainOne { task, what, iterations, precision, gemm } => {
            gemm.parse::<crate::nn::gemm::Backend>().and_then(crate::nn::gemm::set_backend)?;
            let m = if what == "physics" {
                crate::bench::train::physics(&task, (iterations * 2048) as usize, 0)?
            } else {
                let precision = precision.as_deref().map(str::parse::<crate::nn::Precision>).transpose()?;
                crate::bench::train::training(&task, what.parse()?, iterations, 10, precision)?
            };
            println!("{}", serde_json::to_string(&m)?);
        }
    }
    Ok(())
}
