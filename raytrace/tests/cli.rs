//! The `raytrace` command end to end: renders write their files, bad input writes nothing and
//! exits non-zero with one line per error naming file, line and column.

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_raytrace"))
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("raytrace-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The value of `key` in the flat stats JSON, as written (strings without their quotes).
fn json_field<'a>(json: &'a str, key: &str) -> &'a str {
    let at = json.find(&format!("\"{key}\":")).unwrap_or_else(|| panic!("{key} missing from {json}"));
    let rest = &json[at + key.len() + 3..];
    let end = rest.find([',', '}']).unwrap_or(rest.len());
    rest[..end].trim_matches('"')
}

/// The data of a 2-D `.npy` file of 4-byte little-endian values: its header's shape and values.
fn npy_values(bytes: &[u8]) -> (String, Vec<[u8; 4]>) {
    assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
    let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = String::from_utf8_lossy(&bytes[10..10 + len]).to_string();
    let data = bytes[10 + len..].chunks_exact(4).map(|c| [c[0], c[1], c[2], c[3]]).collect();
    (header, data)
}

/// A render writes its PNG, ids, depths and stats, and each holds what the same render made in
/// the library holds: the ids and depths pixel for pixel, the stats' sizes, counts and names.
#[test]
fn render_writes_png_ids_depth_and_stats() {
    use raytrace::render::{Options, Technique, render};
    let d = tmpdir("ok");
    let out = bin()
        .args(["render", "--technique", "homogeneous", "--size", "64x48", "-o"])
        .arg(d.join("a.png"))
        .arg("--ids")
        .arg(d.join("ids.npy"))
        .arg("--depth")
        .arg(d.join("depth.npy"))
        .arg("--stats")
        .arg(d.join("s.json"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let png = std::fs::read(d.join("a.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let mut scene = raytrace::scene::Scene::default_scene();
    (scene.camera.width, scene.camera.height) = (64, 48);
    let (want, st) =
        render(&scene, &Options { technique: Technique::Homogeneous, ..Options::default() }).unwrap();
    let (header, ids) = npy_values(&std::fs::read(d.join("ids.npy")).unwrap());
    assert!(header.contains("'descr': '<i4'") && header.contains("'shape': (48, 64)"), "{header}");
    let ids: Vec<i32> = ids.into_iter().map(i32::from_le_bytes).collect();
    assert_eq!(ids, want.ids.iter().map(|id| id.lane()).collect::<Vec<_>>());
    let (header, depth) = npy_values(&std::fs::read(d.join("depth.npy")).unwrap());
    assert!(header.contains("'descr': '<f4'") && header.contains("'shape': (48, 64)"), "{header}");
    let depth: Vec<u32> = depth.into_iter().map(u32::from_le_bytes).collect();
    assert_eq!(depth, want.depth.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
    let stats = std::fs::read_to_string(d.join("s.json")).unwrap();
    let cases: [(&str, String); 10] = [
        ("technique", "homogeneous".into()),
        ("precision", "f32".into()),
        ("width", "64".into()),
        ("height", "48".into()),
        ("objects", "7".into()),
        ("occupancy", format!("{:.6}", want.occupancy())),
        ("tiles_total", "4".into()),
        ("tiles_degenerate", st.tiles_degenerate.to_string()),
        ("rays_primary", (64 * 48).to_string()),
        ("lanes", multic::LANES.to_string()),
    ];
    for (key, value) in cases {
        assert_eq!(json_field(&stats, key), value, "{key} in {stats}");
    }
    for key in ["threads", "isa", "time_total_ms", "rays_secondary", "handoff_bytes_per_pixel"] {
        assert!(!json_field(&stats, key).is_empty(), "{key} in {stats}");
    }
}

/// A scene file is read: the built-in scene rewritten by the scene writer (other text, the same
/// scene) renders the built-in scene's PNG, and the same file with another background does not.
#[test]
fn the_scene_file_renders_like_the_built_in_scene() {
    let d = tmpdir("file");
    let mut scene = raytrace::scene::Scene::default_scene();
    let same = d.join("same.csg");
    std::fs::write(&same, raytrace::io::scene_lang::write(&scene)).unwrap();
    scene.background = raytrace::math::V3::new(1.0, 0.0, 0.0);
    let other = d.join("other.csg");
    std::fs::write(&other, raytrace::io::scene_lang::write(&scene)).unwrap();
    assert_ne!(std::fs::read_to_string(&same).unwrap(), raytrace::io::DEFAULT_SCENE);
    for (args, name) in [(vec![same], "f.png"), (vec![], "b.png"), (vec![other], "o.png")] {
        let st = bin()
            .arg("render")
            .args(&args)
            .args(["--technique", "homogeneous", "--size", "48x36", "-o"])
            .arg(d.join(name))
            .status()
            .unwrap();
        assert!(st.success());
    }
    let png = |n: &str| std::fs::read(d.join(n)).unwrap();
    assert_eq!(png("f.png"), png("b.png"));
    assert_ne!(png("o.png"), png("b.png"));
}

#[test]
fn bad_scenes_fail_with_diagnostics_and_write_nothing() {
    let d = tmpdir("bad");
    let cases = [
        (
            "truncated.csg",
            "camera { eye 0 0 5\n",
            vec!["truncated.csg:2:1: error: expected '}' to close camera, found end of file"],
        ),
        (
            "typo.csg",
            "camera { }\nmaterial m { }\nobjekt m { }\n",
            vec!["typo.csg:3:1: error: unknown keyword 'objekt'"],
        ),
        (
            "nan.csg",
            "camera { fov nan }\n",
            vec!["nan.csg:1:14: error: expected a finite number for fov, found 'nan'"],
        ),
        (
            "radius.csg",
            "camera { }\nmaterial m { }\nobject m { sphere { centre 0 0 0 radius -1 } }\nobject m { sphere { centre 0 0 0 radius 0 } }\n",
            vec![
                "radius.csg:3:41: error: expected a radius > 0, found '-1'",
                "radius.csg:4:41: error: expected a radius > 0, found '0'",
            ],
        ),
    ];
    for (name, src, want) in cases {
        let path = d.join(name);
        std::fs::write(&path, src).unwrap();
        let png = d.join(format!("{name}.png"));
        let out = bin().arg("render").arg(&path).arg("-o").arg(&png).output().unwrap();
        assert!(!out.status.success(), "{name} should fail");
        let err = String::from_utf8_lossy(&out.stderr);
        let lines: Vec<&str> = err.lines().collect();
        assert_eq!(lines.len(), want.len(), "{name}: {err}");
        for (l, w) in lines.iter().zip(&want) {
            assert!(l.ends_with(&w[..]) || l.contains(w), "{name}: got {l:?}, want {w:?}");
        }
        assert!(!png.exists(), "{name}: no output may be written");
        assert!(
            std::fs::read_dir(&d).unwrap().all(|e| !e
                .unwrap()
                .file_name()
                .to_string_lossy()
                .contains(".tmp")),
            "no temporary left"
        );
    }
}

#[test]
fn quick_experiment_writes_every_output_and_checks_the_images() {
    let d = tmpdir("experiment");
    let out = bin().args(["experiment", "all", "--quick", "--reps", "1", "--out"]).arg(&d).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report = std::fs::read_to_string(d.join("REPORT.md")).unwrap();
    assert!(report.contains("bit for bit"), "{report}");
    for section in ["## Objects", "## Occupied area", "## Image size", "## Tile size"] {
        assert!(report.contains(section), "{section} missing:\n{report}");
    }
    // One row per render: 10 settings x 3 techniques x 2 ways of tracing the secondary rays x 1
    // repetition, each technique once per setting in each way.
    let runs = std::fs::read_to_string(d.join("runs.csv")).unwrap();
    assert_eq!(runs.lines().count(), 1 + 10 * 3 * 2, "{runs}");
    for way in ["scalar", "lanes"] {
        for t in ["homogeneous", "heterogeneous", "tiled-simd"] {
            let rows = runs.lines().filter(|l| l.contains(&format!(",{t},{way},"))).count();
            assert_eq!(rows, 10, "{t} {way}");
        }
    }
    assert!(report.contains("| heterogeneous+lanes |"), "{report}");
    let summary = std::fs::read_to_string(d.join("summary.csv")).unwrap();
    assert!(summary.starts_with("experiment,x,"), "{summary}");
    // Two object counts, two occupancies, two sizes, two tiles.
    assert_eq!(summary.lines().count(), 1 + 4 * 2, "{summary}");
    for chart in ["objects", "occupancy", "size", "tiles"] {
        let png = std::fs::read(d.join(format!("{chart}.png"))).unwrap();
        assert_eq!(&png[1..4], b"PNG", "{chart}");
        assert!(report.contains(&format!("]({chart}.png)")), "{chart} not in the report");
    }
}

#[test]
fn quick_accuracy_report_writes_every_output() {
    let d = tmpdir("accuracy");
    let out = bin().args(["experiment", "accuracy", "--quick", "--out"]).arg(&d).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report = std::fs::read_to_string(d.join("ACCURACY.md")).unwrap();
    for section in ["## Techniques, every scene", "max depth swept", "threshold swept", "## Pareto front"] {
        assert!(report.contains(section), "{section} missing:\n{report}");
    }
    // The reference and three techniques in two precisions, and two f32 techniques with their
    // secondary rays depth first, on 9 scenes (built-in, 2 random, 6 hard), then 2 x (3 depths +
    // 3 thresholds) sweep runs.
    let csv = std::fs::read_to_string(d.join("accuracy.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 9 * 9 + 12, "{csv}");
    let fields = |line: &str| -> Vec<String> {
        line.rsplitn(22, ',').collect::<Vec<_>>().into_iter().rev().map(String::from).collect()
    };
    // Depth first and in lanes, the same errors (the same images), scene by scene.
    let rows: Vec<Vec<String>> = csv.lines().skip(1).map(fields).collect();
    let errors = |r: &[String]| r[13..].to_vec();
    let mut compared = 0;
    for r in rows.iter().filter(|r| r[6] == "scalar") {
        let lanes = rows
            .iter()
            .find(|l| l[0] == r[0] && l[4] == r[4] && l[5] == r[5] && l[7] == r[7] && l[6] == "lanes");
        assert_eq!(lanes.map(|l| errors(l)), Some(errors(r)), "{r:?}");
        compared += 1;
    }
    assert_eq!(compared, 9 * 2);
    // The reference against itself is exact; every f32 run of the random scenes (measured: 113
    // and 118 dB, no differing id) stays above 100 dB with every id the reference's.
    for line in csv.lines().skip(1) {
        let f = fields(line);
        let (kind, sweep, precision) = (f[1].as_str(), f[4].as_str(), f[7].as_str());
        let (psnr, ids) = (f[14].as_str(), f[16].as_str());
        // Every technique in f64 gives the reference's image exactly.
        if precision == "f64" && sweep == "techniques" {
            assert_eq!(psnr, "inf", "{line}");
        }
        if kind == "random" {
            assert!(psnr == "inf" || psnr.parse::<f64>().unwrap() >= 100.0, "{line}");
            assert_eq!(ids, "0", "{line}");
        }
    }
    let png = std::fs::read(d.join("accuracy.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    assert!(report.contains("](accuracy.png)"));
}

/// The cluster study writes its CSV (3 scenes x 2 techniques x 5 networks x 9 worker counts),
/// report and chart; the model's speedups never exceed the worker count, and one process and
/// farms of 1 and 2 workers run here are set beside the model.
#[test]
fn quick_cluster_study_writes_every_output() {
    let d = tmpdir("cluster");
    let out = bin().args(["experiment", "cluster", "--quick", "--out"]).arg(&d).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report = std::fs::read_to_string(d.join("CLUSTER.md")).unwrap();
    for section in [
        "## What was measured",
        "## Networks modelled",
        "## The model against renders run here",
        "## Predictions",
    ] {
        assert!(report.contains(section), "{section} missing:\n{report}");
    }
    // One process, then 1 and 2 workers as threads, per scene and technique; under mpirun as well
    // (1 to 3 ranks) where the binary has the mpi feature and mpirun is found.
    for (ranks, via) in [(1, "one process"), (2, "threads"), (3, "threads")] {
        let rows = report.matches(&format!(" | {ranks} | {via} |")).count();
        assert_eq!(rows, 6, "{ranks} ranks as {via}:\n{report}");
    }
    assert!([0, 18].contains(&report.matches(" | mpirun |").count()), "{report}");
    assert_eq!(
        report.matches("| homogeneous | 2 |").count() + report.matches("| heterogeneous | 2 |").count(),
        6 + report.matches(" | 2 | mpirun |").count()
    );
    let csv = std::fs::read_to_string(d.join("cluster.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 3 * 2 * 5 * 9, "{csv}");
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.rsplitn(7, ',').collect();
        let (workers, speedup): (f64, f64) = (f[5].parse().unwrap(), f[3].parse().unwrap());
        assert!(speedup > 0.0 && speedup <= workers * 1.000_001, "{line}");
    }
    for chart in ["cluster", "cluster-advantage"] {
        let png = std::fs::read(d.join(format!("{chart}.png"))).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        assert!(report.contains(&format!("]({chart}.png)")), "{chart} not in the report");
    }
}

#[test]
fn experiment_refuses_bad_arguments_before_work() {
    let d = tmpdir("experiment-bad");
    let file = d.join("file");
    std::fs::write(&file, "x").unwrap();
    let cases: [(&[&str], &str); 6] = [
        (&["experiment", "all", "--quick", "--reps", "0", "--out"], "--reps"),
        (&["experiment", "cluster", "--quick", "--reps", "0", "--out"], "reps"),
        (&["experiment", "cluster", "--quick", "--threads", "2", "--out"], "one core"),
        (&["experiment", "accuracy", "--quick", "--reps", "0", "--out"], "--reps"),
        (&["experiment", "all", "--quick", "--threads", "0", "--out"], "--threads"),
        (&["experiment", "objects", "--quick", "--out"], "not a directory"),
    ];
    for (args, expect) in cases {
        let target = if expect == "not a directory" { file.clone() } else { d.join("out") };
        let out = bin().args(args).arg(&target).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && err.contains(expect), "{args:?}: {err}");
        assert!(!d.join("out").exists(), "{args:?} created the output directory");
    }
}

/// Impossible limits and outputs that would clobber something are refused before any work, and
/// nothing is written: a ray tree deeper than 256, more than 256 threads, one path named for two
/// outputs, the input scene as an output, an output in a directory that does not exist.
#[test]
fn clobbering_or_impossible_runs_are_refused_before_work() {
    let d = tmpdir("refused");
    let scene = d.join("scene.csg");
    std::fs::write(&scene, raytrace::io::DEFAULT_SCENE).unwrap();
    let p = |name: &str| d.join(name).display().to_string();
    let missing = d.join("no-such-dir").join("ids.npy").display().to_string();
    let s = scene.display().to_string();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["--max-depth".into(), "257".into(), "-o".into(), p("a.png")], "maximum depth 257 is above 256"),
        (
            vec!["--threads".into(), "10000".into(), "-o".into(), p("a.png")],
            "10000 worker threads is above 256",
        ),
        (vec!["-o".into(), p("x.png"), "--ids".into(), p("x.png")], "named for two outputs (-o and --ids)"),
        (vec!["-o".into(), p("a.png"), "--stats".into(), s.clone()], "is the input scene"),
        (vec!["-o".into(), p("a.png"), "--ids".into(), missing], "cannot write in"),
    ];
    for (args, expect) in cases {
        let out = bin()
            .args(["render", &s, "--technique", "homogeneous", "--size", "32x24"])
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && err.contains(expect), "{args:?}: {err}");
        let files: Vec<_> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(files, vec![std::ffi::OsString::from("scene.csg")], "{args:?} wrote something");
        assert_eq!(std::fs::read_to_string(&scene).unwrap(), raytrace::io::DEFAULT_SCENE);
    }
}

/// Special outputs: `-o -` pipes the PNG alone on standard output (the messages go to standard
/// error); a symbolic link keeps being a link and the file it names gets the image; a ray tree
/// 256 deep inside a mirror sphere (the deepest accepted: 192 pixels x 256 bounces) renders
/// without exhausting the stack.
#[test]
fn outputs_to_pipes_links_and_deep_trees() {
    let d = tmpdir("special");
    let out =
        bin().args(["render", "--technique", "homogeneous", "--size", "32x24", "-o", "-"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(&out.stdout[..8], b"\x89PNG\r\n\x1a\n", "standard output is the PNG alone");
    assert!(String::from_utf8_lossy(&out.stderr).contains("homogeneous (f32)"));
    let real = d.join("real.png");
    std::fs::write(&real, b"old").unwrap();
    let link = d.join("link.png");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    let out = bin()
        .args(["render", "--technique", "homogeneous", "--size", "32x24", "-o"])
        .arg(&link)
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "the link was replaced");
    assert_eq!(&std::fs::read(&real).unwrap()[..4], b"\x89PNG");
    let mirror = d.join("mirror.csg");
    std::fs::write(
        &mirror,
        "camera { eye 0 0 0 look_at 0 0 -1 up 0 1 0 fov 45 resolution 16 12 }\n\
         light { position 0 0.5 0 colour 1 1 1 }\nmaterial m { colour 1 1 1 diffuse 0.1 reflection 1 }\n\
         object m { sphere { centre 0 0 0 radius 1 } }\n",
    )
    .unwrap();
    let out = bin()
        .arg("render")
        .arg(&mirror)
        .args(["--technique", "reference", "--max-depth", "256", "--threshold", "0", "-o"])
        .arg(d.join("deep.png"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        String::from_utf8_lossy(&out.stdout).contains(" 49152 secondary"),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
}

/// Scene text as editors leave it: a byte-order mark and old Mac line ends (a lone CR) read as
/// the plain file does; a Latin-1 byte is reported at its line and column; a long bad token is
/// cut short in the message; a negative threshold is a value, refused as one; `gen spheres`
/// refuses to write NFF it could not express.
#[test]
fn scene_text_quirks_and_argument_edges() {
    let d = tmpdir("quirks");
    let plain = raytrace::io::DEFAULT_SCENE;
    let render = |file: &std::path::Path| {
        bin()
            .arg("render")
            .arg(file)
            .args(["--technique", "homogeneous", "--size", "16x12", "-o"])
            .arg(d.join("x.png"))
            .output()
            .unwrap()
    };
    for (name, bytes) in [
        ("bom.csg", [b"\xef\xbb\xbf".as_slice(), plain.as_bytes()].concat()),
        ("cr.csg", plain.replace('\n', "\r").into_bytes()),
    ] {
        std::fs::write(d.join(name), bytes).unwrap();
        let out = render(&d.join(name));
        assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
    }
    let cases: [(&str, Vec<u8>, &str); 2] = [
        (
            "latin1.csg",
            [b"# caf\xe9\n".as_slice(), plain.as_bytes()].concat(),
            "latin1.csg:1:6: error: byte 0xe9 is not UTF-8",
        ),
        ("long.csg", format!("{plain}\n{}\n", "z".repeat(100_000)).into_bytes(), "more bytes)"),
    ];
    for (name, bytes, expect) in cases {
        std::fs::write(d.join(name), bytes).unwrap();
        let out = render(&d.join(name));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains(expect) && err.len() < 2000,
            "{name}: {}",
            &err[..err.len().min(500)]
        );
    }
    let out = bin().args(["render", "--threshold", "-1", "-o"]).arg(d.join("t.png")).output().unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("--threshold -1 must be a finite number >= 0"));
    let out = bin()
        .args(["gen", "spheres", "--count", "5", "--occupancy", "0.3", "--size", "32", "-o"])
        .arg(d.join("s.nff"))
        .output()
        .unwrap();
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("name the file .csg"));
    assert!(!d.join("s.nff").exists() && !d.join("t.png").exists());
}

/// `gen spd` writes each database as NFF that renders; a size out of range or a file not named
/// `.nff` is refused with the range or the reason, and nothing is written.
#[test]
fn gen_spd_writes_the_databases_and_refuses_bad_sizes() {
    let d = tmpdir("spd");
    for (db, size, objects) in [("gears", "1", 147), ("tree", "2", 15), ("teapot", "2", 244)] {
        let f = d.join(format!("{db}.nff"));
        let out = bin().args(["gen", "spd", db, "--size", size, "-o"]).arg(&f).output().unwrap();
        assert!(out.status.success(), "{db}: {}", String::from_utf8_lossy(&out.stderr));
        let scene = raytrace::io::nff::parse(&std::fs::read_to_string(&f).unwrap()).unwrap();
        assert_eq!(scene.objects.len(), objects, "{db}");
    }
    let png = d.join("tree.png");
    let out = bin()
        .arg("render")
        .arg(d.join("tree.nff"))
        .args(["--technique", "heterogeneous", "--size", "24x24", "-o"])
        .arg(&png)
        .output()
        .unwrap();
    assert!(out.status.success() && png.exists(), "{}", String::from_utf8_lossy(&out.stderr));
    for (args, says, file) in [
        (&["gen", "spd", "mount", "--size", "8", "-o"][..], "mount size 8 is outside 1..=7", "m.nff"),
        (&["gen", "spd", "rings", "--size", "0", "-o"][..], "rings size 0 is outside 1..=30", "r.nff"),
        (&["gen", "spd", "tree", "-o"][..], "name the file .nff", "t.csg"),
        (&["gen", "spd", "teapots", "-o"][..], "invalid value 'teapots'", "x.nff"),
    ] {
        let out = bin().args(args).arg(d.join(file)).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && err.contains(says), "{args:?}: {err}");
        assert!(!d.join(file).exists(), "{args:?}");
    }
}

/// Memory grows by the frame (colour, id and depth: 20 bytes a pixel) and the outputs' encoding,
/// not by the rays of a tile: each technique's peak resident memory over a 1024 x 1024 render,
/// less a tiny render's, is under 40 bytes a pixel; the reference, one tile of the whole image,
/// included (it held every pixel's primary ray and hit, ~115 bytes a pixel, before it went
/// part by part).
#[test]
fn memory_per_pixel_stays_bounded() {
    let d = tmpdir("memory");
    let peak = |technique: &str, size: &str| -> Option<f64> {
        let stats = d.join(format!("{technique}-{size}.json"));
        let out = bin()
            .args(["render", "--technique", technique, "--size", size, "--threads", "2", "-o"])
            .arg(d.join("m.png"))
            .arg("--stats")
            .arg(&stats)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let json = std::fs::read_to_string(&stats).unwrap();
        json.contains("peak_memory_bytes").then(|| json_field(&json, "peak_memory_bytes").parse().unwrap())
    };
    for technique in ["reference", "homogeneous", "heterogeneous", "tiled-simd"] {
        let (Some(small), Some(big)) = (peak(technique, "16x16"), peak(technique, "1024x1024")) else {
            eprintln!("skipped: this system does not report peak memory");
            return;
        };
        let per_pixel = (big - small) / (1024.0 * 1024.0);
        assert!(per_pixel < 40.0, "{technique}: {per_pixel:.1} bytes a pixel");
    }
}

/// SIGINT or SIGTERM in the middle of a render: the process says so, exits with 128 + the
/// signal's number, and leaves no file, temporary or not.
#[test]
fn signals_stop_a_render_and_leave_nothing() {
    use std::os::unix::process::ExitStatusExt;
    for (signal, number) in [("INT", 2), ("TERM", 15)] {
        let d = tmpdir(&format!("signal-{signal}"));
        let child = bin()
            .args(["render", "--technique", "reference", "--size", "4096x4096", "-o"])
            .arg(d.join("x.png"))
            .arg("--ids")
            .arg(d.join("x.npy"))
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(700));
        let kill = Command::new("kill").args([format!("-{signal}"), child.id().to_string()]).status();
        assert!(kill.is_ok_and(|s| s.success()), "kill -{signal}");
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(128 + number), "{:?} {stderr}", out.status.signal());
        assert!(stderr.contains(&format!("stopped by signal {number}")), "{stderr}");
        let left: Vec<_> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert!(left.is_empty(), "left behind: {left:?}");
    }
}

/// Sizes at the edges that once reserved tile^2 or width x tile entries (a 28.8 GB and a
/// 44.8 GB allocation, aborting): a tile far larger than the image, and 20000-pixel-wide
/// images in one tile (the reference) and in every technique, render in a few megabytes.
#[test]
fn extreme_tiles_and_sizes_render_in_little_memory() {
    let d = tmpdir("extreme");
    let cases: [(&[&str], usize); 3] = [
        (&["--technique", "homogeneous", "--size", "32x24", "--tile", "20000"], 1),
        (&["--technique", "reference", "--size", "20000x1"], 1),
        (&["--technique", "all", "--size", "20000x2"], 4),
    ];
    for (args, outputs) in cases {
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        let out = bin()
            .arg("render")
            .args(args)
            .arg("-o")
            .arg(d.join("x.png"))
            .arg("--stats")
            .arg(d.join("s.json"))
            .output()
            .unwrap();
        assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
        let stats: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "json"))
            .collect();
        assert_eq!(stats.len(), outputs, "{args:?}");
        for s in stats {
            let json = std::fs::read_to_string(&s).unwrap();
            if json.contains("peak_memory_bytes") {
                let peak: f64 = json_field(&json, "peak_memory_bytes").parse().unwrap();
                assert!(peak < 200e6, "{args:?}: {} peaked at {:.0} MB", s.display(), peak / 1e6);
            }
        }
    }
}
