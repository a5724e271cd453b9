//! Whole episodes: determinism of seeded episodes (frames and rewards), a goal reached by a
//! scripted policy, and the `render` command writing valid PNGs of exactly what the agent saw.
use deoc::algo::seeding::{env_seed, stream_rng, RngStream};
use deoc::envs::make_pixel_env;
use deoc::envs::miniworld::{success_reward, MiniWorldConfig};
use deoc::envs::Task;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::process::Command;

/// Frames and rewards of `steps` random actions (resetting with `None` when an episode ends).
fn rollout(task: &str, config: MiniWorldConfig, seed: u64, steps: usize) -> (Vec<u8>, Vec<f64>) {
    let mut env = make_pixel_env(task, config).unwrap();
    let mut frames = env.reset(Some(seed)).unwrap().pixels().unwrap().to_vec();
    let mut rewards = Vec::new();
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    for _ in 0..steps {
        let o = env.step(&[rng.gen_range(0..env.spec().n_actions().unwrap()) as f64]).unwrap();
        frames.extend_from_slice(env.observation().pixels().unwrap());
        rewards.push(o.reward);
        if o.terminated || o.truncated {
            frames.extend_from_slice(env.reset(None).unwrap().pixels().unwrap());
        }
    }
    (frames, rewards)
}

#[test]
fn a_seeded_episode_repeats_frame_for_frame() {
    let dr = MiniWorldConfig { domain_rand: true, ..Default::default() };
    for (task, config) in [("sidewalk", MiniWorldConfig::default()), ("miniworld-tmaze", dr)] {
        let a = rollout(task, config.clone(), 42, 120);
        let b = rollout(task, config.clone(), 42, 120);
        assert_eq!(a.0.len(), b.0.len());
        assert!(a.0 == b.0, "{task}: frames differ between two runs of seed 42");
        assert_eq!(a.1, b.1, "{task}: rewards differ");
        let c = rollout(task, config, 43, 0);
        assert_ne!(c.0, a.0[..c.0.len()], "{task}: seeds 42 and 43 start identically");
    }
}

#[test]
fn envs_on_two_threads_at_once_render_the_same_episode() {
    let run = || std::thread::spawn(|| rollout("oneroom", MiniWorldConfig::default(), 11, 60));
    let (a, b) = (run(), run());
    let (a, b) = (a.join().unwrap(), b.join().unwrap());
    assert!(a == b, "two threads rendering the same seeded episode disagree");
    assert_eq!(a, rollout("oneroom", MiniWorldConfig::default(), 11, 60), "the main thread disagrees");
}

#[test]
fn reset_without_a_seed_continues_the_stream() {
    let mut env = make_pixel_env("oneroom", MiniWorldConfig::default()).unwrap();
    let first = env.reset(Some(5)).unwrap().pixels().unwrap().to_vec();
    let s1 = env.state();
    let second = env.reset(None).unwrap().pixels().unwrap().to_vec();
    assert_ne!((s1.agent_pos, s1.goal_pos), (env.state().agent_pos, env.state().goal_pos));
    assert_ne!(first, second);
    assert_eq!(env.reset(Some(5)).unwrap().pixels().unwrap(), &first[..], "reseeding repeats the first episode");
}

#[test]
fn a_scripted_agent_reaches_the_box_in_oneroom() {
    let mut env = make_pixel_env("oneroom", MiniWorldConfig::default()).unwrap();
    let mut successes = 0;
    for seed in 0..3 {
        env.reset(Some(seed)).unwrap();
        loop {
            let s = env.state();
            let (dx, dz) = (s.goal_pos[0] - s.agent_pos[0], s.goal_pos[1] - s.agent_pos[1]);
            // Forward is (cos dir, −sin dir), so the goal's bearing is atan2(−dz, dx).
            let err =
                ((-dz).atan2(dx) - s.agent_dir + 3.0 * std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI;
            let action = if err.abs() < 7.6f64.to_radians() {
                2
            } else if err > 0.0 {
                0
            } else {
                1
            };
            let o = env.step(&[action as f64]).unwrap();
            if o.terminated || o.truncated {
                let t = env.state().step_count;
                assert!(o.terminated && !o.truncated, "seed {seed}: no success in {t} steps");
                assert_eq!(o.reward, success_reward(t, 180));
                let s = env.state();
                let d = (s.goal_pos[0] - s.agent_pos[0]).hypot(s.goal_pos[1] - s.agent_pos[1]);
                assert!((0.965685..1.152685).contains(&d), "success at distance {d}");
                successes += 1;
                break;
            }
        }
    }
    assert_eq!(successes, 3);
}

fn read_png(path: &std::path::Path) -> (u32, u32, Vec<u8>) {
    let mut reader = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap())).read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.color_type, info.bit_depth), (png::ColorType::Rgb, png::BitDepth::Eight));
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

#[test]
fn render_command_writes_what_the_agent_sees() {
    let dir = std::env::temp_dir().join(format!("deoc-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (frame, big, top) = (dir.join("frame.png"), dir.join("big.png"), dir.join("top.png"));
    let exe = env!("CARGO_BIN_EXE_mujoco-train");
    let out = Command::new(exe)
        .args(["render", "sidewalk", "--seed", "3", "--steps", "12", "--scale", "1", "--out"])
        .arg(&frame)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (w, h, pixels) = read_png(&frame);
    assert_eq!((w, h), (80, 60));
    // The same root seed in-process: reset seed env_seed(3), actions from the seed's action stream.
    let mut env = make_pixel_env("sidewalk", MiniWorldConfig::default()).unwrap();
    env.reset(Some(env_seed(3))).unwrap();
    let mut rng = stream_rng(3, RngStream::Actions);
    for _ in 0..12 {
        let o = env.step(&[rng.gen_range(0..4usize) as f64]).unwrap();
        if o.terminated || o.truncated {
            break;
        }
    }
    assert!(pixels == env.observation().pixels().unwrap(), "the PNG is not the observation");
    let out = Command::new(exe)
        .args(["render", "oneroom", "--actions", "left,forward,2,back", "--top"])
        .arg(&top)
        .arg("--out")
        .arg(&big)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("steps 4"), "{}", String::from_utf8_lossy(&out.stdout));
    assert_eq!(read_png(&big).0, 320);
    let (tw, th, tpix) = read_png(&top);
    assert_eq!((tw, th), (320, 240));
    // The agent's red triangle and the red box are in the top view.
    assert!(tpix.chunks(3).filter(|p| p[0] > 200 && p[1] < 40 && p[2] < 40).count() > 20);
    let bad = Command::new(exe).args(["render", "oneroom", "--actions", "jump", "--out"]).arg(&big).output().unwrap();
    assert!(!bad.status.success());
    assert!(
        String::from_utf8_lossy(&bad.stderr).contains("action \"jump\" is not one of left (0), right (1), forward (2), back (3)"),
        "{}",
        String::from_utf8_lossy(&bad.stderr)
    );
    let bad = Command::new(exe).args(["render", "tmaze", "--out"]).arg(&big).output().unwrap();
    assert!(String::from_utf8_lossy(&bad.stderr).contains("unknown pixel task \"tmaze\""), "{}", String::from_utf8_lossy(&bad.stderr));
    std::fs::remove_dir_all(&dir).unwrap();
}
