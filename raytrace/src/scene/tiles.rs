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

    /// The pixels in 4 x 4 blocks, blocks row by row, each block in Z order (its 2 x 2 quads
    /// left to right, top to bottom, each quad's pixels the same way); blocks cut by the
    /// rectangle's right or bottom edge skip what falls outside. Every pixel once. Any run of
    /// 4, 8 or 16 pixels aligned in a whole block is a 2 x 2, 4 x 2 or 4 x 4 square: the
    /// neighbourhoods a packet of secondary rays keeps together.
    pub fn pixels_in_blocks(self) -> BlockPixels {
        BlockPixels { rect: self, bx: self.x0, by: self.y0, z: 0 }
    }
}

/// [`Rect::pixels_in_blocks`]: the next pixel is `z` (a Morton code, y1 x1 y0 x0 in bits) of the
/// block whose top left is `(bx, by)`. (A plain state machine: the chain of `flat_map`s it
/// replaced cost about 1% of a one-thread render of the built-in scene in a profile.)
#[derive(Clone, Debug)]
pub struct BlockPixels {
    rect: Rect,
    bx: usize,
    by: usize,
    z: usize,
}

impl Iterator for BlockPixels {
    type Item = (usize, usize);

    #[inline]
    fn next(&mut self) -> Option<(usize, usize)> {
        let (x1, y1) = (self.rect.x0 + self.rect.w, self.rect.y0 + self.rect.h);
        while self.by < y1 && self.rect.w > 0 {
            let z = self.z;
            let (x, y) = (self.bx + (z & 1 | (z >> 1) & 2), self.by + ((z >> 1) & 1 | (z >> 2) & 2));
            self.z += 1;
            if self.z == 16 {
                self.z = 0;
                self.bx += 4;
                if self.bx >= x1 {
                    self.bx = self.rect.x0;
                    self.by += 4;
                }
            }
            if x < x1 && y < y1 {
                return Some((x, y));
            }
        }
        None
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Every pixel once, whatever the rectangle (cut blocks on both edges, thin and empty ones);
    /// whole blocks in Z order.
    #[test]
    fn blocks_cover_the_rectangle_once() {
        for (x0, y0, w, h) in
            [(0, 0, 32, 32), (3, 5, 7, 6), (0, 0, 1, 9), (10, 0, 13, 1), (0, 0, 5, 5), (2, 2, 0, 4)]
        {
            let r = Rect { x0, y0, w, h };
            let mut got: Vec<_> = r.pixels_in_blocks().collect();
            assert_eq!(got.len(), w * h, "{r:?}");
            got.sort_unstable_by_key(|&(x, y)| (y, x));
            assert_eq!(got, r.pixels().collect::<Vec<_>>(), "{r:?}");
        }
        let first: Vec<_> = Rect { x0: 8, y0: 4, w: 8, h: 8 }.pixels_in_blocks().take(17).collect();
        let z = [(0, 0), (1, 0), (0, 1), (1, 1), (2, 0), (3, 0), (2, 1), (3, 1)];
        // The block's top two rows, then its bottom two, then the next block's first pixel.
        let want: Vec<_> = z
            .into_iter()
            .chain(z.map(|(x, y)| (x, y + 2)))
            .map(|(x, y)| (8 + x, 4 + y))
            .chain([(12, 4)])
            .collect();
        assert_eq!(first, want);
    }
}
