//! The paper's experiments (its section 5), reproduced: random-sphere scenes over the number of
//! objects, the occupied area and the image size, with 32 x 32 tiles, plus a sweep of the tile
//! size; every technique side by side on the same scenes, several repetitions, medians.
//!
//! One plan covers them all: the objects and occupancy experiments share the `size` x `size`
//! scenes (every object count at every occupancy), the size experiment adds the other sizes, and
//! the tile sweep re-renders some of the same scenes with other tiles. Each setting is rendered
//! once by every technique before timing (a warm-up that also checks that all techniques give
//! the same image, bit for bit); then come `reps` timed rounds, each over every setting, every
//! technique once per setting in a rotating order, so that neither a busy spell of the machine
//! nor going first favours one technique or setting.
//!
//! The advantage of a technique is `1 - T / T_homogeneous`, the fraction of the homogeneous
//! technique's time it saves (the paper's percentages); where an experiment averages over
//! scenes, it averages the median times first and takes the advantage of the averages.
//!
//! Each technique runs in the paper's setting (its MIMD side's secondary rays depth first, one
//! at a time, as the paper's scalar nodes traced them: the baseline and the comparison with the
//! paper) and with its secondary rays in lanes (today's best, `+lanes`), side by side.

mod report;

pub use report::*;

use std::collections::BTreeMap;

use crate::render::{Frame, Options, Secondary, Technique, render};
use crate::scene::Scene;
use crate::study::{Progress, median};
use crate::trace::Limits;

/// One of the experiments.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Which {
    /// Figure 1: time against the number of objects, `size` x `size`, averaged over occupancies.
    Objects,
    /// Figure 2: time against the occupied area, `size` x `size`, averaged over object counts.
    Occupancy,
    /// Figure 3: time against the image side, averaged over object counts and occupancies.
    Size,
    /// Not in the paper (it fixed 32 x 32): time against the tile side.
    Tiles,
}

impl Which {
    /// Every experiment.
    pub const ALL: [Which; 4] = [Which::Objects, Which::Occupancy, Which::Size, Which::Tiles];

    /// The name the CLI and the outputs use.
    pub fn name(self) -> &'static str {
        match self {
            Which::Objects => "objects",
            Which::Occupancy => "occupancy",
            Which::Size => "size",
            Which::Tiles => "tiles",
        }
    }

    /// The paper's advantage of the heterogeneous technique (percent) at the ends of its range,
    /// keyed by the experiment's x value; the paper gives no others in its text.
    pub fn paper(self) -> &'static [(f64, f64)] {
        match self {
            Which::Objects => &[(10.0, 10.0), (50.0, 23.0)],
            Which::Occupancy => &[(20.0, 17.0), (80.0, 12.0)],
            Which::Size => &[(192.0, 11.0), (384.0, 17.0)],
            Which::Tiles => &[],
        }
    }

    fn x_label(self) -> &'static str {
        match self {
            Which::Objects => "objects",
            Which::Occupancy => "occupancy (%)",
            Which::Size => "image side (pixels)",
            Which::Tiles => "tile side (pixels)",
        }
    }
}

/// A technique as the experiments run it: its secondary rays depth first (the paper's setting)
/// or in lanes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Variant {
    /// The technique.
    pub technique: Technique,
    /// How its MIMD side traces the secondary rays.
    pub secondary: Secondary,
}

impl Variant {
    /// The technique in the paper's setting: secondary rays depth first, one at a time.
    pub const fn paper(technique: Technique) -> Variant {
        Variant { technique, secondary: Secondary::Scalar }
    }

    /// The technique with its secondary rays in lanes.
    pub const fn lanes(technique: Technique) -> Variant {
        Variant { technique, secondary: Secondary::Lanes }
    }

    /// The name the outputs use: the technique's, with `+lanes` for secondary rays in lanes.
    pub fn name(self) -> &'static str {
        match (self.technique, self.secondary) {
            (t, Secondary::Scalar) => t.name(),
            (Technique::Homogeneous, Secondary::Lanes) => "homogeneous+lanes",
            (Technique::Heterogeneous, Secondary::Lanes) => "heterogeneous+lanes",
            (Technique::TiledSimd, Secondary::Lanes) => "tiled-simd+lanes",
            (Technique::Reference, Secondary::Lanes) => "reference+lanes",
        }
    }
}

/// What to run.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Image sides of the size experiment.
    pub sizes: Vec<usize>,
    /// Object counts.
    pub counts: Vec<usize>,
    /// Target occupancies (fractions).
    pub occupancies: Vec<f64>,
    /// Image side of the objects, occupancy and tiles experiments.
    pub size: usize,
    /// Tile side of the paper's experiments.
    pub tile: usize,
    /// Tile sides of the tile sweep.
    pub tile_sweep: Vec<usize>,
    /// Object counts of the tile sweep (at every occupancy).
    pub tile_counts: Vec<usize>,
    /// Timed repetitions of each render.
    pub reps: usize,
    /// Seed of the scene generator (each scene's own seed is derived from it).
    pub seed: u64,
    /// Worker threads (`None`: every core).
    pub threads: Option<usize>,
    /// Techniques to compare; the first is the baseline of the advantages and of the image
    /// check, and must be the homogeneous one in the paper's setting.
    pub techniques: Vec<Variant>,
    /// Ray-tree limits.
    pub limits: Limits,
}

impl Plan {
    /// The paper's parameters: 384 x 384 with 10..50 spheres at 20/50/80%, sides 192..384,
    /// 32 x 32 tiles; a sweep of 8..128 tiles; eleven repetitions; the three techniques in the
    /// paper's setting, then with their secondary rays in lanes.
    pub fn paper() -> Plan {
        Plan {
            sizes: vec![192, 256, 320, 384],
            counts: vec![10, 20, 30, 40, 50],
            occupancies: vec![0.2, 0.5, 0.8],
            size: 384,
            tile: 32,
            tile_sweep: vec![8, 16, 32, 64, 128],
            tile_counts: vec![10, 30, 50],
            reps: 11,
            seed: 1,
            threads: None,
            techniques: [Variant::paper, Variant::lanes]
                .into_iter()
                .flat_map(|v| [Technique::Homogeneous, Technique::Heterogeneous, Technique::TiledSimd].map(v))
                .collect(),
            limits: Limits::default(),
        }
    }

    /// A small plan of the same shape that runs in seconds (for CI and a first look).
    pub fn quick() -> Plan {
        Plan {
            sizes: vec![64, 96],
            counts: vec![4, 12],
            occupancies: vec![0.2, 0.8],
            size: 96,
            tile: 32,
            tile_sweep: vec![16, 32],
            tile_counts: vec![12],
            reps: 2,
            ..Plan::paper()
        }
    }

    /// The renders the experiments need, each once, in a stable order.
    pub fn configs(&self, which: &[Which]) -> Vec<Config> {
        let mut out = std::collections::BTreeSet::new();
        let occs = 0..self.occupancies.len();
        for &w in which {
            match w {
                Which::Objects | Which::Occupancy => {
                    for &count in &self.counts {
                        out.extend(occs.clone().map(|occ| Config {
                            size: self.size,
                            count,
                            occ,
                            tile: self.tile,
                        }));
                    }
                }
                Which::Size => {
                    for &size in &self.sizes {
                        for &count in &self.counts {
                            out.extend(occs.clone().map(|occ| Config { size, count, occ, tile: self.tile }));
                        }
                    }
                }
                Which::Tiles => {
                    for &tile in &self.tile_sweep {
                        for &count in &self.tile_counts {
                            out.extend(occs.clone().map(|occ| Config { size: self.size, count, occ, tile }));
                        }
                    }
                }
            }
        }
        out.into_iter().collect()
    }

    /// Refuses plans that cannot run.
    ///
    /// # Errors
    /// Empty lists, zero sizes or repetitions, occupancies outside (0, 1), or a first technique
    /// that is not the homogeneous one in the paper's setting.
    pub fn check(&self) -> Result<(), String> {
        if self.sizes.is_empty() || self.counts.is_empty() || self.occupancies.is_empty() {
            return Err("the plan needs at least one size, object count and occupancy".into());
        }
        if self.tile_sweep.is_empty() || self.tile_counts.is_empty() {
            return Err("the tile sweep needs at least one tile side and object count".into());
        }
        if self.reps == 0 {
            return Err("--reps must be at least 1".into());
        }
        if let Some(t) = self.tile_sweep.iter().chain([&self.tile]).find(|&&t| t == 0) {
            return Err(format!("tile side {t} must be at least 1"));
        }
        if let Some(o) = self.occupancies.iter().find(|o| !(**o > 0.0 && **o < 1.0)) {
            return Err(format!("occupancy {o} must be strictly between 0 and 1"));
        }
        if self.techniques.first() != Some(&Variant::paper(Technique::Homogeneous)) {
            return Err(
                "the first technique must be the homogeneous one with its secondary rays depth first (the baseline)"
                    .into(),
            );
        }
        Ok(())
    }

    fn scene_seed(&self, count: usize, occ: usize) -> u64 {
        self.seed.wrapping_mul(1_000_003).wrapping_add(1000 * count as u64 + occ as u64)
    }
}

/// One render setting: image side, object count, occupancy (an index into the plan's list) and
/// tile side.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Config {
    /// Image side.
    pub size: usize,
    /// Spheres.
    pub count: usize,
    /// Index into [`Plan::occupancies`].
    pub occ: usize,
    /// Tile side.
    pub tile: usize,
}

/// One timed render.
#[derive(Clone, Debug)]
pub struct Measurement {
    /// Its setting.
    pub config: Config,
    /// The occupancy the scene reached.
    pub occupancy: f64,
    /// The technique.
    pub technique: Variant,
    /// Repetition number.
    pub rep: usize,
    /// Wall time, ms.
    pub total_ms: f64,
    /// Primary phase, ms (as [`crate::render::Stats`]).
    pub primary_ms: f64,
    /// Secondary phase, ms.
    pub secondary_ms: f64,
    /// Tiles in the image.
    pub tiles: usize,
    /// Tiles no primary ray hits.
    pub degenerate: usize,
}

/// A technique whose image differed from the baseline's.
#[derive(Clone, Debug)]
pub struct Mismatch {
    /// Where.
    pub config: Config,
    /// Which technique.
    pub technique: Variant,
    /// Pixels whose colour, id or depth differ in any bit.
    pub pixels: usize,
}

/// Everything a run measured.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// The plan it ran.
    pub plan: Plan,
    /// The experiments it ran.
    pub which: Vec<Which>,
    /// Every timed render.
    pub runs: Vec<Measurement>,
    /// Every image that differed from the homogeneous technique's (none expected).
    pub mismatches: Vec<Mismatch>,
    /// Settings compared for the image check.
    pub checked: usize,
}

/// Runs the experiments of `which` under `plan`.
///
/// # Errors
/// A plan that [`Plan::check`] refuses, a scene that cannot reach its occupancy, or a failing
/// render.
pub fn run(plan: &Plan, which: &[Which], progress: Progress<'_>) -> Result<Outcome, String> {
    plan.check()?;
    run_rounds(plan, which, plan.reps, progress)
}

/// The image check alone: every setting of the experiments rendered once by every technique
/// and compared with the baseline's image, bit for bit. The settings checked and the
/// mismatches.
///
/// # Errors
/// As [`run`] (the plan's repetitions are not used).
pub fn check_images(plan: &Plan, which: &[Which]) -> Result<(usize, Vec<Mismatch>), String> {
    Plan { reps: 1, ..plan.clone() }.check()?;
    let out = run_rounds(plan, which, 0, &mut |_, _, _| {})?;
    Ok((out.checked, out.mismatches))
}

fn run_rounds(plan: &Plan, which: &[Which], reps: usize, progress: Progress<'_>) -> Result<Outcome, String> {
    let configs = plan.configs(which);
    let n = plan.techniques.len();
    let total = configs.len() * n * (reps + 1);
    let mut out = Outcome {
        plan: plan.clone(),
        which: which.to_vec(),
        runs: Vec::new(),
        mismatches: Vec::new(),
        checked: 0,
    };
    // Every scene first (several settings share one).
    let mut scenes: BTreeMap<(usize, usize, usize), (Scene, f64)> = BTreeMap::new();
    for c in &configs {
        if let std::collections::btree_map::Entry::Vacant(v) = scenes.entry((c.size, c.count, c.occ)) {
            let target = plan.occupancies[c.occ];
            progress(
                0,
                total,
                &format!("scene {}x{}, {} spheres, {:.0}%", c.size, c.size, c.count, 100.0 * target),
            );
            v.insert(crate::scene::random::spheres(
                c.count,
                target,
                c.size,
                plan.scene_seed(c.count, c.occ),
            )?);
        }
    }
    let opts = |c: &Config, v: Variant| Options {
        technique: v.technique,
        tile: c.tile,
        threads: plan.threads,
        limits: plan.limits,
        secondary: v.secondary,
        ..Options::default()
    };
    let label = |c: &Config, occupancy: f64, round: &str| {
        format!(
            "{round}: {}x{}, {} spheres, {:.0}%, tile {}",
            c.size,
            c.size,
            c.count,
            100.0 * occupancy,
            c.tile
        )
    };
    let mut done = 0;
    // Round 0: every render once, as a warm-up and to check that every technique gives the
    // baseline's image.
    for c in &configs {
        let (scene, occupancy) = &scenes[&(c.size, c.count, c.occ)];
        progress(done, total, &label(c, *occupancy, "check"));
        let mut baseline: Option<Frame> = None;
        for &t in &plan.techniques {
            let (frame, _) = render(scene, &opts(c, t))?;
            match &baseline {
                None => baseline = Some(frame),
                Some(b) => {
                    let pixels = differing_pixels(b, &frame);
                    if pixels > 0 {
                        out.mismatches.push(Mismatch { config: *c, technique: t, pixels });
                    }
                }
            }
            done += 1;
        }
        out.checked += 1;
    }
    // Then `reps` timed rounds over every setting, so that a busy spell of the machine falls on
    // one repetition of many settings rather than on every repetition of one; within a setting
    // the techniques take turns going first.
    for rep in 0..reps {
        for (i, c) in configs.iter().enumerate() {
            let (scene, occupancy) = &scenes[&(c.size, c.count, c.occ)];
            progress(done, total, &label(c, *occupancy, &format!("round {}/{reps}", rep + 1)));
            for k in 0..n {
                let technique = plan.techniques[(k + rep + i) % n];
                let (_, s) = render(scene, &opts(c, technique))?;
                out.runs.push(Measurement {
                    config: *c,
                    occupancy: *occupancy,
                    technique,
                    rep,
                    total_ms: s.time_total_ms,
                    primary_ms: s.time_primary_ms,
                    secondary_ms: s.time_secondary_ms,
                    tiles: s.tiles_total,
                    degenerate: s.tiles_degenerate,
                });
                done += 1;
            }
        }
    }
    progress(total, total, "done");
    Ok(out)
}

/// Pixels whose colour, object id or depth differ in any bit.
pub fn differing_pixels(a: &Frame, b: &Frame) -> usize {
    if (a.width, a.height) != (b.width, b.height) {
        return a.width * a.height;
    }
    let bits = |c: &[f32; 3]| c.map(f32::to_bits);
    (0..a.rgb.len())
        .filter(|&i| {
            bits(&a.rgb[i]) != bits(&b.rgb[i])
                || a.ids[i] != b.ids[i]
                || a.depth[i].to_bits() != b.depth[i].to_bits()
        })
        .count()
}

/// The medians of one setting and technique.
#[derive(Clone, Copy, Debug)]
pub struct Cell {
    /// Median wall time, ms.
    pub total_ms: f64,
    /// Median primary phase, ms.
    pub primary_ms: f64,
    /// Median secondary phase, ms.
    pub secondary_ms: f64,
    /// Fastest and slowest repetitions, ms.
    pub range_ms: (f64, f64),
}

impl Outcome {
    /// Medians per setting and technique.
    pub fn cells(&self) -> BTreeMap<(Config, usize), Cell> {
        let mut groups: BTreeMap<(Config, usize), Vec<&Measurement>> = BTreeMap::new();
        for m in &self.runs {
            let t = self.plan.techniques.iter().position(|&t| t == m.technique).unwrap_or(0);
            groups.entry((m.config, t)).or_default().push(m);
        }
        groups
            .into_iter()
            .map(|(k, ms)| {
                let col = |f: fn(&Measurement) -> f64| median(&ms.iter().map(|m| f(m)).collect::<Vec<_>>());
                let totals = ms.iter().map(|m| m.total_ms);
                let range = (totals.clone().fold(f64::INFINITY, f64::min), totals.fold(0.0, f64::max));
                let cell = Cell {
                    total_ms: col(|m| m.total_ms),
                    primary_ms: col(|m| m.primary_ms),
                    secondary_ms: col(|m| m.secondary_ms),
                    range_ms: range,
                };
                (k, cell)
            })
            .collect()
    }

    /// The settings of an experiment, each with its x value.
    fn points(&self, w: Which) -> Vec<(Config, f64)> {
        let p = &self.plan;
        self.plan
            .configs(&[w])
            .into_iter()
            .map(|c| {
                let x = match w {
                    Which::Objects => c.count as f64,
                    Which::Occupancy => (100.0 * p.occupancies[c.occ]).round(),
                    Which::Size => c.size as f64,
                    Which::Tiles => c.tile as f64,
                };
                (c, x)
            })
            .collect()
    }

    /// One experiment's rows: each x value with every technique's mean (over the settings at
    /// that x) of median times, ms.
    pub fn rows(&self, w: Which) -> Vec<Row> {
        let cells = self.cells();
        let mut by_x: BTreeMap<u64, (f64, Vec<Config>)> = BTreeMap::new();
        for (c, x) in self.points(w) {
            by_x.entry(x.to_bits()).or_insert((x, Vec::new())).1.push(c);
        }
        let mut rows: Vec<Row> = by_x
            .into_values()
            .map(|(x, configs)| {
                let mean = |t: usize, f: fn(&Cell) -> f64| {
                    let v: Vec<f64> = configs.iter().filter_map(|c| cells.get(&(*c, t)).map(f)).collect();
                    v.iter().sum::<f64>() / v.len() as f64
                };
                let n = self.plan.techniques.len();
                let wins = (1..n)
                    .map(|t| {
                        configs
                            .iter()
                            .filter(|c| match (cells.get(&(**c, t)), cells.get(&(**c, 0))) {
                                (Some(a), Some(b)) => a.total_ms < b.total_ms,
                                _ => false,
                            })
                            .count()
                    })
                    .collect();
                Row {
                    x,
                    total_ms: (0..n).map(|t| mean(t, |c| c.total_ms)).collect(),
                    primary_ms: (0..n).map(|t| mean(t, |c| c.primary_ms)).collect(),
                    secondary_ms: (0..n).map(|t| mean(t, |c| c.secondary_ms)).collect(),
                    wins,
                    settings: configs.len(),
                    degenerate: {
                        let ds: Vec<f64> = configs
                            .iter()
                            .filter_map(|c| {
                                self.runs
                                    .iter()
                                    .find(|m| m.config == *c)
                                    .map(|m| m.degenerate as f64 / m.tiles as f64)
                            })
                            .collect();
                        ds.iter().sum::<f64>() / ds.len() as f64
                    },
                }
            })
            .collect();
        rows.sort_by(|a, b| a.x.total_cmp(&b.x));
        rows
    }
}

/// One x value of an experiment.
#[derive(Clone, Debug)]
pub struct Row {
    /// The experiment's parameter.
    pub x: f64,
    /// Per technique (plan order), the mean of median wall times, ms.
    pub total_ms: Vec<f64>,
    /// Per technique, the mean of median primary-phase times, ms.
    pub primary_ms: Vec<f64>,
    /// Per technique, the mean of median secondary-phase times, ms.
    pub secondary_ms: Vec<f64>,
    /// Per technique after the first, the settings where its median beats the baseline's.
    pub wins: Vec<usize>,
    /// Settings averaged.
    pub settings: usize,
    /// Mean fraction of degenerate tiles.
    pub degenerate: f64,
}

impl Row {
    /// Technique `t`'s advantage over the baseline, percent.
    pub fn advantage(&self, t: usize) -> f64 {
        100.0 * (1.0 - self.total_ms[t] / self.total_ms[0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn medians() {
        for (xs, m) in [(&[3.0, 1.0, 2.0][..], 2.0), (&[4.0, 1.0, 3.0, 2.0], 2.5), (&[5.0], 5.0)] {
            assert_eq!(median(xs), m);
        }
        assert!(median(&[]).is_nan());
    }

    #[test]
    fn the_paper_plan_has_the_papers_settings() {
        let p = Plan::paper();
        // 5 counts x 3 occupancies at 384; the size experiment adds 3 more sides; the sweep adds
        // 4 more tiles x 3 counts x 3 occupancies.
        assert_eq!(p.configs(&[Which::Objects]).len(), 15);
        assert_eq!(p.configs(&[Which::Objects, Which::Occupancy]).len(), 15);
        assert_eq!(p.configs(&[Which::Size]).len(), 60);
        assert_eq!(p.configs(&Which::ALL).len(), 60 + 4 * 9);
    }

    #[test]
    fn bad_plans_are_refused() {
        type Case = (&'static str, fn(&mut Plan));
        let cases: [Case; 6] = [
            ("reps", |p| p.reps = 0),
            ("occupancy", |p| p.occupancies = vec![1.0]),
            ("tile", |p| p.tile_sweep = vec![0]),
            ("first technique", |p| p.techniques = vec![Variant::paper(Technique::Heterogeneous)]),
            ("first technique", |p| p.techniques = vec![Variant::lanes(Technique::Homogeneous)]),
            ("at least one", |p| p.counts.clear()),
        ];
        for (what, f) in cases {
            let mut p = Plan::quick();
            f(&mut p);
            let e = p.check().unwrap_err();
            assert!(e.contains(what), "{what}: {e}");
        }
    }
}
