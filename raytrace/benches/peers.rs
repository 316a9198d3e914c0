//! Against what a user would pick instead, side by side in one run:
//! - **Embree 3** (`libembree-dev`): the SIMD phase's nearest hit of every primary ray against
//!   Embree's 16-ray packets and single rays, on the same spheres seen by the same rays
//!   (`peers/embree_primary.c`, built here with the system C compiler);
//! - **POV-Ray 3.7** (`povray`): whole Whitted renders of the same databases at matched depth
//!   and threshold (`max_trace_level` = depth + 1, `adc_bailout` = threshold), POV-Ray's own
//!   "Trace Time" (its parse and start-up excluded) against our whole render.
//!
//! Each peer is skipped with a message when it is missing. Rounds alternate ours and theirs;
//! medians. Prints Markdown tables; with Embree, also the SIMD phase against Embree's packets
//! over random-sphere scenes of 10 to 100,000 spheres (384 x 384, the scaling report's scenes),
//! as `peers_scaling.csv` and a log-log chart `peers_scaling.png` in `PEERS_OUT` (an absolute
//! path: benches run in `raytrace/`; default: the bench's scratch directory).
//!
//! `cargo bench -p raytrace --bench peers` (about a minute with both peers). Under `cargo test`
//! (no `--bench`) it runs one tiny case of each, to check the harness.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use raytrace::aggregate::Accel;
use raytrace::geom::Prim;
use raytrace::geom::csg::Csg;
use raytrace::render::{Options, Technique, render};
use raytrace::scene::{Compiled, Scene};
use raytrace::simd_phase;
use raytrace::study::median;

fn out_dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("peers");
    std::fs::create_dir_all(&d).expect("a scratch directory");
    d
}

/// The SPD balls database at `level`, `size` pixels square.
fn balls(level: u32, size: usize) -> Scene {
    let mut s = raytrace::io::nff::parse(&raytrace::io::spd::balls(level).unwrap()).unwrap();
    s.camera.width = size;
    s.camera.height = size;
    s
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

/// The scene as a POV-Ray 3.7 file at matched depth and threshold.
fn pov(scene: &Scene, depth: u32, threshold: f64) -> String {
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
    for o in &scene.objects {
        let m = &scene.materials[o.material];
        let finish = format!(
            "pigment {{ color rgb {} }} finish {{ ambient 1 diffuse {} phong {} phong_size {} reflection {} }}",
            v(m.colour),
            m.diffuse,
            m.specular,
            m.shininess,
            m.reflection
        );
        match &o.solid {
            Csg::Prim(Prim::Sphere { c, r }) => {
                let _ = writeln!(s, "sphere {{ {}, {r} {finish} }}", v(*c));
            }
            Csg::Polygon { verts, .. } => {
                let pts: Vec<String> = verts.iter().chain(verts.first()).map(|p| v(*p)).collect();
                let _ = writeln!(s, "polygon {{ {}, {} {finish} }}", pts.len(), pts.join(", "));
            }
            other => panic!("no POV-Ray form for {other:?} in this benchmark"),
        }
    }
    s
}

/// POV-Ray's trace time (s) for `scene` on `threads` threads, or why not.
fn povray(dir: &Path, scene: &Scene, threads: usize) -> Result<f64, String> {
    let file = dir.join("scene.pov");
    std::fs::write(&file, pov(scene, 5, 1e-3)).map_err(|e| e.to_string())?;
    let out = Command::new("povray")
        .current_dir(dir)
        .arg("+Iscene.pov")
        .arg("+Oscene.png")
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
    let cases: Vec<(String, Scene)> = if bench {
        vec![
            (
                "random spheres (the paper's), 50, 384 x 384".into(),
                raytrace::scene::random::spheres(50, 0.5, 384, 1).unwrap().0,
            ),
            ("SPD balls 3: 820 spheres, 512 x 512".into(), balls(3, 512)),
            ("SPD balls 4: 7381 spheres, 512 x 512".into(), balls(4, 512)),
        ]
    } else {
        vec![("SPD balls 1, 64 x 64".into(), balls(1, 64))]
    };

    // The SIMD phase against Embree.
    match embree_harness(&dir) {
        Err(e) => println!("Embree: skipped: {e}\n"),
        Ok(exe) => {
            println!(
                "| primary rays, nearest sphere | ours: SIMD phase (ms) | Embree packet16 (ms) | Embree single rays (ms) | Embree build (ms) | ours / packet16 | hits (ours, Embree) |"
            );
            println!("|---|---:|---:|---:|---:|---:|---|");
            for (name, scene) in &cases {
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
    for (name, scene) in cases.iter().filter(|(n, _)| !n.starts_with("random")) {
        let (mut het, mut hom, mut pr) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..rounds {
            for (technique, v) in [(Technique::Heterogeneous, &mut het), (Technique::Homogeneous, &mut hom)] {
                let (_, st) = render(scene, &Options { technique, ..Options::default() }).unwrap();
                v.push(st.time_total_ms);
            }
            match povray(&dir, scene, threads) {
                Ok(s) => pr.push(s * 1e3),
                Err(e) => {
                    println!("POV-Ray failed: {e}");
                    return;
                }
            }
        }
        let (a, b, p) = (median(&het), median(&hom), median(&pr));
        println!("| {name} | {a:.1} | {b:.1} | {p:.1} | {:.1}x |", p / a);
    }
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
