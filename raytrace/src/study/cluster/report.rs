//! The cluster study's CSV, Markdown report and chart.

use std::fmt::Write as _;

use super::{Outcome, Row};
use crate::render::Technique;

/// Every prediction, one line each.
pub fn csv(o: &Outcome) -> String {
    let mut s = String::from(
        "scene,technique,network,latency_us,bandwidth_MBps,workers,time_ms,speedup,efficiency,master_busy,worker_busy\n",
    );
    for r in &o.rows {
        let (m, n) = (&o.measured[r.of], &o.nets[r.net]);
        let _ = writeln!(
            s,
            "\"{}\",{},\"{}\",{:.3},{:.3},{},{:.4},{:.4},{:.4},{:.4},{:.4}",
            m.scene,
            m.technique,
            n.name,
            n.latency_s * 1e6,
            n.bandwidth / 1e6,
            r.workers,
            r.p.makespan_ms,
            speedup(o, r),
            speedup(o, r) / r.workers as f64,
            r.p.master_busy,
            r.p.worker_busy
        );
    }
    s
}

/// The one-core render of the same scene and technique over the farm's time: the speedup the
/// farm gives over one process on one of its nodes (its whole work: the SIMD phase and every
/// tile, as measured piece by piece, at the network's nodes' speed).
fn speedup(o: &Outcome, r: &Row) -> f64 {
    let c = &o.measured[r.of].costs;
    (c.simd_ms + c.tiles.iter().map(|t| t.ms).sum::<f64>()) * o.nets[r.net].slower / r.p.makespan_ms
}

/// The prediction for a scene's technique, network and worker count.
fn find<'a>(o: &'a Outcome, scene: &str, t: Technique, net: usize, workers: usize) -> Option<&'a Row> {
    o.rows.iter().find(|r| {
        let m = &o.measured[r.of];
        m.scene == scene && m.technique == t && r.net == net && r.workers == workers
    })
}

/// The first worker count whose efficiency is under half, if any.
fn saturation(o: &Outcome, scene: &str, t: Technique, net: usize) -> Option<usize> {
    o.rows
        .iter()
        .filter(|r| {
            let m = &o.measured[r.of];
            m.scene == scene && m.technique == t && r.net == net
        })
        .find(|r| speedup(o, r) < 0.5 * r.workers as f64)
        .map(|r| r.workers)
}

/// The report: what was measured, the model's parameters, its check against farms run here,
/// and its predictions.
pub fn markdown(o: &Outcome, machine: &str, chart: Option<&str>) -> String {
    let mut s = String::from("# The MIMD phase on a cluster: measured tile costs, modelled farms\n\n");
    let _ = writeln!(
        s,
        "Machine: {machine}. Every rank is one core (one thread); tiles of {0} x {0}; medians of {1} \
         repetitions. Each farmed tile's render and message sizes, the master's SIMD phase and its work per \
         message were measured in real renders here (`render::farm::costs`), then fed to a discrete-event model \
         of the farm (`study::cluster::model`): the master one server taking messages in arrival order, each \
         worker one core, every message a latency plus its bytes over a bandwidth (a shared Ethernet carries one \
         message at a time; a switched network queues only at the master's link). Workers ask for 2 tiles, then \
         one for each they return, as the farm does.\n",
        o.tile, o.reps
    );
    s.push_str("## What was measured\n\n| scene | technique | farmed tiles | tile (ms, mean) | SIMD phase (ms) | worker setup (ms) | master per tile (us) | bytes out / back per tile | one core, whole render (ms) |\n|---|---|---:|---:|---:|---:|---:|---:|---:|\n");
    for m in &o.measured {
        let c = &m.costs;
        let n = c.tiles.len().max(1) as f64;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.3} | {:.2} | {:.2} | {:.1} | {:.0} / {:.0} | {:.1} |",
            m.scene,
            m.technique,
            c.tiles.len(),
            c.tiles.iter().map(|t| t.ms).sum::<f64>() / n,
            c.simd_ms,
            c.setup_ms,
            c.serve_ms * 1e3,
            c.tiles.iter().map(|t| t.out_bytes as f64).sum::<f64>() / n,
            c.tiles.iter().map(|t| t.back_bytes as f64).sum::<f64>() / n,
            m.alone_ms
        );
    }
    s.push_str("\n## Networks modelled\n\n| network | latency (us) | bandwidth (MB/s) | medium |\n|---|---:|---:|---|\n");
    for n in &o.nets {
        let _ = writeln!(
            s,
            "| {} | {:.2} | {:.1} | {} |",
            n.name,
            n.latency_s * 1e6,
            n.bandwidth / 1e6,
            if n.shared { "shared" } else { "switched" }
        );
    }
    s.push_str(
        "\n## The model against renders run here\n\nOne process alone (1 rank: the model is the sum of the \
         measured pieces), and farms of 1 and more workers (one thread each): ranks as threads of one process \
         (`render::farm::render_local`), and, where the binary has the `mpi` feature and `mpirun` is found, MPI \
         processes (`mpirun -n RANKS raytrace render`, the master's own wall time). The model runs over the \
         measured in-process link for both. The error is the median over the repetitions of predicted over \
         measured, each prediction from the costs measured in the same repetition.\n\n\
         | scene | technique | ranks | run as | measured (ms) | predicted (ms) | error |\n|---|---|---:|---|---:|---:|---:|\n",
    );
    for c in &o.checks {
        let m = &o.measured[c.of];
        let via = match c.via {
            super::Via::Threads if c.workers == 0 => "one process",
            super::Via::Threads => "threads",
            super::Via::Mpi => "mpirun",
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {via} | {:.1} | {:.1} | {:+.1}% |",
            m.scene,
            m.technique,
            c.workers + 1,
            c.measured_ms,
            c.predicted_ms,
            (c.ratio - 1.0) * 100.0
        );
    }
    let mut scenes: Vec<&str> = o.measured.iter().map(|m| m.scene.as_str()).collect();
    scenes.dedup();
    let max_w = o.rows.iter().map(|r| r.workers).max().unwrap_or(1);
    s.push_str("\n## Predictions\n\nSpeedup over one core doing the whole render; the master's busy share at the most workers; where efficiency first falls under half (saturation); and the homogeneous technique's time over the heterogeneous one's (above 1: heterogeneous faster).\n\n");
    let _ = writeln!(
        s,
        "| scene | network | homogeneous speedup at 1 / {max_w} | heterogeneous speedup at 1 / {max_w} | master busy at {max_w} (hom / het) | efficiency < 50% from (hom / het) | hom / het time at 1 | at {max_w} |\n|---|---|---:|---:|---:|---:|---:|---:|"
    );
    for scene in &scenes {
        for (ni, n) in o.nets.iter().enumerate() {
            let (Some(h1), Some(hm), Some(e1), Some(em)) = (
                find(o, scene, Technique::Homogeneous, ni, 1),
                find(o, scene, Technique::Homogeneous, ni, max_w),
                find(o, scene, Technique::Heterogeneous, ni, 1),
                find(o, scene, Technique::Heterogeneous, ni, max_w),
            ) else {
                continue;
            };
            let sat = |t| saturation(o, scene, t, ni).map_or_else(|| "never".to_string(), |w| w.to_string());
            let _ = writeln!(
                s,
                "| {scene} | {} | {:.2} / {:.1} | {:.2} / {:.1} | {:.0}% / {:.0}% | {} / {} | {:.2} | {:.2} |",
                n.name,
                speedup(o, h1),
                speedup(o, hm),
                speedup(o, e1),
                speedup(o, em),
                hm.p.master_busy * 100.0,
                em.p.master_busy * 100.0,
                sat(Technique::Homogeneous),
                sat(Technique::Heterogeneous),
                h1.p.makespan_ms / e1.p.makespan_ms,
                hm.p.makespan_ms / em.p.makespan_ms,
            );
        }
    }
    if let Some(c) = chart {
        let _ = writeln!(s, "\n![speedup against workers]({c})");
        let _ = writeln!(s, "\n![the heterogeneous advantage against workers](cluster-advantage.png)");
    }
    s
}

/// Speedup against workers, log-log: each technique on the 1993 network (with today's nodes and
/// with nodes of its time) and on the fastest of today's, for the last scene (the SPD one in the
/// plans). (Today's other networks lie on the fastest one's points.)
#[cfg(feature = "charts")]
pub fn chart(o: &Outcome) -> crate::study::chart::Scatter {
    let scene = o.measured.last().map_or("", |m| m.scene.as_str());
    let mut groups = Vec::new();
    let fastest = (0..o.nets.len()).filter(|&i| o.nets[i].slower == 1.0).max_by(|&a, &b| {
        let (x, y) = (&o.nets[a], &o.nets[b]);
        (x.bandwidth / x.latency_s.max(1e-12)).total_cmp(&(y.bandwidth / y.latency_s.max(1e-12)))
    });
    let shown = |i: usize| o.nets[i].shared || Some(i) == fastest;
    for (ni, n) in o.nets.iter().enumerate().filter(|&(i, _)| shown(i)) {
        for t in [Technique::Homogeneous, Technique::Heterogeneous] {
            let pts: Vec<(f64, f64)> = o
                .rows
                .iter()
                .filter(|r| r.net == ni && o.measured[r.of].scene == scene && o.measured[r.of].technique == t)
                .map(|r| (r.workers as f64, speedup(o, r)))
                .collect();
            groups.push((format!("{t}, {}", n.name), pts));
        }
    }
    crate::study::chart::Scatter {
        title: format!("Farm speedup over one core, {scene} (model)"),
        x_label: "workers".into(),
        y_label: "speedup".into(),
        groups,
        front: Vec::new(),
    }
}

/// The heterogeneous technique's advantage against workers (the homogeneous technique's time over
/// its own; above 1 it is faster), log-log: each scene on the fastest of today's networks and on
/// the 1993 network with nodes of its time.
#[cfg(feature = "charts")]
pub fn advantage_chart(o: &Outcome) -> crate::study::chart::Scatter {
    let mut scenes: Vec<&str> = o.measured.iter().map(|m| m.scene.as_str()).collect();
    scenes.dedup();
    let fastest = (0..o.nets.len())
        .filter(|&i| !o.nets[i].shared)
        .min_by(|&a, &b| o.nets[a].latency_s.total_cmp(&o.nets[b].latency_s));
    let old = (0..o.nets.len()).find(|&i| o.nets[i].shared && o.nets[i].slower > 1.0);
    let mut groups = Vec::new();
    for ni in [old, fastest].into_iter().flatten() {
        for scene in &scenes {
            let pts: Vec<(f64, f64)> = o
                .rows
                .iter()
                .filter(|r| {
                    r.net == ni
                        && o.measured[r.of].scene == *scene
                        && o.measured[r.of].technique == Technique::Homogeneous
                })
                .filter_map(|h| {
                    find(o, scene, Technique::Heterogeneous, ni, h.workers)
                        .map(|e| (h.workers as f64, h.p.makespan_ms / e.p.makespan_ms))
                })
                .collect();
            groups.push((format!("{scene}, {}", o.nets[ni].name), pts));
        }
    }
    crate::study::chart::Scatter {
        title: "Heterogeneous advantage: homogeneous time / heterogeneous time (model)".into(),
        x_label: "workers".into(),
        y_label: "time ratio (above 1: heterogeneous faster)".into(),
        groups,
        front: Vec::new(),
    }
}
