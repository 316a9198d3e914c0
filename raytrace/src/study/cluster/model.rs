//! A discrete-event model of the master/worker farm ([`crate::render::farm`]): the master a
//! single server taking messages in arrival order, each worker one processor rendering its tiles
//! in turn, and a network of messages each costing a latency plus its bytes over a bandwidth,
//! through the links it shares (a shared Ethernet segment carries one frame at a time; a switched
//! network serialises only at the master's own link, one each way).
//!
//! The protocol is the farm's: every worker asks for `prefetch` tiles at once (and gets no more
//! than its share of the tiles left), then each tile it sends back is answered with the next one
//! (or with none, when none are left).

use std::cmp::Ordering;
use std::collections::{BinaryHeap, VecDeque};

use crate::render::farm::Costs;

/// A network between the master and its workers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Net {
    /// Its name in reports.
    pub name: &'static str,
    /// Per message, one way: the software's and the wire's fixed delay, seconds.
    pub latency_s: f64,
    /// Bytes per second on a link.
    pub bandwidth: f64,
    /// One medium for every message (a shared Ethernet segment) rather than a switch.
    pub shared: bool,
    /// How many times longer than measured here every rank takes to compute (1: today's cores).
    pub slower: f64,
}

/// The networks of the report: the paper's era and today's.
pub const NETS: [Net; 4] = [
    // PVM 3 over a 10 Mbit/s Ethernet segment shared by every host: about a millisecond of
    // software per message, 1.25 MB/s on the wire for all of them together.
    Net {
        name: "1993: PVM, 10 Mbit/s Ethernet (shared)",
        latency_s: 1e-3,
        bandwidth: 1.25e6,
        shared: true,
        slower: 1.0,
    },
    // The same network with nodes of its time: a workstation of 1993 (tens of MFLOPS) taken as
    // a thousand times slower than one core here (an assumption, not a measurement).
    Net {
        name: "1993 network and nodes (1000x slower, assumed)",
        latency_s: 1e-3,
        bandwidth: 1.25e6,
        shared: true,
        slower: 1000.0,
    },
    // MPI over switched 10 Gbit/s Ethernet (TCP): tens of microseconds a message.
    Net {
        name: "10 Gbit/s Ethernet, switched",
        latency_s: 25e-6,
        bandwidth: 1.25e9,
        shared: false,
        slower: 1.0,
    },
    // MPI over a 100 Gbit/s RDMA fabric (InfiniBand class): a couple of microseconds.
    Net { name: "100 Gbit/s RDMA fabric", latency_s: 2e-6, bandwidth: 12.5e9, shared: false, slower: 1.0 },
];

/// What the model predicts for one farm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prediction {
    /// From the start (the SIMD phase included) to the last tile placed, ms.
    pub makespan_ms: f64,
    /// The share of that time the master was busy (its SIMD phase and its messages).
    pub master_busy: f64,
    /// The workers' mean share of the farm's time (after the SIMD phase) spent rendering.
    pub worker_busy: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Event {
    /// A worker's message reaches the master: its first request, or tile `Some(i)`.
    AtMaster { worker: usize, tile: Option<usize> },
    /// Tiles (or an empty answer) reach a worker.
    AtWorker { worker: usize, first: usize, count: usize },
    /// A worker finishes a tile.
    Rendered { worker: usize, tile: usize },
}

/// An event at a time; the heap pops the earliest, ties in the order they were made.
struct At(f64, u64, Event);

impl PartialEq for At {
    fn eq(&self, o: &At) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for At {}
impl PartialOrd for At {
    fn partial_cmp(&self, o: &At) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for At {
    fn cmp(&self, o: &At) -> Ordering {
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}

/// The links a message crosses, as resources busy until a time (s).
struct Links {
    net: Net,
    /// The shared medium, or the master's outgoing link.
    out: f64,
    /// The master's incoming link (the medium again when shared).
    back: f64,
}

impl Links {
    /// A message of `bytes` sent at `t` (s), towards the master or from it: when it arrives.
    fn send(&mut self, t: f64, bytes: usize, to_master: bool) -> f64 {
        let wire = bytes as f64 / self.net.bandwidth;
        let link = if to_master && !self.net.shared { &mut self.back } else { &mut self.out };
        let start = t.max(*link);
        *link = start + wire;
        start + wire + self.net.latency_s
    }
}

/// Predicts the farm of `costs` on `workers` one-thread workers over `net`, each asking for
/// `prefetch` tiles to start with.
///
/// # Panics
/// When `workers` or `prefetch` is zero.
pub fn predict(costs: &Costs, net: &Net, workers: usize, prefetch: usize) -> Prediction {
    assert!(workers > 0 && prefetch > 0, "a farm needs a worker and a tile in flight");
    let n = costs.tiles.len();
    // Seconds of computing, at the network's nodes' speed.
    let k = 1e-3 * net.slower;
    let (simd, serve, request) = (costs.simd_ms * k, costs.serve_ms * k, costs.request_ms * k);
    let setup = costs.setup_ms * k;
    let cost = |i: usize| costs.tiles[i].ms * k;
    let mut links = Links { net: *net, out: simd, back: simd };
    let mut heap = BinaryHeap::new();
    let mut seq = 0u64;
    let mut push = |heap: &mut BinaryHeap<At>, t: f64, e: Event| {
        seq += 1;
        heap.push(At(t, seq, e));
    };
    // Every worker asks once the master's job has reached it (after the SIMD phase) and it has
    // set up (built its tracer).
    for w in 0..workers {
        let t = links.send(simd + setup, costs.request_bytes, true);
        push(&mut heap, t, Event::AtMaster { worker: w, tile: None });
    }
    let (mut next, mut placed, mut master_free, mut master_busy) = (0usize, 0usize, simd, simd);
    let mut queues: Vec<VecDeque<usize>> = vec![VecDeque::new(); workers];
    let (mut free, mut rendering) = (vec![true; workers], 0.0f64);
    let mut end = simd;
    while let Some(At(t, _, e)) = heap.pop() {
        match e {
            Event::AtMaster { worker, tile } => {
                let start = t.max(master_free);
                let service = if tile.is_some() { serve } else { request };
                master_free = start + service;
                master_busy += service;
                // As the farm: a first request gets no more than its share of the tiles left.
                let want = if tile.is_some() { 1 } else { prefetch.min(((n - next) / workers).max(1)) };
                let count = want.min(n - next);
                let bytes = (next..next + count)
                    .map(|i| costs.tiles[i].out_bytes)
                    .sum::<usize>()
                    .max(costs.request_bytes);
                let at = links.send(master_free, bytes, false);
                push(&mut heap, at, Event::AtWorker { worker, first: next, count });
                next += count;
                if tile.is_some() {
                    placed += 1;
                    if placed == n {
                        end = master_free;
                    }
                }
            }
            Event::AtWorker { worker, first, count } => {
                queues[worker].extend(first..first + count);
                if free[worker]
                    && let Some(i) = queues[worker].pop_front()
                {
                    free[worker] = false;
                    rendering += cost(i);
                    push(&mut heap, t + cost(i), Event::Rendered { worker, tile: i });
                }
            }
            Event::Rendered { worker, tile } => {
                let at = links.send(t, costs.tiles[tile].back_bytes, true);
                push(&mut heap, at, Event::AtMaster { worker, tile: Some(tile) });
                match queues[worker].pop_front() {
                    Some(i) => {
                        rendering += cost(i);
                        push(&mut heap, t + cost(i), Event::Rendered { worker, tile: i });
                    }
                    None => free[worker] = true,
                }
            }
        }
    }
    let farm = (end - simd).max(f64::MIN_POSITIVE);
    Prediction {
        makespan_ms: end * 1e3,
        master_busy: if end > 0.0 { master_busy / end } else { 0.0 },
        worker_busy: rendering / (farm * workers as f64),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::farm::TileCost;

    fn costs(tiles: &[f64], simd_ms: f64, serve_ms: f64, bytes: usize) -> Costs {
        Costs {
            simd_ms,
            setup_ms: 0.0,
            tiles: tiles.iter().map(|&ms| TileCost { ms, out_bytes: bytes, back_bytes: bytes }).collect(),
            serve_ms,
            request_ms: serve_ms,
            request_bytes: 8,
        }
    }

    const FREE: Net =
        Net { name: "free", latency_s: 0.0, bandwidth: f64::INFINITY, shared: false, slower: 1.0 };

    /// Cases worked by hand: (tiles' ms, SIMD ms, service ms, bytes, net, workers, prefetch,
    /// makespan ms).
    #[test]
    fn small_farms_take_the_times_worked_by_hand() {
        let slow = Net { name: "slow", latency_s: 1e-3, bandwidth: 1e6, shared: true, slower: 1.0 };
        let slower = Net { slower: 10.0, ..FREE };
        type Case = (&'static [f64], f64, f64, usize, Net, usize, usize, f64);
        let cases: [Case; 8] = [
            // One worker, a free network and master: the tiles' sum.
            (&[1.0, 2.0, 3.0], 0.0, 0.0, 0, FREE, 1, 2, 6.0),
            // The SIMD phase goes first.
            (&[1.0, 2.0, 3.0], 10.0, 0.0, 0, FREE, 1, 2, 16.0),
            // Nodes ten times slower: every computing time ten times longer.
            (&[1.0, 2.0, 3.0], 10.0, 0.0, 0, slower, 1, 2, 160.0),
            // Two workers, one tile in flight each: worker 0 renders the 4 ms tile (0-4), worker 1
            // the 3 and the first 1 (0-3, 3-4); the last goes to whichever asks first at 4 (4-5).
            (&[4.0, 3.0, 1.0, 1.0], 0.0, 0.0, 0, FREE, 2, 1, 5.0),
            // More workers than tiles: the longest tile (a first request takes no more than its
            // share of the tiles, here one).
            (&[4.0, 3.0], 0.0, 0.0, 0, FREE, 8, 2, 4.0),
            // A master of 1 ms a message with one worker, prefetch 1: request served 0-1, tile
            // 1-3 (2 ms), served 3-4, tile 4-6, served 6-7.
            (&[2.0, 2.0], 0.0, 1.0, 0, FREE, 1, 1, 7.0),
            // The same with prefetch 2: the second tile starts as the first ends (tile 1-3, 3-5),
            // results served 3-4 and 5-6.
            (&[2.0, 2.0], 0.0, 1.0, 0, FREE, 1, 2, 6.0),
            // A shared 1 MB/s medium and 1 ms latency, 1000-byte messages (1 ms on the wire): the
            // 8-byte request arrives at 1.008; the answer (two tiles, 2 ms on the wire, 1.008 to
            // 3.008) at 4.008; tile 1 renders 4.008-5.008 and its result crosses 5.008-6.008,
            // arriving 7.008; tile 2 renders 5.008-6.008, its result crosses 6.008-7.008 and
            // arrives 8.008.
            (&[1.0, 1.0], 0.0, 0.0, 1000, slow, 1, 2, 8.008),
        ];
        for (i, (tiles, simd, serve, bytes, net, workers, prefetch, want)) in cases.into_iter().enumerate() {
            let p = predict(&costs(tiles, simd, serve, bytes), &net, workers, prefetch);
            assert!((p.makespan_ms - want).abs() < 1e-9, "case {i}: {} ms, expected {want}", p.makespan_ms);
            assert!(
                (0.0..=1.0 + 1e-12).contains(&p.master_busy) && p.worker_busy <= 1.0 + 1e-12,
                "case {i}: {p:?}"
            );
        }
    }

    /// With a free master and network, time falls with workers as the tiles allow: never below
    /// the sum over the workers, nor the longest tile, nor above the sum over the workers plus
    /// two of the longest tiles (list scheduling with two in flight); and a saturated master
    /// bounds it by its service times.
    #[test]
    fn speedup_is_bounded_by_work_and_by_the_master() {
        let tiles: Vec<f64> = (0..256).map(|i| 1.0 + (i % 7) as f64).collect();
        let sum: f64 = tiles.iter().sum();
        for workers in [1, 2, 3, 16, 100, 300] {
            let p = predict(&costs(&tiles, 0.0, 0.0, 0), &FREE, workers, 2);
            assert!(p.makespan_ms + 1e-9 >= (sum / workers as f64).max(7.0), "{workers}: {p:?}");
            // A tile in hand waits behind at most one other (two in flight).
            assert!(p.makespan_ms <= sum / workers as f64 + 2.0 * 7.0 + 1e-9, "{workers}: {p:?}");
        }
        let p = predict(&costs(&tiles, 0.0, 0.5, 0), &FREE, 256, 2);
        assert!(p.makespan_ms >= 0.5 * (256 + 256) as f64 - 1e-9, "{p:?}");
        assert!(p.master_busy > 0.9, "{p:?}");
    }
}
