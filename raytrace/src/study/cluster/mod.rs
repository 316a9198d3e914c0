//! The MIMD phase beyond one machine, by measurement and model: each farmed tile's cost and
//! message sizes measured in real renders here ([`crate::render::farm::costs`]), fed to a
//! discrete-event model of the master/worker farm ([`model`]) for 1 to 256 workers under the
//! paper's network and today's, for the homogeneous and heterogeneous techniques; the model
//! checked against farms run here (ranks as threads of this process, over a link whose latency
//! and bandwidth are measured first).
//!
//! Every rank is one core: each worker renders its tiles on one thread, and the master's SIMD
//! phase runs on one thread too, so that a tile's measured cost is a worker's.

pub mod model;
mod report;

use std::time::Instant;

pub use model::{NETS, Net, Prediction, predict};
#[cfg(feature = "charts")]
pub use report::{advantage_chart, chart};
pub use report::{csv, markdown};

use super::{Progress, median};
use crate::render::farm::{self, Costs, Link, LocalLink, local_links};
use crate::render::{Options, Technique};
use crate::scene::Scene;

/// What to measure and model.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The scenes: name and scene (its camera's size is used).
    pub scenes: Vec<(String, Scene)>,
    /// Tile side (the paper's 32).
    pub tile: usize,
    /// Timed repetitions of every measurement (after a warm-up), medians reported.
    pub reps: usize,
    /// Worker counts the model predicts for.
    pub workers: Vec<usize>,
    /// Worker counts run here to check the model (0 workers: none).
    pub checks: Vec<usize>,
    /// Tiles a worker asks for at once (the farm's: two per thread).
    pub prefetch: usize,
}

impl Plan {
    /// The paper's scenes (the built-in one and 50 random spheres over half the image, both at
    /// 512 x 512) and SPD balls (820 spheres, 512 x 512), 1 to 256 workers, checked with 1 and
    /// 2 workers; 5 repetitions.
    ///
    /// # Errors
    /// When a scene cannot be made.
    pub fn full() -> Result<Plan, String> {
        Ok(Plan {
            scenes: scenes(512, 3)?,
            tile: 32,
            reps: 5,
            workers: (0..=8).map(|k| 1 << k).collect(),
            checks: vec![1, 2],
            prefetch: 2,
        })
    }

    /// The same shape in seconds: 128 x 128 images, SPD balls of 91 spheres.
    ///
    /// # Errors
    /// As [`Plan::full`].
    pub fn quick() -> Result<Plan, String> {
        Ok(Plan { scenes: scenes(128, 2)?, tile: 16, reps: 1, ..Plan::full()? })
    }

    /// Refuses plans that cannot run.
    ///
    /// # Errors
    /// When a list is empty or holds a zero, or nothing is repeated.
    pub fn check(&self) -> Result<(), String> {
        if self.scenes.is_empty() || self.workers.is_empty() || self.workers.contains(&0) {
            return Err("a cluster plan needs scenes and worker counts of at least 1".into());
        }
        if self.checks.iter().any(|&w| w == 0 || w > 16)
            || self.reps == 0
            || self.tile == 0
            || self.prefetch == 0
        {
            return Err("checks need 1 to 16 workers, and reps, tile and prefetch at least 1".into());
        }
        Ok(())
    }
}

fn scenes(size: usize, balls: u32) -> Result<Vec<(String, Scene)>, String> {
    let sized = |mut s: Scene| {
        (s.camera.width, s.camera.height) = (size, size);
        s
    };
    let (random, _) = crate::scene::random::spheres(50, 0.5, size, 1)?;
    let spd = crate::io::nff::parse(&crate::io::spd::balls(balls)?).map_err(|e| {
        format!("SPD balls: {}", e.iter().map(ToString::to_string).collect::<Vec<_>>().join("; "))
    })?;
    let n = spd.objects.len();
    Ok(vec![
        ("built-in".into(), sized(Scene::default_scene())),
        ("50 random spheres".into(), random),
        (format!("SPD balls ({n} objects)"), sized(spd)),
    ])
}

/// One scene and technique, measured: its costs (each tile's the median over the repetitions).
#[derive(Clone, Debug)]
pub struct Measured {
    /// The scene's name.
    pub scene: String,
    /// The technique.
    pub technique: Technique,
    /// The costs.
    pub costs: Costs,
    /// One process on one core, its whole render (wall, ms, median).
    pub alone_ms: f64,
}

/// A prediction of the model.
#[derive(Clone, Debug)]
pub struct Row {
    /// Index into [`Outcome::measured`].
    pub of: usize,
    /// Index into [`Outcome::nets`].
    pub net: usize,
    /// Workers.
    pub workers: usize,
    /// What the model says.
    pub p: Prediction,
}

/// A farm run here beside the model's prediction for it.
#[derive(Clone, Debug)]
pub struct Check {
    /// Index into [`Outcome::measured`].
    pub of: usize,
    /// How it ran.
    pub via: Via,
    /// Workers (ranks: one more); 0 for one process alone.
    pub workers: usize,
    /// The farm's render, wall, ms (median).
    pub measured_ms: f64,
    /// The model's, over the measured link (median).
    pub predicted_ms: f64,
    /// Predicted over measured, the median over the repetitions (each prediction from the
    /// costs measured in the same repetition).
    pub ratio: f64,
}

/// What a run measured and modelled.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// Per scene and technique.
    pub measured: Vec<Measured>,
    /// The networks modelled; the last is this process's own link, as measured.
    pub nets: Vec<Net>,
    /// Every prediction.
    pub rows: Vec<Row>,
    /// The model against farms run here.
    pub checks: Vec<Check>,
    /// Tile side.
    pub tile: usize,
    /// Repetitions.
    pub reps: usize,
}

/// The in-process link's one-way latency (s) and bandwidth (bytes/s), by ping-pong between two
/// threads: small messages for the latency, 1 MiB ones for the bandwidth.
pub fn measure_link() -> (f64, f64) {
    let mut links = local_links(2);
    let (b, a) = (links.pop().expect("two ends"), links.pop().expect("two ends"));
    let round = |a: &LocalLink, bytes: usize, times: usize| -> f64 {
        let msg = vec![7u8; bytes];
        let t = Instant::now();
        for _ in 0..times {
            if a.send(1, &msg).is_err() || a.recv().is_err() {
                return f64::NAN;
            }
        }
        t.elapsed().as_secs_f64() / times as f64
    };
    std::thread::scope(|s| {
        s.spawn(move || {
            while let Ok((_, m)) = b.recv() {
                if m.is_empty() || b.send(0, &m).is_err() {
                    break;
                }
            }
        });
        let small = median(&(0..5).map(|_| round(&a, 16, 200)).collect::<Vec<_>>());
        let big = median(&(0..5).map(|_| round(&a, 1 << 20, 10)).collect::<Vec<_>>());
        let _ = a.send(1, &[]);
        let latency = small / 2.0;
        (latency, f64::from(1 << 20) / (big / 2.0 - latency).max(1e-9))
    })
}

/// How a farm set beside the model ran.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Via {
    /// Ranks as threads of this process ([`farm::render_local`]).
    Threads,
    /// MPI processes under `mpirun` (the `mpi` feature's binary).
    Mpi,
}

/// Renders `scene` with `opts` on `ranks` MPI processes; the render's wall time (ms) as its
/// master measured it. The command line supplies it where it can launch ranks.
pub type Launch<'a> = &'a dyn Fn(&Scene, &Options, usize) -> Result<f64, String>;

/// An owned [`Launch`].
pub type Launcher = Box<dyn Fn(&Scene, &Options, usize) -> Result<f64, String>>;

/// The model's time for `workers` (0: one process alone, no farm).
fn predicted(c: &Costs, net: &Net, workers: usize, prefetch: usize) -> f64 {
    if workers == 0 {
        c.simd_ms + c.setup_ms + c.tiles.iter().map(|t| t.ms).sum::<f64>()
    } else {
        predict(c, net, workers, prefetch).makespan_ms
    }
}

/// Runs the plan; with `launch`, the farms are also run as MPI processes (1 to 3 ranks, or as
/// many as the plan checks).
///
/// # Errors
/// When a render fails.
pub fn run(plan: &Plan, progress: Progress<'_>, launch: Option<Launch<'_>>) -> Result<Outcome, String> {
    plan.check()?;
    let techniques = [Technique::Homogeneous, Technique::Heterogeneous];
    let mut trials: Vec<(Via, usize)> = vec![(Via::Threads, 0)];
    trials.extend(plan.checks.iter().map(|&w| (Via::Threads, w)));
    if launch.is_some() {
        let most = plan.checks.iter().copied().max().unwrap_or(0);
        trials.extend((0..=most).map(|w| (Via::Mpi, w)));
    }
    let total = plan.scenes.len() * techniques.len() * (plan.reps + 1);
    let mut done = 0;
    let (latency_s, bandwidth) = measure_link();
    let mut nets = NETS.to_vec();
    nets.push(Net {
        name: "this machine: ranks as threads (measured)",
        latency_s,
        bandwidth,
        shared: false,
        slower: 1.0,
    });
    let here = nets[nets.len() - 1];
    let mut measured = Vec::new();
    let mut checks = Vec::new();
    for (name, scene) in &plan.scenes {
        for &technique in &techniques {
            let opts = Options { technique, tile: plan.tile, threads: Some(1), ..Options::default() };
            // Interleaved: each repetition measures the costs, then every trial, so that the
            // machine's drift touches all alike.
            let (mut runs, mut times) = (Vec::new(), vec![Vec::new(); trials.len()]);
            for rep in 0..=plan.reps {
                progress(done, total, &format!("{name}, {technique}: repetition {rep} of {}", plan.reps));
                let c = farm::costs(scene, &opts)?;
                let mut t = Vec::with_capacity(trials.len());
                for &(via, workers) in &trials {
                    t.push(match (via, launch) {
                        (Via::Threads, _) if workers == 0 => {
                            crate::render::render(scene, &opts)?.1.time_total_ms
                        }
                        (Via::Threads, _) => {
                            farm::render_local(scene, &[opts], workers + 1)?[0].1.time_total_ms
                        }
                        (Via::Mpi, Some(l)) => l(scene, &opts, workers + 1)?,
                        (Via::Mpi, None) => f64::NAN,
                    });
                }
                done += 1;
                // The first repetition warms up.
                if rep > 0 {
                    runs.push(c);
                    times.iter_mut().zip(t).for_each(|(v, t)| v.push(t));
                }
            }
            let of = measured.len();
            for (&(via, workers), measured_ms) in trials.iter().zip(&times) {
                let p: Vec<f64> = runs.iter().map(|c| predicted(c, &here, workers, plan.prefetch)).collect();
                let ratio: Vec<f64> = p.iter().zip(measured_ms).map(|(p, m)| p / m).collect();
                checks.push(Check {
                    of,
                    via,
                    workers,
                    measured_ms: median(measured_ms),
                    predicted_ms: median(&p),
                    ratio: median(&ratio),
                });
            }
            measured.push(Measured {
                scene: name.clone(),
                technique,
                costs: median_costs(&runs),
                alone_ms: median(&times[0]),
            });
        }
    }
    let mut rows = Vec::new();
    for (of, m) in measured.iter().enumerate() {
        for (net, n) in nets.iter().enumerate() {
            for &workers in &plan.workers {
                rows.push(Row { of, net, workers, p: predict(&m.costs, n, workers, plan.prefetch) });
            }
        }
    }
    Ok(Outcome { measured, nets, rows, checks, tile: plan.tile, reps: plan.reps })
}

/// Costs whose every time is the median over `runs` (the same render's, so the same tiles).
fn median_costs(runs: &[Costs]) -> Costs {
    let mut c = runs[0].clone();
    let med = |f: &dyn Fn(&Costs) -> f64| median(&runs.iter().map(f).collect::<Vec<_>>());
    c.simd_ms = med(&|r| r.simd_ms);
    c.setup_ms = med(&|r| r.setup_ms);
    c.serve_ms = med(&|r| r.serve_ms);
    c.request_ms = med(&|r| r.request_ms);
    for i in 0..c.tiles.len() {
        c.tiles[i].ms = med(&|r| r.tiles[i].ms);
    }
    c
}
