//! `video`'s bad input gets a typed error naming the problem before any work is done; MP4
//! goes through ffmpeg when it is installed (and says which package to install when it is not).
mod video_common;
use deoc::checkpoint::CheckpointError;
use deoc::video::{make_video, FilmstripPick, VideoError, VideoRequest};
use std::path::{Path, PathBuf};
use std::process::Command;
use video_common::{tmp, trained};

fn run_dir() -> PathBuf {
    trained("errors").0.checkpoint.parent().unwrap().to_path_buf()
}

fn request(dir: &Path, out: &str) -> VideoRequest {
    let mut r = VideoRequest::new("hopper", &run_dir(), &dir.join(out));
    r.size = (96, 72);
    r.max_steps = Some(5);
    r.filmstrip = None;
    r
}

#[test]
fn missing_and_corrupt_checkpoints() {
    let dir = tmp("errors_checkpoint");
    let mut r = request(&dir, "a.gif");
    r.checkpoint = dir.join("nothing-here.ckpt");
    let e = make_video(&r).unwrap_err();
    assert!(matches!(e, VideoError::NoCheckpoint { .. }), "{e:?}");
    assert!(e.to_string().contains("nothing-here.ckpt") && e.to_string().contains("run folder"), "{e}");
    assert!(!dir.join("a.gif").exists(), "no output for a failed run");
    // An empty folder.
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    r.checkpoint = empty.clone();
    let e = make_video(&r).unwrap_err();
    assert!(matches!(e, VideoError::Checkpoint(CheckpointError::NoCheckpoint { .. })), "{e:?}");
    // A corrupt file: one flipped byte in the payload fails the checksum.
    let stem = deoc::checkpoint::find_run_stem(&run_dir()).unwrap();
    let mut bytes = std::fs::read(deoc::checkpoint::checkpoint_path(&run_dir(), &stem)).unwrap();
    let n = bytes.len();
    bytes[n / 2] ^= 0x40;
    let bad = dir.join("corrupt.ckpt");
    std::fs::write(&bad, &bytes).unwrap();
    r.checkpoint = bad.clone();
    let e = make_video(&r).unwrap_err();
    assert!(matches!(e, VideoError::Checkpoint(CheckpointError::Checksum { .. })), "{e:?}");
    assert!(e.to_string().contains("corrupt.ckpt") && e.to_string().contains("corrupt"), "{e}");
    // Not a checkpoint at all.
    std::fs::write(&bad, b"hello").unwrap();
    let e = make_video(&r).unwrap_err();
    assert!(matches!(e, VideoError::Checkpoint(_)), "{e:?}");
}

#[test]
fn unknown_and_mismatched_tasks() {
    let dir = tmp("errors_task");
    let mut r = request(&dir, "a.gif");
    r.task = "hoppr".into();
    let e = make_video(&r).unwrap_err();
    assert!(matches!(e, VideoError::UnknownTask { .. }), "{e:?}");
    assert!(
        e.to_string().contains("hopper-icewall") && e.to_string().contains("tmaze") && e.to_string().contains("oneroom"),
        "lists the valid tasks: {e}"
    );
    // A MuJoCo checkpoint for a pixel task: the problem (kinds) and both fixes.
    r.task = "oneroom".into();
    let e = make_video(&r).unwrap_err();
    assert!(matches!(&e, VideoError::KindMismatch { found, task_kind: "pixel", found_kind: "MuJoCo", .. } if found == "hopper"), "{e:?}");
    let m = e.to_string();
    assert!(
        m.contains("a hopper run, a MuJoCo task, but oneroom is a pixel task")
            && m.contains("mujoco-train video hopper --checkpoint")
            && m.contains("mujoco-train oneroom --out"),
        "{m}"
    );
    assert!(!dir.join("a.gif").exists(), "no output for a refused checkpoint");
    r.task = "walker2d".into();
    let e = make_video(&r).unwrap_err();
    assert!(matches!(&e, VideoError::TaskMismatch { found, .. } if found == "hopper"), "{e:?}");
    assert!(e.to_string().contains("mujoco-train video hopper"), "{e}");
}

#[test]
fn unwritable_outputs_and_unsupported_extensions() {
    let dir = tmp("errors_output");
    let e = make_video(&request(&dir, "no-such-folder/a.gif")).unwrap_err();
    assert!(matches!(e, VideoError::Output { .. }), "{e:?}");
    assert!(e.to_string().contains("no-such-folder"), "{e}");
    std::fs::create_dir_all(dir.join("a-folder.gif")).unwrap();
    assert!(matches!(make_video(&request(&dir, "a-folder.gif")).unwrap_err(), VideoError::Output { .. }));
    for out in ["run.avi", "run"] {
        let e = make_video(&request(&dir, out)).unwrap_err();
        assert!(matches!(e, VideoError::Extension { .. }), "{e:?}");
        assert!(e.to_string().contains(".gif or .mp4"), "{e}");
    }
    let mut r = request(&dir, "ok.gif");
    r.filmstrip = Some(dir.join("strip.jpg"));
    assert!(matches!(make_video(&r).unwrap_err(), VideoError::Extension { ext, .. } if ext == "jpg"));
    assert!(!dir.join("ok.gif").exists(), "checked before the video is started");
    r.filmstrip = Some(dir.join("strip.png"));
    r.filmstrip_pick = FilmstripPick::Steps(vec![2, 6]);
    let e = make_video(&r).unwrap_err();
    assert!(matches!(e, VideoError::FilmstripStep { step: 6, length: 5 }), "{e:?}");
    // Odd sizes are fine for GIF, not for H.264.
    let mut r = request(&dir, "odd.gif");
    r.size = (95, 71);
    assert_eq!(make_video(&r).unwrap().frame_size, (95, 111));
    r.out = dir.join("odd.mp4");
    assert!(matches!(make_video(&r).unwrap_err(), VideoError::OddSize { width: 95, height: 111 }));
    assert!(!dir.join("odd.mp4").exists(), "a failed video leaves no file");
}

#[test]
fn settings_out_of_range() {
    let dir = tmp("errors_settings");
    type Case = (&'static str, fn(&mut VideoRequest));
    let cases: [Case; 4] = [
        ("--episodes must be at least 1", |r| r.episodes = 0),
        ("--max-steps must be at least 1", |r| r.max_steps = Some(0)),
        ("--every must be at least 1", |r| r.every = Some(0)),
        ("--size must be at least 1x1, not 0x72", |r| r.size = (0, 72)),
    ];
    for (message, set) in cases {
        let mut r = request(&dir, "a.gif");
        set(&mut r);
        let e = make_video(&r).unwrap_err();
        assert!(matches!(e, VideoError::Setting { .. }) && e.to_string().starts_with(message), "{e}");
    }
    // The models' offscreen buffer is 640x480: a larger picture names the MJCF setting.
    let mut r = request(&dir, "a.gif");
    r.size = (800, 600);
    let e = make_video(&r).unwrap_err();
    assert!(matches!(e, VideoError::Render(_)) && e.to_string().contains("offwidth=\"800\""), "{e}");
    assert!(!dir.join("a.gif").exists());
}

fn ffmpeg_installed() -> bool {
    Command::new("ffmpeg").arg("-version").output().is_ok_and(|o| o.status.success())
}

#[test]
fn mp4_through_ffmpeg() {
    let dir = tmp("errors_mp4");
    let mut r = request(&dir, "run.mp4");
    r.ffmpeg = dir.join("not-installed/ffmpeg");
    let e = make_video(&r).unwrap_err();
    assert!(matches!(e, VideoError::NoFfmpeg { .. }), "{e:?}");
    assert!(e.to_string().contains("apt-get install ffmpeg") && e.to_string().contains(".gif"), "{e}");
    assert!(!dir.join("run.mp4").exists());
    if !ffmpeg_installed() {
        // CI (`.ci/run` sets CI) must encode: scripts/setup installs ffmpeg there.
        assert!(std::env::var_os("CI").is_none(), "ffmpeg is not installed in CI: scripts/setup installs the Debian package ffmpeg");
        println!("skipping the MP4 encoding check: ffmpeg is not installed (Debian package ffmpeg; scripts/setup installs it)");
        return;
    }
    r.ffmpeg = PathBuf::from("ffmpeg");
    r.every = Some(1);
    let s = make_video(&r).unwrap();
    // Hopper at every step: 125 frames/s; 6 states, the last held 1 s (125 frames).
    assert_eq!((s.frames.clone(), s.fps), (vec![6], 125.0));
    let probe = Command::new("ffprobe")
        .args([
            "-v",
            "error",
            "-count_frames",
            "-select_streams",
            "v:0",
            "-show_entries",
            "stream=codec_name,width,height,nb_read_frames,r_frame_rate",
            "-of",
            "csv=p=0",
        ])
        .arg(dir.join("run.mp4"))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&probe.stdout).trim().to_string();
    assert_eq!(text, "h264,96,112,125/1,130", "ffprobe: {text} {}", String::from_utf8_lossy(&probe.stderr));
}
