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

#[test]
fn render_writes_png_ids_depth_and_stats() {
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
    assert_eq!(std::fs::read(d.join("ids.npy")).unwrap().len(), 128 + 64 * 48 * 4);
    let stats = std::fs::read_to_string(d.join("s.json")).unwrap();
    for key in [
        "technique",
        "width",
        "height",
        "objects",
        "occupancy",
        "tiles_total",
        "tiles_degenerate",
        "threads",
        "isa",
        "lanes",
        "time_total_ms",
        "rays_primary",
        "rays_secondary",
        "handoff_bytes_per_pixel",
    ] {
        assert!(stats.contains(&format!("\"{key}\"")), "{key} missing from {stats}");
    }
}

#[test]
fn the_scene_file_renders_like_the_built_in_scene() {
    let d = tmpdir("file");
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/default.csg");
    for (args, name) in [(vec![scene], "f.png"), (vec![], "b.png")] {
        let st = bin()
            .arg("render")
            .args(&args)
            .args(["--technique", "homogeneous", "--size", "48x36", "-o"])
            .arg(d.join(name))
            .status()
            .unwrap();
        assert!(st.success());
    }
    assert_eq!(std::fs::read(d.join("f.png")).unwrap(), std::fs::read(d.join("b.png")).unwrap());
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
    // One row per render: 10 settings x 3 techniques x 1 repetition.
    let runs = std::fs::read_to_string(d.join("runs.csv")).unwrap();
    assert_eq!(runs.lines().count(), 1 + 10 * 3, "{runs}");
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
    // The reference and three techniques in two precisions on 9 scenes (built-in, 2 random, 6
    // hard), then 2 x (3 depths + 3 thresholds) sweep runs.
    let csv = std::fs::read_to_string(d.join("accuracy.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 9 * 7 + 12, "{csv}");
    // The reference against itself is exact; every f32 run of the random scenes is far above
    // 50 dB and has no misclassified pixel.
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.rsplitn(21, ',').collect::<Vec<_>>().into_iter().rev().collect();
        let (kind, sweep, precision) = (f[1], f[4], f[6]);
        let (psnr, other) = (f[13], f[19]);
        // Every technique in f64 gives the reference's image exactly.
        if precision == "f64" && sweep == "techniques" {
            assert_eq!(psnr, "inf", "{line}");
        }
        if kind == "random" {
            assert!(psnr == "inf" || psnr.parse::<f64>().unwrap() >= 50.0, "{line}");
            assert_eq!(other, "0", "{line}");
        }
    }
    let png = std::fs::read(d.join("accuracy.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    assert!(report.contains("](accuracy.png)"));
}

#[test]
fn experiment_refuses_bad_arguments_before_work() {
    let d = tmpdir("experiment-bad");
    let file = d.join("file");
    std::fs::write(&file, "x").unwrap();
    let cases: [(&[&str], &str); 4] = [
        (&["experiment", "all", "--quick", "--reps", "0", "--out"], "--reps"),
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
