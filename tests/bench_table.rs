//! The `bench train` table from hand-made measurements: ratios to physics, the rollout's seconds
//! inside the task, update share and GFLOP/s, each computed by hand here.
use deoc::bench::train::{table, TrainMeasurement};

fn row(what: &str, steps_per_s: f64, rollout_s: f64, env_s: f64, update_s: f64, update_flops: f64) -> TrainMeasurement {
    TrainMeasurement {
        what: what.into(),
        steps_per_s,
        rollout_s,
        update_s,
        peak_rss_mib: 14.25,
        update_flops,
        iterations: 5,
        env_s,
        cpu_s: 0.0,
    }
}

#[test]
fn table_gives_ratios_task_seconds_share_and_gflops() {
    let rows =
        [row("physics", 1000.0, 0.5, 0.5, 0.0, 0.0), row("ppo", 800.0, 1.0, 0.9, 0.25, 5e9), row("tdeoc", 640.0, 1.2, 0.95, 0.4, 8e9)];
    let t = table("hopper", &rows, "a note");
    // ppo: 800/1000 = 0.800; share 0.25/1.25 = 20 %; 5e9/0.25 = 20.0 GFLOP/s.
    assert!(t.contains("| ppo | 800 | 0.800 | 1.00 | 0.90 | 0.25 | 20% | 20.0 | 14.2 |"), "{t}");
    // tdeoc: 640/1000 = 0.640; share 0.4/1.6 = 25 %; 8e9/0.4 = 20.0 GFLOP/s.
    assert!(t.contains("| tdeoc | 640 | 0.640 | 1.20 | 0.95 | 0.40 | 25% | 20.0 | 14.2 |"), "{t}");
    assert!(t.contains("| physics | 1000 | 1.000 | 0.50 | 0.50 | 0.00 | 0% | – | 14.2 |"), "{t}");
    assert!(t.contains("| of it in the task |") && t.ends_with("a note\n"), "{t}");
}
