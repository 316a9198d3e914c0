//! `raytrace render` under `mpirun` (the `mpi` feature): 1, 2 and 3 ranks give the image of one
//! process bit for bit (PNG, ids, depths); a bad scene is reported once and fails every rank; a
//! worker that dies fails the job and leaves no output. Needs Open MPI's `mpirun` (or another
//! launcher of that name taking `-n`), as the feature's build needs MPI.
#![cfg(feature = "mpi")]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("raytrace-mpi-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `raytrace` alone, with `args`.
fn alone(args: &[&str]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_raytrace")).args(args).output().unwrap();
    assert!(out.status.success(), "alone {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    out
}

/// `raytrace` as `ranks` MPI ranks, with `args` (and `env`).
fn ranks(ranks: usize, args: &[&str], env: &[(&str, &str)]) -> Output {
    Command::new("mpirun")
        // Root in containers; more ranks than cores; each rank's pool free to use every core.
        .envs([("OMPI_ALLOW_RUN_AS_ROOT", "1"), ("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")])
        .envs(env.iter().copied())
        .args(["--oversubscribe", "--bind-to", "none", "-n", &ranks.to_string()])
        .arg(env!("CARGO_BIN_EXE_raytrace"))
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("mpirun (the mpi feature's tests need Open MPI's): {e}"))
}

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// The value of `key` in the flat stats JSON, as written.
fn json_field<'a>(json: &'a str, key: &str) -> &'a str {
    let at = json.find(&format!("\"{key}\":")).unwrap_or_else(|| panic!("{key} missing from {json}"));
    let rest = &json[at + key.len() + 3..];
    let end =
        if rest.starts_with('[') { rest.find(']').unwrap() + 1 } else { rest.find([',', '}']).unwrap() };
    &rest[..end]
}

/// Every technique on the built-in scene, and the heterogeneous and tiled-simd techniques on 91
/// spheres under a hierarchy, on 1, 2 and 3 ranks: each output file equal, byte for byte, to one
/// process's; the stats say how many ranks and how the tiles were shared.
#[test]
fn ranks_give_one_process_image() {
    let d = tmpdir("same");
    let balls = d.join("balls.nff");
    alone(&["gen", "balls", "--level", "2", "-o", balls.to_str().unwrap()]);
    let cases: [(&str, Option<&Path>, &str, usize); 3] = [
        ("all", None, "80x60", 4),
        ("heterogeneous", Some(&balls), "72x56", 1),
        ("tiled-simd", Some(&balls), "72x56", 1),
    ];
    for (technique, scene, size, renders) in cases {
        let run = |dir: &Path, ranks_n: Option<usize>| {
            std::fs::create_dir_all(dir).unwrap();
            let mut args: Vec<String> = vec!["render".into()];
            args.extend(scene.map(|s| s.display().to_string()));
            for (k, v) in [("--technique", technique), ("--size", size), ("--tile", "16"), ("--threads", "1")]
            {
                args.extend([k.to_string(), v.to_string()]);
            }
            for (k, f) in
                [("-o", "r.png"), ("--ids", "ids.npy"), ("--depth", "depth.npy"), ("--stats", "s.json")]
            {
                args.extend([k.to_string(), dir.join(f).display().to_string()]);
            }
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            match ranks_n {
                None => alone(&args),
                Some(n) => {
                    let out = ranks(n, &args, &[]);
                    assert!(
                        out.status.success(),
                        "{n} ranks {args:?}: {}",
                        String::from_utf8_lossy(&out.stderr)
                    );
                    out
                }
            }
        };
        let one = d.join(format!("{technique}-alone"));
        run(&one, None);
        let names = files(&one);
        assert_eq!(names.len(), 4 * renders, "{names:?}");
        for n in 1..=3 {
            let dir = d.join(format!("{technique}-{n}"));
            let out = run(&dir, Some(n));
            assert_eq!(files(&dir), names, "{technique}, {n} ranks");
            for f in names.iter().filter(|f| !f.ends_with(".json")) {
                let same = std::fs::read(one.join(f)).unwrap() == std::fs::read(dir.join(f)).unwrap();
                assert!(same, "{technique}, {n} ranks: {f} differs");
            }
            for f in names.iter().filter(|f| f.ends_with(".json")) {
                let json = std::fs::read_to_string(dir.join(f)).unwrap();
                let farmed = n > 1 && !f.contains("reference");
                assert_eq!(
                    json_field(&json, "ranks"),
                    if farmed { n.to_string() } else { "1".into() },
                    "{f}: {json}"
                );
                if farmed {
                    let tiles: usize = json_field(&json, "worker_tiles")
                        .trim_matches(['[', ']'])
                        .split(',')
                        .map(|t| t.parse::<usize>().unwrap())
                        .sum();
                    let total: usize = json_field(&json, "tiles_total").parse().unwrap();
                    let degenerate: usize = json_field(&json, "tiles_degenerate").parse().unwrap();
                    let sent = if f.contains("heterogeneous") { total - degenerate } else { total };
                    assert_eq!(tiles, sent, "{f}: {json}");
                }
            }
            if n > 1 {
                let said = String::from_utf8_lossy(&out.stdout);
                assert!(
                    said.contains(&format!("ranks: {n} (rank 0 the master, {} workers)", n - 1)),
                    "{said}"
                );
            }
        }
    }
}

/// A scene error under three ranks: said once (by the master), every rank exits non-zero, no
/// output written.
#[test]
fn a_bad_scene_is_reported_once_and_fails_every_rank() {
    let d = tmpdir("bad");
    let bad = d.join("bad.nff");
    std::fs::write(
        &bad,
        "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 40\nhither 1\nresolution 8 8\ns 0 0 0 zz\n",
    )
    .unwrap();
    let out = ranks(3, &["render", bad.to_str().unwrap(), "-o", d.join("r.png").to_str().unwrap()], &[]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.matches("expected a number for the radius").count(), 1, "{err}");
    assert!(err.contains("bad.nff:8:9"), "{err}");
    assert_eq!(files(&d), ["bad.nff"]);
}

/// A worker rank that dies mid-render (exits without finishing MPI, as a crash does): the job
/// fails, the launcher names the rank, and no output (nor a temporary file) is left.
#[test]
fn a_dying_worker_fails_the_job_and_leaves_no_output() {
    let d = tmpdir("dies");
    let png = d.join("r.png");
    let args = ["render", "--size", "96x64", "--tile", "8", "--threads", "1", "-o", png.to_str().unwrap()];
    let out = ranks(3, &args, &[("RAYTRACE_TEST_RANK1_EXIT_AFTER_TILES", "2")]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("rank 1: exiting abruptly"), "{err}");
    assert!(files(&d).is_empty(), "{:?}", files(&d));
}

/// Only `render` runs across ranks: any other command under several ranks is refused once (each
/// rank would write the same files) and writes nothing.
#[test]
fn other_commands_are_refused_across_ranks() {
    let d = tmpdir("other");
    let out = ranks(2, &["gen", "balls", "--level", "1", "-o", d.join("b.nff").to_str().unwrap()], &[]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.matches("only `render` runs across MPI ranks").count(), 1, "{err}");
    assert!(files(&d).is_empty(), "{:?}", files(&d));
}
