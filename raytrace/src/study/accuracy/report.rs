//! The accuracy report's outputs: the CSV, the Markdown report and the speed-against-error chart
//! with its Pareto front.

use std::fmt::Write as _;

use super::{Outcome, Run, SILHOUETTE, Sweep, TIE};
use crate::render::Technique;
#[cfg(feature = "charts")]
use crate::study::chart::Scatter;
use crate::trace::Limits;
/// The indices of the points no other point beats in both coordinates (smaller is better in
/// both), in increasing x.
pub fn pareto(points: &[(f64, f64)]) -> Vec<usize> {
    let mut idx: Vec<usize> =
        (0..points.len()).filter(|&i| points[i].0.is_finite() && !points[i].1.is_nan()).collect();
    idx.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0).then(points[a].1.total_cmp(&points[b].1)));
    let mut front = Vec::new();
    let mut best = f64::INFINITY;
    for i in idx {
        if points[i].1 < best {
            best = points[i].1;
            front.push(i);
        }
    }
    front
}

fn fmt_e(x: f64) -> String {
    if x == 0.0 { "0".into() } else { format!("{x:.2e}") }
}

fn fmt_psnr(x: f64) -> String {
    if x.is_infinite() { "exact".into() } else { format!("{x:.1}") }
}

fn limits_text(l: &Limits) -> String {
    format!("depth {}, threshold {}", l.max_depth, l.threshold)
}

/// Every run, one line each.
pub fn csv(o: &Outcome) -> String {
    let mut s = String::from(
        "case,kind,width,height,sweep,technique,secondary,precision,max_depth,threshold,time_ms,time_min_ms,time_max_ms,rmse,psnr_db,relmse,id_mismatches,silhouette,ties,edge,other,rays\n",
    );
    for r in &o.runs {
        let (name, kind, w, h) = &o.cases[r.case];
        let e = &r.errors;
        let _ = writeln!(
            s,
            "\"{name}\",{kind},{w},{h},{},{},{},{},{},{},{:.3},{:.3},{:.3},{:e},{},{:e},{},{},{},{},{},{}",
            r.sweep.name(),
            r.technique.name(),
            r.secondary.name(),
            r.precision(),
            r.limits.max_depth,
            r.limits.threshold,
            r.time_ms,
            r.range_ms.0,
            r.range_ms.1,
            e.rmse,
            if e.psnr.is_infinite() { "inf".to_string() } else { format!("{:.3}", e.psnr) },
            e.relmse,
            e.id_mismatches,
            e.silhouette,
            e.ties,
            e.edge,
            e.other,
            r.rays
        );
    }
    s
}

/// A run of the built-in scene on the chart: time (ms), RMSE, label, group.
pub type Point = (f64, f64, String, &'static str);

/// The built-in scene's runs as points (time, RMSE against the converged reference) with their
/// labels and groups, and which of them are on the Pareto front.
pub fn builtin_points(o: &Outcome) -> (Vec<Point>, Vec<usize>) {
    let pts: Vec<Point> = o
        .runs
        .iter()
        .filter(|r| r.case == 0)
        .map(|r| {
            let label = match r.sweep {
                Sweep::Techniques => format!("{} ({})", r.technique_name(), r.precision()),
                Sweep::Depth => format!("{} depth {}", r.precision(), r.limits.max_depth),
                Sweep::Threshold => format!("{} threshold {}", r.precision(), r.limits.threshold),
            };
            let group = match (r.sweep, r.technique) {
                (Sweep::Techniques, _) if r.precision() == "f32" => "f32 techniques, default limits",
                (Sweep::Techniques, _) => "f64 techniques, default limits",
                (_, Technique::Reference) => "f64 reference, limits swept",
                _ => "heterogeneous f32, limits swept",
            };
            (r.time_ms, r.converged_rmse.unwrap_or(r.errors.rmse), label, group)
        })
        .collect();
    let front = pareto(&pts.iter().map(|p| (p.0, p.1)).collect::<Vec<_>>());
    (pts, front)
}

/// The chart: the built-in scene's runs, time against RMSE, the Pareto front drawn through.
#[cfg(feature = "charts")]
pub fn chart(o: &Outcome) -> Scatter {
    let (pts, front) = builtin_points(o);
    let mut groups: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for (t, e, _, g) in &pts {
        match groups.iter_mut().find(|(n, _)| n == g) {
            Some((_, v)) => v.push((*t, *e)),
            None => groups.push(((*g).to_string(), vec![(*t, *e)])),
        }
    }
    Scatter {
        title: format!("Speed against error: the built-in scene, {} x {}", o.cases[0].2, o.cases[0].3),
        x_label: "time (ms, median)".into(),
        y_label: "RMSE against the converged f64 image (linear colour)".into(),
        groups,
        front: front.iter().map(|&i| (pts[i].0, pts[i].1)).collect(),
    }
}

/// The report: one table of techniques per case, the sweeps, the Pareto front.
pub fn markdown(o: &Outcome, machine: &str, chart: Option<&str>) -> String {
    let mut s = String::from("# Speed against error\n\n");
    let _ = writeln!(
        s,
        "{machine}; {} timed repetitions of every run after a warm-up, medians, wall clock of the whole render. \
         Errors in linear colour against the f64 reference: technique rows against the reference at the same limits \
         (default: depth {}, threshold {}), sweep rows against the reference at the sweep's strictest limits. \
         PSNR with peak 1. Differing ids on spheres are classified: silhouette (the f64 ray within {SILHOUETTE:e} \
         relative discriminant of a sphere's edge), depth tie (hits within {TIE:e} relative), other. Secondary rays \
         in lanes (the default) unless the row says \"depth first\" (one at a time, the paper's setting: the same \
         image bit for bit, so the same errors; only the time differs).\n",
        o.plan.reps,
        Limits::default().max_depth,
        Limits::default().threshold
    );
    s += "## Techniques, every scene\n\n";
    s += "| scene | technique | precision | time (ms) | RMSE | PSNR (dB) | relMSE | ids differing | silhouette | tie | edge | other | rays |\n";
    s += "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for r in o.runs.iter().filter(|r| r.sweep == Sweep::Techniques) {
        let (name, _, w, h) = &o.cases[r.case];
        let e = &r.errors;
        let _ = writeln!(
            s,
            "| {name} ({w}x{h}) | {} | {} | {:.1} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.technique_name(),
            r.precision(),
            r.time_ms,
            fmt_e(e.rmse),
            fmt_psnr(e.psnr),
            fmt_e(e.relmse),
            e.id_mismatches,
            e.silhouette,
            e.ties,
            e.edge,
            e.other,
            r.rays
        );
    }
    let random: Vec<&Run> = o
        .runs
        .iter()
        .filter(|r| r.sweep == Sweep::Techniques && o.cases[r.case].1 == "random" && r.precision() == "f32")
        .collect();
    if !random.is_empty() {
        let other: usize = random.iter().map(|r| r.errors.other).sum();
        let sil: usize = random.iter().map(|r| r.errors.silhouette + r.errors.ties + r.errors.edge).sum();
        let worst = random.iter().map(|r| r.errors.psnr).fold(f64::INFINITY, f64::min);
        let _ = writeln!(
            s,
            "\nOn the random-sphere scenes the f32 techniques' ids differ from the f64 reference's at {sil} pixels \
             at silhouettes or depth ties and at {other} others (misclassified); the lowest PSNR there is {} dB.\n",
            fmt_psnr(worst)
        );
    }
    for sweep in [Sweep::Depth, Sweep::Threshold] {
        let _ = writeln!(s, "\n## The built-in scene: {} swept\n", sweep.name());
        s += "| technique | precision | limits | time (ms) | RMSE | PSNR (dB) | relMSE | ids differing | rays |\n";
        s += "|---|---|---|---:|---:|---:|---:|---:|---:|\n";
        for r in o.runs.iter().filter(|r| r.sweep == sweep) {
            let e = &r.errors;
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.1} | {} | {} | {} | {} | {} |",
                r.technique.name(),
                r.precision(),
                limits_text(&r.limits),
                r.time_ms,
                fmt_e(e.rmse),
                fmt_psnr(e.psnr),
                fmt_e(e.relmse),
                e.id_mismatches,
                r.rays
            );
        }
    }
    let (pts, front) = builtin_points(o);
    s += "\n## Pareto front (the built-in scene: no run is both faster and more accurate)\n\n";
    let _ = writeln!(
        s,
        "Every run of the built-in scene against the converged f64 image (depth {}, threshold {}), so that precision and \
         the ray tree's limits are on one scale; \"reference (f64)\" is at the default limits.\n",
        o.runs
            .iter()
            .filter(|r| r.case == 0 && r.sweep != Sweep::Techniques)
            .map(|r| r.limits.max_depth)
            .max()
            .unwrap_or(0),
        o.runs
            .iter()
            .filter(|r| r.case == 0 && r.sweep != Sweep::Techniques)
            .map(|r| r.limits.threshold)
            .fold(f64::INFINITY, f64::min)
    );
    s += "| run | time (ms) | RMSE |\n|---|---:|---:|\n";
    for &i in &front {
        let _ = writeln!(s, "| {} | {:.1} | {} |", pts[i].2, pts[i].0, fmt_e(pts[i].1));
    }
    if let Some(c) = chart {
        let _ = writeln!(s, "\n![speed against error]({c})");
    }
    s
}
