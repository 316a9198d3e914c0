//! The experiments' outputs: every run and the summary as CSV, the Markdown report, the charts.

use std::fmt::Write as _;

#[cfg(feature = "charts")]
use super::Row;
use super::{Outcome, Variant, Which};
use crate::render::Technique;
#[cfg(feature = "charts")]
use crate::study::chart::{Chart, Series};
/// Every timed render, one per line.
pub fn runs_csv(o: &Outcome) -> String {
    let mut s = String::from(
        "size,objects,occupancy_target,occupancy,tile,technique,secondary,rep,total_ms,primary_ms,secondary_ms,tiles,degenerate_tiles\n",
    );
    for m in &o.runs {
        let c = m.config;
        let _ = writeln!(
            s,
            "{},{},{},{:.4},{},{},{},{},{:.3},{:.3},{:.3},{},{}",
            c.size,
            c.count,
            o.plan.occupancies[c.occ],
            m.occupancy,
            c.tile,
            m.technique.technique.name(),
            m.technique.secondary.name(),
            m.rep,
            m.total_ms,
            m.primary_ms,
            m.secondary_ms,
            m.tiles,
            m.degenerate
        );
    }
    s
}

/// Each experiment's rows: x, every technique's time, and the advantages.
pub fn summary_csv(o: &Outcome) -> String {
    let names: Vec<&str> = o.plan.techniques.iter().map(|t| t.name()).collect();
    let mut s = String::from("experiment,x,settings,degenerate_fraction");
    for n in &names {
        let _ = write!(s, ",{n}_ms,{n}_primary_ms,{n}_secondary_ms");
    }
    for n in &names[1..] {
        let _ = write!(s, ",{n}_advantage_pct,{n}_wins");
    }
    s.push('\n');
    for &w in &o.which {
        for r in o.rows(w) {
            let _ = write!(s, "{},{},{},{:.4}", w.name(), r.x, r.settings, r.degenerate);
            for t in 0..names.len() {
                let _ = write!(s, ",{:.3},{:.3},{:.3}", r.total_ms[t], r.primary_ms[t], r.secondary_ms[t]);
            }
            for t in 1..names.len() {
                let _ = write!(s, ",{:.2},{}", r.advantage(t), r.wins[t - 1]);
            }
            s.push('\n');
        }
    }
    s
}

/// The report: a table per experiment with the paper's advantages beside ours.
pub fn markdown(o: &Outcome, machine: &str, charts: &[(Which, String)]) -> String {
    let p = &o.plan;
    let names: Vec<&str> = p.techniques.iter().map(|t| t.name()).collect();
    // The SIMD phase's time: the heterogeneous technique's primary phase (the paper's setting).
    let hetero = p.techniques.iter().position(|&t| t == Variant::paper(Technique::Heterogeneous));
    let mut s = String::new();
    let _ = writeln!(s, "# The paper's experiments, reproduced\n");
    let _ = writeln!(
        s,
        "{machine}; {} timed repetitions of every render after a warm-up, medians; times in ms, wall \
         clock of the whole render (primary and secondary phases); advantage = 1 - T / T(homogeneous), \
         from the times averaged over the settings of each row. A technique's name alone is the paper's \
         setting (its MIMD side traces the secondary rays depth first, one at a time, as the paper's \
         scalar nodes did); `+lanes`: the same technique with its secondary rays traced breadth first \
         in lanes (the same image, bit for bit).\n",
        p.reps
    );
    if o.mismatches.is_empty() {
        let _ = writeln!(
            s,
            "Every technique gave the homogeneous technique's image, bit for bit, on all {} settings.\n",
            o.checked
        );
    } else {
        let _ = writeln!(s, "**Images differing from the homogeneous technique's:**\n");
        for m in &o.mismatches {
            let c = m.config;
            let _ = writeln!(
                s,
                "- {} at {}x{}, {} spheres, occupancy {}, tile {}: {} pixels",
                m.technique.name(),
                c.size,
                c.size,
                c.count,
                p.occupancies[c.occ],
                c.tile,
                m.pixels
            );
        }
        s.push('\n');
    }
    for &w in &o.which {
        let rows = o.rows(w);
        let occs: Vec<String> = p.occupancies.iter().map(|o| format!("{:.0}%", 100.0 * o)).collect();
        let counts: Vec<String> = p.counts.iter().map(ToString::to_string).collect();
        let tcounts: Vec<String> = p.tile_counts.iter().map(ToString::to_string).collect();
        let what = match w {
            Which::Objects => format!(
                "## Objects (the paper's figure 1)\n\n{0}x{0} images, {1}x{1} tiles, each row averaged over occupancies {2}.",
                p.size,
                p.tile,
                occs.join(", ")
            ),
            Which::Occupancy => format!(
                "## Occupied area (figure 2)\n\n{0}x{0} images, {1}x{1} tiles, each row averaged over {2} spheres.",
                p.size,
                p.tile,
                counts.join(", ")
            ),
            Which::Size => format!(
                "## Image size (figure 3)\n\n{0}x{0} tiles, each row averaged over {1} spheres at occupancies {2}.",
                p.tile,
                counts.join(", "),
                occs.join(", ")
            ),
            Which::Tiles => format!(
                "## Tile size (not in the paper, which fixed 32x32)\n\n{0}x{0} images, each row averaged over {1} spheres at occupancies {2}.",
                p.size,
                tcounts.join(", "),
                occs.join(", ")
            ),
        };
        let _ = writeln!(s, "{what}\n");
        let _ = write!(s, "| {} | degenerate tiles |", w.x_label());
        for n in &names {
            let _ = write!(s, " {n} |");
        }
        if hetero.is_some() {
            let _ = write!(s, " SIMD phase |");
        }
        for n in &names[1..] {
            let _ = write!(s, " advantage, {n} |");
        }
        let _ = writeln!(s, " paper (heterogeneous) |");
        let _ = writeln!(s, "|---:|---:|{}", "---:|".repeat(2 * names.len() + usize::from(hetero.is_some())));
        let paper = w.paper();
        for r in &rows {
            let _ = write!(s, "| {} | {:.0}% |", r.x, 100.0 * r.degenerate);
            for t in 0..names.len() {
                let _ = write!(s, " {:.2} |", r.total_ms[t]);
            }
            if let Some(h) = hetero {
                let _ = write!(s, " {:.2} |", r.primary_ms[h]);
            }
            for t in 1..names.len() {
                let _ = write!(s, " {:.0}% ({}/{} won) |", r.advantage(t), r.wins[t - 1], r.settings);
            }
            match paper.iter().find(|(x, _)| *x == r.x) {
                Some((_, a)) => {
                    let _ = writeln!(s, " {a:.0}% |");
                }
                None => {
                    let _ = writeln!(s, " |");
                }
            }
        }
        if let Some((_, file)) = charts.iter().find(|(c, _)| *c == w) {
            let _ = writeln!(s, "\n![{}]({file})", w.name());
        }
        s.push('\n');
    }
    s
}

/// One experiment's chart: each technique's time on the left; on the right, the advantage of
/// every other technique with the paper's figures dashed.
#[cfg(feature = "charts")]
pub fn chart(o: &Outcome, w: Which) -> Chart {
    let rows = o.rows(w);
    let names: Vec<&str> = o.plan.techniques.iter().map(|t| t.name()).collect();
    let line = |name: String, colour, f: &dyn Fn(&Row) -> f64| Series {
        name,
        colour,
        points: rows.iter().map(|r| (r.x, f(r))).collect(),
        dashed: false,
    };
    // A technique keeps its colour in both panels; black (3) is the paper's.
    let colour = |t: usize| if t < 3 { t } else { t + 1 };
    let times = (0..names.len()).map(|t| line(names[t].to_string(), colour(t), &|r| r.total_ms[t])).collect();
    let mut adv: Vec<Series> = (1..names.len())
        .map(|t| line(format!("{}, ours", names[t]), colour(t), &|r| r.advantage(t)))
        .collect();
    if !w.paper().is_empty() {
        adv.push(Series {
            name: "heterogeneous, paper".into(),
            points: w.paper().to_vec(),
            dashed: true,
            colour: 3,
        });
    }
    Chart {
        title: format!("{}: time and advantage over the homogeneous technique", w.name()),
        x_label: w.x_label().into(),
        left: ("time (ms)".into(), times),
        right: ("advantage (%)".into(), adv),
    }
}
