//! What each option did in a rollout (`algo::option_stats`), on hand-made rollouts with
//! hand-computed values: per-option action means, standard deviations and shares, and the
//! option durations' quantiles; and the same numbers in a real run's log.
use deoc::algo::option_stats::{action_stats_by_option, duration_quantiles, option_segment_lengths};
use deoc::algo::rollout::Rollout;
use deoc::nn::ActionDist;

fn rollout(options: &[usize], actions: &[f64]) -> Rollout {
    let n = options.len();
    Rollout {
        options: options.to_vec(),
        actions: actions.to_vec(),
        switched: vec![false; n],
        terminated: vec![false; n],
        truncated: vec![false; n],
        ..Default::default()
    }
}

#[test]
fn continuous_actions_per_option_by_hand() {
    // Option 0 acts at steps 0, 1, 3: (1, 2), (3, 4), (5, 0). Option 1 at 2, 4: (10, −2), (20, 2).
    let r = rollout(&[0, 0, 1, 0, 1], &[1.0, 2.0, 3.0, 4.0, 10.0, -2.0, 5.0, 0.0, 20.0, 2.0]);
    let s = action_stats_by_option(&r, 3, ActionDist::Gaussian { act_dim: 2 });
    assert_eq!(s.mean, [3.0, 2.0, 15.0, 0.0, 0.0, 0.0]);
    // Deviations (−2, 0, 2) and (0, 2, −2): variance 8/3; option 1: (−5, 5) and (−2, 2).
    let third = (8.0f64 / 3.0).sqrt();
    assert_eq!(s.std, [third, third, 5.0, 2.0, 0.0, 0.0]);
    assert!(s.share.is_empty());
}

#[test]
fn discrete_action_shares_per_option_by_hand() {
    let r = rollout(&[0, 0, 0, 1, 1], &[0.0, 1.0, 0.0, 2.0, 2.0]);
    let s = action_stats_by_option(&r, 2, ActionDist::Categorical { n_actions: 4 });
    assert_eq!(s.share, [2.0 / 3.0, 1.0 / 3.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    assert!(s.mean.is_empty() && s.std.is_empty());
}

#[test]
fn option_segments_end_at_terminations_episode_ends_and_the_rollout_end() {
    let mut r = rollout(&[0; 10], &[0.0; 10]);
    r.switched[2] = true;
    r.terminated[5] = true;
    r.truncated[7] = true;
    assert_eq!(option_segment_lengths(&r), [3, 3, 2, 2]);
    // Sorted 2, 2, 3, 3: numpy's linear quantiles at 10, 50, 90, 100 %.
    assert_eq!(duration_quantiles(&r), [2.0, 2.5, 3.0, 3.0]);
    // One option for the whole rollout: one segment as long as the rollout.
    assert_eq!(duration_quantiles(&rollout(&[1; 7], &[0.0; 7])), [7.0; 4]);
    assert!(duration_quantiles(&Rollout::default()).is_empty());
}

#[test]
fn a_run_logs_them_and_they_agree_with_the_logged_option_steps() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("algo_option_stats");
    let _ = std::fs::remove_dir_all(&dir);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mujoco-train"))
        .args(["hopper", "--algo", "tdeoc", "--steps", "1024", "--steps-per-iteration", "512", "--epochs", "1", "--progress", "quiet"])
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let log = stdout.lines().find_map(|l| l.strip_prefix("log: ")).unwrap();
    let run = deoc::log::read_run(std::path::Path::new(log)).unwrap();
    for m in &run.iterations {
        // Hopper: 3 actuators, K = 2.
        assert_eq!((m.action_mean_by_option.len(), m.action_std_by_option.len(), m.action_share_by_option.len()), (6, 6, 0));
        let q = &m.option_duration_quantiles;
        assert_eq!(q.len(), 4);
        assert!(q.windows(2).all(|w| w[0] <= w[1]) && q[0] >= 1.0 && q[3] <= 512.0, "{q:?}");
        for (o, &steps) in m.option_steps.iter().enumerate() {
            if steps == 0 {
                assert!(m.action_std_by_option[o * 3..o * 3 + 3].iter().all(|&s| s == 0.0));
            } else {
                assert!(m.action_std_by_option[o * 3..o * 3 + 3].iter().all(|&s| s > 0.0), "sampled actions vary");
            }
        }
    }
}
