//! Shared by the video tests: one real short training run (hopper, TDEOC, evaluated after
//! every iteration) whose checkpoint the tests film, and readers for what they write.
#![allow(dead_code)]
use deoc::algo::config::{Algo, TrainConfig};
use deoc::envs::EnvOptions;
use deoc::log::{read_run, EvalEpisodeRecord, RunRecord};
use deoc::train::{run_request, EvalSettings, RunRequest, RunSummary};
use deoc::video::canvas::{option_rgb, HIGHLIGHT};
use deoc::video::film::frame_states;
use deoc::video::overlay::{BAND_HEIGHT, BAR_HEIGHT};
use deoc::video::trace::{EpisodeTrace, Mark};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::OnceLock;

/// A fresh folder under the target's tmp dir.
pub fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("video_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The training run: hopper, TDEOC K = 2, seed 5, 3 iterations of 512 steps, 2 evaluation
/// episodes after each iteration; trained once per test binary.
pub fn trained(binary: &str) -> &'static (RunSummary, RunRecord) {
    static RUN: OnceLock<(RunSummary, RunRecord)> = OnceLock::new();
    RUN.get_or_init(|| {
        let mut c = TrainConfig::for_task("hopper", Algo::Tdeoc).unwrap();
        c.seed = 5;
        c.steps_per_iteration = 512;
        c.total_steps = 3 * 512;
        c.epochs = 2;
        train(c, &tmp(&format!("{binary}_run")), EvalSettings { every: 1, episodes: 2 })
    })
}

/// A short training run of `c` into `dir`, evaluated as `eval` says, and its log read back.
pub fn train(c: TrainConfig, dir: &Path, eval: EvalSettings) -> (RunSummary, RunRecord) {
    let mut req = RunRequest::new(c, EnvOptions::default(), dir);
    req.eval = Some(eval);
    let summary = run_request(&req, &AtomicBool::new(false)).unwrap();
    let record = read_run(&summary.log).unwrap();
    (summary, record)
}

/// The `/eval/episode` records of the last evaluation round.
pub fn last_evaluation(r: &RunRecord) -> Vec<EvalEpisodeRecord> {
    let all: Vec<EvalEpisodeRecord> =
        r.other_topics["/eval/episode"].iter().map(|m| serde_json::from_value(m.json.clone()).unwrap()).collect();
    let last = all.iter().map(|e| e.iteration).max().unwrap();
    all.into_iter().filter(|e| e.iteration == last).collect()
}

/// A decoded GIF frame: RGBA pixels and its delay (centiseconds).
pub struct GifFrame {
    pub width: usize,
    pub height: usize,
    pub rgba: Vec<u8>,
    pub delay: u16,
}

impl GifFrame {
    pub fn rgb(&self, x: usize, y: usize) -> [u8; 3] {
        let i = 4 * (y * self.width + x);
        [self.rgba[i], self.rgba[i + 1], self.rgba[i + 2]]
    }
}

/// Every frame of a GIF, decoded by the `gif` crate.
pub fn read_gif(path: &Path) -> Vec<GifFrame> {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut d = opts.read_info(std::fs::File::open(path).unwrap()).unwrap();
    let mut frames = Vec::new();
    while let Some(f) = d.read_next_frame().unwrap() {
        frames.push(GifFrame { width: f.width as usize, height: f.height as usize, rgba: f.buffer.to_vec(), delay: f.delay });
    }
    frames
}

/// A PNG decoded to RGB: (width, height, pixels).
pub fn read_png(path: &Path) -> (usize, usize, Vec<u8>) {
    let d = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut r = d.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width as usize, info.height as usize, buf)
}

/// Checks every frame of a GIF of `episodes` (pictures of `width` × `height`) filmed every `every` steps
/// against their traces: frame count and size, the colour bar, the borders, the delays, and the
/// timeline of each episode's last frame.
pub fn check_frames(gif: &Path, episodes: &[EpisodeTrace], (width, height): (usize, usize), every: usize, delay: u16, delay_last: u16) {
    let frames = read_gif(gif);
    let states: Vec<Vec<usize>> = episodes.iter().map(|e| frame_states(e.len(), every)).collect();
    assert_eq!(frames.len(), states.iter().map(Vec::len).sum::<usize>(), "frames: every {every}-th state and the last of each episode");
    let mut f = frames.iter();
    for (e, states) in episodes.iter().zip(&states) {
        for (k, &t) in states.iter().enumerate() {
            let frame = f.next().unwrap();
            assert_eq!((frame.width, frame.height), (width, height + BAND_HEIGHT));
            // The colour bar: the option acting in s_t (the last one at the final state), exactly.
            let option = e.options[t.min(e.len() - 1)];
            assert_eq!(frame.rgb(2, height + 2), option_rgb(option), "state {t}: the bar shows option {option}");
            assert_eq!(frame.rgb(2, height + BAR_HEIGHT - 2), option_rgb(option));
            // The border: the strongest event since the previous frame; thick at a switch, thin
            // at a re-picking termination, none otherwise.
            let since = if k == 0 { 0 } else { states[k - 1] + 1 };
            let mark = (since..=t).map(|s| e.mark_at(s)).max().unwrap();
            let (outer, inner) = (frame.rgb(1, 1) == HIGHLIGHT, frame.rgb(3, 3) == HIGHLIGHT);
            let expected = match mark {
                Mark::Switched => (true, true),
                Mark::Terminated => (true, false),
                Mark::None => (false, false),
            };
            assert_eq!((outer, inner), expected, "state {t}: border of {mark:?}");
            assert_eq!(frame.delay, if t == e.len() { delay_last } else { delay }, "state {t}: delay");
        }
    }
    // The timeline of each episode's final frame: step s in the colour of the option that acted
    // (checked in the middle of each step's columns, away from the ticks).
    let mut at = 0;
    for (e, states) in episodes.iter().zip(&states) {
        at += states.len();
        let frame = &frames[at - 1];
        let y = height + BAR_HEIGHT + (BAND_HEIGHT - BAR_HEIGHT) * 3 / 4;
        let x_of = |s: usize| s * width / e.len();
        for s in 0..e.len() {
            let (x0, x1) = (x_of(s), x_of(s + 1));
            let near_tick = e.termination_states().iter().any(|&k| x_of(k) + 1 >= x0 && x_of(k) <= x1 + 1);
            if x1 > x0 + 2 && !near_tick {
                assert_eq!(frame.rgb((x0 + x1) / 2, y), option_rgb(e.options[s]), "timeline step {s}");
            }
        }
    }
}
