//! `video` on a real checkpoint: the episodes it films are the logged evaluation episodes and
//! the ones an independent implementation of the policy produces; the GIF's colour bar, borders
//! and timeline show the options that acted; the filmstrip shows the states it says; same
//! checkpoint, same bytes.
mod video_common;
use deoc::algo::learner::Learner;
use deoc::algo::seeding::{eval_seed, stream_rng, RngStream};
use deoc::checkpoint::{find_run_stem, load_latest};
use deoc::envs::make;
use deoc::nn::ActOutputs;
use deoc::video::canvas::{option_rgb, HIGHLIGHT};
use deoc::video::filmstrip::{CAPTION_HEIGHT, GAP, TITLE_HEIGHT};
use deoc::video::trace::Mark;
use deoc::video::{make_video, FilmstripPick, VideoRequest};
use rand::Rng;
use std::path::Path;
use video_common::{check_frames, last_evaluation, read_gif, read_png, tmp, trained};

const W: usize = 160;
const H: usize = 120;

fn request(dir: &Path, out: &str) -> VideoRequest {
    let run_dir = trained("policy").0.checkpoint.parent().unwrap().to_path_buf();
    let mut r = VideoRequest::new("hopper", &run_dir, &dir.join(out));
    r.size = (W, H);
    r.every = Some(1);
    r.episodes = 2;
    r
}

/// The options an independent implementation of the policy takes: a hand-written loop over the
/// network's outputs (greedy / β > 0.5 / mean, or the training's draws from the seed's streams).
fn independent_options(stochastic: bool) -> Vec<Vec<usize>> {
    let dir = trained("policy").0.checkpoint.parent().unwrap().to_path_buf();
    let c = load_latest(&dir, &find_run_stem(&dir).unwrap()).unwrap().checkpoint;
    let cfg = c.spec.config.clone();
    let mut learner = Learner::from_state(cfg.clone(), make("hopper", &c.spec.env_options).unwrap(), &c.learner).unwrap();
    let norm = learner.normalizer().clone();
    let net = learner.net_mut();
    let mut env = make("hopper", &c.spec.env_options).unwrap();
    env.restore_state(&c.learner.collector.env).unwrap();
    let mut actions = stream_rng(cfg.seed, RngStream::Actions);
    let mut options = stream_rng(cfg.seed, RngStream::Options);
    let draw = |p: &[f64], rng: &mut rand_chacha::ChaCha8Rng| {
        let u: f64 = rng.gen();
        let mut acc = 0.0;
        p.iter()
            .position(|&q| {
                acc += q;
                u < acc
            })
            .unwrap_or(p.len() - 1)
    };
    let mut out = ActOutputs::new(2, 3);
    let mut buf = vec![0.0; 11];
    let mut all = Vec::new();
    for episode in 0..2 {
        env.reset((episode == 0).then_some(eval_seed(cfg.seed, c.header.iteration))).unwrap();
        norm.normalize_into(env.observation().vector().unwrap(), &mut buf).unwrap();
        net.act_outputs(&buf, &mut out).unwrap();
        let greedy = |p: &[f64]| if p[1] > p[0] { 1 } else { 0 };
        let mut o = if stochastic { draw(&out.pi_omega, &mut options) } else { greedy(&out.pi_omega) };
        let mut seq = Vec::new();
        loop {
            seq.push(o);
            let mut a = out.mean_of(o).to_vec();
            if stochastic {
                out.sample_action(o, &mut actions, &mut a);
            }
            let s = env.step(&a).unwrap();
            if s.terminated || s.truncated {
                break;
            }
            norm.normalize_into(env.observation().vector().unwrap(), &mut buf).unwrap();
            net.act_outputs(&buf, &mut out).unwrap();
            let ends = if stochastic { options.gen::<f64>() < out.beta[o] } else { out.beta[o] > 0.5 };
            if ends {
                o = if stochastic { draw(&out.pi_omega, &mut options) } else { greedy(&out.pi_omega) };
            }
        }
        all.push(seq);
    }
    all
}

#[test]
fn deterministic_video_is_the_logged_evaluation_and_shows_the_options_that_acted() {
    let (_, record) = trained("policy");
    let dir = tmp("policy_deterministic");
    let mut r = request(&dir, "run.gif");
    r.every = Some(7);
    let s = make_video(&r).unwrap();
    // The filmed episodes are the evaluation episodes logged after the checkpoint's iteration.
    let logged = last_evaluation(record);
    assert_eq!(logged.len(), 2);
    for (e, l) in s.episodes.iter().zip(&logged) {
        assert_eq!(e.len() as u64, l.length);
        assert!((e.total_return() - l.r#return).abs() < 1e-9, "return {} vs logged {}", e.total_return(), l.r#return);
        assert_eq!(e.option_steps(2), l.option_steps);
    }
    // … and an independent loop over the same network takes the same options.
    let options: Vec<Vec<usize>> = s.episodes.iter().map(|e| e.options.clone()).collect();
    assert_eq!(options, independent_options(false));
    // Hopper dt = 0.008 s: 7 steps = 5.6 cs, rounded to 6 cs per frame; the last frame is held
    // 1 s (17 frames of 6 cs).
    assert_eq!((s.every, s.fps), (7, 100.0 / 6.0));
    check_frames(&dir.join("run.gif"), &s.episodes, (W, H), 7, 6, 6 * 17);
}

#[test]
fn stochastic_video_samples_from_the_seed_streams_and_its_bar_follows_the_options() {
    let dir = tmp("policy_stochastic");
    let mut r = request(&dir, "run.gif");
    r.stochastic = true;
    let s = make_video(&r).unwrap();
    // Hopper: a frame per step is 0.8 cs, played at the 2 cs minimum; the last frame is held
    // 1 s (50 frames of 2 cs).
    assert_eq!((s.every, s.fps), (1, 50.0));
    let options: Vec<Vec<usize>> = s.episodes.iter().map(|e| e.options.clone()).collect();
    assert_eq!(options, independent_options(true), "actions from stream_rng(seed, Actions), options from stream_rng(seed, Options)");
    let switches: usize = s.episodes.iter().map(|e| e.switch_states().len()).sum();
    let repicks: usize = s.episodes.iter().map(|e| e.termination_states().len()).sum::<usize>() - switches;
    assert!(
        switches >= 3 && repicks >= 3,
        "the sampled policy switches ({switches}) and re-picks ({repicks}) often enough to test the marks"
    );
    check_frames(&dir.join("run.gif"), &s.episodes, (W, H), 1, 2, 100);
}

#[test]
fn filmstrip_shows_the_switches_with_their_options() {
    let dir = tmp("policy_filmstrip");
    let mut r = request(&dir, "run.gif");
    r.stochastic = true;
    r.filmstrip = Some(dir.join("strip.png"));
    r.filmstrip_frames = 5;
    r.filmstrip_columns = 3;
    r.episodes = 1;
    r.every = Some(100);
    let s = make_video(&r).unwrap();
    let e = &s.episodes[0];
    let (path, states) = s.filmstrip.clone().unwrap();
    // The switches first, filled up with evenly spaced states.
    assert!(!e.switch_states().is_empty() && e.switch_states().len() < 5, "{:?}", e.switch_states());
    assert_eq!(states.len(), 5);
    assert!(e.switch_states().iter().all(|t| states.contains(t)), "{states:?} misses a switch of {:?}", e.switch_states());
    assert!(states.windows(2).all(|p| p[0] < p[1]));
    let (w, h, rgb) = read_png(&path);
    assert_eq!((w, h), (GAP + 3 * (W + GAP), TITLE_HEIGHT + 2 * (H + CAPTION_HEIGHT + GAP)));
    let px = |x: usize, y: usize| [rgb[3 * (y * w + x)], rgb[3 * (y * w + x) + 1], rgb[3 * (y * w + x) + 2]];
    for (i, &t) in states.iter().enumerate() {
        let (x, y) = (GAP + (i % 3) * (W + GAP), TITLE_HEIGHT + (i / 3) * (H + CAPTION_HEIGHT + GAP));
        let framed = (px(x + 1, y + 1) == HIGHLIGHT, px(x + 4, y + 4) == HIGHLIGHT);
        let expected = match e.mark_at(t) {
            Mark::Switched => (true, true),
            Mark::Terminated => (true, false),
            Mark::None => (false, false),
        };
        assert_eq!(framed, expected, "panel {i} (state {t}, {:?})", e.mark_at(t));
        // The caption's chip: the option active at the state (picked there at a switch).
        assert_eq!(px(x + 9, y + H + 30), option_rgb(e.option_at(t)), "panel {i}: chip of option {}", e.option_at(t));
    }
    // Evenly spaced states, and explicit ones.
    r.filmstrip_pick = FilmstripPick::Even;
    let even = make_video(&r).unwrap().filmstrip.unwrap().1;
    let l = e.len();
    assert_eq!(even, (0..5).map(|i| (i * l + 2) / 4).collect::<Vec<_>>());
    r.filmstrip_pick = FilmstripPick::Steps(vec![3, 0, 1]);
    assert_eq!(make_video(&r).unwrap().filmstrip.unwrap().1, [0, 1, 3]);
}

#[test]
fn same_checkpoint_same_bytes() {
    let dir = tmp("policy_bytes");
    for stochastic in [false, true] {
        let mut a = request(&dir, "a.gif");
        a.stochastic = stochastic;
        a.max_steps = Some(40);
        a.every = Some(2);
        a.filmstrip = Some(dir.join("a.png"));
        let mut b = a.clone();
        b.out = dir.join("b.gif");
        b.filmstrip = Some(dir.join("b.png"));
        make_video(&a).unwrap();
        make_video(&b).unwrap();
        let read = |p: &str| std::fs::read(dir.join(p)).unwrap();
        assert_eq!(read("a.gif"), read("b.gif"), "stochastic {stochastic}: GIF bytes differ");
        assert_eq!(read("a.png"), read("b.png"), "stochastic {stochastic}: filmstrip bytes differ");
    }
}

#[test]
fn max_steps_cuts_episodes_and_the_default_stride_plays_in_real_time() {
    let dir = tmp("policy_cut");
    let mut r = request(&dir, "cut.gif");
    r.max_steps = Some(7);
    r.every = None;
    r.stochastic = true;
    let s = make_video(&r).unwrap();
    assert!(s.episodes.iter().all(|e| e.len() == 7 && e.cut), "{:?}", s.episodes.iter().map(|e| e.len()).collect::<Vec<_>>());
    // Hopper: 5 steps of 0.008 s = 4 cs per frame, 25 frames/s; states 0, 5, 7 of each episode.
    assert_eq!((s.every, s.fps, s.frames.clone()), (5, 25.0, vec![3, 3]));
    let frames = read_gif(&dir.join("cut.gif"));
    assert_eq!(frames.iter().map(|f| f.delay).collect::<Vec<_>>(), [4, 4, 100, 4, 4, 100]);
}
