//! Shared by the video tests: one real short training run (hopper, TDEOC, evaluated after
//! every iteration) whose checkpoint the tests film, and readers for what they write.
#![allow(dead_code)]
use deoc::algo::config::{Algo, TrainConfig};
use deoc::envs::EnvOptions;
use deoc::log::{read_run, EvalEpisodeRecord, RunRecord};
use deoc::train::{run_request, EvalSettings, RunRequest, RunSummary};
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
        let mut req = RunRequest::new(c, EnvOptions::default(), &tmp(&format!("{binary}_run")));
        req.eval = Some(EvalSettings { every: 1, episodes: 2 });
        let summary = run_request(&req, &AtomicBool::new(false)).unwrap();
        let record = read_run(&summary.log).unwrap();
        (summary, record)
    })
}

/// The `/eval/episode` records of the last evaluation round.
pub fn last_evaluation(r: &RunRecord) -> Vec<EvalEpisodeRecord> {
    let all: Vec<EvalEpisodeRecord> = r.other_topics["/eval/episode"].iter().map(|m| serde_json::from_value(m.json.clone()).unwrap()).collect();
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
