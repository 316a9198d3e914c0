//! The farm's messages as bytes: little-endian fixed-width fields, lengths before sequences, one
//! tag byte per message. Both ends are the same binary, but a message is still checked as it is
//! read (a short or malformed one is an error, never a panic).

use super::TilePixels;
use super::mimd::TileDone;
use super::{Options, Precision, Technique};
use crate::aggregate::{Accel, BvhInfo};
use crate::scene::{ObjectId, Rect};
use crate::trace::{Limits, RayCount};
use crate::waves::{LaneUse, Secondary};

/// One tile to render: its index in the image's tiles, and the SIMD phase's ids for its pixels
/// (row-major; heterogeneous technique only, else empty).
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Item {
    pub index: u32,
    pub ids: Vec<i32>,
}

/// From the master to a worker.
#[derive(Debug)]
pub(super) enum ToWorker {
    /// Render tiles with these options (as many as are handed out) until an empty [`Tiles`].
    ///
    /// [`Tiles`]: ToWorker::Tiles
    Job(Options),
    /// Tiles to render; empty when the job has none left.
    Tiles(Vec<Item>),
    /// No more jobs: `ok` false when the run failed (the worker exits non-zero).
    Finish { ok: bool },
}

/// What a worker rank did in one job.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct Load {
    /// Pool threads.
    pub threads: u32,
    /// Tiles rendered.
    pub tiles: u32,
    /// Time its threads spent rendering tiles, summed, ms.
    pub busy_ms: f64,
}

/// From a worker to the master.
#[derive(Debug)]
pub(super) enum ToMaster {
    /// Ready for a job's first tiles: up to `n` of them, for `threads` pool threads.
    Want { n: u32, threads: u32 },
    /// A rendered tile (each one answered with more tiles, or none).
    Done { index: u32, pixels: TilePixels, done: TileDone },
    /// The job's last tile is rendered.
    Bye { load: Load, lanes: Option<LaneUse>, bvh: Option<BvhInfo> },
    /// The job failed on this rank.
    Failed(String),
}

/// Appends fields to a message.
#[derive(Default)]
pub(crate) struct Writer(pub Vec<u8>);

impl Writer {
    pub fn u8(&mut self, v: u8) -> &mut Self {
        self.0.push(v);
        self
    }
    pub fn u32(&mut self, v: u32) -> &mut Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    pub fn u64(&mut self, v: u64) -> &mut Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    pub fn f64(&mut self, v: f64) -> &mut Self {
        self.u64(v.to_bits())
    }
    pub fn bytes(&mut self, b: &[u8]) -> &mut Self {
        self.u64(b.len() as u64);
        self.0.extend_from_slice(b);
        self
    }
    fn i32s(&mut self, v: &[i32]) -> &mut Self {
        self.u64(v.len() as u64);
        v.iter().for_each(|x| self.0.extend_from_slice(&x.to_le_bytes()));
        self
    }
    fn f32s(&mut self, v: &[f32]) -> &mut Self {
        self.u64(v.len() as u64);
        v.iter().for_each(|x| self.0.extend_from_slice(&x.to_le_bytes()));
        self
    }
}

/// Reads a message's fields in order.
pub(crate) struct Reader<'a> {
    rest: &'a [u8],
}

impl<'a> Reader<'a> {
    pub fn new(b: &'a [u8]) -> Self {
        Reader { rest: b }
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if self.rest.len() < n {
            return Err(format!("a farm message ended early ({} bytes short)", n - self.rest.len()));
        }
        let (a, b) = self.rest.split_at(n);
        self.rest = b;
        Ok(a)
    }
    fn array<const N: usize>(&mut self) -> Result<[u8; N], String> {
        Ok(self.take(N)?.try_into().expect("take gives N bytes"))
    }
    pub fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    pub fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.array()?))
    }
    pub fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.array()?))
    }
    pub fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }
    /// A length, refused when the rest of the message cannot hold that many `size`-byte items.
    fn len(&mut self, size: usize) -> Result<usize, String> {
        let n = self.u64()?;
        match usize::try_from(n) {
            Ok(n) if n.checked_mul(size).is_some_and(|b| b <= self.rest.len()) => Ok(n),
            _ => Err(format!("a farm message names {n} items but holds {} bytes", self.rest.len())),
        }
    }
    pub fn bytes(&mut self) -> Result<&'a [u8], String> {
        let n = self.len(1)?;
        self.take(n)
    }
    fn i32s(&mut self) -> Result<Vec<i32>, String> {
        let n = self.len(4)?;
        Ok(self
            .take(4 * n)?
            .chunks_exact(4)
            .map(|c| i32::from_le_bytes(c.try_into().expect("4 bytes")))
            .collect())
    }
    fn f32s(&mut self) -> Result<Vec<f32>, String> {
        let n = self.len(4)?;
        Ok(self
            .take(4 * n)?
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes(c.try_into().expect("4 bytes")))
            .collect())
    }
    /// The end of the message: nothing may follow.
    pub fn end(&self) -> Result<(), String> {
        if self.rest.is_empty() {
            Ok(())
        } else {
            Err(format!("{} stray bytes after a farm message", self.rest.len()))
        }
    }
}

/// Object ids as a kernel writes them, refused where one names no object, none or deferred.
fn ids(v: Vec<i32>) -> Result<Vec<i32>, String> {
    match v.iter().find(|&&i| i < -2) {
        Some(i) => Err(format!("object id {i} in a farm message")),
        None => Ok(v),
    }
}

fn put_options(w: &mut Writer, o: &Options) {
    let technique = match o.technique {
        Technique::Homogeneous => 0,
        Technique::Heterogeneous => 1,
        Technique::TiledSimd => 2,
        Technique::Reference => 3,
    };
    w.u8(technique).u8(u8::from(o.precision == Precision::F64)).u64(o.tile as u64);
    w.u64(o.threads.map_or(0, |t| t as u64 + 1));
    w.u32(o.limits.max_depth).f64(o.limits.threshold);
    w.u8(match o.accel {
        Accel::Auto => 0,
        Accel::Exhaustive => 1,
        Accel::Bvh => 2,
    });
    w.u8(u8::from(o.secondary == Secondary::Scalar));
}

fn get_options(r: &mut Reader<'_>) -> Result<Options, String> {
    let technique = match r.u8()? {
        0 => Technique::Homogeneous,
        1 => Technique::Heterogeneous,
        2 => Technique::TiledSimd,
        3 => Technique::Reference,
        t => return Err(format!("technique {t} in a farm message")),
    };
    let precision = if r.u8()? == 1 { Precision::F64 } else { Precision::F32 };
    let tile = usize::try_from(r.u64()?).map_err(|e| e.to_string())?;
    let threads = match r.u64()? {
        0 => None,
        t => Some(usize::try_from(t - 1).map_err(|e| e.to_string())?),
    };
    let limits = Limits { max_depth: r.u32()?, threshold: r.f64()? };
    let accel = match r.u8()? {
        0 => Accel::Auto,
        1 => Accel::Exhaustive,
        2 => Accel::Bvh,
        a => return Err(format!("acceleration {a} in a farm message")),
    };
    let secondary = if r.u8()? == 1 { Secondary::Scalar } else { Secondary::Lanes };
    Ok(Options { technique, precision, tile, threads, limits, accel, secondary })
}

impl ToWorker {
    pub fn encode(&self) -> Vec<u8> {
        let mut w = Writer::default();
        match self {
            ToWorker::Job(o) => {
                w.u8(0);
                put_options(&mut w, o);
            }
            ToWorker::Tiles(items) => {
                w.u8(1).u64(items.len() as u64);
                for it in items {
                    w.u32(it.index).i32s(&it.ids);
                }
            }
            ToWorker::Finish { ok } => {
                w.u8(2).u8(u8::from(*ok));
            }
        }
        w.0
    }

    pub fn decode(b: &[u8]) -> Result<ToWorker, String> {
        let mut r = Reader::new(b);
        let m = match r.u8()? {
            0 => ToWorker::Job(get_options(&mut r)?),
            1 => {
                let n = r.len(12)?;
                let mut items = Vec::with_capacity(n);
                for _ in 0..n {
                    items.push(Item { index: r.u32()?, ids: ids(r.i32s()?)? });
                }
                ToWorker::Tiles(items)
            }
            2 => ToWorker::Finish { ok: r.u8()? == 1 },
            t => return Err(format!("message {t} from the master is unknown")),
        };
        r.end()?;
        Ok(m)
    }
}

fn put_rect(w: &mut Writer, r: Rect) {
    for v in [r.x0, r.y0, r.w, r.h] {
        w.u64(v as u64);
    }
}

fn get_rect(r: &mut Reader<'_>) -> Result<Rect, String> {
    let mut v = [0usize; 4];
    for x in &mut v {
        *x = usize::try_from(r.u64()?).map_err(|e| e.to_string())?;
    }
    Ok(Rect { x0: v[0], y0: v[1], w: v[2], h: v[3] })
}

fn put_rays(w: &mut Writer, c: &RayCount) {
    for v in [c.primary, c.secondary, c.shadow, c.refraction, c.deferred] {
        w.u64(v);
    }
}

fn get_rays(r: &mut Reader<'_>) -> Result<RayCount, String> {
    Ok(RayCount {
        primary: r.u64()?,
        secondary: r.u64()?,
        shadow: r.u64()?,
        refraction: r.u64()?,
        deferred: r.u64()?,
    })
}

impl ToMaster {
    pub fn encode(&self) -> Vec<u8> {
        let mut w = Writer::default();
        match self {
            ToMaster::Want { n, threads } => {
                w.u8(0).u32(*n).u32(*threads);
            }
            ToMaster::Done { index, pixels, done } => {
                w.u8(1).u32(*index);
                put_rect(&mut w, pixels.rect);
                w.f32s(pixels.rgb.as_flattened());
                w.i32s(&pixels.ids.iter().map(|i| i.lane()).collect::<Vec<_>>());
                w.f32s(&pixels.depth);
                put_rays(&mut w, &done.rays);
                w.u8(u8::from(done.degenerate)).f64(done.primary_ms).f64(done.secondary_ms);
            }
            ToMaster::Bye { load, lanes, bvh } => {
                w.u8(2).u32(load.threads).u32(load.tiles).f64(load.busy_ms);
                match lanes {
                    Some(l) => w.u8(1).u64(l.rays).u64(l.slots).u64(l.calls).u64(l.deferred),
                    None => w.u8(0),
                };
                match bvh {
                    Some(b) => w
                        .u8(1)
                        .u64(b.nodes as u64)
                        .u64(b.objects as u64)
                        .u64(b.unbounded as u64)
                        .u64(b.bytes as u64)
                        .f64(b.build_seconds),
                    None => w.u8(0),
                };
            }
            ToMaster::Failed(e) => {
                w.u8(3).bytes(e.as_bytes());
            }
        }
        w.0
    }

    pub fn decode(b: &[u8]) -> Result<ToMaster, String> {
        let mut r = Reader::new(b);
        let size = |v: u64| usize::try_from(v).map_err(|e| e.to_string());
        let m = match r.u8()? {
            0 => ToMaster::Want { n: r.u32()?, threads: r.u32()? },
            1 => {
                let index = r.u32()?;
                let rect = get_rect(&mut r)?;
                let rgb = r.f32s()?;
                let lane_ids = ids(r.i32s()?)?;
                let depth = r.f32s()?;
                let n = rect.w.checked_mul(rect.h).ok_or("a tile too large")?;
                if rgb.len() != 3 * n || lane_ids.len() != n || depth.len() != n {
                    return Err(format!("a {}x{} tile's pixels do not match its size", rect.w, rect.h));
                }
                let pixels = TilePixels {
                    rect,
                    rgb: rgb.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
                    ids: lane_ids.into_iter().map(ObjectId::from_lane).collect(),
                    depth,
                };
                let rays = get_rays(&mut r)?;
                let done =
                    TileDone { rays, degenerate: r.u8()? == 1, primary_ms: r.f64()?, secondary_ms: r.f64()? };
                ToMaster::Done { index, pixels, done }
            }
            2 => {
                let load = Load { threads: r.u32()?, tiles: r.u32()?, busy_ms: r.f64()? };
                let lanes = match r.u8()? {
                    1 => {
                        Some(LaneUse { rays: r.u64()?, slots: r.u64()?, calls: r.u64()?, deferred: r.u64()? })
                    }
                    _ => None,
                };
                let bvh = match r.u8()? {
                    1 => Some(BvhInfo {
                        nodes: size(r.u64()?)?,
                        objects: size(r.u64()?)?,
                        unbounded: size(r.u64()?)?,
                        bytes: size(r.u64()?)?,
                        build_seconds: r.f64()?,
                    }),
                    _ => None,
                };
                ToMaster::Bye { load, lanes, bvh }
            }
            3 => ToMaster::Failed(String::from_utf8_lossy(r.bytes()?).into_owned()),
            t => return Err(format!("message {t} from a worker is unknown")),
        };
        r.end()?;
        Ok(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every message comes back as it went, and every shortened one is refused, not misread.
    #[test]
    fn messages_round_trip_and_truncations_are_refused() {
        let opts = Options {
            technique: Technique::TiledSimd,
            precision: Precision::F64,
            tile: 7,
            threads: Some(3),
            limits: Limits { max_depth: 4, threshold: 0.25 },
            accel: Accel::Bvh,
            secondary: Secondary::Scalar,
        };
        let rect = Rect { x0: 4, y0: 2, w: 2, h: 1 };
        let pixels = TilePixels {
            rect,
            rgb: vec![[0.5, -0.0, 1e-30], [f32::MAX, 2.0, 3.0]],
            ids: vec![ObjectId::object(9), ObjectId::NONE],
            depth: vec![1.5, f32::INFINITY],
        };
        let rays = RayCount { primary: 1, secondary: 2, shadow: 3, refraction: 4, deferred: 5 };
        let done = TileDone { rays, degenerate: true, primary_ms: 0.125, secondary_ms: 7.5 };
        let bvh = BvhInfo { nodes: 3, objects: 40, unbounded: 1, bytes: 999, build_seconds: 0.01 };
        let lanes = LaneUse { rays: 10, slots: 16, calls: 1, deferred: 2 };
        let to_worker = [
            ToWorker::Job(opts),
            ToWorker::Tiles(vec![Item { index: 3, ids: vec![-2, -1, 0, 5] }, Item { index: 8, ids: vec![] }]),
            ToWorker::Tiles(vec![]),
            ToWorker::Finish { ok: false },
        ];
        for m in &to_worker {
            let b = m.encode();
            assert_eq!(format!("{:?}", ToWorker::decode(&b).unwrap()), format!("{m:?}"));
            for cut in 0..b.len() {
                assert!(ToWorker::decode(&b[..cut]).is_err(), "{m:?} cut to {cut} bytes");
            }
        }
        let to_master = [
            ToMaster::Want { n: 4, threads: 2 },
            ToMaster::Done { index: 11, pixels, done },
            ToMaster::Bye {
                load: Load { threads: 2, tiles: 9, busy_ms: 3.5 },
                lanes: Some(lanes),
                bvh: Some(bvh),
            },
            ToMaster::Bye { load: Load::default(), lanes: None, bvh: None },
            ToMaster::Failed("SIMD phase: too big".into()),
        ];
        for m in &to_master {
            let b = m.encode();
            assert_eq!(format!("{:?}", ToMaster::decode(&b).unwrap()), format!("{m:?}"));
            for cut in 0..b.len() {
                assert!(ToMaster::decode(&b[..cut]).is_err(), "{m:?} cut to {cut} bytes");
            }
            let mut long = b.clone();
            long.push(0);
            assert!(ToMaster::decode(&long).is_err(), "{m:?} with a stray byte");
        }
        // An id below "deferred" is refused where it arrives.
        let bad = ToWorker::Tiles(vec![Item { index: 0, ids: vec![-3] }]).encode();
        assert!(ToWorker::decode(&bad).unwrap_err().contains("object id -3"));
    }
}
