//! Checkerboards: the board's geometry and colours, synthetic board images and corner
//! detection.
//!
//! A board has `cols × rows` inner corners (the corners where four squares meet) spaced
//! `square_m` metres apart, so `(cols + 1) × (rows + 1)` squares. In the board frame the inner
//! corner in column `i` and row `j` is at `(i·square, j·square, 0)`, and corners are numbered
//! row by row, `k = j·cols + i` (OpenCV's order). The square diagonally between corners 0 and
//! `cols + 1` is black; the camera looks at the printed side, which faces −z.

pub mod detect;
pub mod synth;

use nalgebra::Vector3;

/// A checkerboard: inner-corner counts and square size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Board {
    /// Inner corners along the board's x axis (a row).
    pub cols: usize,
    /// Inner corners along the board's y axis (a column).
    pub rows: usize,
    /// Side of one square (m).
    pub square_m: f64,
}

/// A board specification that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BoardError {
    /// The size is not `COLSxROWS` with both at least 2.
    #[error("board size {0:?}: expected inner corners as COLSxROWS, e.g. 9x6, each at least 2 and at most 100")]
    Size(String),
    /// The square size is not positive and finite.
    #[error("square size {0} m: expected a positive length")]
    Square(f64),
}

impl Board {
    /// A board of `cols × rows` inner corners with squares of `square_m` metres.
    pub fn new(cols: usize, rows: usize, square_m: f64) -> Result<Board, BoardError> {
        if !(2..=100).contains(&cols) || !(2..=100).contains(&rows) {
            return Err(BoardError::Size(format!("{cols}x{rows}")));
        }
        if !(square_m.is_finite() && square_m > 0.0) {
            return Err(BoardError::Square(square_m));
        }
        Ok(Board { cols, rows, square_m })
    }

    /// Parse the inner-corner counts `"9x6"` (also `9X6`, `9×6`) into `(cols, rows)`.
    pub fn parse_size(s: &str) -> Result<(usize, usize), BoardError> {
        let bad = || BoardError::Size(s.to_string());
        let t = s.trim();
        let (a, b) = t.split_once(['x', 'X', '×']).ok_or_else(bad)?;
        let cols: usize = a.trim().parse().map_err(|_| bad())?;
        let rows: usize = b.trim().parse().map_err(|_| bad())?;
        if !(2..=100).contains(&cols) || !(2..=100).contains(&rows) {
            return Err(bad());
        }
        Ok((cols, rows))
    }

    /// Number of inner corners.
    pub fn n_corners(&self) -> usize {
        self.cols * self.rows
    }

    /// The inner corners in the board frame (m), numbered row by row.
    pub fn corners(&self) -> Vec<Vector3<f64>> {
        (0..self.rows)
            .flat_map(|j| {
                (0..self.cols).map(move |i| Vector3::new(i as f64 * self.square_m, j as f64 * self.square_m, 0.0))
            })
            .collect()
    }

    /// What the board shows at board-frame point (x, y) (m): black or white square, the white
    /// paper margin (`margin` squares wide around the pattern), or nothing (off the paper).
    pub fn surface_at(&self, x_m: f64, y_m: f64, margin: f64) -> Surface {
        let (a, b) = ((x_m / self.square_m).floor() + 1.0, (y_m / self.square_m).floor() + 1.0);
        let (na, nb) = (self.cols as f64, self.rows as f64);
        if (0.0..=na).contains(&a) && (0.0..=nb).contains(&b) {
            // Square (a, b) is black when a + b is even.
            if (a as i64 + b as i64) % 2 == 0 {
                Surface::Black
            } else {
                Surface::White
            }
        } else {
            let (u, v) = (x_m / self.square_m, y_m / self.square_m);
            if u >= -1.0 - margin && u <= na + margin && v >= -1.0 - margin && v <= nb + margin {
                Surface::White
            } else {
                Surface::Off
            }
        }
    }
}

/// What a board-frame point shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Surface {
    /// A black square.
    Black,
    /// A white square or the white margin.
    White,
    /// Beyond the paper.
    Off,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_board_sizes_and_rejects_bad_ones() {
        assert_eq!(Board::parse_size("9x6"), Ok((9, 6)));
        assert_eq!(Board::parse_size(" 7 X 5 "), Ok((7, 5)));
        for bad in ["9", "9x", "x6", "9x1", "ax6", "9x6x2", "-9x6", ""] {
            let e = Board::parse_size(bad).unwrap_err().to_string();
            assert!(e.contains("COLSxROWS"), "{bad}: {e}");
        }
        assert!(Board::new(9, 6, 0.0).is_err());
    }

    #[test]
    fn corner_numbering_and_colours() {
        let b = Board::new(9, 6, 0.025).unwrap();
        let c = b.corners();
        assert_eq!(c.len(), 54);
        assert_eq!(c[1], Vector3::new(0.025, 0.0, 0.0));
        assert_eq!(c[9], Vector3::new(0.0, 0.025, 0.0));
        // The square between corners 0 and 10 is black, its neighbours white.
        assert_eq!(b.surface_at(0.0125, 0.0125, 0.5), Surface::Black);
        assert_eq!(b.surface_at(0.0375, 0.0125, 0.5), Surface::White);
        assert_eq!(b.surface_at(-0.0125, -0.0125, 0.5), Surface::Black);
        assert_eq!(b.surface_at(-0.03, 0.0, 0.5), Surface::White);
        assert_eq!(b.surface_at(-0.1, 0.0, 0.5), Surface::Off);
    }
}
