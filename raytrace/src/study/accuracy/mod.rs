//! Speed against error: every technique on the built-in scene, on random-sphere scenes of the
//! paper's sizes and on one scene per hard case, against the f64 reference; and sweeps of the ray
//! tree's limits (maximum depth, adaptive-depth threshold) against a converged f64 image.
//!
//! Each run is timed over several repetitions (the median; the runs of one round go in rotating
//! order, as in [`crate::study::experiment`]) and compared with its truth in linear colour: RMSE, PSNR
//! (peak 1), relMSE (`(a - b)^2 / (b^2 + 0.01)`, averaged), and the pixels whose object id (or
//! hit / miss) differs. On scenes of spheres a differing id is classified: at a **silhouette**
//! when the f64 ray passes within [`SILHOUETTE`] of the edge of either sphere (its relative
//! discriminant `1 - |g|^2 / r^2` is smaller), a **depth tie** when both spheres are hit at
//! distances within [`TIE`] of each other; where another kind of object is involved, at an
//! **edge** when the reference's ids change within the pixel's 3 x 3 neighbourhood (the pixel
//! straddles an outline); otherwise **other** (a real misclassification).
//!
//! Technique rows compare with the reference at the same limits (the error of f32 and of the
//! kernels alone); sweep rows compare with the reference at the strictest limits of the sweep
//! (the error of cutting the ray tree short), so that point of the f64 sweep is exact by
//! construction.

mod report;

pub use report::*;

use crate::math::V3;
use crate::render::{Frame, Options, Precision, Secondary, Technique, render};
use crate::scene::{Compiled, ObjectId, Scene};
use crate::study::{Progress, median};
use crate::trace::Limits;

/// A differing id counts as a silhouette case when the ray passes closer than this (relative
/// discriminant) to a sphere's edge: within about `SILHOUETTE / 2` of the radius.
pub const SILHOUETTE: f64 = 1e-3;

/// A differing id counts as a depth tie when both objects are hit within this relative distance.
pub const TIE: f64 = 1e-4;

/// What to run.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Random-sphere scenes: image side, spheres, target occupancy.
    pub random: Vec<(usize, usize, f64)>,
    /// Image width of the built-in and hard-case scenes (the height keeps their aspect).
    pub width: usize,
    /// Maximum depths of the depth sweep (at the default threshold).
    pub depths: Vec<u32>,
    /// Thresholds of the adaptive-depth sweep (at the default maximum depth).
    pub thresholds: Vec<f64>,
    /// Timed repetitions of each run.
    pub reps: usize,
    /// Worker threads (`None`: every core).
    pub threads: Option<usize>,
    /// Seed of the random scenes.
    pub seed: u64,
}

impl Plan {
    /// The full plan: the paper's image sides (192 and 384) with 10 to 50 spheres at 20 to 80%
    /// occupancy, the built-in scene at 640 x 480, depths 1..8, thresholds 0..0.1.
    pub fn full() -> Plan {
        Plan {
            random: vec![(384, 10, 0.5), (384, 50, 0.5), (192, 30, 0.2), (192, 30, 0.8)],
            width: 640,
            depths: (1..=8).collect(),
            thresholds: vec![0.0, 1e-4, 1e-3, 1e-2, 3e-2, 1e-1],
            reps: 5,
            threads: None,
            seed: 1,
        }
    }

    /// The same shape at small sizes, in seconds (for CI and a first look).
    pub fn quick() -> Plan {
        Plan {
            random: vec![(64, 10, 0.5), (48, 20, 0.8)],
            width: 96,
            depths: vec![1, 3, 5],
            thresholds: vec![0.0, 1e-3, 1e-1],
            reps: 1,
            ..Plan::full()
        }
    }

    /// Refuses plans that cannot run.
    ///
    /// # Errors
    /// No repetitions, an empty sweep, a zero size, an occupancy outside (0, 1), a negative or
    /// non-finite threshold, a zero depth.
    pub fn check(&self) -> Result<(), String> {
        if self.reps == 0 {
            return Err("--reps must be at least 1".into());
        }
        if self.depths.is_empty() || self.thresholds.is_empty() {
            return Err("the sweeps need at least one depth and one threshold".into());
        }
        if self.width < 8 {
            return Err(format!("image width {} must be at least 8", self.width));
        }
        if let Some(d) = self.depths.iter().find(|&&d| d == 0) {
            return Err(format!("maximum depth {d} must be at least 1"));
        }
        if let Some(t) = self.thresholds.iter().find(|t| !(t.is_finite() && **t >= 0.0)) {
            return Err(format!("threshold {t} must be finite and at least 0"));
        }
        for &(size, count, occ) in &self.random {
            if size == 0 || count == 0 || !(occ > 0.0 && occ < 1.0) {
                return Err(format!("random scene {size} px, {count} spheres, occupancy {occ}: impossible"));
            }
        }
        Ok(())
    }
}

/// One scene of the report.
#[derive(Clone, Debug)]
pub struct Case {
    /// Short name.
    pub name: String,
    /// `built-in`, `random` or `hard`.
    pub kind: &'static str,
    /// The scene.
    pub scene: Scene,
}

/// The hard cases, each a scene in the scene language: what makes it hard is in its name.
const HARD: &[(&str, &str)] = &[
    (
        "small sphere far away",
        "camera { eye 0 0 0 look_at 0 0 -1 up 0 1 0 fov 0.01 resolution 64 64 }
         light { position 0 1e4 0 colour 1 1 1 }
         material m { colour 0.8 0.7 0.6 diffuse 0.9 specular 0.3 shininess 20 }
         object m { sphere { centre 0.3 0.2 -10000 radius 0.7 } }
         object m { sphere { centre -0.4 -0.3 -10000.5 radius 0.6 } }",
    ),
    (
        "huge sphere under the eye",
        "camera { eye 0 1 0 look_at 0 0 -6 up 0 1 0 fov 60 resolution 64 48 }
         light { position 4 8 2 colour 1 1 1 }
         material ground { colour 0.7 0.7 0.7 diffuse 0.9 }
         material red { colour 0.9 0.2 0.1 diffuse 0.8 specular 0.4 shininess 30 reflection 0.2 }
         object ground { sphere { centre 0 -10000 0 radius 10000 } }
         object red { sphere { centre 0 0.6 -5 radius 0.6 } }",
    ),
    (
        "glass with total internal reflection",
        "camera { eye 0 1.6 4.5 look_at 0 0.6 0 up 0 1 0 fov 45 resolution 64 48 }
         light { position -3 6 4 colour 1 1 1 }
         background 0.3 0.4 0.6
         material floor { colour 0.8 0.8 0.7 diffuse 0.8 reflection 0.1 }
         material glass { colour 1 1 1 diffuse 0.05 specular 0.9 shininess 200 reflection 0.1 transmission 0.85 ior 1.5 }
         material red { colour 0.9 0.2 0.1 diffuse 0.8 }
         object floor { plane { normal 0 1 0 offset 0 } }
         object glass { box { min -0.8 0 -0.8 max 0.8 1.6 0.8 rotate 0 1 0 35 } }
         object red { sphere { centre 0.6 0.4 -2 radius 0.4 } }",
    ),
    (
        "CSG with coincident faces",
        "camera { eye 3 2.5 6 look_at 0 0.6 0 up 0 1 0 fov 45 resolution 64 48 }
         light { position 5 8 5 colour 1 1 1 }
         material m { colour 0.8 0.6 0.3 diffuse 0.8 specular 0.3 shininess 20 }
         object m { difference { box { min -1 0 -1 max 1 1 1 } box { min 0 0 -1 max 1 1 1 } } }
         object m { union { box { min 1.5 0 -1 max 2.5 1 0 } box { min 1.5 0 0 max 2.5 1 1 } } }
         object m { difference { box { min -1 1.2 -1 max 1 1.8 1 } sphere { centre 1 1.8 1 radius 0.5 } } }
         object m { intersection { sphere { centre -2.2 0.5 0 radius 0.7 } sphere { centre -2.2 0.5 0 radius 0.7 } } }",
    ),
    (
        "grazing rays",
        "camera { eye 0 0.02 0 look_at 0 0.02 -10 up 0 1 0 fov 40 resolution 64 48 }
         light { position 3 5 -2 colour 1 1 1 }
         material floor { colour 0.8 0.8 0.8 diffuse 0.9 reflection 0.3 }
         material ball { colour 0.2 0.4 0.9 diffuse 0.8 specular 0.5 shininess 40 }
         object floor { plane { normal 0 1 0 offset 0 } }
         object ball { sphere { centre -1 0.5 -6 radius 0.5 } }
         object ball { sphere { centre 1.5 0.3 -9 radius 0.3 } }",
    ),
];

/// Sets a scene's width to `width`, keeping its aspect ratio.
fn resized(mut s: Scene, width: usize) -> Scene {
    let aspect = s.camera.height as f64 / s.camera.width as f64;
    s.camera.width = width;
    s.camera.height = ((width as f64 * aspect).round() as usize).max(1);
    s
}

/// The scenes of the plan: the built-in one, the random ones, the hard cases (the built-in scene
/// moved 1e4 from the origin among them).
///
/// # Errors
/// A random scene that cannot reach its occupancy.
pub fn cases(plan: &Plan) -> Result<Vec<Case>, String> {
    let mut out = vec![Case {
        name: "built-in".into(),
        kind: "built-in",
        scene: resized(Scene::default_scene(), plan.width),
    }];
    for (i, &(size, count, occ)) in plan.random.iter().enumerate() {
        let (scene, _) = crate::scene::random::spheres(count, occ, size, plan.seed.wrapping_add(i as u64))?;
        out.push(Case {
            name: format!("{size}x{size}, {count} spheres, {:.0}%", 100.0 * occ),
            kind: "random",
            scene,
        });
    }
    for (name, src) in HARD {
        let scene = crate::io::scene_lang::parse(src).map_err(|e| format!("hard case {name}: {e:?}"))?;
        out.push(Case { name: (*name).into(), kind: "hard", scene: resized(scene, plan.width / 2) });
    }
    out.push(Case {
        name: "far from the origin (built-in, moved 1e4)".into(),
        kind: "hard",
        scene: resized(Scene::default_scene(), plan.width / 2).transformed(1.0, V3::splat(1e4)),
    });
    Ok(out)
}

/// Which comparison a run belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sweep {
    /// Every technique at the default limits, against the reference at the same limits.
    Techniques,
    /// The maximum depth, against the reference at the sweep's strictest limits.
    Depth,
    /// The adaptive-depth threshold, likewise.
    Threshold,
}

impl Sweep {
    /// The name the outputs use.
    pub fn name(self) -> &'static str {
        match self {
            Sweep::Techniques => "techniques",
            Sweep::Depth => "max depth",
            Sweep::Threshold => "threshold",
        }
    }
}

/// Errors of an image against its truth, in linear colour.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Errors {
    /// Root mean squared error over pixels and channels.
    pub rmse: f64,
    /// Peak signal-to-noise ratio, dB, peak 1 (infinite for identical images).
    pub psnr: f64,
    /// Mean of `(a - b)^2 / (b^2 + 0.01)` over pixels and channels.
    pub relmse: f64,
    /// Pixels whose object id differs (hit against miss included).
    pub id_mismatches: usize,
    /// Of those, at a silhouette ([`SILHOUETTE`]).
    pub silhouette: usize,
    /// Of those, depth ties ([`TIE`]).
    pub ties: usize,
    /// Of those, not on spheres but within a pixel of an outline in the reference.
    pub edge: usize,
    /// Of those, neither (or not classified: objects other than spheres).
    pub other: usize,
}

/// The mean squared error and the relMSE of `a` against `truth` in linear colour.
fn colour_errors(a: &Frame, truth: &Frame) -> (f64, f64) {
    let n = a.rgb.len().max(1) as f64 * 3.0;
    let (mut se, mut rel) = (0.0, 0.0);
    for (p, q) in a.rgb.iter().zip(&truth.rgb) {
        for k in 0..3 {
            let (x, y) = (f64::from(p[k]), f64::from(q[k]));
            se += (x - y) * (x - y);
            rel += (x - y) * (x - y) / (y * y + 0.01);
        }
    }
    (se / n, rel / n)
}

/// `a` against `truth` (frames of one scene's size). Differing ids are classified against the
/// f64 scene `scene`.
pub fn errors(a: &Frame, truth: &Frame, scene: &Compiled<f64>) -> Errors {
    let (mse, relmse) = colour_errors(a, truth);
    let mut e = Errors {
        rmse: mse.sqrt(),
        psnr: if mse > 0.0 { -10.0 * mse.log10() } else { f64::INFINITY },
        relmse,
        ..Errors::default()
    };
    for (i, (&x, &y)) in a.ids.iter().zip(&truth.ids).enumerate() {
        if x != y {
            e.id_mismatches += 1;
            let (px, py) = (i % a.width, i / a.width);
            match classify(scene, px, py, [x, y]) {
                Class::Silhouette => e.silhouette += 1,
                Class::Tie => e.ties += 1,
                Class::Unknown if on_outline(truth, px, py) => e.edge += 1,
                Class::Other | Class::Unknown => e.other += 1,
            }
        }
    }
    e
}

enum Class {
    Silhouette,
    Tie,
    /// Both spheres (or a sphere and nothing), neither grazed nor tied.
    Other,
    /// An object other than a sphere is involved.
    Unknown,
}

/// Whether the ids of `f` change within the 3 x 3 pixels around `(px, py)`.
fn on_outline(f: &Frame, px: usize, py: usize) -> bool {
    let id = f.ids[py * f.width + px];
    (py.saturating_sub(1)..(py + 2).min(f.height))
        .any(|y| (px.saturating_sub(1)..(px + 2).min(f.width)).any(|x| f.ids[y * f.width + x] != id))
}

/// Why two ids of pixel `(px, py)` can differ: the f64 primary ray grazes one of the spheres,
/// or meets both at (nearly) the same distance.
fn classify(scene: &Compiled<f64>, px: usize, py: usize, ids: [ObjectId; 2]) -> Class {
    let (o, d) = (scene.eye, scene.primary_dir(px, py));
    // Per id: the sphere's relative discriminant and its nearer distance, if it is a sphere.
    let sphere = |id: ObjectId| -> Option<(f64, f64)> {
        let s = scene.objects.solids().get(id.index()?)?;
        let crate::geom::Prim::Sphere { c, r } = *s.as_prim()? else { return None };
        let f: V3<f64> = o - c;
        let b = -f.dot(d);
        let g = f + d * b;
        let rel = 1.0 - g.length_squared() / (r * r);
        Some((rel, b - (rel.max(0.0) * r * r).sqrt()))
    };
    let (a, b) = (sphere(ids[0]), sphere(ids[1]));
    // A miss against a hit: only the hit sphere can be grazed.
    let known = |id: ObjectId, s: Option<(f64, f64)>| !id.is_object() || s.is_some();
    if !known(ids[0], a) || !known(ids[1], b) {
        return Class::Unknown;
    }
    if [a, b].iter().flatten().any(|(rel, _)| rel.abs() < SILHOUETTE) {
        return Class::Silhouette;
    }
    if let (Some((_, ta)), Some((_, tb))) = (a, b)
        && (ta - tb).abs() <= TIE * ta.abs().max(tb.abs())
    {
        return Class::Tie;
    }
    Class::Other
}

/// One run of the report: its setting, median time and errors.
#[derive(Clone, Debug)]
pub struct Run {
    /// Index into [`Outcome::cases`].
    pub case: usize,
    /// Which comparison.
    pub sweep: Sweep,
    /// Technique.
    pub technique: Technique,
    /// Its precision (the reference's is f64).
    pub precision: Precision,
    /// How its secondary rays were traced.
    pub secondary: Secondary,
    /// Ray-tree limits.
    pub limits: Limits,
    /// Median wall time, ms.
    pub time_ms: f64,
    /// Fastest and slowest repetitions, ms.
    pub range_ms: (f64, f64),
    /// Against its truth.
    pub errors: Errors,
    /// On the built-in scene, the RMSE against the converged reference (the sweeps' truth), so
    /// that every run of that scene is on one scale for the chart; `None` elsewhere.
    pub converged_rmse: Option<f64>,
    /// Rays traced (primary, secondary and shadow).
    pub rays: u64,
}

impl Run {
    /// `f32` or `f64`.
    pub fn precision(&self) -> &'static str {
        if self.technique == Technique::Reference { "f64" } else { self.precision.name() }
    }

    /// The technique's name, with "depth first" where its secondary rays were not in lanes.
    pub fn technique_name(&self) -> String {
        match self.secondary {
            Secondary::Lanes => self.technique.name().into(),
            Secondary::Scalar => format!("{}, depth first", self.technique.name()),
        }
    }
}

/// Everything a run measured.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// The plan.
    pub plan: Plan,
    /// The scenes: name, kind, width, height.
    pub cases: Vec<(String, &'static str, usize, usize)>,
    /// Every run, techniques first, case by case, then the sweeps on the built-in scene.
    pub runs: Vec<Run>,
}

/// One run to make: case, sweep, technique and precision, limits, and the limits of the
/// reference it is compared with.
type Setting = (usize, Sweep, (Technique, Precision, Secondary), Limits, Limits);

/// Runs the plan.
///
/// # Errors
/// A plan [`Plan::check`] refuses, a scene that cannot be made, or a failing render.
pub fn run(plan: &Plan, progress: Progress<'_>) -> Result<Outcome, String> {
    plan.check()?;
    let cases = cases(plan)?;
    // Each scene in f64, once, for classifying differing ids.
    let compiled: Vec<Compiled<f64>> = cases.iter().map(|c| Compiled::new(&c.scene)).collect();
    // The reference, then every other technique in f32 and in f64, secondary rays in lanes (the
    // default); then the paper's two techniques in f32 with them depth first, one at a time
    // (the same images bit for bit, so the same errors: what they show is the time).
    let mut techniques = vec![(Technique::Reference, Precision::F64, Secondary::Lanes)];
    for p in [Precision::F32, Precision::F64] {
        for t in [Technique::Homogeneous, Technique::Heterogeneous, Technique::TiledSimd] {
            techniques.push((t, p, Secondary::Lanes));
        }
    }
    for t in [Technique::Homogeneous, Technique::Heterogeneous] {
        techniques.push((t, Precision::F32, Secondary::Scalar));
    }
    let default = Limits::default();
    let strict = Limits {
        max_depth: plan.depths.iter().copied().max().unwrap_or(default.max_depth).max(default.max_depth),
        threshold: plan.thresholds.iter().copied().fold(default.threshold, f64::min),
    };
    // (case, sweep, technique, limits, truth: the limits of its reference)
    let mut settings: Vec<Setting> = Vec::new();
    for c in 0..cases.len() {
        settings.extend(techniques.iter().map(|&t| (c, Sweep::Techniques, t, default, default)));
    }
    // The sweeps on the built-in scene (case 0): the reference and the heterogeneous technique.
    for t in [
        (Technique::Reference, Precision::F64, Secondary::Lanes),
        (Technique::Heterogeneous, Precision::F32, Secondary::Lanes),
    ] {
        for &d in &plan.depths {
            settings.push((0, Sweep::Depth, t, Limits { max_depth: d, ..default }, strict));
        }
        for &th in &plan.thresholds {
            settings.push((0, Sweep::Threshold, t, Limits { threshold: th, ..default }, strict));
        }
    }
    let mut truths: Vec<(usize, Limits, Frame)> = Vec::new();
    let total = settings.len() * (plan.reps + 1);
    let mut done = 0;
    let opts = |(technique, precision, secondary): (Technique, Precision, Secondary), limits| Options {
        technique,
        precision,
        limits,
        secondary,
        threads: plan.threads,
        ..Options::default()
    };
    // Round 0: every run once (a warm-up), its errors against its truth.
    let mut rows: Vec<Run> = Vec::new();
    for &(c, sweep, technique, limits, truth) in &settings {
        let case = &cases[c];
        let what = format!("{}: {} {} ({})", case.name, technique.0.name(), technique.1.name(), sweep.name());
        progress(done, total, &what);
        let mut truth_of = |limits: Limits| -> Result<usize, String> {
            if let Some(i) = truths.iter().position(|(tc, tl, _)| *tc == c && *tl == limits) {
                return Ok(i);
            }
            let (f, _) =
                render(&case.scene, &opts((Technique::Reference, Precision::F64, Secondary::Lanes), limits))?;
            truths.push((c, limits, f));
            Ok(truths.len() - 1)
        };
        let ti = truth_of(truth)?;
        let converged = if c == 0 { Some(truth_of(strict)?) } else { None };
        let (frame, stats) = render(&case.scene, &opts(technique, limits))?;
        let errors = errors(&frame, &truths[ti].2, &compiled[c]);
        let converged_rmse = converged.map(|i| colour_errors(&frame, &truths[i].2).0.sqrt());
        let r = stats.rays;
        rows.push(Run {
            case: c,
            sweep,
            technique: technique.0,
            precision: technique.1,
            secondary: technique.2,
            limits,
            time_ms: 0.0,
            range_ms: (0.0, 0.0),
            errors,
            converged_rmse,
            rays: r.primary + r.secondary + r.shadow,
        });
        done += 1;
    }
    // Then the timed rounds, each over every run, in rotating order.
    let mut times: Vec<Vec<f64>> = vec![Vec::with_capacity(plan.reps); settings.len()];
    for rep in 0..plan.reps {
        let n = settings.len();
        for k in 0..n {
            let i = (k + rep * 7) % n;
            let (c, sweep, technique, limits, _) = settings[i];
            progress(
                done,
                total,
                &format!("round {}/{}: {} ({})", rep + 1, plan.reps, cases[c].name, sweep.name()),
            );
            let (_, stats) = render(&cases[c].scene, &opts(technique, limits))?;
            times[i].push(stats.time_total_ms);
            done += 1;
        }
    }
    for (row, t) in rows.iter_mut().zip(&times) {
        row.time_ms = median(t);
        row.range_ms =
            (t.iter().copied().fold(f64::INFINITY, f64::min), t.iter().copied().fold(0.0, f64::max));
    }
    progress(total, total, "done");
    let cases =
        cases.iter().map(|c| (c.name.clone(), c.kind, c.scene.camera.width, c.scene.camera.height)).collect();
    Ok(Outcome { plan: plan.clone(), cases, runs: rows })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pareto_front_keeps_only_undominated_points() {
        let pts = [(1.0, 5.0), (2.0, 3.0), (2.5, 4.0), (3.0, 1.0), (4.0, 1.0), (0.5, 9.0), (f64::NAN, 0.0)];
        assert_eq!(pareto(&pts), vec![5, 0, 1, 3]);
        assert!(pareto(&[]).is_empty());
    }

    #[test]
    fn errors_of_identical_and_shifted_frames() {
        let scene = Compiled::<f64>::new(&Scene::default_scene());
        let f = |v: f32, id: i32| Frame {
            width: 2,
            height: 1,
            rgb: vec![[v; 3]; 2],
            ids: vec![ObjectId::from_lane(id), ObjectId::NONE],
            depth: vec![1.0; 2],
        };
        let e = errors(&f(0.5, 0), &f(0.5, 0), &scene);
        assert_eq!((e.rmse, e.psnr, e.relmse, e.id_mismatches), (0.0, f64::INFINITY, 0.0, 0));
        let e = errors(&f(0.6, 0), &f(0.5, 1), &scene);
        assert!((e.rmse - 0.1).abs() < 1e-6, "{}", e.rmse);
        assert!((e.psnr - 20.0).abs() < 1e-4, "{}", e.psnr);
        assert!((e.relmse - 0.01 / 0.26).abs() < 1e-6, "{}", e.relmse);
        // Object 0 of the built-in scene is a plane: not classified analytically, and pixel 0's
        // neighbour has another id in the truth: an edge.
        assert_eq!((e.id_mismatches, e.edge, e.other), (1, 1, 0));
    }

    #[test]
    fn bad_plans_are_refused() {
        let bad = [
            Plan { reps: 0, ..Plan::quick() },
            Plan { depths: vec![], ..Plan::quick() },
            Plan { depths: vec![0], ..Plan::quick() },
            Plan { thresholds: vec![f64::NAN], ..Plan::quick() },
            Plan { thresholds: vec![-1.0], ..Plan::quick() },
            Plan { random: vec![(64, 10, 1.0)], ..Plan::quick() },
            Plan { width: 0, ..Plan::quick() },
        ];
        for p in bad {
            assert!(p.check().is_err(), "{p:?}");
        }
        assert!(Plan::quick().check().is_ok() && Plan::full().check().is_ok());
    }

    #[test]
    fn every_hard_case_parses() {
        let c = cases(&Plan::quick()).unwrap();
        assert_eq!(c.iter().filter(|c| c.kind == "hard").count(), HARD.len() + 1);
    }

    /// A sphere whose edge passes exactly along one pixel's ray is a silhouette case there; its
    /// centre is not; two coincident spheres tie.
    #[test]
    fn differing_ids_are_classified() {
        let scene_with = |r: f64| {
            let src = format!(
                "camera {{ eye 0 0 5 look_at 0 0 0 up 0 1 0 fov 40 resolution 41 41 }}
                 light {{ position 0 5 5 colour 1 1 1 }} material m {{ colour 1 1 1 diffuse 1 }}
                 object m {{ sphere {{ centre 0 0 0 radius {r:.17} }} }}
                 object m {{ sphere {{ centre 0 0 0 radius {r:.17} }} }}"
            );
            Compiled::<f64>::new(&crate::io::scene_lang::parse(&src).unwrap())
        };
        // The distance from the centre to pixel (30, 20)'s ray: the radius that grazes it.
        let probe = scene_with(1.0);
        let d = probe.primary_dir(30, 20);
        let f: V3<f64> = probe.eye;
        let r = (f + d * -f.dot(d)).length();
        let scene = scene_with(r);
        assert!(matches!(classify(&scene, 30, 20, [0, -1].map(ObjectId::from_lane)), Class::Silhouette));
        assert!(matches!(classify(&scene, 20, 20, [0, -1].map(ObjectId::from_lane)), Class::Other));
        assert!(matches!(classify(&scene, 20, 20, [0, 1].map(ObjectId::from_lane)), Class::Tie));
    }
}
