//! The MIMD phase across processes: the paper's master and slaves, over any [`Link`] (MPI ranks
//! with the `mpi` feature, threads of one process for tests).
//!
//! Rank 0 is the master. It hands tiles to the worker ranks on demand (self-scheduling: a
//! worker asks for two tiles per pool thread to start with, and gets no more than its share of
//! the tiles left; every tile it sends back is answered with the next one), places the tiles it gets back in the film, and alone writes the
//! outputs. For the heterogeneous technique it first runs the SIMD phase over the whole image
//! on its own cores, as the paper's SIMD machine did, and sends each live tile with its pixels'
//! object ids (4 bytes a pixel); degenerate tiles are never sent. The workers render tiles
//! with their own thread pools, exactly as one process does, so the image is the same bit for
//! bit whatever the number of ranks.
//!
//! The reference technique is one path through one tile, so the master renders it alone.

use std::collections::VecDeque;
use std::sync::mpsc;
use std::time::Instant;

use super::mimd::{TileDone, TileJob, ms};
use super::stats::{ClusterStats, RankLoad};
use super::wire::{Item, Load, ToMaster, ToWorker};
use super::{Frame, Options, Precision, Stats, Technique, TilePixels, Tiles, checked_pool, heterogeneous};
use super::{homogeneous, render_with_progress, tiled_simd};
use crate::aggregate::BvhInfo;
use crate::scene::Scene;
use crate::simd_phase::LaneReal;
use crate::trace::{RayCount, Tracer};
use crate::waves::LaneUse;

/// How the ranks of a farm reach each other. Rank 0 is the master; messages between two ranks
/// arrive in the order they were sent.
pub trait Link {
    /// This process's rank.
    fn rank(&self) -> usize;
    /// Ranks in all, the master included.
    fn ranks(&self) -> usize;
    /// Sends a message to rank `to`.
    ///
    /// # Errors
    /// When the message cannot be sent.
    fn send(&self, to: usize, bytes: &[u8]) -> Result<(), String>;
    /// Waits for the next message to this rank from any rank: its sender and bytes.
    ///
    /// # Errors
    /// When no message can arrive (the other ranks are gone).
    fn recv(&self) -> Result<(usize, Vec<u8>), String>;
    /// The master's `bytes` on every rank (`bytes` is read on rank 0 only): sent once to each
    /// worker, point to point unless the link has a better way.
    ///
    /// # Errors
    /// As [`Link::send`] and [`Link::recv`].
    fn broadcast(&self, bytes: Vec<u8>) -> Result<Vec<u8>, String> {
        if self.rank() == 0 {
            for to in 1..self.ranks() {
                self.send(to, &bytes)?;
            }
            Ok(bytes)
        } else {
            let (from, b) = self.recv()?;
            if from != 0 {
                return Err(format!("expected the master's broadcast, got a message from rank {from}"));
            }
            Ok(b)
        }
    }
}

/// A worker's first request, in tiles per pool thread (one to render, one to start on while the
/// next is on its way).
const TILES_PER_THREAD: u32 = 2;

/// Renders on the master (rank 0), with every other rank serving tiles ([`serve`]); the
/// options' threads are each rank's. The master's own pool runs the heterogeneous technique's
/// SIMD phase. Call [`finish`] when no more renders follow.
///
/// # Errors
/// As [`render_with_progress`], and when a worker fails or a message is lost or malformed.
pub fn master(
    scene: &Scene,
    opts: &Options,
    link: &dyn Link,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(Frame, Stats), String> {
    let workers = link.ranks().saturating_sub(1);
    if workers == 0 || opts.technique == Technique::Reference {
        return render_with_progress(scene, opts, progress);
    }
    let pool = checked_pool(opts)?;
    let start = Instant::now();
    let tiles = Tiles::new(scene.camera.width, scene.camera.height, opts.tile);
    // The SIMD phase, for the technique that has one ahead of the tiles.
    let (items, simd_ms, master_bvh) = if opts.technique == Technique::Heterogeneous {
        let t0 = Instant::now();
        let (found, bvh) = pool.install(|| match opts.precision {
            Precision::F32 => simd_phase_items::<f32>(scene, opts, &tiles),
            Precision::F64 => simd_phase_items::<f64>(scene, opts, &tiles),
        })?;
        (found, ms(t0, Instant::now()), bvh)
    } else {
        ((0..tiles.count() as u32).map(|index| Item { index, ids: Vec::new() }).collect(), 0.0, None)
    };
    let farm_start = Instant::now();
    let sent = items.len();
    let mut queue: VecDeque<Item> = items.into();
    for w in 1..=workers {
        link.send(w, &ToWorker::Job(*opts).encode())?;
    }
    let mut frame = Frame::background(scene);
    let mut got = vec![false; tiles.count()];
    let (mut received, mut byes, mut idle) = (0usize, 0usize, 0.0f64);
    let mut rays = RayCount::default();
    let (mut primary_ms, mut secondary_ms, mut degenerate) = (0.0, 0.0, tiles.count() - sent);
    let mut loads = vec![Load::default(); workers];
    let (mut lanes, mut bvh): (Option<LaneUse>, Option<BvhInfo>) = (None, master_bvh);
    let hand_out = |to: usize, n: u32, queue: &mut VecDeque<Item>| {
        let batch: Vec<Item> = (0..n).map_while(|_| queue.pop_front()).collect();
        link.send(to, &ToWorker::Tiles(batch).encode())
    };
    while byes < workers {
        let t = Instant::now();
        let (from, bytes) = link.recv()?;
        idle += ms(t, Instant::now());
        if from == 0 || from > workers {
            return Err(format!("a farm message from rank {from}, which is no worker"));
        }
        match ToMaster::decode(&bytes).map_err(|e| format!("rank {from}: {e}"))? {
            ToMaster::Want { n, threads } => {
                loads[from - 1].threads = threads;
                // No more than its share of the tiles left, so that every worker starts busy.
                let share = u32::try_from(queue.len() / workers).unwrap_or(u32::MAX).max(1);
                hand_out(from, n.min(share), &mut queue)?;
            }
            ToMaster::Done { index, pixels, done } => {
                let i = index as usize;
                if i >= tiles.count() || pixels.rect != tiles.rect(i) || got[i] {
                    return Err(format!("rank {from} sent tile {index}, which it was not given"));
                }
                got[i] = true;
                frame.put(&pixels);
                received += 1;
                rays += done.rays;
                degenerate += usize::from(done.degenerate);
                (primary_ms, secondary_ms) = (primary_ms + done.primary_ms, secondary_ms + done.secondary_ms);
                hand_out(from, 1, &mut queue)?;
                progress(received, sent);
            }
            ToMaster::Bye { load, lanes: l, bvh: b } => {
                byes += 1;
                loads[from - 1] = load;
                if let Some(l) = l {
                    *lanes.get_or_insert_default() += l;
                }
                bvh = bvh.or(b);
            }
            ToMaster::Failed(e) => return Err(format!("worker rank {from}: {e}")),
        }
    }
    if received != sent {
        return Err(format!("the workers returned {received} of {sent} tiles"));
    }
    let end = Instant::now();
    let threads: usize = loads.iter().map(|l| l.threads as usize).sum();
    let (time_primary_ms, time_secondary_ms) = if opts.technique == Technique::Heterogeneous {
        rays.primary = (scene.camera.width * scene.camera.height) as u64;
        (simd_ms, ms(farm_start, end))
    } else {
        let t = threads.max(1) as f64;
        (primary_ms / t, secondary_ms / t)
    };
    let wall = ms(start, end);
    let stats = Stats {
        technique: opts.technique,
        precision: opts.precision,
        threads,
        objects: scene.objects.len(),
        occupancy: frame.occupancy(),
        tiles_total: tiles.count(),
        tiles_degenerate: degenerate,
        time_total_ms: wall,
        time_primary_ms,
        time_secondary_ms,
        rays,
        bvh,
        secondary: opts.secondary,
        lanes,
        handoff_bytes_per_pixel: opts.technique.handoff_bytes_per_pixel(),
        cluster: Some(ClusterStats {
            ranks: link.ranks(),
            workers: loads
                .iter()
                .map(|l| RankLoad {
                    threads: l.threads as usize,
                    tiles: l.tiles as usize,
                    busy_ms: l.busy_ms,
                })
                .collect(),
            master_idle_share: if wall > 0.0 { idle / wall } else { 0.0 },
        }),
    };
    Ok((frame, stats))
}

/// The SIMD phase on the master: the live tiles with their pixels' ids, and the hierarchy.
fn simd_phase_items<R: LaneReal>(
    scene: &Scene,
    opts: &Options,
    tiles: &Tiles,
) -> Result<(Vec<Item>, Option<BvhInfo>), String> {
    let tracer = Tracer::<R>::with_accel(scene, opts.limits, opts.accel);
    let found = heterogeneous::simd(&tracer, tiles)?;
    let (w, all) = (scene.camera.width, found.ids.as_slice());
    let items = (0..tiles.count())
        .filter(|&i| found.live[i])
        .map(|i| {
            let r = tiles.rect(i);
            let ids = (r.y0..r.y0 + r.h).flat_map(|y| &all[y * w + r.x0..y * w + r.x0 + r.w]).copied();
            Item { index: i as u32, ids: ids.collect() }
        })
        .collect();
    Ok((items, tracer.scene.objects.bvh_info()))
}

/// What farming a render out costs, measured piece by piece on this machine: the master's SIMD
/// phase (heterogeneous technique), each farmed tile's render on one thread with the bytes of
/// its two messages, and the master's own work per message. The input of a model of the farm
/// ([`crate::study::cluster`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Costs {
    /// The master's SIMD phase on its pool, ms (0 but for the heterogeneous technique).
    pub simd_ms: f64,
    /// A worker's setup for a job on one thread (its tracer, hierarchy and shading queues), ms.
    pub setup_ms: f64,
    /// The tiles the master hands out, in the order it does.
    pub tiles: Vec<TileCost>,
    /// The master's time to take in a tile and answer with the next (decode, place in the film,
    /// encode), ms, the mean over the tiles.
    pub serve_ms: f64,
    /// The master's time to answer a worker's first request with its tiles, ms.
    pub request_ms: f64,
    /// Bytes of a worker's first request and of an empty answer.
    pub request_bytes: usize,
}

/// One farmed tile's cost.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TileCost {
    /// Its render on one thread, ms.
    pub ms: f64,
    /// Bytes of the message that hands it out (alone).
    pub out_bytes: usize,
    /// Bytes of the message that brings it back.
    pub back_bytes: usize,
}

/// Measures a render's [`Costs`]: the SIMD phase on a pool of the options' threads, each tile
/// on one thread, in turn.
///
/// # Errors
/// As [`render_with_progress`]; the reference technique is not farmed.
pub fn costs(scene: &Scene, opts: &Options) -> Result<Costs, String> {
    if opts.technique == Technique::Reference {
        return Err("the reference is not farmed out".into());
    }
    let pool = checked_pool(opts)?;
    let one = checked_pool(&Options { threads: Some(1), ..*opts })?;
    let tiles = Tiles::new(scene.camera.width, scene.camera.height, opts.tile);
    match opts.precision {
        Precision::F32 => costs_in::<f32>(scene, opts, &tiles, &pool, &one),
        Precision::F64 => costs_in::<f64>(scene, opts, &tiles, &pool, &one),
    }
}

fn costs_in<R: LaneReal>(
    scene: &Scene,
    opts: &Options,
    tiles: &Tiles,
    pool: &rayon::ThreadPool,
    one: &rayon::ThreadPool,
) -> Result<Costs, String> {
    let t0 = Instant::now();
    let (items, simd_ms) = if opts.technique == Technique::Heterogeneous {
        let items = pool.install(|| simd_phase_items::<R>(scene, opts, tiles))?.0;
        (items, ms(t0, Instant::now()))
    } else {
        ((0..tiles.count() as u32).map(|index| Item { index, ids: Vec::new() }).collect(), 0.0)
    };
    let t = Instant::now();
    let tracer = one.install(|| Tracer::<R>::with_accel(scene, opts.limits, opts.accel));
    let job: Box<dyn TileJob> = one.install(|| -> Box<dyn TileJob> {
        match opts.technique {
            Technique::Heterogeneous => Box::new(heterogeneous::Worker::new(&tracer, opts)),
            Technique::TiledSimd => Box::new(tiled_simd::Worker::new(&tracer, opts)),
            _ => Box::new(homogeneous::Worker::new(&tracer, opts)),
        }
    });
    let setup_ms = ms(t, Instant::now());
    let mut frame = Frame::background(scene);
    let (mut out, mut serve_ms) = (Vec::with_capacity(items.len()), 0.0);
    for it in &items {
        let t = Instant::now();
        let mut pixels = TilePixels::background(scene, tiles.rect(it.index as usize));
        let done = one.install(|| job.run(&mut pixels.view(), &it.ids))?;
        let took = ms(t, Instant::now());
        let back = ToMaster::Done { index: it.index, pixels, done }.encode();
        let out_bytes = ToWorker::Tiles(vec![it.clone()]).encode().len();
        // The master's share: the tile taken in and placed, the next one sent.
        let t = Instant::now();
        let ToMaster::Done { pixels, .. } = ToMaster::decode(&back)? else {
            return Err("a tile's message decoded as another".into());
        };
        frame.put(&pixels);
        let answer = ToWorker::Tiles(vec![it.clone()]).encode();
        serve_ms += ms(t, Instant::now());
        std::hint::black_box(answer);
        out.push(TileCost { ms: took, out_bytes, back_bytes: back.len() });
    }
    let want = ToMaster::Want { n: 2, threads: 1 }.encode();
    let t = Instant::now();
    const REQUESTS: usize = 64;
    for _ in 0..REQUESTS {
        let ToMaster::Want { n, .. } = ToMaster::decode(std::hint::black_box(&want))? else {
            return Err("a request decoded as another message".into());
        };
        std::hint::black_box(ToWorker::Tiles(items.iter().take(n as usize).cloned().collect()).encode());
    }
    let request_ms = ms(t, Instant::now()) / REQUESTS as f64;
    Ok(Costs {
        simd_ms,
        setup_ms,
        serve_ms: serve_ms / items.len().max(1) as f64,
        tiles: out,
        request_ms,
        request_bytes: want.len(),
    })
}

/// Tells every worker that no more renders follow (`ok`: whether the run succeeded; a worker
/// told otherwise exits with an error).
///
/// # Errors
/// When a message cannot be sent.
pub fn finish(link: &dyn Link, ok: bool) -> Result<(), String> {
    (1..link.ranks()).try_for_each(|w| link.send(w, &ToWorker::Finish { ok }.encode()))
}

/// A worker rank: renders the master's tiles, job after job, until it is told to finish.
///
/// # Errors
/// When a job fails here (the master is told first), when the master says the run failed, or
/// when a message is lost or malformed.
pub fn serve(scene: &Scene, link: &dyn Link) -> Result<(), String> {
    loop {
        match from_master(link)? {
            ToWorker::Job(opts) => {
                if let Err(e) = serve_job(scene, &opts, link) {
                    fail(link, &e);
                    return Err(e);
                }
            }
            ToWorker::Finish { ok: true } => return Ok(()),
            ToWorker::Finish { ok: false } => return Err("the master stopped the run".into()),
            ToWorker::Tiles(_) => return Err("tiles from the master outside a job".into()),
        }
    }
}

/// Tells the master that this worker cannot go on, and why (the master reports it and the run
/// fails); for a worker that fails before it serves, as when the scene does not parse here.
pub fn fail(link: &dyn Link, why: &str) {
    // The master may already be gone; the failure is this rank's either way.
    let _ = link.send(0, &ToMaster::Failed(why.to_string()).encode());
}

/// The next message from the master.
fn from_master(link: &dyn Link) -> Result<ToWorker, String> {
    let (from, bytes) = link.recv()?;
    if from != 0 {
        return Err(format!("a message from rank {from}; workers hear only from the master"));
    }
    ToWorker::decode(&bytes)
}

fn serve_job(scene: &Scene, opts: &Options, link: &dyn Link) -> Result<(), String> {
    let pool = checked_pool(opts)?;
    match opts.precision {
        Precision::F32 => serve_in::<f32>(scene, opts, link, &pool),
        Precision::F64 => serve_in::<f64>(scene, opts, link, &pool),
    }
}

/// A job in precision `R`: this rank's tracer (and hierarchy) built once, then tiles on the
/// pool while this thread, the only one that speaks to the master, sends each finished tile
/// and takes the next.
fn serve_in<R: LaneReal>(
    scene: &Scene,
    opts: &Options,
    link: &dyn Link,
    pool: &rayon::ThreadPool,
) -> Result<(), String> {
    let tracer = pool.install(|| Tracer::<R>::with_accel(scene, opts.limits, opts.accel));
    let bvh = tracer.scene.objects.bvh_info();
    let job: Box<dyn TileJob> = pool.install(|| -> Result<Box<dyn TileJob>, String> {
        Ok(match opts.technique {
            Technique::Homogeneous => Box::new(homogeneous::Worker::new(&tracer, opts)),
            Technique::Heterogeneous => Box::new(heterogeneous::Worker::new(&tracer, opts)),
            Technique::TiledSimd => Box::new(tiled_simd::Worker::new(&tracer, opts)),
            Technique::Reference => return Err("the reference is not farmed out".into()),
        })
    })?;
    let threads = pool.current_num_threads() as u32;
    let tiles = Tiles::new(scene.camera.width, scene.camera.height, opts.tile);
    let mut load = Load { threads, tiles: 0, busy_ms: 0.0 };
    type Finished = (u32, Result<(TilePixels, TileDone), String>, f64);
    let (tx, rx) = mpsc::channel::<Finished>();
    pool.in_place_scope(|s| -> Result<(), String> {
        let job = &*job;
        let start = |items: Vec<Item>| -> Result<usize, String> {
            let n = items.len();
            for it in items {
                let i = it.index as usize;
                if i >= tiles.count() {
                    return Err(format!("the master sent tile {i} of {}", tiles.count()));
                }
                let (tx, rect) = (tx.clone(), tiles.rect(i));
                s.spawn(move |_| {
                    let t0 = Instant::now();
                    let mut pixels = TilePixels::background(scene, rect);
                    let done = job.run(&mut pixels.view(), &it.ids).map(|d| (pixels, d));
                    // The receiver outlives the scope.
                    let _ = tx.send((it.index, done, ms(t0, Instant::now())));
                });
            }
            Ok(n)
        };
        link.send(0, &ToMaster::Want { n: TILES_PER_THREAD * threads, threads }.encode())?;
        let mut in_flight = start(tiles_from(link)?)?;
        while in_flight > 0 {
            let (index, done, took) = rx.recv().map_err(|e| format!("a tile was lost: {e}"))?;
            in_flight -= 1;
            let (pixels, done) = done?;
            load.tiles += 1;
            load.busy_ms += took;
            link.send(0, &ToMaster::Done { index, pixels, done }.encode())?;
            in_flight += start(tiles_from(link)?)?;
        }
        Ok(())
    })?;
    link.send(0, &ToMaster::Bye { load, lanes: job.lanes(), bvh }.encode())
}

/// The master's answer to a request: tiles, or none when the job has no more.
fn tiles_from(link: &dyn Link) -> Result<Vec<Item>, String> {
    match from_master(link)? {
        ToWorker::Tiles(items) => Ok(items),
        ToWorker::Finish { .. } => Err("the master stopped the run".into()),
        ToWorker::Job(_) => Err("a new job from the master while one runs".into()),
    }
}

/// One end of an in-process link: ranks as threads of one process, over channels.
pub struct LocalLink {
    rank: usize,
    to: Vec<mpsc::Sender<(usize, Vec<u8>)>>,
    inbox: mpsc::Receiver<(usize, Vec<u8>)>,
}

/// `ranks` connected ends of an in-process link, rank 0 first.
pub fn local_links(ranks: usize) -> Vec<LocalLink> {
    let (to, inboxes): (Vec<_>, Vec<_>) = (0..ranks).map(|_| mpsc::channel()).unzip();
    inboxes.into_iter().enumerate().map(|(rank, inbox)| LocalLink { rank, to: to.clone(), inbox }).collect()
}

impl Link for LocalLink {
    fn rank(&self) -> usize {
        self.rank
    }
    fn ranks(&self) -> usize {
        self.to.len()
    }
    fn send(&self, to: usize, bytes: &[u8]) -> Result<(), String> {
        let end = self.to.get(to).ok_or_else(|| format!("no rank {to}"))?;
        end.send((self.rank, bytes.to_vec())).map_err(|_| format!("rank {to} is gone"))
    }
    fn recv(&self) -> Result<(usize, Vec<u8>), String> {
        // Every end holds a sender to every inbox, its own included, so this waits for as long
        // as this end lives; ranks that fail say so before they go.
        self.inbox.recv().map_err(|_| "every other rank is gone".into())
    }
}

/// Renders with `ranks` ranks in this process (rank 0 the master on this thread, the workers on
/// threads of their own, each with its own pool): every render of `opts` in turn, then
/// [`finish`]. For tests and for measuring the farm without MPI.
///
/// # Errors
/// As [`master`]; a worker's own error is reported through the master.
pub fn render_local(scene: &Scene, opts: &[Options], ranks: usize) -> Result<Vec<(Frame, Stats)>, String> {
    let mut links = local_links(ranks.max(1));
    let master_link = links.remove(0);
    std::thread::scope(|s| {
        let workers: Vec<_> = links.into_iter().map(|l| s.spawn(move || serve(scene, &l))).collect();
        let mut out = Vec::with_capacity(opts.len());
        let mut result = Ok(());
        for o in opts {
            match master(scene, o, &master_link, &|_, _| {}) {
                Ok(r) => out.push(r),
                Err(e) => {
                    result = Err(e);
                    break;
                }
            }
        }
        let told = finish(&master_link, result.is_ok());
        for w in workers {
            // A worker's error reached the master as its own message, or follows from it.
            let _ = w.join().map_err(|_| "a worker thread panicked".to_string()).and_then(|r| r);
        }
        result.and(told).map(|()| out)
    })
}

/// What the master says before any render: the scene every rank renders (its file's name and
/// bytes, or the built-in scene, and an image size that overrides the scene's), or that the run
/// was refused (a bad scene or bad options: the master has said why, and every rank exits with
/// an error).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Opening {
    /// The run stops before it starts.
    Refused,
    /// The scene, sent once.
    Scene {
        /// The scene file's name as the master was given it (its extension says the format),
        /// or `None` for the built-in scene.
        name: Option<String>,
        /// The file's bytes (empty for the built-in scene).
        bytes: Vec<u8>,
        /// Width and height that override the scene's.
        size: Option<(usize, usize)>,
    },
}

impl Opening {
    /// As bytes.
    pub fn encode(&self) -> Vec<u8> {
        let mut w = super::wire::Writer::default();
        match self {
            Opening::Refused => {
                w.u8(0);
            }
            Opening::Scene { name, bytes, size } => {
                w.u8(1);
                match name {
                    Some(n) => w.u8(1).bytes(n.as_bytes()),
                    None => w.u8(0),
                };
                w.bytes(bytes);
                match size {
                    Some((x, y)) => w.u8(1).u64(*x as u64).u64(*y as u64),
                    None => w.u8(0),
                };
            }
        }
        w.0
    }

    /// From bytes.
    ///
    /// # Errors
    /// When the bytes are not an opening.
    pub fn decode(b: &[u8]) -> Result<Opening, String> {
        let mut r = super::wire::Reader::new(b);
        let size = |v: u64| usize::try_from(v).map_err(|e| e.to_string());
        let o = match r.u8()? {
            0 => Opening::Refused,
            1 => {
                let name = match r.u8()? {
                    1 => Some(String::from_utf8(r.bytes()?.to_vec()).map_err(|e| e.to_string())?),
                    _ => None,
                };
                let bytes = r.bytes()?.to_vec();
                let size = match r.u8()? {
                    1 => Some((size(r.u64()?)?, size(r.u64()?)?)),
                    _ => None,
                };
                Opening::Scene { name, bytes, size }
            }
            t => return Err(format!("opening {t} from the master is unknown")),
        };
        r.end()?;
        Ok(o)
    }
}

/// The farm over MPI: every rank of `MPI_COMM_WORLD`, rank 0 the master.
#[cfg(feature = "mpi")]
pub mod mpi_link {
    use mpi::traits::{Communicator, Destination, Root, Source};

    use super::Link;

    /// [`Link`] over MPI point-to-point messages (byte buffers, tag 0) and `MPI_Bcast`. Only the
    /// thread that made it may use it (MPI's "funneled" threading).
    pub struct MpiLink {
        world: mpi::topology::SimpleCommunicator,
    }

    impl MpiLink {
        /// The link over the world of an initialised universe.
        pub fn new(universe: &mpi::environment::Universe) -> MpiLink {
            MpiLink { world: universe.world() }
        }
    }

    impl Link for MpiLink {
        fn rank(&self) -> usize {
            self.world.rank() as usize
        }
        fn ranks(&self) -> usize {
            self.world.size() as usize
        }
        fn send(&self, to: usize, bytes: &[u8]) -> Result<(), String> {
            let to = i32::try_from(to).map_err(|_| format!("no rank {to}"))?;
            if to >= self.world.size() {
                return Err(format!("no rank {to}"));
            }
            // MPI's errors are fatal to the job (its default handler): a send returns only
            // when it succeeded.
            self.world.process_at_rank(to).send(bytes);
            Ok(())
        }
        fn recv(&self) -> Result<(usize, Vec<u8>), String> {
            // A blocking receive (Open MPI spins in it; polling with sleeps instead measured no
            // faster with three ranks on two cores, where the spinning master shares a core).
            let (bytes, status) = self.world.any_process().receive_vec::<u8>();
            Ok((status.source_rank() as usize, bytes))
        }
        fn broadcast(&self, mut bytes: Vec<u8>) -> Result<Vec<u8>, String> {
            let root = self.world.process_at_rank(0);
            let mut len = bytes.len() as u64;
            root.broadcast_into(&mut len);
            let len = usize::try_from(len).map_err(|e| e.to_string())?;
            bytes.resize(len, 0);
            root.broadcast_into(&mut bytes[..]);
            Ok(bytes)
        }
    }
}
