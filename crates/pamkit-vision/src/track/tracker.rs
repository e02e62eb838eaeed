//! Frame-to-frame marker tracking. Detection is per frame and independent, so batches of frames
//! are searched in parallel (rayon) over the whole frame; association is then sequential: a
//! marker seen in the previous frame takes the one blob whose centroid lies in a region of
//! interest (ROI) around its previous position, a marker not seen takes the one blob in the
//! whole frame. No blob, or two or more, flags the marker for that frame and drops it (its
//! next frame searches the whole frame again): nothing is guessed.

use super::blob::{Blob, HsvFrame, find_blobs};
use super::markers_file::MarkerSpec;
use crate::frames::Frame;
use rayon::prelude::*;

/// Default half-side of the ROI (px).
pub const DEFAULT_ROI_HALF_PX: f64 = 40.0;

/// Tracking settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackOptions {
    /// Half-side of the square ROI around the previous position (px).
    pub roi_half_px: f64,
}

impl Default for TrackOptions {
    fn default() -> Self {
        TrackOptions {
            roi_half_px: DEFAULT_ROI_HALF_PX,
        }
    }
}

/// A rectangle of the image (px, inclusive bounds, pixel centres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Roi {
    /// Left (px).
    pub x0_px: f64,
    /// Top (px).
    pub y0_px: f64,
    /// Right (px).
    pub x1_px: f64,
    /// Bottom (px).
    pub y1_px: f64,
}

impl Roi {
    /// Whether a point lies inside.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        p[0] >= self.x0_px && p[0] <= self.x1_px && p[1] >= self.y0_px && p[1] <= self.y1_px
    }
}

/// One marker in one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerTrack {
    /// Its centroid (px), `None` when it is dropped for this frame.
    pub centroid_px: Option<[f64; 2]>,
    /// Its blob's area (px), 0 when dropped.
    pub area_px: usize,
    /// The ROI searched, `None` for the whole frame.
    pub roi: Option<Roi>,
    /// Why it was dropped (`None` when tracked).
    pub flag: Option<String>,
}

/// Every marker in one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameTrack {
    /// Frame number, from 0.
    pub index: usize,
    /// Capture time (s).
    pub time_s: f64,
    /// Per marker, in the order of the markers file.
    pub markers: Vec<MarkerTrack>,
}

/// Tracking state across frames.
#[derive(Debug, Clone)]
pub struct Tracker {
    markers: Vec<MarkerSpec>,
    opts: TrackOptions,
    last_px: Vec<Option<[f64; 2]>>,
}

impl Tracker {
    /// A tracker of `markers`, none seen yet.
    pub fn new(markers: Vec<MarkerSpec>, opts: TrackOptions) -> Tracker {
        let n = markers.len();
        Tracker {
            markers,
            opts,
            last_px: vec![None; n],
        }
    }

    /// The markers tracked.
    pub fn markers(&self) -> &[MarkerSpec] {
        &self.markers
    }

    /// Every blob of every marker's colour in one frame (whole frame), per marker.
    pub fn detect(&self, frame: &Frame) -> Vec<Vec<Blob>> {
        let hsv = HsvFrame::new(&frame.image);
        self.markers.iter().map(|m| find_blobs(&hsv, m)).collect()
    }

    /// Associate one frame's blobs (from [`Tracker::detect`]) with the markers, in frame order.
    pub fn associate(&mut self, frame: &Frame, blobs: &[Vec<Blob>]) -> FrameTrack {
        let (w, h) = (f64::from(frame.image.width()), f64::from(frame.image.height()));
        let r = self.opts.roi_half_px;
        let mut out = Vec::with_capacity(self.markers.len());
        for (k, last) in self.last_px.iter_mut().enumerate() {
            let roi = last.map(|[u, v]| Roi {
                x0_px: (u - r).max(0.0),
                y0_px: (v - r).max(0.0),
                x1_px: (u + r).min(w - 1.0),
                y1_px: (v + r).min(h - 1.0),
            });
            let found: Vec<&Blob> = blobs
                .get(k)
                .map(|b| {
                    b.iter()
                        .filter(|b| roi.is_none_or(|r| r.contains(b.centroid_px)))
                        .collect()
                })
                .unwrap_or_default();
            let place = match &roi {
                None => "the whole frame".to_string(),
                Some(r) => format!(
                    "the ROI x {:.0}-{:.0} px y {:.0}-{:.0} px",
                    r.x0_px, r.x1_px, r.y0_px, r.y1_px
                ),
            };
            let track = match found.as_slice() {
                [b] => MarkerTrack {
                    centroid_px: Some(b.centroid_px),
                    area_px: b.area_px,
                    roi,
                    flag: None,
                },
                [] => MarkerTrack {
                    centroid_px: None,
                    area_px: 0,
                    roi,
                    flag: Some(format!("missing: no blob of its colour in {place}")),
                },
                many => {
                    let at: Vec<String> = many
                        .iter()
                        .map(|b| format!("({:.1} {:.1})", b.centroid_px[0], b.centroid_px[1]))
                        .collect();
                    MarkerTrack {
                        centroid_px: None,
                        area_px: 0,
                        roi,
                        flag: Some(format!(
                            "ambiguous: {} blobs of its colour in {place} at {} px",
                            many.len(),
                            at.join(" ")
                        )),
                    }
                }
            };
            *last = track.centroid_px;
            out.push(track);
        }
        FrameTrack {
            index: frame.index,
            time_s: frame.time_s,
            markers: out,
        }
    }

    /// Track a batch of consecutive frames: detection in parallel, association in order.
    pub fn track_batch(&mut self, frames: &[Frame]) -> Vec<FrameTrack> {
        let blobs: Vec<Vec<Vec<Blob>>> = frames.par_iter().map(|f| self.detect(f)).collect();
        frames.iter().zip(&blobs).map(|(f, b)| self.associate(f, b)).collect()
    }
}
