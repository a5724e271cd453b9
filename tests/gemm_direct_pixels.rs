//! The `direct` GEMM backend (the default) learns on pixels exactly what matrixmultiply does:
//! a tiny OneRoom run of PPO and of TDEOC (K = 2) trained with each backend ends with the same
//! parameters and Adam state bit for bit, the same per-iteration metrics and the same episodes.
//! With `direct`, the CNN's products take its paths (the convolutions' forwards from Wᵀ copies,
//! the dense layer's forward as (W·xᵀ)ᵀ for minibatches of 64 and 32 frames, the weight and
//! input gradients with depths up to 200·266 across matrixmultiply's blocks of 256); with
//! `matrixmultiply`, none of them. The last minibatch of each epoch (8 frames) and the
//! rollout's single frames keep the other paths, so both are covered. Alone in its test binary,
//! because the backend is process-wide.
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use deoc::algo::config::{Algo, TrainConfig};
use deoc::algo::learner::ModelState;
use deoc::checkpoint;
use deoc::envs::EnvOptions;
use deoc::log::{read_run, IterationMetrics, RunRecord};
use deoc::nn::gemm::{self, Backend};
use deoc::train::{run_request, RunRequest};

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("gemm_direct_pixels_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn without_timing(m: &[IterationMetrics]) -> Vec<IterationMetrics> {
    m.iter().map(|m| IterationMetrics { wall_time_s: 0.0, env_steps_per_s: 0.0, update_s: 0.0, rollout_s: 0.0, ..m.clone() }).collect()
}

/// Two iterations of 200 steps, 2 epochs, with `backend`: the log and the final model.
fn train(algo: Algo, backend: Backend) -> (RunRecord, ModelState) {
    gemm::set_backend(backend).unwrap();
    let mut cfg = TrainConfig::for_task("oneroom", algo).unwrap();
    cfg.seed = 5;
    cfg.steps_per_iteration = 200;
    cfg.total_steps = 400;
    cfg.epochs = 2;
    cfg.reuse_min_samples_few_options = 40;
    let dir = tmp(&format!("{algo}_{}", backend.as_str()));
    let out = run_request(&RunRequest::new(cfg, EnvOptions::default(), &dir), &AtomicBool::new(false)).unwrap();
    let model = checkpoint::load_latest(&dir, &out.run_stem).unwrap().checkpoint.learner.model;
    (read_run(&out.log).unwrap(), model)
}

#[test]
fn direct_backend_learns_the_bits_of_matrixmultiply_on_pixels() {
    for algo in [Algo::Ppo, Algo::Tdeoc] {
        let (direct_log, direct) = train(algo, Backend::Direct);
        let (mm_log, mm) = train(algo, Backend::Matrixmultiply);
        let (ModelState::F32 { params: d, adam: da }, ModelState::F32 { params: m, adam: ma }) = (&direct, &mm) else {
            panic!("{algo}: pixel runs train in f32");
        };
        let differ = d.iter().zip(m).filter(|(a, b)| a.to_bits() != b.to_bits()).count();
        assert_eq!(differ, 0, "{algo}: {differ} of {} parameters differ between direct and matrixmultiply", d.len());
        assert_eq!(da, ma, "{algo}: Adam states differ");
        assert_eq!(without_timing(&direct_log.iterations), without_timing(&mm_log.iterations), "{algo}: metrics differ");
        assert_eq!(direct_log.episodes, mm_log.episodes, "{algo}: episodes differ");
        assert_eq!(direct_log.iterations.len(), 2);
    }
    gemm::set_backend(Backend::Direct).unwrap();
}
