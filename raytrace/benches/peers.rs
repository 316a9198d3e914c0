//! Against what a user would pick instead, side by side in one run:
//! - **Embree 3** (`libembree-dev`): the SIMD phase's nearest hit of every primary ray against
//!   Embree's 16-ray packets and single rays, on the same spheres seen by the same rays
//!   (`peers/embree_primary.c`, built here with the system C compiler);
//! - **POV-Ray 3.7** (`povray`): whole Whitted renders of the Standard Procedural Databases
//!   (all six at their default sizes, and balls 3) at matched depth and threshold
//!   (`max_trace_level` = depth + 1, `adc_bailout` = threshold), POV-Ray's own "Trace Time"
//!   (its parse and start-up excluded) against our whole render, and the ratios' geometric mean
//!   over the six. The POV-Ray files and images stay in the scratch directory, named by case.
//!
//! Each peer is skipped with a message when it is missing. Rounds alternate ours and theirs;
//! medians. Prints Markdown tables; with Embree, also the SIMD phase against Embree's packets
//! over random-sphere scenes of 10 to 100,000 spheres (384 x 384, the scaling report's scenes),
//! as `peers_scaling.csv` and a log-log chart `peers_scaling.png` in `PEERS_OUT` (an absolute
//! path: benches run in `raytrace/`; default: the bench's scratch directory).
//!
//! `cargo bench -p raytrace --bench peers` (a few minutes with both peers). Under `cargo test`
//! (no `--bench`) it runs tiny cases (Embree: one; POV-Ray: one of each kind of primitive), to
//! check the harness.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use raytrace::aggregate::Accel;
use raytrace::geom::Prim;
use raytrace::geom::csg::Csg;
use raytrace::io::spd::Database;
use raytrace::render::{Options, Technique, render};
use raytrace::scene::{Compiled, Scene};
use raytrace::simd_phase;
use raytrace::study::median;

fn out_dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("peers");
    std::fs::create_dir_all(&d).expect("a scratch directory");
    d
}

/// A case: its name, the scene, and (for the SPD databases) the NFF it was read from, which
/// the POV-Ray file is written from.
struct Case {
    name: String,
    scene: Scene,
    nff: Option<String>,
}

/// The SPD database `db` at `size`, `px` pixels square.
fn spd(db: Database, size: u32, px: usize) -> Case {
    let nff = db.generate(size).unwrap();
    let mut scene = raytrace::io::nff::parse(&nff).unwrap();
    scene.camera.width = px;
    scene.camera.height = px;
    let name = format!("SPD {} {size}: {}, {px} x {px}", db.name(), db.contents(size));
    Case { name, scene, nff: Some(nff) }
}

/// Builds the Embree harness, or says why not.
fn embree_harness(dir: &Path) -> Result<PathBuf, String> {
    if !Path::new("/usr/include/embree3/rtcore.h").exists() {
        return Err("Embree 3 is not installed (apt-get install libembree-dev)".into());
    }
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/peers/embree_primary.c");
    let exe = dir.join("embree_primary");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let out = Command::new(&cc)
        .args(["-O3", "-march=native", "-fopenmp"])
        .arg(&src)
        .args(["-lembree3", "-lm", "-o"])
        .arg(&exe)
        .output()
        .map_err(|e| format!("{cc}: {e}"))?;
    if !out.status.success() {
        return Err(format!("building the Embree harness failed:\n{}", String::from_utf8_lossy(&out.stderr)));
    }
    Ok(exe)
}

/// Embree's times on the spheres of `scene` (ms: build, packets, single rays) and its hit count.
fn embree(exe: &Path, dir: &Path, scene: &Scene, reps: usize, threads: usize) -> Result<[f64; 4], String> {
    let c = Compiled::<f32>::new(scene);
    let mut s = format!("{} {} {reps} {threads}\n", c.width, c.height);
    for v in [c.eye, c.forward, c.right, c.up] {
        let _ = writeln!(s, "{:e} {:e} {:e}", v.x, v.y, v.z);
    }
    let spheres: Vec<_> = c
        .objects
        .solids()
        .iter()
        .filter_map(|o| match o {
            Csg::Prim(Prim::Sphere { c, r }) => Some((*c, *r)),
            _ => None,
        })
        .collect();
    let _ = writeln!(s, "{}", spheres.len());
    for (p, r) in spheres {
        let _ = writeln!(s, "{:e} {:e} {:e} {:e}", p.x, p.y, p.z, r);
    }
    let input = dir.join("spheres.txt");
    std::fs::write(&input, s).map_err(|e| e.to_string())?;
    let out = Command::new(exe).arg(&input).output().map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned());
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let f: Vec<f64> = text.split_whitespace().skip(1).step_by(2).filter_map(|v| v.parse().ok()).collect();
    match f[..] {
        [b, p, s, h] => Ok([b, p, s, h]),
        _ => Err(format!("unexpected output: {text}")),
    }
}

/// The scene without its non-spheres (what the Embree harness traces).
fn spheres_only(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    s.objects.retain(|o| matches!(o.solid, Csg::Prim(Prim::Sphere { .. })));
    s
}

/// Our SIMD phase over `scene` (ms) and the pixels it finds a sphere for.
fn ours_simd(c: &Compiled<f32>) -> (f64, usize) {
    let t = Instant::now();
    let p = if simd_phase::culls(c) {
        simd_phase::primary_culled(c, &simd_phase::terms(c), 32)
    } else {
        simd_phase::primary(c, None, 32)
    }
    .unwrap();
    let ms = t.elapsed().as_secs_f64() * 1e3;
    (ms, p.ids.to_vec().iter().filter(|&&i| i >= 0).count())
}

/// NFF text as whitespace-separated tokens (the scenes generated here: well formed).
struct Tokens<'a> {
    toks: Vec<&'a str>,
    at: usize,
}

impl<'a> Tokens<'a> {
    fn next(&mut self) -> Option<&'a str> {
        let t = self.toks.get(self.at).copied();
        self.at += 1;
        t
    }
    fn num(&mut self) -> f64 {
        let t = self.next().unwrap_or("end of text");
        t.parse().unwrap_or_else(|_| panic!("a number at token {}, not {t}", self.at - 1))
    }
    /// Three numbers as a POV-Ray vector.
    fn point(&mut self) -> String {
        format!("<{}, {}, {}>", self.num(), self.num(), self.num())
    }
    fn skip_to_keyword(&mut self) {
        while self
            .toks
            .get(self.at)
            .is_some_and(|t| !matches!(*t, "f" | "s" | "c" | "p" | "pp" | "v" | "b" | "l"))
        {
            self.at += 1;
        }
    }
}

/// The scene as a POV-Ray 3.7 file at matched depth and threshold: the camera, lights and
/// background from `scene`, the surfaces and objects from its NFF text, each primitive as
/// POV-Ray's own (spheres; cones and cylinders, capped as ours are; triangles and polygons;
/// smooth triangles for NFF's patches, fanned from the first vertex), as the SPD's own POV-Ray
/// output has them. A surface is NFF's: diffuse `Kd`, a Phong highlight and a mirror both
/// `Ks`, and (transparent ones) `T` through `ior`, as POV-Ray's filter (whose shadows pass light
/// where ours stop) with an interior.
fn pov(scene: &Scene, nff: &str, depth: u32, threshold: f64) -> String {
    let c = &scene.camera;
    let v = |p: raytrace::math::V3<f64>| format!("<{}, {}, {}>", p.x, p.y, p.z);
    let aspect = c.width as f64 / c.height as f64;
    let angle = 2.0 * ((c.fov_deg.to_radians() * 0.5).tan() * aspect).atan().to_degrees();
    let mut s = format!(
        "#version 3.7;\nglobal_settings {{ assumed_gamma 1.0 max_trace_level {} adc_bailout {threshold} ambient_light rgb {} }}\n",
        depth + 1,
        v(scene.ambient)
    );
    let _ = writeln!(s, "background {{ color rgb {} }}", v(scene.background));
    // Right-handed coordinates: the right vector points to -x in POV-Ray's left-handed frame.
    let _ = writeln!(
        s,
        "camera {{ perspective location {} sky {} look_at {} right <{}, 0, 0> angle {angle} }}",
        v(c.eye),
        v(c.up),
        v(c.look_at),
        -aspect
    );
    for l in &scene.lights {
        let _ = writeln!(s, "light_source {{ {} color rgb {} }}", v(l.pos), v(l.colour));
    }
    let mut t = Tokens {
        toks: nff
            .lines()
            .filter(|l| !l.trim_start().starts_with('#'))
            .flat_map(str::split_whitespace)
            .collect(),
        at: 0,
    };
    let mut textures = 0;
    while let Some(kw) = t.next() {
        let m = format!("material {{ T{textures} }}");
        match kw {
            "f" => {
                let (r, g, b) = (t.num(), t.num(), t.num());
                let (kd, ks, shine, kt, ior) = (t.num(), t.num(), t.num(), t.num(), t.num());
                textures += 1;
                let phong = if ks > 0.0 {
                    format!(" phong {ks} phong_size {}", shine.min(1e4))
                } else {
                    String::new()
                };
                let _ = writeln!(
                    s,
                    "#declare T{textures} = material {{ texture {{ pigment {{ color rgbf <{r}, {g}, {b}, {kt}> }} finish {{ ambient 1 diffuse {kd}{phong} reflection {ks} }} }} interior {{ ior {} }} }}",
                    if kt > 0.0 { ior } else { 1.0 }
                );
            }
            "s" => {
                let (p, r) = (t.point(), t.num());
                let _ = writeln!(s, "sphere {{ {p}, {r} {m} }}");
            }
            "c" => {
                let (b, rb, a, ra) = (t.point(), t.num(), t.point(), t.num());
                if rb == ra {
                    let _ = writeln!(s, "cylinder {{ {b}, {a}, {rb} {m} }}");
                } else {
                    let _ = writeln!(s, "cone {{ {b}, {rb}, {a}, {ra} {m} }}");
                }
            }
            "p" => {
                let n = t.num() as usize;
                let vs: Vec<String> = (0..n).map(|_| t.point()).collect();
                if n == 3 {
                    let _ = writeln!(s, "triangle {{ {}, {}, {} {m} }}", vs[0], vs[1], vs[2]);
                } else {
                    let _ = writeln!(s, "polygon {{ {}, {}, {} {m} }}", n + 1, vs.join(", "), vs[0]);
                }
            }
            "pp" => {
                let n = t.num() as usize;
                let vs: Vec<(String, String)> = (0..n).map(|_| (t.point(), t.point())).collect();
                let (p0, n0) = &vs[0];
                for k in 1..n - 1 {
                    let ((p1, n1), (p2, n2)) = (&vs[k], &vs[k + 1]);
                    let _ = writeln!(s, "smooth_triangle {{ {p0}, {n0}, {p1}, {n1}, {p2}, {n2} {m} }}");
                }
            }
            // The camera, background and lights come from the parsed scene.
            _ => t.skip_to_keyword(),
        }
    }
    s
}

/// POV-Ray's trace time (s) for `scene` on `threads` threads, or why not.
fn povray(dir: &Path, stem: &str, scene: &Scene, nff: &str, threads: usize) -> Result<f64, String> {
    let file = dir.join(format!("{stem}.pov"));
    std::fs::write(&file, pov(scene, nff, 5, 1e-3)).map_err(|e| e.to_string())?;
    let out = Command::new("povray")
        .current_dir(dir)
        .arg(format!("+I{stem}.pov"))
        .arg(format!("+O{stem}.png"))
        .arg(format!("+W{}", scene.camera.width))
        .arg(format!("+H{}", scene.camera.height))
        .arg(format!("+WT{threads}"))
        .args(["-D", "-V", "+FN"])
        .output()
        .map_err(|e| format!("povray: {e} (apt-get install povray)"))?;
    let text = String::from_utf8_lossy(&out.stderr);
    let line = text
        .lines()
        .find(|l| l.contains("Trace Time"))
        .ok_or_else(|| format!("no Trace Time in:\n{text}"))?;
    let secs = line.rsplit('(').next().and_then(|r| r.split_whitespace().next()).and_then(|v| v.parse().ok());
    secs.ok_or_else(|| format!("unreadable: {line}"))
}

fn main() {
    let bench = std::env::args().any(|a| a == "--bench");
    let (rounds, reps) = if bench { (5, 5) } else { (1, 1) };
    let threads = rayon::current_num_threads();
    let dir = out_dir();
    let info = multic::isa();
    println!("lanes: {info}; {threads} threads\n");
    // Against Embree: scenes of spheres. Against POV-Ray: every SPD database, at its default
    // size (and balls 3), 512 x 512 as the databases ask; under `cargo test`, tiny ones of
    // each kind of primitive.
    let (embree_cases, pov_cases): (Vec<Case>, Vec<Case>) = if bench {
        let random = raytrace::scene::random::spheres(50, 0.5, 384, 1).unwrap().0;
        let random =
            Case { name: "random spheres (the paper's), 50, 384 x 384".into(), scene: random, nff: None };
        let mut pov = vec![spd(Database::Balls, 3, 512)];
        pov.extend(Database::ALL.map(|d| spd(d, d.default_size(), 512)));
        (vec![random, spd(Database::Balls, 3, 512), spd(Database::Balls, 4, 512)], pov)
    } else {
        let tiny = [
            (Database::Balls, 1),
            (Database::Gears, 1),
            (Database::Mount, 1),
            (Database::Teapot, 2),
            (Database::Tree, 2),
        ];
        (vec![spd(Database::Balls, 1, 64)], tiny.map(|(d, size)| spd(d, size, 48)).into())
    };

    // The SIMD phase against Embree.
    match embree_harness(&dir) {
        Err(e) => println!("Embree: skipped: {e}\n"),
        Ok(exe) => {
            println!(
                "| primary rays, nearest sphere | ours: SIMD phase (ms) | Embree packet16 (ms) | Embree single rays (ms) | Embree build (ms) | ours / packet16 | hits (ours, Embree) |"
            );
            println!("|---|---:|---:|---:|---:|---:|---|");
            for Case { name, scene, .. } in &embree_cases {
                let only = spheres_only(scene);
                let c = Compiled::<f32>::with_accel(&only, Accel::Auto);
                let (mut ours, mut theirs) = (Vec::new(), Vec::new());
                let mut last = ([0.0; 4], 0);
                for _ in 0..rounds {
                    let mut ts = Vec::new();
                    for _ in 0..=reps {
                        let (ms, hits) = ours_simd(&c);
                        ts.push(ms);
                        last.1 = hits;
                    }
                    ours.push(median(&ts[1..]));
                    match embree(&exe, &dir, &only, reps, threads) {
                        Ok(e) => {
                            theirs.push(e);
                            last.0 = e;
                        }
                        Err(e) => {
                            println!("Embree failed: {e}");
                            return;
                        }
                    }
                }
                let m = |k: usize| median(&theirs.iter().map(|e| e[k]).collect::<Vec<_>>());
                let o = median(&ours);
                println!(
                    "| {name} | {o:.2} | {:.2} | {:.2} | {:.2} | {:.2}x | {}, {} |",
                    m(1),
                    m(2),
                    m(0),
                    o / m(1),
                    last.1,
                    last.0[3]
                );
            }
            println!();
        }
    }

    // The SIMD phase against Embree over the object count.
    if bench && let Ok(exe) = embree_harness(&dir) {
        let out = std::env::var("PEERS_OUT").map_or(dir.clone(), PathBuf::from);
        if let Err(e) = scaling(&exe, &dir, &out, threads) {
            println!("scaling against Embree failed: {e}");
        }
    }

    // Whole renders against POV-Ray.
    if Command::new("povray").arg("--version").output().is_err() {
        println!("POV-Ray: skipped: povray is not installed (apt-get install povray)");
        return;
    }
    println!(
        "| whole Whitted render (depth 5, threshold 1e-3) | ours: heterogeneous (ms) | ours: homogeneous (ms) | POV-Ray trace time (ms) | POV-Ray / ours (heterogeneous) |"
    );
    println!("|---|---:|---:|---:|---:|");
    let mut ratios = Vec::new();
    for Case { name, scene, nff } in &pov_cases {
        let nff = nff.as_deref().expect("an SPD case");
        // The POV-Ray file and image stay in the scratch directory, named by the case.
        let stem: String = name.split(':').next().unwrap_or(name).replace(' ', "_");
        let (mut het, mut hom, mut pr) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..rounds {
            for (technique, v) in [(Technique::Heterogeneous, &mut het), (Technique::Homogeneous, &mut hom)] {
                let (_, st) = render(scene, &Options { technique, ..Options::default() }).unwrap();
                v.push(st.time_total_ms);
            }
            match povray(&dir, &stem, scene, nff, threads) {
                Ok(s) => pr.push(s * 1e3),
                Err(e) => {
                    println!("POV-Ray failed: {e}");
                    return;
                }
            }
        }
        let (a, b, p) = (median(&het), median(&hom), median(&pr));
        println!("| {name} | {a:.1} | {b:.1} | {p:.1} | {:.1}x |", p / a);
        ratios.push(p / a);
    }
    // The geometric mean over the six databases at their default sizes (balls 3 left out).
    let defaults = if bench { &ratios[1..] } else { &ratios[..] };
    let mean = (defaults.iter().map(|r| r.ln()).sum::<f64>() / defaults.len() as f64).exp();
    let least = defaults.iter().copied().fold(f64::INFINITY, f64::min);
    println!(
        "\nPOV-Ray / ours over the {} databases: geometric mean {mean:.2}x, least {least:.2}x",
        defaults.len()
    );
}

/// The SIMD phase and Embree's packets and single rays over 10 to 100,000 random spheres.
fn scaling(exe: &Path, dir: &Path, out: &Path, threads: usize) -> Result<(), String> {
    let counts = [10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10_000, 20_000, 50_000, 100_000];
    let mut csv = String::from(
        "spheres,ours_simd_ms,embree_packet16_ms,embree_single_ms,embree_build_ms,ours_hits,embree_hits\n",
    );
    let mut rows = Vec::new();
    println!(
        "| spheres (384 x 384) | ours: SIMD phase (ms) | Embree packet16 (ms) | Embree single (ms) | ours / packet16 |"
    );
    println!("|---:|---:|---:|---:|---:|");
    for (i, &n) in counts.iter().enumerate() {
        let (scene, _) = raytrace::scene::random::spheres(n, 0.5, 384, 1 + i as u64)?;
        let c = Compiled::<f32>::new(&scene);
        let mut ours = Vec::new();
        let mut hits = 0;
        for _ in 0..6 {
            let (ms, h) = ours_simd(&c);
            ours.push(ms);
            hits = h;
        }
        let o = median(&ours[1..]);
        let e = embree(exe, dir, &scene, 5, threads)?;
        println!("| {n} | {o:.2} | {:.2} | {:.2} | {:.2}x |", e[1], e[2], o / e[1]);
        let _ = writeln!(csv, "{n},{o:.4},{:.4},{:.4},{:.4},{hits},{}", e[1], e[2], e[0], e[3]);
        rows.push((n as f64, o, e[1], e[2]));
    }
    std::fs::create_dir_all(out).map_err(|e| e.to_string())?;
    std::fs::write(out.join("peers_scaling.csv"), csv).map_err(|e| e.to_string())?;
    let chart = raytrace::study::chart::Scatter {
        title: "Primary rays against the object count: the SIMD phase and Embree 3, 384 x 384".into(),
        x_label: "spheres".into(),
        y_label: "time (ms, median)".into(),
        groups: vec![
            ("ours: SIMD phase".into(), rows.iter().map(|r| (r.0, r.1)).collect()),
            ("Embree 3, 16-ray packets".into(), rows.iter().map(|r| (r.0, r.2)).collect()),
            ("Embree 3, single rays".into(), rows.iter().map(|r| (r.0, r.3)).collect()),
        ],
        front: Vec::new(),
    };
    match chart.png() {
        Ok(png) => std::fs::write(out.join("peers_scaling.png"), png).map_err(|e| e.to_string())?,
        Err(e) => println!("no chart: {e}"),
    }
    println!("\nwrote {}", out.display());
    Ok(())
}
