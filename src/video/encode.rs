//! Writing frames to a file: GIF with the `gif` crate (a palette per frame: the colours the
//! overlay draws, exactly, plus NeuQuant's for the rest of the frame), MP4 (H.264) by piping raw
//! frames to `ffmpeg`, which must be installed (Debian package `ffmpeg`).
use super::canvas::{Canvas, Rgb};
use super::error::VideoError;
use std::io::{BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};

/// The Debian package that provides `ffmpeg`.
pub const FFMPEG_PACKAGE: &str = "ffmpeg";

/// A video container, chosen by the output's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VideoFormat {
    /// `.gif`: the `gif` crate.
    Gif,
    /// `.mp4`: H.264 through `ffmpeg`.
    Mp4,
}

impl VideoFormat {
    /// The format of `path` from its extension (case-insensitive).
    pub fn of(path: &Path) -> Result<VideoFormat, VideoError> {
        let ext = path.extension().map(|e| e.to_string_lossy().to_lowercase()).unwrap_or_default();
        match ext.as_str() {
            "gif" => Ok(VideoFormat::Gif),
            "mp4" => Ok(VideoFormat::Mp4),
            _ => Err(VideoError::Extension { path: path.to_path_buf(), ext }),
        }
    }
}

/// Something frames are written to.
pub trait FrameSink {
    /// Adds a frame shown for `hold` frame intervals (1 = one interval of the video's rate).
    fn push(&mut self, frame: &Canvas, hold: usize) -> Result<(), VideoError>;
    /// Completes the file.
    fn finish(self: Box<Self>) -> Result<(), VideoError>;
}

/// Opens `path` for writing (an unwritable path fails here, before any work is done).
pub fn create_output(path: &Path) -> Result<std::fs::File, VideoError> {
    std::fs::File::create(path).map_err(|source| VideoError::Output { path: path.to_path_buf(), source })
}

/// A GIF (looping forever) whose frames last `delay_cs` hundredths of a second each.
pub struct GifSink {
    encoder: gif::Encoder<BufWriter<std::fs::File>>,
    delay_cs: u16,
    reserved: Vec<Rgb>,
    path: PathBuf,
}

fn gif_err(path: &Path) -> impl Fn(gif::EncodingError) -> VideoError + '_ {
    move |e| VideoError::Encode { path: path.to_path_buf(), reason: e.to_string() }
}

impl GifSink {
    /// A GIF of `width` × `height` frames in `file` (written at `path`); `reserved` colours keep
    /// their exact value in every frame's palette (at most 64).
    pub fn new(
        file: std::fs::File,
        path: &Path,
        width: usize,
        height: usize,
        delay_cs: u16,
        reserved: Vec<Rgb>,
    ) -> Result<GifSink, VideoError> {
        let (w, h) = (u16::try_from(width), u16::try_from(height));
        let (Ok(w), Ok(h)) = (w, h) else {
            return Err(VideoError::Encode {
                path: path.to_path_buf(),
                reason: format!("a GIF frame is at most 65535 pixels wide and high, not {width}x{height}"),
            });
        };
        let mut encoder = gif::Encoder::new(BufWriter::new(file), w, h, &[]).map_err(gif_err(path))?;
        encoder.set_repeat(gif::Repeat::Infinite).map_err(gif_err(path))?;
        let mut unique: Vec<Rgb> = Vec::new();
        for c in reserved {
            if !unique.contains(&c) && unique.len() < 64 {
                unique.push(c);
            }
        }
        let reserved = unique;
        Ok(GifSink { encoder, delay_cs, reserved, path: path.to_path_buf() })
    }
}

/// A palette (≤ 256 colours, RGB bytes) and per-pixel indices of an RGB picture: the reserved
/// colours exactly, every other pixel its nearest NeuQuant colour.
pub fn quantize(rgb: &[u8], reserved: &[Rgb]) -> (Vec<u8>, Vec<u8>) {
    let rgba: Vec<u8> = rgb.chunks_exact(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect();
    let learned = 256 - reserved.len();
    let nq = color_quant::NeuQuant::new(10, learned, &rgba);
    let mut palette = nq.color_map_rgb();
    palette.extend(reserved.iter().flatten());
    let indices = rgb
        .chunks_exact(3)
        .zip(rgba.chunks_exact(4))
        .map(|(p, q)| match reserved.iter().position(|r| r[..] == *p) {
            Some(i) => (learned + i) as u8,
            None => nq.index_of(q) as u8,
        })
        .collect();
    (palette, indices)
}

impl FrameSink for GifSink {
    fn push(&mut self, frame: &Canvas, hold: usize) -> Result<(), VideoError> {
        let (palette, indices) = quantize(&frame.rgb, &self.reserved);
        let delay = usize::from(self.delay_cs).saturating_mul(hold.max(1)).min(usize::from(u16::MAX)) as u16;
        let f = gif::Frame {
            width: frame.width as u16,
            height: frame.height as u16,
            delay,
            palette: Some(palette),
            buffer: indices.into(),
            ..gif::Frame::default()
        };
        self.encoder.write_frame(&f).map_err(gif_err(&self.path))
    }

    fn finish(self: Box<Self>) -> Result<(), VideoError> {
        let path = self.path.clone();
        let mut w = self.encoder.into_inner().map_err(|e| VideoError::Output { path: path.clone(), source: e })?;
        w.flush().map_err(|source| VideoError::Output { path, source })
    }
}

/// An MP4 (H.264, yuv420p) written by an `ffmpeg` child process fed raw RGB frames.
pub struct Mp4Sink {
    child: Child,
    stdin: Option<ChildStdin>,
    stderr: Option<std::thread::JoinHandle<String>>,
    path: PathBuf,
    program: PathBuf,
}

impl Mp4Sink {
    /// Starts `program` (ffmpeg) writing `path` at `fps` frames per second; width and height
    /// must be even (4:2:0 chroma).
    pub fn new(program: &Path, path: &Path, width: usize, height: usize, fps: f64) -> Result<Mp4Sink, VideoError> {
        if !width.is_multiple_of(2) || !height.is_multiple_of(2) {
            return Err(VideoError::OddSize { width, height });
        }
        let mut child = Command::new(program)
            .args(["-hide_banner", "-loglevel", "error", "-nostdin", "-y", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s"])
            .arg(format!("{width}x{height}"))
            .arg("-framerate")
            .arg(format!("{fps:.6}"))
            .args([
                "-i",
                "pipe:0",
                "-c:v",
                "libx264",
                "-preset",
                "medium",
                "-crf",
                "20",
                "-pix_fmt",
                "yuv420p",
                "-movflags",
                "+faststart",
                "-f",
                "mp4",
            ])
            .arg(path)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|source| match source.kind() {
                std::io::ErrorKind::NotFound => VideoError::NoFfmpeg { program: program.to_path_buf() },
                _ => VideoError::FfmpegStart { program: program.to_path_buf(), source },
            })?;
        let stdin = child.stdin.take();
        let mut err = child.stderr.take().expect("stderr is piped");
        let stderr = std::thread::spawn(move || {
            let mut s = String::new();
            let _ = err.read_to_string(&mut s);
            s
        });
        Ok(Mp4Sink { child, stdin, stderr: Some(stderr), path: path.to_path_buf(), program: program.to_path_buf() })
    }

    fn failed(&mut self) -> VideoError {
        drop(self.stdin.take());
        let status = self.child.wait().map(|s| s.to_string()).unwrap_or_else(|e| e.to_string());
        let stderr = self.stderr.take().and_then(|h| h.join().ok()).unwrap_or_default();
        VideoError::Ffmpeg { program: self.program.clone(), path: self.path.clone(), status, stderr: stderr.trim().to_string() }
    }
}

impl FrameSink for Mp4Sink {
    fn push(&mut self, frame: &Canvas, hold: usize) -> Result<(), VideoError> {
        for _ in 0..hold.max(1) {
            let ok = self.stdin.as_mut().is_some_and(|s| s.write_all(&frame.rgb).is_ok());
            if !ok {
                return Err(self.failed());
            }
        }
        Ok(())
    }

    fn finish(mut self: Box<Self>) -> Result<(), VideoError> {
        drop(self.stdin.take());
        match self.child.wait() {
            Ok(s) if s.success() => Ok(()),
            _ => Err(self.failed()),
        }
    }
}
