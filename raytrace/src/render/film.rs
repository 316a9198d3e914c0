//! The film: the frame a render writes (linear RGB, object ids, depths), and views of one tile
//! each ([`Tiles`]) that workers write into in place.

use crate::math::{Real, V3};
use crate::scene::{ObjectId, Rect, Scene, Tiles};

/// A rendered image and its per-pixel outputs.
#[derive(Clone, Debug)]
pub struct Frame {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Linear RGB, row-major from the top-left.
    pub rgb: Vec<[f32; 3]>,
    /// Object id of each primary ray's first hit ([`ObjectId::NONE`] for none).
    pub ids: Vec<ObjectId>,
    /// Distance to each primary ray's first hit along its unit direction, +inf for none.
    pub depth: Vec<f32>,
}

/// The scene's background as a pixel stores it (rounded to f32).
fn background_rgb(scene: &Scene) -> [f32; 3] {
    [scene.background.x as f32, scene.background.y as f32, scene.background.z as f32]
}

impl Frame {
    /// A frame of background pixels that no ray hit, the size of the scene's image.
    pub fn background(scene: &Scene) -> Frame {
        let (w, h) = (scene.camera.width, scene.camera.height);
        let b = background_rgb(scene);
        Frame {
            width: w,
            height: h,
            rgb: vec![b; w * h],
            ids: vec![ObjectId::NONE; w * h],
            depth: vec![f32::INFINITY; w * h],
        }
    }

    /// A frame the size of the scene's image whose every pixel its tiles' views will write
    /// ([`TileView::set`], [`TileView::fill_background`]) before anything reads it: until then
    /// each pixel is zero (black, object 0, depth 0). Fresh zeroed memory, which the system maps
    /// page by page as it is first written: the workers writing their tiles take those page
    /// faults on their own threads, beside their work, instead of one thread taking them all
    /// before the work starts, as filling a [`Frame::background`] does (20 bytes a pixel: 6 MB
    /// for 640 x 480, about 4 ms of one thread's page faults on the machine measured,
    /// BENCHMARKS.md).
    pub fn unwritten(scene: &Scene) -> Frame {
        let n = scene.camera.width * scene.camera.height;
        Frame {
            width: scene.camera.width,
            height: scene.camera.height,
            rgb: bytemuck::zeroed_vec(n),
            ids: bytemuck::zeroed_vec(n),
            depth: bytemuck::zeroed_vec(n),
        }
    }

    /// The fraction of pixels whose primary ray hits an object.
    pub fn occupancy(&self) -> f64 {
        self.ids.iter().filter(|i| i.is_object()).count() as f64 / self.ids.len() as f64
    }

    /// Views of every tile of `tiles` (which must be this frame's), in tile order, each writing
    /// its own pixels in place.
    ///
    /// # Panics
    /// When `tiles` is not of this frame's size.
    pub fn tile_views(&mut self, tiles: &Tiles) -> Vec<TileView<'_>> {
        assert_eq!((tiles.width, tiles.height), (self.width, self.height), "the tiles are not the frame's");
        let (across, side, w) = (tiles.across(), tiles.side, self.width);
        let mut views: Vec<TileView<'_>> =
            (0..tiles.count()).map(|i| TileView::empty(tiles.rect(i))).collect();
        let rows = self.rgb.chunks_mut(w).zip(self.ids.chunks_mut(w)).zip(self.depth.chunks_mut(w));
        for (y, ((mut rgb, mut ids), mut depth)) in rows.enumerate() {
            for tx in 0..across {
                let n = side.min(rgb.len());
                let (a, r) = std::mem::take(&mut rgb).split_at_mut(n);
                let (b, i) = std::mem::take(&mut ids).split_at_mut(n);
                let (c, d) = std::mem::take(&mut depth).split_at_mut(n);
                (rgb, ids, depth) = (r, i, d);
                let v = &mut views[(y / side) * across + tx];
                v.rgb.push(a);
                v.ids.push(b);
                v.depth.push(c);
            }
        }
        views
    }
}

/// One tile's pixels held apart from any frame (a worker rank's, sent to the master whole),
/// row-major within the tile.
#[derive(Clone, Debug, PartialEq)]
pub struct TilePixels {
    /// Which pixels.
    pub rect: Rect,
    /// Linear RGB.
    pub rgb: Vec<[f32; 3]>,
    /// Object ids of the primary rays' first hits.
    pub ids: Vec<ObjectId>,
    /// Hit distances, +inf for none.
    pub depth: Vec<f32>,
}

impl TilePixels {
    /// Background pixels for `rect`, as [`Frame::background`] starts.
    pub fn background(scene: &Scene, rect: Rect) -> TilePixels {
        let n = rect.w * rect.h;
        let b = background_rgb(scene);
        TilePixels { rect, rgb: vec![b; n], ids: vec![ObjectId::NONE; n], depth: vec![f32::INFINITY; n] }
    }

    /// A view that writes these pixels.
    pub fn view(&mut self) -> TileView<'_> {
        let w = self.rect.w.max(1);
        TileView {
            rect: self.rect,
            rgb: self.rgb.chunks_mut(w).collect(),
            ids: self.ids.chunks_mut(w).collect(),
            depth: self.depth.chunks_mut(w).collect(),
        }
    }
}

impl Frame {
    /// Copies a tile's pixels into the frame.
    ///
    /// # Panics
    /// When the tile lies outside the frame or its buffers are not its rectangle's size.
    pub fn put(&mut self, tile: &TilePixels) {
        let r = tile.rect;
        assert!(r.x0 + r.w <= self.width && r.y0 + r.h <= self.height, "tile {r:?} outside the frame");
        assert!(
            [tile.rgb.len(), tile.ids.len(), tile.depth.len()].iter().all(|&n| n == r.w * r.h),
            "tile {r:?}: buffers of the wrong size"
        );
        for row in 0..r.h {
            let (at, from) = ((r.y0 + row) * self.width + r.x0, row * r.w);
            self.rgb[at..at + r.w].copy_from_slice(&tile.rgb[from..from + r.w]);
            self.ids[at..at + r.w].copy_from_slice(&tile.ids[from..from + r.w]);
            self.depth[at..at + r.w].copy_from_slice(&tile.depth[from..from + r.w]);
        }
    }
}

/// One tile's pixels of a [`Frame`], written in place by the worker that owns the tile.
#[derive(Debug)]
pub struct TileView<'a> {
    /// Which pixels.
    pub rect: Rect,
    rgb: Vec<&'a mut [[f32; 3]]>,
    ids: Vec<&'a mut [ObjectId]>,
    depth: Vec<&'a mut [f32]>,
}

impl<'a> TileView<'a> {
    fn empty(rect: Rect) -> TileView<'a> {
        TileView {
            rect,
            rgb: Vec::with_capacity(rect.h),
            ids: Vec::with_capacity(rect.h),
            depth: Vec::with_capacity(rect.h),
        }
    }

    /// Sets pixel `(x, y)` (image coordinates, inside the tile): its colour (rounded to f32) and
    /// its primary ray's first hit, object and distance, if any (else [`ObjectId::NONE`] and
    /// +inf).
    #[inline]
    pub fn set<R: Real>(&mut self, (x, y): (usize, usize), colour: V3<R>, hit: Option<(usize, R)>) {
        let (i, j) = (y - self.rect.y0, x - self.rect.x0);
        self.rgb[i][j] = [colour.x.f64() as f32, colour.y.f64() as f32, colour.z.f64() as f32];
        (self.ids[i][j], self.depth[i][j]) = match hit {
            Some((object, t)) => (ObjectId::object(object), t.f64() as f32),
            None => (ObjectId::NONE, f32::INFINITY),
        };
    }

    /// Sets every pixel of the tile to the scene's background, hit by nothing (as
    /// [`Frame::background`] starts them).
    pub fn fill_background(&mut self, scene: &Scene) {
        let b = background_rgb(scene);
        for ((rgb, ids), depth) in self.rgb.iter_mut().zip(&mut self.ids).zip(&mut self.depth) {
            rgb.fill(b);
            ids.fill(ObjectId::NONE);
            depth.fill(f32::INFINITY);
        }
    }

    /// Whether no primary ray in the tile hit an object (so far).
    pub fn degenerate(&self) -> bool {
        self.ids.iter().all(|row| row.iter().all(|id| !id.is_object()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A frame of unwritten pixels, its tiles written by `set` (half the pixels hit, half not)
    /// or `fill_background`, holds every pixel's colour, id and depth as written, the pixels no
    /// ray hit and the filled tiles' as the scene's background (checked pixel by pixel against
    /// the values each pixel was given).
    #[test]
    fn an_unwritten_frame_is_whole_once_its_views_are_written() {
        let mut scene = Scene::default_scene();
        (scene.camera.width, scene.camera.height) = (13, 7);
        let bg = [scene.background.x as f32, scene.background.y as f32, scene.background.z as f32];
        let tiles = Tiles::new(13, 7, 4);
        let mut frame = Frame::unwritten(&scene);
        for (i, mut v) in frame.tile_views(&tiles).into_iter().enumerate() {
            if i % 3 == 2 {
                v.fill_background(&scene);
                continue;
            }
            for (x, y) in v.rect.pixels() {
                let hit = ((x + y) % 2 == 0).then_some((x, y as f32 + 0.5));
                v.set((x, y), V3::new(x as f32, y as f32, 0.5), hit);
            }
        }
        for i in 0..tiles.count() {
            for (x, y) in tiles.rect(i).pixels() {
                let p = y * 13 + x;
                let want = if i % 3 == 2 {
                    (bg, ObjectId::NONE, f32::INFINITY)
                } else if (x + y) % 2 == 0 {
                    ([x as f32, y as f32, 0.5], ObjectId::object(x), y as f32 + 0.5)
                } else {
                    ([x as f32, y as f32, 0.5], ObjectId::NONE, f32::INFINITY)
                };
                assert_eq!((frame.rgb[p], frame.ids[p], frame.depth[p]), want, "pixel ({x}, {y})");
            }
        }
    }

    /// Every pixel belongs to exactly one tile, whatever the side (sides that divide the image,
    /// that do not, and that exceed it), and a view writes only its own pixels.
    #[test]
    fn tiles_cover_the_image_once() {
        for (w, h, side) in [(7, 5, 2), (8, 8, 4), (3, 9, 10), (1, 1, 1), (33, 17, 32)] {
            let tiles = Tiles::new(w, h, side);
            let mut owner = vec![usize::MAX; w * h];
            for i in 0..tiles.count() {
                for (x, y) in tiles.rect(i).pixels() {
                    assert_eq!(owner[y * w + x], usize::MAX, "{w}x{h}/{side}: ({x}, {y}) twice");
                    owner[y * w + x] = i;
                }
            }
            assert!(owner.iter().all(|&o| o != usize::MAX), "{w}x{h}/{side}: a pixel in no tile");
            let mut frame = Frame {
                width: w,
                height: h,
                rgb: vec![[0.0; 3]; w * h],
                ids: vec![ObjectId::NONE; w * h],
                depth: vec![f32::INFINITY; w * h],
            };
            for (i, mut v) in frame.tile_views(&tiles).into_iter().enumerate() {
                assert_eq!(v.rect, tiles.rect(i));
                for (x, y) in v.rect.pixels() {
                    v.set((x, y), V3::new(i as f32, 0.0, 0.0), Some((i, 1.0f32)));
                }
            }
            for (p, &o) in owner.iter().enumerate() {
                assert_eq!(
                    (frame.rgb[p][0], frame.ids[p]),
                    (o as f32, ObjectId::object(o)),
                    "{w}x{h}/{side}: pixel {p}"
                );
            }
        }
    }
}
