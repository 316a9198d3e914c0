//! The image in tiles: the one tile geometry the SIMD phase's live-tile map, the film and every
//! technique share.

/// The `side` x `side` tiles of a `width` x `height` image, row by row (the last column and row
/// may be narrower).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tiles {
    /// Image width.
    pub width: usize,
    /// Image height.
    pub height: usize,
    /// Tile side (at least 1).
    pub side: usize,
}

/// A rectangle of pixels: top-left corner and size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rect {
    /// Left column.
    pub x0: usize,
    /// Top row.
    pub y0: usize,
    /// Width.
    pub w: usize,
    /// Height.
    pub h: usize,
}

impl Rect {
    /// The pixels, row by row.
    pub fn pixels(self) -> impl Iterator<Item = (usize, usize)> {
        (self.y0..self.y0 + self.h).flat_map(move |y| (self.x0..self.x0 + self.w).map(move |x| (x, y)))
    }
}

impl Tiles {
    /// The tiles of a `width` x `height` image; a side of 0 is taken as 1.
    pub fn new(width: usize, height: usize, side: usize) -> Tiles {
        Tiles { width, height, side: side.max(1) }
    }

    /// Tiles across.
    pub fn across(&self) -> usize {
        self.width.div_ceil(self.side)
    }

    /// Tiles down.
    pub fn down(&self) -> usize {
        self.height.div_ceil(self.side)
    }

    /// How many tiles there are.
    pub fn count(&self) -> usize {
        self.across() * self.down()
    }

    /// Tile `i`'s pixels (row-major tile order).
    pub fn rect(&self, i: usize) -> Rect {
        let (x0, y0) = ((i % self.across()) * self.side, (i / self.across()) * self.side);
        Rect { x0, y0, w: self.side.min(self.width - x0), h: self.side.min(self.height - y0) }
    }
}
