//! Frames in: a folder of PNG/JPEG frames in natural file-name order (`f2.png` before
//! `f10.png`), or a video file decoded by the `ffmpeg` command-line tool piped as raw RGB
//! (`ffmpeg -i FILE -f rawvideo -pix_fmt rgb24 -`; no C bindings). Frames are read in batches,
//! never all at once. Frame `k` has time `k / fps` s, with `fps` the **capture** rate (high-speed
//! cameras often store a 30 fps playback rate in the file, so the file's rate is not used).

use image::RgbImage;
use rayon::prelude::*;
use std::cmp::Ordering;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdout, Command, Stdio};

/// Default capture rate (frames/s): the thesis films its jumps at 240 fps.
pub const DEFAULT_FPS: f64 = 240.0;

/// One frame.
#[derive(Debug, Clone)]
pub struct Frame {
    /// Frame number, from 0.
    pub index: usize,
    /// Capture time, `index / fps` (s).
    pub time_s: f64,
    /// The image.
    pub image: RgbImage,
}

/// Why frames cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum FrameError {
    /// The capture rate is not a positive number.
    #[error("--fps {0}: expected a capture rate above 0 frames/s")]
    Fps(f64),
    /// The path does not exist.
    #[error("{0}: no such folder or video file")]
    NotFound(PathBuf),
    /// The folder holds no frames.
    #[error("{0}: holds no .png, .jpg or .jpeg frames")]
    Empty(PathBuf),
    /// A folder or file cannot be read.
    #[error("{path}: {message}")]
    Read {
        /// The file or folder.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A frame's size differs from the first frame's.
    #[error("{path}: {got_w}x{got_h} px, but the first frame is {w}x{h} px")]
    Size {
        /// The frame.
        path: PathBuf,
        /// Its width (px).
        got_w: u32,
        /// Its height (px).
        got_h: u32,
        /// The first frame's width (px).
        w: u32,
        /// The first frame's height (px).
        h: u32,
    },
    /// `ffmpeg` (or `ffprobe`) is not installed.
    #[error(
        "{file}: reading a video needs the `{tool}` command-line tool, which is not installed (or not on PATH): install ffmpeg (e.g. `apt-get install ffmpeg`), or extract the frames to a folder of PNG files and give the folder"
    )]
    ToolMissing {
        /// The video.
        file: PathBuf,
        /// `ffmpeg` or `ffprobe`.
        tool: String,
    },
    /// The frame size could not be found.
    #[error("{file}: cannot find the video's frame size with ffprobe ({why}); give it with --size WIDTHxHEIGHT")]
    NoSize {
        /// The video.
        file: PathBuf,
        /// Why.
        why: String,
    },
    /// ffmpeg failed or stopped inside a frame.
    #[error("{file}: ffmpeg: {message}")]
    Ffmpeg {
        /// The video.
        file: PathBuf,
        /// ffmpeg's complaint.
        message: String,
    },
}

/// The `ffmpeg` and `ffprobe` programs to run (names on PATH, or paths).
#[derive(Debug, Clone)]
pub struct Tools {
    /// The decoder.
    pub ffmpeg: String,
    /// The size probe.
    pub ffprobe: String,
}

impl Default for Tools {
    fn default() -> Self {
        Tools {
            ffmpeg: "ffmpeg".into(),
            ffprobe: "ffprobe".into(),
        }
    }
}

/// A running ffmpeg decoder.
struct Decoder {
    file: PathBuf,
    child: Child,
    stdout: ChildStdout,
}

impl Drop for Decoder {
    fn drop(&mut self) {
        // Stops a decoder left running by an early end (an error, or a caller that stopped).
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

enum Source {
    Files(Vec<PathBuf>),
    Video(Option<Decoder>),
}

/// A stream of frames from a folder or a video.
pub struct Frames {
    source: Source,
    fps: f64,
    next: usize,
    size_px: Option<(u32, u32)>,
    count: Option<usize>,
}

/// Whether a path is a PNG or JPEG by its extension.
fn is_frame_file(p: &Path) -> bool {
    p.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| matches!(e.to_ascii_lowercase().as_str(), "png" | "jpg" | "jpeg"))
}

/// Natural order of file names: runs of digits compare as numbers (`f2` < `f10`), the rest
/// as text.
pub fn natural_cmp(a: &str, b: &str) -> Ordering {
    let (mut a, mut b) = (a, b);
    loop {
        match (a.chars().next(), b.chars().next()) {
            (None, None) => return Ordering::Equal,
            (None, _) => return Ordering::Less,
            (_, None) => return Ordering::Greater,
            (Some(ca), Some(cb)) => {
                if ca.is_ascii_digit() && cb.is_ascii_digit() {
                    let na = a.find(|c: char| !c.is_ascii_digit()).unwrap_or(a.len());
                    let nb = b.find(|c: char| !c.is_ascii_digit()).unwrap_or(b.len());
                    let (da, db) = (a[..na].trim_start_matches('0'), b[..nb].trim_start_matches('0'));
                    let o = da
                        .len()
                        .cmp(&db.len())
                        .then_with(|| da.cmp(db))
                        .then_with(|| na.cmp(&nb));
                    if o != Ordering::Equal {
                        return o;
                    }
                    a = &a[na..];
                    b = &b[nb..];
                } else {
                    if ca != cb {
                        return ca.cmp(&cb);
                    }
                    a = &a[ca.len_utf8()..];
                    b = &b[cb.len_utf8()..];
                }
            }
        }
    }
}

impl Frames {
    /// Frames from a folder of PNG/JPEG files or a video file (through ffmpeg), at capture
    /// rate `fps`. `size_px` gives a video's frame size when ffprobe cannot.
    pub fn open(path: &Path, fps: f64, size_px: Option<(u32, u32)>) -> Result<Frames, FrameError> {
        Frames::open_with(path, fps, size_px, &Tools::default())
    }

    /// As [`Frames::open`], with the ffmpeg programs named.
    pub fn open_with(path: &Path, fps: f64, size_px: Option<(u32, u32)>, tools: &Tools) -> Result<Frames, FrameError> {
        if !(fps.is_finite() && fps > 0.0) {
            return Err(FrameError::Fps(fps));
        }
        if path.is_dir() {
            let mut files: Vec<PathBuf> = std::fs::read_dir(path)
                .map_err(|e| FrameError::Read {
                    path: path.to_path_buf(),
                    message: format!("cannot read folder: {e}"),
                })?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.is_file() && is_frame_file(p))
                .collect();
            if files.is_empty() {
                return Err(FrameError::Empty(path.to_path_buf()));
            }
            files.sort_by(|a, b| {
                let name = |p: &PathBuf| {
                    p.file_name()
                        .map(|n| n.to_string_lossy().into_owned())
                        .unwrap_or_default()
                };
                natural_cmp(&name(a), &name(b))
            });
            let count = Some(files.len());
            return Ok(Frames {
                source: Source::Files(files),
                fps,
                next: 0,
                size_px: None,
                count,
            });
        }
        if !path.is_file() {
            return Err(FrameError::NotFound(path.to_path_buf()));
        }
        let (size, count) = match size_px {
            Some(s) => (s, probe(path, tools).ok().and_then(|p| p.1)),
            None => probe(path, tools)?,
        };
        let (w, h) = size;
        let mut child = Command::new(&tools.ffmpeg)
            .args(["-nostdin", "-v", "error", "-i"])
            .arg(path)
            .args(["-f", "rawvideo", "-pix_fmt", "rgb24", "-s"])
            .arg(format!("{w}x{h}"))
            .arg("-")
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| spawn_error(path, &tools.ffmpeg, "ffmpeg", &e))?;
        let Some(stdout) = child.stdout.take() else {
            return Err(FrameError::Ffmpeg {
                file: path.to_path_buf(),
                message: "no output pipe".into(),
            });
        };
        Ok(Frames {
            source: Source::Video(Some(Decoder {
                file: path.to_path_buf(),
                child,
                stdout,
            })),
            fps,
            next: 0,
            size_px: Some(size),
            count,
        })
    }

    /// The number of frames, when known before reading (a folder; a video whose file says).
    pub fn len_hint(&self) -> Option<usize> {
        self.count
    }

    /// The frame size (px), once known (a video at once; a folder after its first frame).
    pub fn size_px(&self) -> Option<(u32, u32)> {
        self.size_px
    }

    /// The capture rate (frames/s).
    pub fn fps(&self) -> f64 {
        self.fps
    }

    /// The next up to `n` frames (a folder's decoded in parallel); empty at the end.
    pub fn next_batch(&mut self, n: usize) -> Result<Vec<Frame>, FrameError> {
        let start = self.next;
        let fps = self.fps;
        let frames = match &mut self.source {
            Source::Files(files) => {
                let end = (start + n).min(files.len());
                let batch = files.get(start..end).unwrap_or_default();
                let images: Vec<Result<RgbImage, FrameError>> = batch
                    .par_iter()
                    .map(|p| {
                        image::open(p).map(|i| i.to_rgb8()).map_err(|e| FrameError::Read {
                            path: p.clone(),
                            message: format!("cannot read image: {e}"),
                        })
                    })
                    .collect();
                let mut out = Vec::with_capacity(images.len());
                for (k, (img, p)) in images.into_iter().zip(batch).enumerate() {
                    let img = img?;
                    let got = (img.width(), img.height());
                    match self.size_px {
                        None => self.size_px = Some(got),
                        Some((w, h)) if (w, h) != got => {
                            return Err(FrameError::Size {
                                path: p.clone(),
                                got_w: got.0,
                                got_h: got.1,
                                w,
                                h,
                            });
                        }
                        Some(_) => {}
                    }
                    let index = start + k;
                    out.push(Frame {
                        index,
                        time_s: index as f64 / fps,
                        image: img,
                    });
                }
                out
            }
            Source::Video(dec) => {
                let (w, h) = self.size_px.unwrap_or((0, 0));
                let mut out = Vec::new();
                while out.len() < n {
                    let Some(d) = dec.as_mut() else { break };
                    match read_frame(d, w, h)? {
                        Some(image) => {
                            let index = start + out.len();
                            out.push(Frame {
                                index,
                                time_s: index as f64 / fps,
                                image,
                            });
                        }
                        None => {
                            if let Some(d) = dec.take() {
                                finish(d)?;
                            }
                            break;
                        }
                    }
                }
                out
            }
        };
        self.next += frames.len();
        Ok(frames)
    }
}

impl Iterator for Frames {
    type Item = Result<Frame, FrameError>;

    fn next(&mut self) -> Option<Self::Item> {
        match self.next_batch(1) {
            Ok(mut v) => v.pop().map(Ok),
            Err(e) => Some(Err(e)),
        }
    }
}

fn spawn_error(file: &Path, program: &str, tool: &str, e: &std::io::Error) -> FrameError {
    if e.kind() == std::io::ErrorKind::NotFound {
        FrameError::ToolMissing {
            file: file.to_path_buf(),
            tool: tool.to_string(),
        }
    } else {
        FrameError::Ffmpeg {
            file: file.to_path_buf(),
            message: format!("cannot run {program}: {e}"),
        }
    }
}

/// The video's frame size (px) and, when the file records it, its frame count, from
/// `ffprobe -show_entries stream=width,height,nb_frames`.
fn probe(file: &Path, tools: &Tools) -> Result<((u32, u32), Option<usize>), FrameError> {
    let out = Command::new(&tools.ffprobe)
        .args([
            "-v",
            "error",
            "-select_streams",
            "v:0",
            "-show_entries",
            "stream=width,height,nb_frames",
            "-of",
            "default=noprint_wrappers=1",
        ])
        .arg(file)
        .stdin(Stdio::null())
        .output()
        .map_err(|e| match spawn_error(file, &tools.ffprobe, "ffprobe", &e) {
            FrameError::ToolMissing { file, .. } => FrameError::NoSize {
                file,
                why: "ffprobe is not installed".into(),
            },
            other => other,
        })?;
    if !out.status.success() {
        return Err(FrameError::NoSize {
            file: file.to_path_buf(),
            why: String::from_utf8_lossy(&out.stderr).trim().to_string(),
        });
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let get = |k: &str| {
        text.lines()
            .find_map(|l| l.strip_prefix(k).and_then(|r| r.strip_prefix('=')))
            .and_then(|v| v.trim().parse::<u64>().ok())
    };
    match (get("width"), get("height")) {
        (Some(w), Some(h)) if w > 0 && h > 0 && w <= 1 << 16 && h <= 1 << 16 => {
            Ok(((w as u32, h as u32), get("nb_frames").map(|n| n as usize)))
        }
        _ => Err(FrameError::NoSize {
            file: file.to_path_buf(),
            why: format!("no video stream with a width and height in {:?}", text.trim()),
        }),
    }
}

/// One raw RGB frame from the decoder, `None` at a clean end of stream.
fn read_frame(d: &mut Decoder, w: u32, h: u32) -> Result<Option<RgbImage>, FrameError> {
    let n = w as usize * h as usize * 3;
    let mut buf = vec![0u8; n];
    let mut got = 0;
    while got < n {
        match d.stdout.read(&mut buf[got..]) {
            Ok(0) => break,
            Ok(k) => got += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => {
                return Err(FrameError::Ffmpeg {
                    file: d.file.clone(),
                    message: format!("cannot read its output: {e}"),
                });
            }
        }
    }
    if got == 0 {
        return Ok(None);
    }
    if got < n {
        return Err(FrameError::Ffmpeg {
            file: d.file.clone(),
            message: format!("the stream ended inside a frame ({got} of {n} bytes of a {w}x{h} RGB frame)"),
        });
    }
    Ok(RgbImage::from_raw(w, h, buf))
}

/// Wait for the decoder; its failure is an error with its message.
fn finish(mut d: Decoder) -> Result<(), FrameError> {
    let mut err = String::new();
    if let Some(mut s) = d.child.stderr.take() {
        let _ = s.read_to_string(&mut err);
    }
    let status = d.child.wait().map_err(|e| FrameError::Ffmpeg {
        file: d.file.clone(),
        message: format!("cannot wait for it: {e}"),
    })?;
    if status.success() {
        Ok(())
    } else {
        Err(FrameError::Ffmpeg {
            file: d.file.clone(),
            message: format!("{status}: {}", err.trim()),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn natural_order() {
        let mut v = vec!["f10.png", "f2.png", "f1.png", "f02.png", "g.png", "f.png"];
        v.sort_by(|a, b| natural_cmp(a, b));
        assert_eq!(v, ["f.png", "f1.png", "f2.png", "f02.png", "f10.png", "g.png"]);
    }

    #[test]
    fn bad_fps_and_paths_are_errors() {
        let e = Frames::open(Path::new("."), 0.0, None).err().unwrap();
        assert!(e.to_string().contains("above 0"), "{e}");
        let e = Frames::open(Path::new("/nonexistent/video.mkv"), 240.0, None)
            .err()
            .unwrap();
        assert!(e.to_string().contains("no such folder"), "{e}");
    }

    #[test]
    fn missing_ffmpeg_is_named() {
        let d = std::env::temp_dir().join(format!("pamkit-frames-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let f = d.join("clip.mkv");
        std::fs::write(&f, b"not a video").unwrap();
        let tools = Tools {
            ffmpeg: "pamkit-no-such-ffmpeg".into(),
            ffprobe: "pamkit-no-such-ffprobe".into(),
        };
        let e = Frames::open_with(&f, 240.0, None, &tools).err().unwrap().to_string();
        assert!(e.contains("ffprobe is not installed") && e.contains("--size"), "{e}");
        let e = Frames::open_with(&f, 240.0, Some((64, 48)), &tools)
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("`ffmpeg` command-line tool, which is not installed"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }
}
