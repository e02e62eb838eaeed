//! Marker tracking: per-marker HSV windows in OpenCV units read from a `markers.toml`, blobs by
//! connected components with sub-pixel centroids, frame-to-frame association in a region of
//! interest, and QA overlay images. Missing or ambiguous markers are flagged and dropped.

pub mod blob;
pub mod hsv;
pub mod markers_file;
pub mod overlay;
pub mod tracker;

pub use blob::Blob;
pub use hsv::{Hsv, HsvWindow};
pub use markers_file::{MarkerSpec, MarkersFileError, parse_markers, read_markers};
pub use tracker::{FrameTrack, MarkerTrack, Roi, TrackOptions, Tracker};

#[cfg(test)]
mod tests;
