//! `video` on a pixel task (OneRoom): a tiny real training run's checkpoint is filmed; the
//! frames show exactly the observations the policy got (the agent's view panel, enlarged),
//! beside the view from above with the path in option colours; the deterministic episodes are
//! the logged evaluation ones; the colour bar and the borders follow the recorded options; the
//! filmstrip's panels are those states; a checkpoint of the other kind of task is refused with
//! the fix.
mod video_common;
use deoc::algo::config::{Algo, TrainConfig};
use deoc::algo::learner::Learner;
use deoc::algo::seeding::eval_seed;
use deoc::checkpoint::{find_run_stem, load_latest};
use deoc::envs::make_pixel_env;
use deoc::envs::miniworld::{MiniWorldConfig, TopRegion};
use deoc::envs::{make, EnvOptions, ObsRef, Task};
use deoc::log::RunRecord;
use deoc::nn::ActOutputs;
use deoc::train::EvalSettings;
use deoc::video::canvas::{option_rgb, Canvas, INK};
use deoc::video::film::PIXEL_STEP_S;
use deoc::video::filmstrip::{CAPTION_HEIGHT, GAP, TITLE_HEIGHT};
use deoc::video::overlay::BAND_HEIGHT;
use deoc::video::trace::{EpisodeTrace, PixelScene, Scene};
use deoc::video::view::{default_size, top_region, MujocoView, PixelView, StateView, MAX_TOP_SPAN, TOP_LABEL};
use deoc::video::{make_video, VideoError, VideoRequest};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use video_common::{check_frames, last_evaluation, read_gif, read_png, tmp, train};

/// The test videos' picture: the 80 × 60 view enlarged twice beside a 160 × 120 view from above.
const W: usize = 320;
const H: usize = 120;
const SCALE: usize = 2;

/// OneRoom, TDEOC K = 2, seed 11, 2 iterations of 200 steps, 2 evaluation episodes after the
/// last; trained once per test binary.
fn trained() -> &'static (PathBuf, RunRecord) {
    static RUN: OnceLock<(PathBuf, RunRecord)> = OnceLock::new();
    RUN.get_or_init(|| {
        let mut c = TrainConfig::for_task("oneroom", Algo::Tdeoc).unwrap();
        c.seed = 11;
        c.steps_per_iteration = 200;
        c.total_steps = 2 * 200;
        c.epochs = 1;
        c.reuse_min_samples_few_options = 40;
        let dir = tmp("pixels_run");
        (dir.clone(), train(c, &dir, EvalSettings { every: 2, episodes: 2 }).1)
    })
}

fn request(dir: &Path, out: &str) -> VideoRequest {
    let mut r = VideoRequest::new("oneroom", &trained().0, &dir.join(out));
    r.size = (W, H);
    r.episodes = 2;
    r
}

fn pixels(e: &EpisodeTrace) -> &PixelScene {
    e.scene.pixels().expect("a pixel task records observations")
}

/// The episodes an independent loop over the checkpoint's network takes (greedy option, β >
/// 0.5, most likely action): the observation it evaluated at each state and the options.
fn independent_episodes() -> Vec<(Vec<Vec<u8>>, Vec<usize>)> {
    let dir = &trained().0;
    let c = load_latest(dir, &find_run_stem(dir).unwrap()).unwrap().checkpoint;
    let cfg = c.spec.config.clone();
    let mut learner = Learner::from_state(cfg.clone(), make("oneroom", &c.spec.env_options).unwrap(), &c.learner).unwrap();
    let net = learner.net_mut();
    let mut env = make("oneroom", &c.spec.env_options).unwrap();
    env.restore_state(&c.learner.collector.env).unwrap();
    let mut out = ActOutputs::with_dist(2, net.action_dist());
    let mut seen = |env: &dyn Task, out: &mut ActOutputs| {
        let ObsRef::Pixels(frame) = env.observation() else { panic!("pixels") };
        net.act_outputs_pixels(frame, out).unwrap();
        frame.to_vec()
    };
    let greedy = |p: &[f64]| if p[1] > p[0] { 1 } else { 0 };
    let mut all = Vec::new();
    for episode in 0..2 {
        env.reset((episode == 0).then_some(eval_seed(cfg.seed, c.header.iteration))).unwrap();
        let mut frames = vec![seen(&env, &mut out)];
        let mut o = greedy(&out.pi_omega);
        let mut options = Vec::new();
        loop {
            options.push(o);
            let mut a = [0.0];
            out.mode_action(o, &mut a);
            let s = env.step(&a).unwrap();
            frames.push(seen(&env, &mut out));
            if s.terminated || s.truncated {
                break;
            }
            if out.beta[o] > 0.5 {
                o = greedy(&out.pi_omega);
            }
        }
        all.push((frames, options));
    }
    all
}

/// The observation enlarged `scale` times, as the agent's panel must show it.
fn scaled_by(obs: &[u8], scale: usize) -> Vec<u8> {
    let mut c = Canvas::new(80 * scale, 60 * scale, [0, 0, 0]);
    for y in 0..60 * scale {
        for x in 0..80 * scale {
            let i = 3 * ((y / scale) * 80 + x / scale);
            c.fill(x, y, 1, 1, [obs[i], obs[i + 1], obs[i + 2]]);
        }
    }
    c.rgb
}

/// The observation enlarged `SCALE` times.
fn scaled(obs: &[u8]) -> Vec<u8> {
    scaled_by(obs, SCALE)
}

/// The agent's panel (`80·scale` × `60·scale` at `origin` of a picture `width` wide) cut out of
/// an RGB(A) buffer.
fn panel_by(buf: &[u8], width: usize, channels: usize, origin: [usize; 2], scale: usize) -> Vec<u8> {
    let mut out = Vec::new();
    for y in 0..60 * scale {
        for x in 0..80 * scale {
            let i = channels * ((origin[1] + y) * width + origin[0] + x);
            out.extend_from_slice(&buf[i..i + 3]);
        }
    }
    out
}

/// The agent's panel of a picture of the test videos (enlarged `SCALE` times).
fn agent_panel(buf: &[u8], width: usize, channels: usize, origin: [usize; 2]) -> Vec<u8> {
    panel_by(buf, width, channels, origin, SCALE)
}

fn mean_abs_diff(a: &[u8], b: &[u8]) -> f64 {
    a.iter().zip(b).map(|(x, y)| f64::from(x.abs_diff(*y))).sum::<f64>() / a.len() as f64
}

#[test]
fn deterministic_video_is_the_logged_evaluation_and_shows_what_the_network_saw() {
    let dir = tmp("pixels_deterministic");
    let mut r = request(&dir, "run.gif");
    r.every = Some(9);
    let s = make_video(&r).unwrap();
    // The filmed episodes are the evaluation episodes logged after the checkpoint's iteration.
    let logged = last_evaluation(&trained().1);
    assert_eq!(logged.len(), 2);
    for (e, l) in s.episodes.iter().zip(&logged) {
        assert_eq!(e.len() as u64, l.length);
        assert!((e.total_return() - l.r#return).abs() < 1e-12, "return {} vs logged {}", e.total_return(), l.r#return);
        assert_eq!(e.option_steps(2), l.option_steps);
    }
    // The observations recorded are the ones an independent loop over the network evaluates,
    // and it takes the same options.
    let independent = independent_episodes();
    for (e, (frames, options)) in s.episodes.iter().zip(&independent) {
        let p = pixels(e);
        assert_eq!((p.size, p.obs.len(), p.states.len()), ((80, 60), e.len() + 1, e.len() + 1));
        assert!(p.obs == *frames, "the trace's observations are the policy's");
        assert_eq!(&e.options, options);
    }
    // A pixel task plays PIXEL_STEP_S = 0.1 s per step: 9 steps = 90 cs per frame; the last
    // frame is held for 1 s rounded to whole frames: one frame.
    assert_eq!((s.every, s.dt, s.simulated_time, s.frame_size), (9, PIXEL_STEP_S, false, (W, H + BAND_HEIGHT)));
    check_frames(&dir.join("run.gif"), &s.episodes, (W, H), 9, 90, 90);
    // The agent's panel of frame k is state t's observation enlarged: close to it (the GIF's
    // palette has 256 colours) and closer than to any other filmed state's observation.
    let (scale, origin) = PixelView::agent_panel(W, H, 80, 60);
    assert_eq!((scale, origin), (SCALE, [0, 0]));
    let gif = read_gif(&dir.join("run.gif"));
    let mut k = 0;
    for e in &s.episodes {
        let p = pixels(e);
        let states = deoc::video::film::frame_states(e.len(), 9);
        for &t in &states {
            let panel = agent_panel(&gif[k].rgba, W, 4, origin);
            let own = mean_abs_diff(&panel, &scaled(&p.obs[t]));
            assert!(own < 4.0, "frame {k} (state {t}): mean difference {own} to its observation");
            for &u in states.iter().filter(|&&u| p.obs[u] != p.obs[t]) {
                assert!(own < mean_abs_diff(&panel, &scaled(&p.obs[u])), "frame {k} shows state {t}, not {u}");
            }
            k += 1;
        }
    }
    assert_eq!(k, gif.len());
}

#[test]
fn stochastic_video_marks_the_switches_and_its_bar_follows_the_options() {
    let dir = tmp("pixels_stochastic");
    let mut r = request(&dir, "run.gif");
    r.stochastic = true;
    r.max_steps = Some(60);
    let s = make_video(&r).unwrap();
    let switches: usize = s.episodes.iter().map(|e| e.switch_states().len()).sum();
    assert!(switches >= 2, "the sampled policy switches ({switches}) often enough to test the marks");
    assert!(s.episodes.iter().all(|e| e.len() <= 60));
    // Every step: 10 cs per frame, the last held 1 s.
    assert_eq!(s.every, 1);
    check_frames(&dir.join("run.gif"), &s.episodes, (W, H), 1, 10, 100);
}

#[test]
fn pixel_view_draws_the_observation_and_the_path_in_option_colours() {
    // A hand-made episode: four steps forward with option 0, then four with option 1.
    let mut env = make_pixel_env("oneroom", MiniWorldConfig::default()).unwrap();
    env.reset(Some(5)).unwrap();
    let mut scene = Scene::starting_at(env.snapshot().unwrap());
    for _ in 0..8 {
        env.step(&[2.0]).unwrap();
        scene.push(env.snapshot().unwrap()).unwrap();
    }
    let states = &scene.pixels().unwrap().states;
    let (start, end) = (states[0].agent.pos, states[8].agent.pos);
    assert!((end[0] - start[0]).hypot(end[1] - start[1]) > 1.1, "the agent walked {start:?} -> {end:?}");
    let e = EpisodeTrace {
        reset_seed: Some(5),
        scene,
        options: vec![0, 0, 0, 0, 1, 1, 1, 1],
        terminated: vec![false; 9],
        rewards: vec![0.0; 8],
        cut: false,
    };
    // The default picture: the view enlarged 4 times beside a 320 × 240 view from above.
    let (w, h) = default_size("oneroom");
    assert_eq!((w, h), (640, 240));
    assert_eq!(PixelView::agent_panel(w, h, 80, 60), (4, [0, 0]));
    let mut view = PixelView::new("oneroom", &EnvOptions::default(), w, h).unwrap();
    assert_eq!(view.size(), (w, h));
    let mut rgb = vec![0; w * h * 3];
    for t in [0, 8] {
        view.render(&e, t, &mut rgb).unwrap();
        // The left half: the observation enlarged exactly.
        assert!(panel_by(&rgb, w, 3, [0, 0], 4) == scaled_by(&pixels(&e).obs[t], 4), "state {t}: agent panel");
        assert!(view.note().contains("goal") && view.note().contains(" m away"), "{}", view.note());
    }
    // The right half at state 8: the path in option 0's colour up to s_4, option 1's after.
    let count = |rgb: &[u8], o: usize| (0..w * h).filter(|&i| i % w >= w / 2 && rgb[3 * i..3 * i + 3] == option_rgb(o)).count();
    let (zero, one) = (count(&rgb, 0), count(&rgb, 1));
    // 4 steps of 0.15 m at 20 pixels/m, 3 pixels wide: ≈ 36 pixels each, less where they overlap.
    assert!(zero >= 20 && one >= 12, "path pixels: option 0 {zero}, option 1 {one}");
    // … and none at s_0, where no step has been taken; the heading tick (ink) points from the
    // agent along its forward direction: its far end is ink.
    view.render(&e, 0, &mut rgb).unwrap();
    assert_eq!((count(&rgb, 0), count(&rgb, 1)), (0, 0));
    let s0 = &pixels(&e).states[0];
    let (pos, f) = (s0.agent.pos, s0.agent.forward());
    let (x0, x1, z0, z1) = env.world().bounds();
    let region = TopRegion { x: [x0 - 1.0, x1 + 1.0], z: [z0 - 1.0, z1 + 1.0] }.fit(w / 2, h);
    let tip = region.pixel([pos[0] + 0.7 * f[0], pos[1] + 0.7 * f[1]], w / 2, h);
    let (tx, ty) = (w / 2 + tip[0].round() as usize, tip[1].round() as usize);
    assert_eq!(&rgb[3 * (ty * w + tx)..][..3], &INK, "heading tick at ({tx}, {ty})");
    // A MuJoCo view refuses a pixel episode (no panic).
    let shot = make("hopper", &EnvOptions::default()).unwrap().shot().unwrap();
    let e2 = MujocoView::new(shot, w, h).render(&e, 0, &mut rgb).unwrap_err();
    assert!(matches!(e2, VideoError::SceneKind { view: "MuJoCo", scene: "pixel" }), "{e2:?}");
    assert!(!TOP_LABEL.is_empty());
}

#[test]
fn every_pixel_task_is_seen_with_the_agent_where_it_stands() {
    let (w, h) = default_size("sidewalk");
    for task in ["oneroom", "miniworld-tmaze", "sidewalk"] {
        let mut env = make_pixel_env(task, MiniWorldConfig::default()).unwrap();
        env.reset(Some(2)).unwrap();
        let e = EpisodeTrace {
            reset_seed: Some(2),
            scene: Scene::starting_at(env.snapshot().unwrap()),
            options: vec![0],
            terminated: vec![false, false],
            rewards: vec![0.0],
            cut: false,
        };
        let mut view = PixelView::new(task, &EnvOptions::default(), w, h).unwrap();
        let mut rgb = vec![0; w * h * 3];
        view.render(&e, 0, &mut rgb).unwrap();
        assert!(panel_by(&rgb, w, 3, [0, 0], 4) == scaled_by(env.observation().pixels().unwrap(), 4), "{task}: agent panel");
        // The region shown: the world ± 1 m, or (Sidewalk's street) a MAX_TOP_SPAN window
        // around the agent; the agent's red marker is at its position in it.
        let (x0, x1, z0, z1) = env.world().bounds();
        let pos = env.agent().pos;
        let region = top_region((x0, x1, z0, z1), pos).fit(w / 2, h);
        let whole = x1 - x0 + 2.0 <= MAX_TOP_SPAN && z1 - z0 + 2.0 <= MAX_TOP_SPAN;
        assert_eq!(whole, task != "sidewalk", "{task}: only Sidewalk's street is larger than the window");
        if whole {
            assert!(
                region.x[0] <= x0 - 1.0 && region.x[1] >= x1 + 1.0 && region.z[0] <= z0 - 1.0 && region.z[1] >= z1 + 1.0,
                "{task}: the whole world {region:?}"
            );
        }
        assert!(
            region.x[1] - region.x[0] <= MAX_TOP_SPAN * 4.0 / 3.0 + 1e-9 && region.z[1] - region.z[0] <= MAX_TOP_SPAN + 1e-9,
            "{task}: {region:?}"
        );
        let [px, py] = region.pixel(pos, w / 2, h);
        let red = (0..w * h)
            .filter(|&i| {
                let (x, y) = ((i % w) as f64 - (w / 2) as f64, (i / w) as f64);
                let [r, g, b] = [rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]];
                (x - px).abs() <= 8.0 && (y - py).abs() <= 8.0 && r > 150 && g < 80 && b < 80
            })
            .count();
        assert!(red >= 5, "{task}: {red} red marker pixels around ({px:.0}, {py:.0})");
    }
}

#[test]
fn filmstrip_panels_are_the_recorded_observations() {
    let dir = tmp("pixels_filmstrip");
    let mut r = request(&dir, "run.gif");
    r.stochastic = true;
    r.episodes = 1;
    r.max_steps = Some(60);
    r.every = Some(30);
    r.filmstrip = Some(dir.join("strip.png"));
    r.filmstrip_frames = 4;
    r.filmstrip_columns = 2;
    let s = make_video(&r).unwrap();
    let e = &s.episodes[0];
    let (path, states) = s.filmstrip.clone().unwrap();
    assert_eq!(states.len(), 4);
    assert!(e.switch_states().iter().take(4).all(|t| states.contains(t)), "{states:?} misses a switch of {:?}", e.switch_states());
    let (w, h, rgb) = read_png(&path);
    assert_eq!((w, h), (GAP + 2 * (W + GAP), TITLE_HEIGHT + 2 * (H + CAPTION_HEIGHT + GAP)));
    for (i, &t) in states.iter().enumerate() {
        let (x, y) = (GAP + (i % 2) * (W + GAP), TITLE_HEIGHT + (i / 2) * (H + CAPTION_HEIGHT + GAP));
        // The panel's agent view is the observation at that state, exactly (PNG is lossless),
        // away from the switch frame's border.
        let panel = agent_panel(&rgb, w, 3, [x, y]);
        let expected = scaled(&pixels(e).obs[t]);
        let inner = |v: &[u8]| -> Vec<u8> {
            (0..v.len() / 3)
                .filter(|&j| (10..60 * SCALE - 10).contains(&(j / (80 * SCALE))) && (10..80 * SCALE - 10).contains(&(j % (80 * SCALE))))
                .flat_map(|j| v[3 * j..3 * j + 3].to_vec())
                .collect()
        };
        assert!(inner(&panel) == inner(&expected), "panel {i} (state {t}) shows its observation");
        assert_eq!(
            &rgb[3 * ((y + H + 30) * w + x + 9)..][..3],
            &option_rgb(e.option_at(t)),
            "panel {i}: chip of option {}",
            e.option_at(t)
        );
    }
}

#[test]
fn a_checkpoint_of_the_other_kind_names_the_problem_and_the_fix() {
    let dir = tmp("pixels_errors");
    let mut r = request(&dir, "a.gif");
    r.task = "hopper".into();
    let e = make_video(&r).unwrap_err();
    assert!(matches!(&e, VideoError::KindMismatch { found, task_kind: "MuJoCo", found_kind: "pixel", .. } if found == "oneroom"), "{e:?}");
    let m = e.to_string();
    assert!(
        m.contains("a oneroom run, a pixel task, but hopper is a MuJoCo task")
            && m.contains("mujoco-train video oneroom --checkpoint")
            && m.contains("mujoco-train hopper --out"),
        "{m}"
    );
    // Another pixel task: the task mismatch, with the command that films it.
    r.task = "sidewalk".into();
    let e = make_video(&r).unwrap_err();
    assert!(matches!(&e, VideoError::TaskMismatch { found, .. } if found == "oneroom"), "{e:?}");
    assert!(e.to_string().contains("mujoco-train video oneroom"), "{e}");
    assert!(!dir.join("a.gif").exists());
}

#[test]
fn cli_films_a_pixel_checkpoint_and_says_its_pace() {
    let dir = tmp("pixels_cli");
    let out = dir.join("room.gif");
    let o = Command::new(env!("CARGO_BIN_EXE_mujoco-train"))
        .args([
            "video",
            "oneroom",
            "--checkpoint",
            trained().0.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--size",
            "320x120",
            "--max-steps",
            "10",
            "--filmstrip-frames",
            "2",
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}{}", String::from_utf8_lossy(&o.stderr));
    // 10 steps, every step: states 0 … 10.
    assert!(stdout.contains("11 frames of 320x160, every 1 steps, 10.00 frames/s = 10.0 steps/s"), "{stdout}");
    assert_eq!(read_gif(&out).len(), 11);
    let (w, _, _) = read_png(&dir.join("room.filmstrip.png"));
    assert_eq!(w, GAP + 2 * (320 + GAP));
}
