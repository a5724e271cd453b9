//! `mujoco-train video` as a user runs it: a run folder in, a GIF and a filmstrip out and a
//! summary printed; bad input is one clear error line and exit code 1, never a panic.
mod video_common;
use std::process::Command;
use video_common::{read_gif, read_png, tmp, trained};

fn video(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_mujoco-train")).arg("video").args(args).output().unwrap()
}

#[test]
fn writes_the_gif_and_the_filmstrip_and_says_what_it_filmed() {
    let run = trained("cli").0.checkpoint.parent().unwrap().to_path_buf();
    let dir = tmp("cli_ok");
    let out = dir.join("hop.gif");
    let o = video(&[
        "hopper",
        "--checkpoint",
        run.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--size",
        "120x90",
        "--max-steps",
        "12",
        "--episodes",
        "2",
        "--filmstrip-frames",
        "3",
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("deterministic policy") && stdout.contains("episode 2: return"), "{stdout}");
    // 12 steps at every 5th: states 0, 5, 10, 12 of each episode.
    assert!(
        stdout.contains("wrote") && stdout.contains("8 frames of 120x130, every 5 steps, 25.00 frames/s = 1.00x real time"),
        "{stdout}"
    );
    assert_eq!(read_gif(&out).len(), 8);
    let (w, _, _) = read_png(&dir.join("hop.filmstrip.png"));
    assert_eq!(w, 8 + 3 * (120 + 8), "three panels in a row");
}

#[test]
fn bad_input_is_one_error_line() {
    let run = trained("cli").0.checkpoint.parent().unwrap().to_path_buf();
    let dir = tmp("cli_bad");
    for (args, expect) in [
        (vec!["hopper", "--checkpoint", run.to_str().unwrap(), "--out", "x.avi"], "unsupported extension \"avi\""),
        (vec!["sidewalk", "--checkpoint", run.to_str().unwrap(), "--out", "x.gif"], "pixel task"),
        (vec!["hopper", "--checkpoint", dir.join("none").to_str().unwrap(), "--out", "x.gif"], "no checkpoint at"),
        (
            vec![
                "hopper",
                "--checkpoint",
                run.to_str().unwrap(),
                "--out",
                dir.join("x.mp4").to_str().unwrap(),
                "--ffmpeg",
                "/nonexistent/ffmpeg",
            ],
            "apt-get install ffmpeg",
        ),
    ] {
        let o = video(&args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(stderr.starts_with("error: ") && stderr.contains(expect) && !stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}

#[test]
fn help_names_the_encoders() {
    let o = video(&["--help"]);
    let help = String::from_utf8_lossy(&o.stdout);
    assert!(help.contains("gif") && help.contains("Debian package `ffmpeg`"), "{help}");
    assert!(
        ["oneroom", "miniworld-tmaze", "sidewalk", "hopper", "agent's own 80x60 view"].iter().all(|t| help.contains(t)),
        "help names the tasks it films: {help}"
    );
}

#[test]
fn a_bad_size_names_the_form_and_the_range() {
    for (cmd, size, expect) in [
        (["video", "hopper"], "8x8", "\"8\" in \"8x8\" is not a size from 16 to 4096"),
        (["video", "hopper"], "120", "\"120\" is not WIDTHxHEIGHT (e.g. 480x360)"),
        (["render", "oneroom"], "0x5", "\"0\" in \"0x5\" is not a size from 1 to 4096"),
        (["render", "oneroom"], "64x5000", "\"5000\" in \"64x5000\" is not a size from 1 to 4096"),
    ] {
        let flag = if cmd[0] == "render" { "--top-size" } else { "--size" };
        let o = Command::new(env!("CARGO_BIN_EXE_mujoco-train")).args(cmd).args(["--out", "x.png", flag, size]).output().unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.code() == Some(2) && stderr.contains(expect), "{cmd:?} --size {size}: {stderr}");
    }
}
