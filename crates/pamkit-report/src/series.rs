//! What a line plot draws: a [`Series`] of points in a [`LineStyle`], and annotated points ([`Marker`]).

/// How a series is drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LineStyle {
    /// A solid line.
    #[default]
    Solid,
    /// A dashed line.
    Dashed,
    /// A dotted line.
    Dotted,
    /// Markers only (one per point), no line.
    Markers,
    /// A solid line with a marker on every point.
    LineAndMarkers,
}

/// One curve of a [`LinePlot`](crate::LinePlot). Points whose coordinates are not finite (or not positive on a log
/// axis) break the line there.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend text; a series with an empty label gets no legend entry.
    pub label: String,
    /// The `(x, y)` points in drawing order.
    pub points: Vec<(f64, f64)>,
    /// How the series is drawn.
    pub style: LineStyle,
}

impl Series {
    /// A solid series from points.
    pub fn new(label: &str, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.to_string(),
            points,
            style: LineStyle::Solid,
        }
    }

    /// A solid series from separate x and y columns (the shorter one decides the length).
    pub fn from_xy(label: &str, x: &[f64], y: &[f64]) -> Self {
        Self::new(label, x.iter().copied().zip(y.iter().copied()).collect())
    }

    /// The same series drawn with `style`.
    pub fn style(mut self, style: LineStyle) -> Self {
        self.style = style;
        self
    }
}

/// An annotated point, e.g. the optimum of a design sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Marker {
    /// x in data units.
    pub x: f64,
    /// y in data units.
    pub y: f64,
    /// Text written next to the point (may be empty).
    pub label: String,
}

impl Marker {
    /// A marker at `(x, y)` with `label`.
    pub fn new(x: f64, y: f64, label: &str) -> Self {
        Self {
            x,
            y,
            label: label.to_string(),
        }
    }
}
