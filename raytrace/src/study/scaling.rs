//! Time against the object count: exhaustive search against the bounding volume hierarchy, for
//! the scalar tracer's primary rays and for the SIMD phase, on random-sphere scenes of 10 to
//! 100,000 spheres (the paper's generator, half the image covered), with the hierarchy's build
//! time and memory and a whole render over it; the crossover where the hierarchy starts to pay
//! is read off the same run.

use std::fmt::Write as _;
use std::time::Instant;

use rayon::prelude::*;

use super::{Progress, median};
use crate::aggregate::Accel;
use crate::geom::Ray;
use crate::render::{Options, Technique, render};
use crate::scene::Compiled;
use crate::simd_phase;

/// What to measure.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Sphere counts.
    pub counts: Vec<usize>,
    /// Image side in pixels.
    pub size: usize,
    /// Timed repetitions of every measurement (after one warm-up), medians reported.
    pub reps: usize,
    /// Worker threads (`None`: every core).
    pub threads: Option<usize>,
    /// Seed of the scenes.
    pub seed: u64,
    /// Exhaustive search is timed only up to this many spheres (beyond, it takes minutes).
    pub exhaustive_max: usize,
}

impl Plan {
    /// 10 to 100,000 spheres at 384 x 384 (the paper's image size), exhaustive up to 5,000.
    pub fn full() -> Plan {
        Plan {
            counts: vec![10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10_000, 20_000, 50_000, 100_000],
            size: 384,
            reps: 5,
            threads: None,
            seed: 1,
            exhaustive_max: 5000,
        }
    }

    /// A small plan of the same shape, for CI.
    pub fn quick() -> Plan {
        Plan { counts: vec![10, 50, 200, 1000], size: 96, reps: 1, exhaustive_max: 1000, ..Plan::full() }
    }

    /// Refuses plans that cannot run.
    ///
    /// # Errors
    /// When a count or the size is out of the generator's range, or there are no repetitions.
    pub fn check(&self) -> Result<(), String> {
        if self.counts.is_empty() || self.counts.iter().any(|&c| !(1..=100_000).contains(&c)) {
            return Err("sphere counts must be in 1..=100000".into());
        }
        if !(8..=8192).contains(&self.size) {
            return Err(format!("image size {} is outside 8..=8192", self.size));
        }
        if self.reps == 0 {
            return Err("at least one repetition is needed".into());
        }
        Ok(())
    }
}

/// One sphere count's measurements (ms, medians; `None` where not timed).
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Spheres in the scene.
    pub count: usize,
    /// The SIMD phase over every object (the whole image at once).
    pub simd_exhaustive_ms: Option<f64>,
    /// The SIMD phase culled by the hierarchy, tile by tile.
    pub simd_culled_ms: f64,
    /// Every primary ray by the scalar tracer, exhaustive search.
    pub scalar_exhaustive_ms: Option<f64>,
    /// Every primary ray by the scalar tracer over the hierarchy.
    pub scalar_bvh_ms: f64,
    /// The whole heterogeneous render over the hierarchy (default limits).
    pub render_ms: f64,
    /// Building the hierarchy (f32), ms.
    pub build_ms: f64,
    /// Its nodes.
    pub nodes: usize,
    /// Its bytes.
    pub bytes: usize,
}

/// What a run measured.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// One row per count.
    pub rows: Vec<Row>,
    /// Image side.
    pub size: usize,
    /// Repetitions.
    pub reps: usize,
}

fn time(reps: usize, mut f: impl FnMut()) -> f64 {
    f();
    let ts: Vec<f64> = (0..reps)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    median(&ts)
}

/// Every primary ray's nearest hit by the scalar tracer, rows in parallel; the number of hits
/// (so that the work cannot be optimised away, and to check both searches agree).
fn scalar_primary(c: &Compiled<f32>) -> usize {
    (0..c.height)
        .into_par_iter()
        .map(|y| {
            (0..c.width)
                .filter(|&x| c.objects.nearest(&Ray { o: c.eye, d: c.primary_dir(x, y) }, 0.0).is_some())
                .count()
        })
        .sum()
}

/// Runs the plan.
///
/// # Errors
/// When a scene cannot be generated, the thread pool cannot be built, or the two searches
/// disagree (which would be a bug).
pub fn run(plan: &Plan, progress: Progress<'_>) -> Result<Outcome, String> {
    plan.check()?;
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(t) = plan.threads {
        builder = builder.num_threads(t);
    }
    let pool = builder.build().map_err(|e| format!("thread pool: {e}"))?;
    let mut rows = Vec::new();
    for (i, &count) in plan.counts.iter().enumerate() {
        progress(i, plan.counts.len(), &format!("{count} spheres"));
        let (scene, _) = crate::scene::random::spheres(count, 0.5, plan.size, plan.seed + i as u64)?;
        let row = pool.install(|| -> Result<Row, String> {
            let exhaustive = count <= plan.exhaustive_max;
            let start = Instant::now();
            let bvh = Compiled::<f32>::with_accel(&scene, Accel::Bvh);
            let build_ms = start.elapsed().as_secs_f64() * 1e3;
            let flat = Compiled::<f32>::with_accel(&scene, Accel::Exhaustive);
            let info = bvh.objects.bvh_info().ok_or("no hierarchy was built")?;
            let (terms_b, terms_f) = (simd_phase::terms(&bvh), simd_phase::terms(&flat));
            let mut hits = (0, 0);
            let scalar_bvh_ms = time(plan.reps, || hits.0 = scalar_primary(&bvh));
            let scalar_exhaustive_ms = exhaustive.then(|| time(plan.reps, || hits.1 = scalar_primary(&flat)));
            if exhaustive && hits.0 != hits.1 {
                return Err(format!(
                    "{count} spheres: {} hits over the hierarchy, {} without",
                    hits.0, hits.1
                ));
            }
            let simd_culled_ms = time(plan.reps, || {
                let p = simd_phase::primary_culled(&bvh, &terms_b, 32).expect("the image fits a space");
                std::hint::black_box(p);
            });
            let simd_exhaustive_ms = exhaustive.then(|| {
                time(plan.reps, || {
                    let space =
                        multic::Space::new_2d(flat.width, flat.height).expect("the image fits a space");
                    let mut ids = multic::Multi::splat(&space, -1);
                    std::hint::black_box(simd_phase::primary_into(&flat, &terms_f, &space, 32, &mut ids));
                })
            });
            let opts = Options {
                technique: Technique::Heterogeneous,
                threads: plan.threads,
                accel: Accel::Bvh,
                ..Options::default()
            };
            let mut render_err = None;
            let render_ms = time(plan.reps, || {
                if let Err(e) = render(&scene, &opts) {
                    render_err = Some(e);
                }
            });
            if let Some(e) = render_err {
                return Err(e);
            }
            Ok(Row {
                count,
                simd_exhaustive_ms,
                simd_culled_ms,
                scalar_exhaustive_ms,
                scalar_bvh_ms,
                render_ms,
                build_ms,
                nodes: info.nodes,
                bytes: info.bytes,
            })
        })?;
        rows.push(row);
    }
    progress(plan.counts.len(), plan.counts.len(), "done");
    Ok(Outcome { rows, size: plan.size, reps: plan.reps })
}

/// The smallest count from which the hierarchy is faster at every larger measured count, for
/// the measurement `pick` returns as (exhaustive, hierarchy).
pub fn crossover(o: &Outcome, pick: impl Fn(&Row) -> (Option<f64>, f64)) -> Option<usize> {
    let measured: Vec<(usize, f64, f64)> =
        o.rows.iter().filter_map(|r| pick(r).0.map(|e| (r.count, e, pick(r).1))).collect();
    let mut from = None;
    for &(count, e, b) in measured.iter().rev() {
        if b < e {
            from = Some(count);
        } else {
            break;
        }
    }
    from
}

fn opt(x: Option<f64>) -> String {
    x.map_or(String::new(), |v| format!("{v:.3}"))
}

/// One line per count.
pub fn csv(o: &Outcome) -> String {
    let mut s = String::from(
        "spheres,simd_exhaustive_ms,simd_culled_ms,scalar_exhaustive_ms,scalar_bvh_ms,render_ms,bvh_build_ms,bvh_nodes,bvh_bytes\n",
    );
    for r in &o.rows {
        let _ = writeln!(
            s,
            "{},{},{:.3},{},{:.3},{:.3},{:.3},{},{}",
            r.count,
            opt(r.simd_exhaustive_ms),
            r.simd_culled_ms,
            opt(r.scalar_exhaustive_ms),
            r.scalar_bvh_ms,
            r.render_ms,
            r.build_ms,
            r.nodes,
            r.bytes
        );
    }
    s
}

/// The report: the table, the crossovers, the build's share of a render.
pub fn markdown(o: &Outcome, machine: &str, chart: Option<&str>) -> String {
    let mut s = String::from("# Time against the object count\n\n");
    let _ = writeln!(
        s,
        "{machine}; random spheres covering half of a {0} x {0} image (the paper's generator); medians of {1} \
         timed repetitions after a warm-up. The SIMD phase and the scalar tracer find every primary ray's nearest \
         object; the render is the heterogeneous technique's whole Whitted render over the hierarchy. The \
         hierarchy changes no result (the searches' hit counts are checked equal).\n",
        o.size, o.reps
    );
    if let Some(c) = chart {
        let _ = writeln!(s, "![time against objects]({c})\n");
    }
    s.push_str(
        "| spheres | SIMD phase, exhaustive (ms) | SIMD phase, culled by the BVH (ms) | scalar, exhaustive (ms) | scalar, BVH (ms) | whole render, BVH (ms) | BVH build (ms) | build / render | BVH nodes | BVH KiB |\n",
    );
    s.push_str("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    let o2 = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.2}"));
    for r in &o.rows {
        let _ = writeln!(
            s,
            "| {} | {} | {:.2} | {} | {:.2} | {:.1} | {:.2} | {:.1}% | {} | {:.1} |",
            r.count,
            o2(r.simd_exhaustive_ms),
            r.simd_culled_ms,
            o2(r.scalar_exhaustive_ms),
            r.scalar_bvh_ms,
            r.render_ms,
            r.build_ms,
            100.0 * r.build_ms / r.render_ms,
            r.nodes,
            r.bytes as f64 / 1024.0
        );
    }
    let say = |what: &str, c: Option<usize>| match c {
        Some(c) => format!(
            "- {what}: the hierarchy is faster from {c} spheres on (at every larger count measured).\n"
        ),
        None => format!("- {what}: exhaustive search is as fast or faster at the largest count measured.\n"),
    };
    s.push('\n');
    s.push_str(&say("SIMD phase", crossover(o, |r| (r.simd_exhaustive_ms, r.simd_culled_ms))));
    s.push_str(&say("scalar tracer", crossover(o, |r| (r.scalar_exhaustive_ms, r.scalar_bvh_ms))));
    s
}

/// Log-log time against the count.
#[cfg(feature = "charts")]
pub fn chart(o: &Outcome) -> crate::study::chart::Scatter {
    let pts = |f: &dyn Fn(&Row) -> Option<f64>| -> Vec<(f64, f64)> {
        o.rows.iter().filter_map(|r| f(r).map(|v| (r.count as f64, v))).collect()
    };
    crate::study::chart::Scatter {
        title: format!("Primary rays against the object count, {0} x {0}", o.size),
        x_label: "spheres".into(),
        y_label: "time (ms, median)".into(),
        groups: vec![
            ("SIMD phase, exhaustive".into(), pts(&|r| r.simd_exhaustive_ms)),
            ("SIMD phase, culled by the BVH".into(), pts(&|r| Some(r.simd_culled_ms))),
            ("scalar, exhaustive".into(), pts(&|r| r.scalar_exhaustive_ms)),
            ("scalar, BVH".into(), pts(&|r| Some(r.scalar_bvh_ms))),
        ],
        front: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(count: usize, e: Option<f64>, b: f64) -> Row {
        Row {
            count,
            simd_exhaustive_ms: e,
            simd_culled_ms: b,
            scalar_exhaustive_ms: None,
            scalar_bvh_ms: 0.0,
            render_ms: 1.0,
            build_ms: 0.0,
            nodes: 0,
            bytes: 0,
        }
    }

    #[test]
    fn crossover_is_where_the_hierarchy_wins_for_good() {
        let cases: [(Vec<Row>, Option<usize>); 4] = [
            (vec![row(10, Some(1.0), 2.0), row(50, Some(3.0), 2.0), row(100, Some(9.0), 3.0)], Some(50)),
            // A win at 10 that is lost at 50 does not count.
            (vec![row(10, Some(1.0), 0.5), row(50, Some(3.0), 4.0), row(100, Some(9.0), 3.0)], Some(100)),
            (vec![row(10, Some(1.0), 2.0), row(50, Some(3.0), 4.0)], None),
            // Counts without an exhaustive time are left out.
            (vec![row(10, Some(1.0), 2.0), row(50, Some(3.0), 2.0), row(1000, None, 5.0)], Some(50)),
        ];
        for (i, (rows, want)) in cases.into_iter().enumerate() {
            let o = Outcome { rows, size: 8, reps: 1 };
            assert_eq!(crossover(&o, |r| (r.simd_exhaustive_ms, r.simd_culled_ms)), want, "case {i}");
        }
    }
}
