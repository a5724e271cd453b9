//! The pure parts of the videos, on a hand-made episode: frame strides, which states a video and a
//! filmstrip show, the marks, the band's colour bar and timeline, and the GIF palette.
use deoc::envs::{make, EnvOptions};
use deoc::video::canvas::{option_rgb, Canvas, HIGHLIGHT, INK};
use deoc::video::encode::quantize;
use deoc::video::film::{default_every, frame_states};
use deoc::video::filmstrip::{pick_states, FilmstripPick};
use deoc::video::overlay::{compose, FrameInfo, BAND_HEIGHT, BAR_HEIGHT, FUTURE, REPICK_TICK, SWITCH_BORDER, TERMINATION_BORDER};
use deoc::video::trace::{EpisodeTrace, Mark, MujocoScene};
use deoc::video::VideoError;

/// Six steps: options 0 0 1 1 1 0; option 0 terminates at s_2 (switch to 1), 1 at s_3 (picked
/// again) and at s_5 (switch to 0); rewards 1, 2, …, 6.
fn episode() -> EpisodeTrace {
    let env = make("hopper", &EnvOptions::default()).unwrap();
    EpisodeTrace {
        reset_seed: Some(1),
        scene: MujocoScene { model: env.physics().unwrap().model().clone(), qpos: vec![env.physics().unwrap().qpos().to_vec(); 7] }.into(),
        options: vec![0, 0, 1, 1, 1, 0],
        terminated: vec![false, false, true, true, false, true, false],
        rewards: vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
        cut: false,
    }
}

#[test]
fn strides_and_frame_states() {
    // Smallest N with N·dt ≥ 1/30 s: Hopper/Walker2d 0.008 s → 5, HalfCheetah/Ant 0.05 → 1,
    // Humanoid 0.015 → 3, TMaze 0.02 → 2.
    for (dt, n) in [(0.008, 5), (0.05, 1), (0.015, 3), (0.02, 2), (1.0 / 30.0, 1)] {
        assert_eq!(default_every(dt), n, "dt {dt}");
    }
    assert_eq!(frame_states(10, 4), [0, 4, 8, 10]);
    assert_eq!(frame_states(8, 4), [0, 4, 8]);
    assert_eq!(frame_states(3, 1), [0, 1, 2, 3]);
}

#[test]
fn marks_switches_and_returns() {
    let e = episode();
    assert_eq!(e.len(), 6);
    assert_eq!(e.termination_states(), [2, 3, 5]);
    assert_eq!(e.switch_states(), [2, 5]);
    assert_eq!(
        [0, 2, 3, 4, 5, 6].map(|t| e.mark_at(t)),
        [Mark::None, Mark::Switched, Mark::Terminated, Mark::None, Mark::Switched, Mark::None]
    );
    assert_eq!((e.option_at(4), e.option_at(6)), (1, 0), "the final state shows the last option");
    assert_eq!((e.return_until(0), e.return_until(3), e.total_return()), (0.0, 6.0, 21.0));
    assert_eq!(e.option_steps(3), [3, 3, 0]);
}

#[test]
fn filmstrip_states() {
    let e = episode();
    // Switches 2, 5, filled from the even states 0, 3, 6.
    assert_eq!(pick_states(&e, 3, &FilmstripPick::Switches).unwrap(), [0, 2, 5]);
    assert_eq!(pick_states(&e, 4, &FilmstripPick::Terminations).unwrap(), [0, 2, 3, 5]);
    assert_eq!(pick_states(&e, 4, &FilmstripPick::Even).unwrap(), [0, 2, 4, 6]);
    assert_eq!(pick_states(&e, 20, &FilmstripPick::Switches).unwrap(), [0, 1, 2, 3, 4, 5, 6], "at most every state once");
    assert_eq!(pick_states(&e, 1, &FilmstripPick::Steps(vec![6, 1, 1])).unwrap(), [1, 6]);
    assert!(matches!(pick_states(&e, 1, &FilmstripPick::Steps(vec![7])), Err(VideoError::FilmstripStep { step: 7, length: 6 })));
}

#[test]
fn band_shows_the_option_and_the_timeline() {
    let e = episode();
    let (w, h) = (120, 40);
    let picture = vec![90u8; w * h * 3];
    let frame = |t: usize, mark: Mark| compose(&picture, w, h, &FrameInfo { episode: &e, t, mark, index: (0, 1) }, "").unwrap();
    let c: Canvas = frame(4, Mark::None);
    assert_eq!((c.width, c.height), (w, h + BAND_HEIGHT));
    assert_eq!(c.pixel(1, h + 1), option_rgb(1), "state 4: option 1 acts");
    assert_eq!(c.pixel(1, 1), [90; 3], "no mark, no border");
    // Timeline: 20 pixels per step; steps 0–3 played (0, 0, 1, 1), 4 and 5 still to come;
    // a full-height black tick at the switch at s_2 (columns 39–40), a short grey one at the
    // re-pick at s_3 (column 60, upper half only).
    let y = h + BAR_HEIGHT;
    let mid = y + (BAND_HEIGHT - BAR_HEIGHT) / 2 + 2;
    assert_eq!(
        [10, 30, 50, 70, 90, 110].map(|x| c.pixel(x, mid)),
        [option_rgb(0), option_rgb(0), option_rgb(1), option_rgb(1), FUTURE, FUTURE]
    );
    assert_eq!([c.pixel(39, y), c.pixel(40, y + 12), c.pixel(39, mid)], [INK; 3]);
    assert_eq!([c.pixel(60, y), c.pixel(60, y + 6)], [REPICK_TICK; 2]);
    assert_eq!(c.pixel(60, y + 10), option_rgb(1), "the re-pick tick is half height");
    assert!(c.pixel(100, y) == FUTURE, "no tick yet for the switch at s_5");
    // Borders: thick at a switch, thin at a re-pick.
    let s = frame(2, Mark::Switched);
    assert!((0..SWITCH_BORDER).all(|i| s.pixel(i, 20) == HIGHLIGHT) && s.pixel(SWITCH_BORDER, 20) == [90; 3]);
    let t = frame(3, Mark::Terminated);
    assert!((0..TERMINATION_BORDER).all(|i| t.pixel(i, 20) == HIGHLIGHT) && t.pixel(TERMINATION_BORDER, 20) == [90; 3]);
}

#[test]
fn gif_palette_keeps_the_reserved_colours_exactly() {
    // 400 distinct greens and the reserved colours: the reserved ones index exactly themselves.
    let reserved = vec![option_rgb(0), option_rgb(1), HIGHLIGHT];
    let mut rgb: Vec<u8> = (0..400u32).flat_map(|i| [(i % 7) as u8 * 30, (i % 256) as u8, (i / 2) as u8]).collect();
    for c in &reserved {
        rgb.extend(c.iter().copied().cycle().take(3 * 50));
    }
    let (palette, indices) = quantize(&rgb, &reserved);
    assert_eq!(palette.len(), 256 * 3);
    for (p, &i) in rgb.chunks(3).zip(&indices).skip(400) {
        let i = usize::from(i);
        assert_eq!(&palette[3 * i..3 * i + 3], p, "reserved colour {p:?}");
        assert!(i >= 253, "reserved colours sit after the 253 learned ones");
    }
}
