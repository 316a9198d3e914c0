//! The `raytrace` command.
#![forbid(unsafe_code)]

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use raytrace::aggregate::Accel;
use raytrace::io::output::{check_outputs, depth_npy, ids_npy, png_bytes, stats_json, write_atomic};
use raytrace::io::spd::Database;
use raytrace::render::{Options, Technique, render_with_progress};
use raytrace::scene::Scene;
use raytrace::trace::Limits;

#[derive(Parser)]
#[command(name = "raytrace", version, about = "A Whitted ray tracer on multic")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Render a scene (the built-in one when no file is given) to a PNG.
    Render(RenderArgs),
    /// Run the paper's experiments (and a tile sweep), or the speed-against-error report: CSV, a
    /// Markdown report and PNG charts.
    Experiment(ExperimentArgs),
    /// Generate a scene file.
    Gen {
        #[command(subcommand)]
        what: GenWhat,
    },
}

#[derive(Subcommand)]
enum GenWhat {
    /// Random spheres as in the paper's experiments, scaled to a target occupancy.
    Spheres(SpheresArgs),
    /// The Standard Procedural Databases' `balls` (sphereflake) as NFF: (9^(level+1)-1)/8
    /// spheres (820 at level 3, 7381 at level 4) and a floor.
    Balls(BallsArgs),
    /// Any of the Standard Procedural Databases as NFF: balls, gears, mount, rings, teapot or
    /// tree, at the SPD program's default size unless told.
    Spd(SpdArgs),
}

#[derive(clap::Args)]
struct SpdArgs {
    /// Which database.
    #[arg(value_parser = clap::builder::PossibleValuesParser::new(Database::ALL.map(Database::name)))]
    database: String,
    /// Size factor (its meaning is the database's: levels, gears per side, layers, steps);
    /// the SPD default when omitted.
    #[arg(long)]
    size: Option<u32>,
    /// Output scene file (.nff).
    #[arg(short, long)]
    output: PathBuf,
}

#[derive(clap::Args)]
struct BallsArgs {
    /// Levels of nine children (0..=6).
    #[arg(long, default_value_t = 4)]
    level: u32,
    /// Output scene file (.nff).
    #[arg(short, long)]
    output: PathBuf,
}

#[derive(clap::Args)]
struct SpheresArgs {
    /// Number of spheres.
    #[arg(long)]
    count: usize,
    /// Target fraction of pixels whose primary ray hits a sphere, strictly between 0 and 1.
    #[arg(long)]
    occupancy: f64,
    /// Image side in pixels.
    #[arg(long, default_value_t = 384)]
    size: usize,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output scene file (.csg).
    #[arg(short, long)]
    output: PathBuf,
}

#[derive(clap::Args)]
struct ExperimentArgs {
    /// Which experiment.
    #[arg(value_enum)]
    which: WhichArg,
    /// Directory for runs.csv, summary.csv, REPORT.md and the charts (PNG and SVG; created if
    /// missing).
    #[arg(long)]
    out: PathBuf,
    /// A small plan of the same shape (seconds, not minutes): for CI and a first look.
    #[arg(long)]
    quick: bool,
    /// Timed repetitions of every render (default: 11, or 2 with --quick).
    #[arg(long)]
    reps: Option<usize>,
    /// Worker threads (default: every core).
    #[arg(long)]
    threads: Option<usize>,
    /// Seed of the random scenes.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum WhichArg {
    /// Time against the number of objects (the paper's figure 1).
    Objects,
    /// Time against the occupied area (figure 2).
    Occupancy,
    /// Time against the image size (figure 3).
    Size,
    /// Time against the tile size (not in the paper).
    Tiles,
    /// All four.
    All,
    /// Speed against error: every technique against the f64 reference on the built-in,
    /// random-sphere and hard-case scenes, and sweeps of the ray tree's limits (not in `all`).
    Accuracy,
    /// Time against the object count (10 to 100,000 spheres): exhaustive search against the
    /// bounding volume hierarchy, for the SIMD phase and the scalar tracer (not in `all`).
    Scaling,
    /// The MIMD phase on a cluster: per-tile costs measured here fed to a model of the
    /// master/worker farm for 1 to 256 workers under the paper's network (PVM, 10 Mbit/s
    /// Ethernet) and today's, checked against farms run here (not in `all`; one core a rank).
    Cluster,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum AccelArg {
    Auto,
    Exhaustive,
    Bvh,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum SecondaryArg {
    Lanes,
    Scalar,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Prec {
    F32,
    F64,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Tech {
    Homogeneous,
    /// SIMD phase (a multic kernel over the whole image) then MIMD shading of the live tiles.
    Heterogeneous,
    /// Each worker runs the SIMD kernel on its own tile (SIMD inside MIMD).
    TiledSimd,
    Reference,
    /// Every technique in turn, each to OUT-<technique>.png, with a table of times.
    All,
}

#[derive(clap::Args)]
struct RenderArgs {
    /// Scene file (.csg or .nff); the built-in scene when omitted.
    scene: Option<PathBuf>,
    /// Output PNG.
    #[arg(short, long, default_value = "render.png")]
    output: PathBuf,
    /// Technique.
    #[arg(long, value_enum, default_value = "all")]
    technique: Tech,
    /// Precision of the homogeneous, heterogeneous and tiled-simd techniques, the SIMD phase's
    /// lanes included (the reference is always f64).
    #[arg(long, value_enum, default_value = "f32")]
    precision: Prec,
    /// Image size WxH (overrides the scene's).
    #[arg(long, value_parser = parse_size)]
    size: Option<(usize, usize)>,
    /// Tile side in pixels.
    #[arg(long, default_value_t = 32)]
    tile: usize,
    /// Worker threads (default: every core).
    #[arg(long)]
    threads: Option<usize>,
    /// Deepest reflection / refraction recursion.
    #[arg(long, default_value_t = 5)]
    max_depth: u32,
    /// Adaptive depth threshold (Hall & Greenberg); 0 disables it.
    #[arg(long, default_value_t = 1e-3, allow_negative_numbers = true)]
    threshold: f64,
    /// How rays reach the objects: a bounding volume hierarchy, every object, or the hierarchy
    /// only past a handful of bounded objects (the same image either way).
    #[arg(long, value_enum, default_value = "auto")]
    accel: AccelArg,
    /// How the secondary rays (shadows, reflections, refractions) are traced: breadth first in
    /// queues the ray kernel traces in lanes, or depth first one at a time as the paper's MIMD
    /// nodes did (the same image either way).
    #[arg(long, value_enum, default_value = "lanes")]
    secondary: SecondaryArg,
    /// Write render statistics as JSON here.
    #[arg(long)]
    stats: Option<PathBuf>,
    /// Write the object id each primary ray hits first (int32 .npy, height x width, -1: none).
    #[arg(long)]
    ids: Option<PathBuf>,
    /// Write each primary ray's hit distance (float32 .npy, height x width, +inf: none).
    #[arg(long)]
    depth: Option<PathBuf>,
}

/// Set when an output of this run is standard output: the run's own messages then go to
/// standard error, so that `-o -` (or `-o /dev/stdout`) pipes a clean PNG.
static STDOUT_IS_OUTPUT: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// `println!` for the run's messages: to standard error when standard output carries an output.
macro_rules! say {
    ($($t:tt)*) => {
        if STDOUT_IS_OUTPUT.load(std::sync::atomic::Ordering::Relaxed) {
            eprintln!($($t)*)
        } else {
            println!($($t)*)
        }
    };
}

fn parse_size(s: &str) -> Result<(usize, usize), String> {
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(|| format!("expected WxH, found {s:?}"))?;
    let p = |v: &str| v.trim().parse::<usize>().map_err(|e| format!("{v:?} in {s:?}: {e}"));
    Ok((p(w)?, p(h)?))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    remove_temporaries_on_signals();
    #[cfg(feature = "mpi")]
    if !matches!(cli.cmd, Cmd::Render(_))
        && let Some((rank, ranks)) = ranks::launched()
        && ranks > 1
    {
        // Every rank would run the command and write the same files.
        if rank == 0 {
            eprintln!("raytrace: only `render` runs across MPI ranks; run this command in one process");
        }
        return ExitCode::FAILURE;
    }
    let result = match cli.cmd {
        Cmd::Render(a) => run_render(&a),
        Cmd::Gen { what: GenWhat::Spheres(a) } => run_gen_spheres(&a),
        Cmd::Gen { what: GenWhat::Balls(a) } => run_gen_balls(&a),
        Cmd::Gen { what: GenWhat::Spd(a) } => run_gen_spd(&a),
        Cmd::Experiment(a) => run_experiment(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            report(&e);
            ExitCode::FAILURE
        }
    }
}

/// Says an error on stderr, line by line (nothing for an empty one: already said).
fn report(e: &str) {
    for line in e.lines() {
        eprintln!("raytrace: {line}");
    }
}

/// On SIGINT, SIGTERM or SIGHUP: lets an output being written finish, removes any temporary
/// file, says so and exits with 128 + the signal's number, as a shell reports a signal.
fn remove_temporaries_on_signals() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        // Left to the default action: a write cut short leaves a hidden temporary file.
        return;
    };
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            let _hold = raytrace::io::output::stop_writing();
            eprintln!("raytrace: stopped by signal {signal}; no output left half written");
            std::process::exit(128 + signal);
        }
    });
}

fn run_render(a: &RenderArgs) -> Result<(), String> {
    #[cfg(feature = "mpi")]
    if let Some(result) = ranks::run(a) {
        return result;
    }
    let plan = plan_render(a)?;
    execute(a, &plan, &render_with_progress)
}

/// A render checked and ready: the scene, its techniques, and the scene file's bytes as read.
struct Plan {
    scene: Scene,
    techniques: Vec<Technique>,
    /// The scene file's bytes (empty for the built-in scene).
    #[cfg_attr(not(feature = "mpi"), allow(dead_code))]
    bytes: Vec<u8>,
}

/// Everything checked before any work: the scene read, parsed and validated, the options, and
/// every output this run will write.
fn plan_render(a: &RenderArgs) -> Result<Plan, String> {
    let (mut scene, bytes) = match &a.scene {
        None => (Scene::default_scene(), Vec::new()),
        Some(path) => {
            scene_parser(path)?;
            let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
            (parse_scene(path, &bytes, true)?, bytes)
        }
    };
    if let Some((w, h)) = a.size {
        scene.camera.width = w;
        scene.camera.height = h;
    }
    if !(a.threshold >= 0.0 && a.threshold.is_finite()) {
        return Err(format!("--threshold {} must be a finite number >= 0", a.threshold));
    }
    let errs = scene.validate();
    if !errs.is_empty() {
        return Err(errs.join("\n"));
    }
    let techniques: Vec<Technique> = match a.technique {
        Tech::Homogeneous => vec![Technique::Homogeneous],
        Tech::Heterogeneous => vec![Technique::Heterogeneous],
        Tech::TiledSimd => vec![Technique::TiledSimd],
        Tech::Reference => vec![Technique::Reference],
        Tech::All => {
            vec![Technique::Homogeneous, Technique::Heterogeneous, Technique::TiledSimd, Technique::Reference]
        }
    };
    // The reference is f64 whatever `--precision` says.
    if a.precision == Prec::F32 && techniques.iter().any(|&t| t != Technique::Reference) {
        let name = a.scene.as_ref().map_or_else(|| "the built-in scene".into(), |p| p.display().to_string());
        for w in scene.beyond_f32() {
            eprintln!("raytrace: {name}: warning: {w}");
        }
    }
    // Every output this run will write, checked before any work. `-` is standard output.
    let mut outputs: Vec<(PathBuf, &str)> = Vec::new();
    for &t in &techniques {
        outputs.push((tagged(a, &a.output, t), "-o"));
        for (p, what) in [(&a.stats, "--stats"), (&a.ids, "--ids"), (&a.depth, "--depth")] {
            if let Some(p) = p {
                outputs.push((tagged(a, p, t), what));
            }
        }
    }
    let outs: Vec<(&std::path::Path, &str)> = outputs.iter().map(|(p, w)| (p.as_path(), *w)).collect();
    let inputs: Vec<&std::path::Path> = a.scene.iter().map(|p| p.as_path()).collect();
    check_outputs(&outs, &inputs)?;
    let stdout = std::fs::canonicalize("/dev/stdout").ok();
    let to_stdout = |p: &std::path::Path| {
        p == std::path::Path::new("/dev/stdout")
            || (stdout.is_some() && std::fs::canonicalize(p).ok() == stdout)
    };
    if outs.iter().any(|(p, _)| to_stdout(p)) {
        STDOUT_IS_OUTPUT.store(true, std::sync::atomic::Ordering::Relaxed);
    }
    Ok(Plan { scene, techniques, bytes })
}

/// Where an output of technique `t` goes: `-` is standard output; with `--technique all` each
/// technique's file is suffixed with its name.
fn tagged(a: &RenderArgs, p: &std::path::Path, t: Technique) -> PathBuf {
    // A special file (a FIFO, a device) is written as it is named, never suffixed.
    let special = std::fs::metadata(p).is_ok_and(|m| !m.is_file() && !m.is_dir());
    if p == std::path::Path::new("-") {
        PathBuf::from("/dev/stdout")
    } else if a.technique == Tech::All && !special {
        suffixed(p, t.name())
    } else {
        p.to_path_buf()
    }
}

/// How one render runs: in this process, or farmed out to other ranks.
type Renderer<'a> = dyn Fn(
        &Scene,
        &Options,
        &(dyn Fn(usize, usize) + Sync),
    ) -> Result<(raytrace::render::Frame, raytrace::render::Stats), String>
    + 'a;

/// Renders every technique of the plan, writing its outputs, and the table of times.
fn execute(a: &RenderArgs, plan: &Plan, renderer: &Renderer<'_>) -> Result<(), String> {
    let info = multic::isa();
    say!("lanes: {info}");
    let mut times = Vec::new();
    for &technique in &plan.techniques {
        let opts = Options {
            technique,
            precision: match a.precision {
                Prec::F32 => raytrace::render::Precision::F32,
                Prec::F64 => raytrace::render::Precision::F64,
            },
            tile: a.tile,
            threads: a.threads,
            limits: Limits { max_depth: a.max_depth, threshold: a.threshold },
            accel: match a.accel {
                AccelArg::Auto => Accel::Auto,
                AccelArg::Exhaustive => Accel::Exhaustive,
                AccelArg::Bvh => Accel::Bvh,
            },
            secondary: match a.secondary {
                SecondaryArg::Lanes => raytrace::render::Secondary::Lanes,
                SecondaryArg::Scalar => raytrace::render::Secondary::Scalar,
            },
        };
        let out = tagged(a, &a.output, technique);
        let tag = |p: &Option<PathBuf>| p.as_ref().map(|p| tagged(a, p, technique));
        let extra = Extra { stats: tag(&a.stats), ids: tag(&a.ids), depth: tag(&a.depth) };
        let ms = render_one(&plan.scene, &opts, &out, &extra, &info, renderer)?;
        times.push((technique.name(), ms));
    }
    if times.len() > 1 {
        say!(
            "\n| technique | total (ms) | primary (ms) | secondary (ms) | speed vs homogeneous | speed vs reference |"
        );
        say!("|---|---:|---:|---:|---:|---:|");
        let of = |name: &str| times.iter().find(|t| t.0 == name).map_or(f64::NAN, |t| t.1.0);
        let (homogeneous, reference) = (of("homogeneous"), of("reference"));
        for (name, (ms, p, s)) in &times {
            say!(
                "| {name} | {ms:.1} | {p:.1} | {s:.1} | {:.2}x | {:.2}x |",
                homogeneous / ms,
                reference / ms
            );
        }
    }
    Ok(())
}

/// `raytrace render` under MPI: launched by `mpirun -n N` with N > 1, rank 0 plans the render
/// as one process would (the scene read and checked, every output checked), sends the scene to
/// the other ranks once, and renders with them as its workers ([`raytrace::render::farm`]).
#[cfg(feature = "mpi")]
mod ranks {
    use std::cell::Cell;

    use raytrace::render::farm::{self, Link, Opening, mpi_link::MpiLink};

    use super::{RenderArgs, STDOUT_IS_OUTPUT, Scene, execute, parse_scene, plan_render};

    /// Environment variables a process launcher sets (Open MPI's `mpirun`, MPICH's Hydra, Slurm's
    /// PMI and PMIx): without one, the process was not launched as a rank and MPI is left alone.
    const LAUNCHED: [&str; 4] = ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "PMI_RANK"];

    /// This process's rank and the number of ranks, as the launcher's environment says (Open
    /// MPI's, or PMI's), without starting MPI; `None` when not launched as a rank.
    pub fn launched() -> Option<(usize, usize)> {
        let var = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<usize>().ok());
        let open_mpi = var("OMPI_COMM_WORLD_RANK").zip(var("OMPI_COMM_WORLD_SIZE"));
        open_mpi.or_else(|| var("PMI_RANK").zip(var("PMI_SIZE")))
    }

    /// For tests of a worker's death: rank 1 exits abruptly (no MPI finalize, as a crash would)
    /// once it has sent this many tiles.
    const TEST_EXIT: &str = "RAYTRACE_TEST_RANK1_EXIT_AFTER_TILES";

    /// The render under MPI (`Some`) when this process is one of several ranks, else `None` (the
    /// render runs in this process alone). A worker's errors go to the master, which reports
    /// them: a worker fails with an empty message.
    pub fn run(a: &RenderArgs) -> Option<Result<(), String>> {
        if !LAUNCHED.iter().any(|v| std::env::var_os(v).is_some()) {
            return None;
        }
        let Some((universe, _)) = mpi::initialize_with_threading(mpi::Threading::Funneled) else {
            return Some(Err("MPI was initialised twice".into()));
        };
        let link = MpiLink::new(&universe);
        if link.ranks() < 2 {
            return None;
        }
        Some(if link.rank() == 0 { master(a, &link) } else { worker(&link).map_err(|_| String::new()) })
    }

    fn master(a: &RenderArgs, link: &MpiLink) -> Result<(), String> {
        let mut plan = match plan_render(a) {
            Ok(plan) => plan,
            Err(e) => {
                // Said before the workers hear of it: a worker then exits at once, and the
                // launcher may stop this rank before it returns.
                crate::report(&e);
                link.broadcast(Opening::Refused.encode())?;
                return Err(String::new());
            }
        };
        let name = a.scene.as_ref().map(|p| p.display().to_string());
        let bytes = std::mem::take(&mut plan.bytes);
        link.broadcast(Opening::Scene { name, bytes, size: a.size }.encode())?;
        say!("ranks: {} (rank 0 the master, {} workers)", link.ranks(), link.ranks() - 1);
        let result = execute(a, &plan, &|scene, opts, progress| farm::master(scene, opts, link, progress));
        farm::finish(link, result.is_ok())?;
        result
    }

    fn worker(link: &MpiLink) -> Result<(), String> {
        let Opening::Scene { name, bytes, size } = Opening::decode(&link.broadcast(Vec::new())?)? else {
            return Err("the master refused the run".into());
        };
        let scene = match &name {
            None => Ok(Scene::default_scene()),
            Some(n) => parse_scene(std::path::Path::new(n), &bytes, false),
        };
        let mut scene = match scene {
            Ok(s) => s,
            Err(e) => {
                farm::fail(link, &e);
                return Err(e);
            }
        };
        if let Some((w, h)) = size {
            (scene.camera.width, scene.camera.height) = (w, h);
        }
        match std::env::var(TEST_EXIT).ok().and_then(|v| v.parse::<usize>().ok()) {
            Some(tiles) if link.rank() == 1 => {
                // Its first message asks for tiles; each later one carries a tile.
                farm::serve(&scene, &Dying { link, sends: Cell::new(tiles + 1) })
            }
            _ => farm::serve(&scene, link),
        }
    }

    /// Renders a scene on N MPI processes of this binary (`mpirun`, every rank one thread) and
    /// reads the master's wall time from its stats; `None` when `mpirun` cannot be run.
    #[allow(clippy::type_complexity)]
    pub fn launcher() -> Option<Box<dyn Fn(&Scene, &raytrace::render::Options, usize) -> Result<f64, String>>>
    {
        let ok =
            std::process::Command::new("mpirun").arg("--version").output().is_ok_and(|o| o.status.success());
        let exe = std::env::current_exe().ok()?;
        ok.then(|| {
            Box::new(move |scene: &Scene, opts: &raytrace::render::Options, ranks: usize| {
                let dir = std::env::temp_dir().join(format!("raytrace-cluster-{}", std::process::id()));
                std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
                let (file, png, json) = (dir.join("scene.csg"), dir.join("r.png"), dir.join("s.json"));
                std::fs::write(&file, raytrace::io::scene_lang::write(scene))
                    .map_err(|e| format!("{}: {e}", file.display()))?;
                let out = std::process::Command::new("mpirun")
                    .envs([("OMPI_ALLOW_RUN_AS_ROOT", "1"), ("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")])
                    .args(["--oversubscribe", "--bind-to", "none", "-n", &ranks.to_string()])
                    .arg(&exe)
                    .arg("render")
                    .arg(&file)
                    .args([
                        "--technique",
                        opts.technique.name(),
                        "--tile",
                        &opts.tile.to_string(),
                        "--threads",
                        "1",
                    ])
                    .arg("-o")
                    .arg(&png)
                    .arg("--stats")
                    .arg(&json)
                    .output()
                    .map_err(|e| format!("mpirun: {e}"))?;
                let stats = std::fs::read_to_string(&json);
                let _ = std::fs::remove_dir_all(&dir);
                if !out.status.success() {
                    return Err(format!(
                        "mpirun -n {ranks}: {}",
                        String::from_utf8_lossy(&out.stderr).trim()
                    ));
                }
                let stats = stats.map_err(|e| format!("{}: {e}", json.display()))?;
                let key = "\"time_total_ms\":";
                let at = stats.find(key).ok_or("no time in the stats")? + key.len();
                let end = stats[at..].find(',').ok_or("no time in the stats")?;
                stats[at..at + end].parse::<f64>().map_err(|e| format!("the stats' time: {e}"))
            }) as raytrace::study::cluster::Launcher
        })
    }

    /// A link whose rank exits abruptly instead of its `sends + 1`-th message ([`TEST_EXIT`]).
    struct Dying<'a> {
        link: &'a MpiLink,
        sends: Cell<usize>,
    }

    impl Link for Dying<'_> {
        fn rank(&self) -> usize {
            self.link.rank()
        }
        fn ranks(&self) -> usize {
            self.link.ranks()
        }
        fn send(&self, to: usize, bytes: &[u8]) -> Result<(), String> {
            if self.sends.get() == 0 {
                eprintln!("raytrace: rank {}: exiting abruptly, as {TEST_EXIT} asks", self.rank());
                std::process::exit(3);
            }
            self.sends.set(self.sends.get() - 1);
            self.link.send(to, bytes)
        }
        fn recv(&self) -> Result<(usize, Vec<u8>), String> {
            self.link.recv()
        }
        fn broadcast(&self, bytes: Vec<u8>) -> Result<Vec<u8>, String> {
            self.link.broadcast(bytes)
        }
    }
}

/// Refuses `--threads 0` before any work.
fn check_threads(a: &ExperimentArgs) -> Result<(), String> {
    if a.threads == Some(0) {
        return Err("--threads must be at least 1".into());
    }
    Ok(())
}

/// Makes the output directory, refusing a path that is a file.
fn make_out_dir(a: &ExperimentArgs) -> Result<(), String> {
    if a.out.exists() && !a.out.is_dir() {
        return Err(format!("{}: exists and is not a directory", a.out.display()));
    }
    std::fs::create_dir_all(&a.out).map_err(|e| format!("{}: {e}", a.out.display()))
}

/// The experiments' progress bar, counting renders.
fn renders_bar() -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(0);
    bar.set_style(
        indicatif::ProgressStyle::with_template("[{bar:40}] {pos}/{len} renders {elapsed} (eta {eta}) {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

fn show(bar: &indicatif::ProgressBar, done: usize, total: usize, msg: &str) {
    bar.set_length(total as u64);
    bar.set_position(done as u64);
    bar.set_message(msg.to_string());
}

fn run_scaling(a: &ExperimentArgs) -> Result<(), String> {
    use raytrace::study::scaling;
    let mut plan = if a.quick { scaling::Plan::quick() } else { scaling::Plan::full() };
    if let Some(r) = a.reps {
        plan.reps = r;
    }
    check_threads(a)?;
    plan.threads = a.threads;
    plan.seed = a.seed;
    plan.check()?;
    make_out_dir(a)?;
    let info = multic::isa();
    let threads = a.threads.unwrap_or_else(rayon::current_num_threads);
    println!("lanes: {info}; {threads} threads");
    let bar = renders_bar();
    let outcome = scaling::run(&plan, &mut |done, total, msg| show(&bar, done, total, msg))?;
    bar.finish_and_clear();
    let machine = format!("{} ({} lanes of f32), {threads} threads", info.isa, info.lanes);
    write_study(
        &a.out,
        "scaling",
        &scaling::csv(&outcome),
        &scaling::chart(&outcome),
        "SCALING.md",
        |chart| scaling::markdown(&outcome, &machine, chart),
    )
}

fn run_cluster(a: &ExperimentArgs) -> Result<(), String> {
    use raytrace::study::cluster;
    let mut plan = if a.quick { cluster::Plan::quick()? } else { cluster::Plan::full()? };
    if let Some(r) = a.reps {
        plan.reps = r;
    }
    if a.threads.is_some() {
        return Err("--threads does not apply: every rank of the cluster study is one core".into());
    }
    plan.check()?;
    make_out_dir(a)?;
    let info = multic::isa();
    println!("lanes: {info}; one thread a rank");
    let bar = renders_bar();
    #[cfg(feature = "mpi")]
    let launcher = ranks::launcher();
    #[cfg(not(feature = "mpi"))]
    let launcher: Option<cluster::Launcher> = None;
    match &launcher {
        Some(_) => println!("MPI: the farms also run under mpirun"),
        None => println!("MPI: not checked (needs a build with the mpi feature and mpirun)"),
    }
    let outcome =
        cluster::run(&plan, &mut |done, total, msg| show(&bar, done, total, msg), launcher.as_deref())?;
    bar.finish_and_clear();
    let machine =
        format!("{} ({} lanes of f32), {} cores", info.isa, info.lanes, rayon::current_num_threads());
    // The second chart, which the report links beside the first.
    let advantage = cluster::advantage_chart(&outcome);
    if let (Ok(png), Ok(svg)) = (advantage.png(), advantage.svg()) {
        write_atomic(&a.out.join("cluster-advantage.png"), &png)?;
        write_atomic(&a.out.join("cluster-advantage.svg"), svg.as_bytes())?;
    }
    write_study(
        &a.out,
        "cluster",
        &cluster::csv(&outcome),
        &cluster::chart(&outcome),
        "CLUSTER.md",
        |chart| cluster::markdown(&outcome, &machine, chart),
    )
}

fn run_accuracy(a: &ExperimentArgs) -> Result<(), String> {
    use raytrace::study::accuracy;
    let mut plan = if a.quick { accuracy::Plan::quick() } else { accuracy::Plan::full() };
    if let Some(r) = a.reps {
        plan.reps = r;
    }
    check_threads(a)?;
    plan.threads = a.threads;
    plan.seed = a.seed;
    plan.check()?;
    make_out_dir(a)?;
    let info = multic::isa();
    let threads = a.threads.unwrap_or_else(rayon::current_num_threads);
    println!("lanes: {info}; {threads} threads");
    let bar = renders_bar();
    let outcome = accuracy::run(&plan, &mut |done, total, msg| show(&bar, done, total, msg))?;
    bar.finish_and_clear();
    let machine = format!("{} ({} lanes of f32), {threads} threads", info.isa, info.lanes);
    write_study(
        &a.out,
        "accuracy",
        &accuracy::csv(&outcome),
        &accuracy::chart(&outcome),
        "ACCURACY.md",
        |chart| accuracy::markdown(&outcome, &machine, chart),
    )
}

/// Writes a study's outputs into `out`: `STEM.csv`, its chart as `STEM.png` and `STEM.svg` (or a
/// note saying why there is none), and the report `md_name` that `markdown` makes given the
/// chart's file name; prints the report.
fn write_study(
    out: &std::path::Path,
    stem: &str,
    csv: &str,
    chart: &raytrace::study::chart::Scatter,
    md_name: &str,
    markdown: impl FnOnce(Option<&str>) -> String,
) -> Result<(), String> {
    write_atomic(&out.join(format!("{stem}.csv")), csv.as_bytes())?;
    let png_name = format!("{stem}.png");
    let (name, note) = match chart.png() {
        Ok(png) => {
            write_atomic(&out.join(&png_name), &png)?;
            write_atomic(&out.join(format!("{stem}.svg")), chart.svg()?.as_bytes())?;
            (Some(png_name.as_str()), None)
        }
        Err(e) => (None, Some(format!("no chart: {e}"))),
    };
    let report = markdown(name);
    write_atomic(&out.join(md_name), report.as_bytes())?;
    println!("{report}");
    if let Some(n) = note {
        println!("note: {n}");
    }
    println!("wrote {}", out.display());
    Ok(())
}

fn run_experiment(a: &ExperimentArgs) -> Result<(), String> {
    use raytrace::study::experiment::{self, Which};
    let which: Vec<Which> = match a.which {
        WhichArg::Accuracy => return run_accuracy(a),
        WhichArg::Scaling => return run_scaling(a),
        WhichArg::Cluster => return run_cluster(a),
        WhichArg::Objects => vec![Which::Objects],
        WhichArg::Occupancy => vec![Which::Occupancy],
        WhichArg::Size => vec![Which::Size],
        WhichArg::Tiles => vec![Which::Tiles],
        WhichArg::All => Which::ALL.to_vec(),
    };
    let mut plan = if a.quick { experiment::Plan::quick() } else { experiment::Plan::paper() };
    if let Some(r) = a.reps {
        plan.reps = r;
    }
    check_threads(a)?;
    plan.threads = a.threads;
    plan.seed = a.seed;
    plan.check()?;
    make_out_dir(a)?;
    let info = multic::isa();
    let threads = a.threads.unwrap_or_else(rayon::current_num_threads);
    println!("lanes: {info}; {threads} threads; {} settings", plan.configs(&which).len());
    let bar = renders_bar();
    let outcome = experiment::run(&plan, &which, &mut |done, total, msg| show(&bar, done, total, msg))?;
    bar.finish_and_clear();
    let file = |name: &str| a.out.join(name);
    write_atomic(&file("runs.csv"), experiment::runs_csv(&outcome).as_bytes())?;
    write_atomic(&file("summary.csv"), experiment::summary_csv(&outcome).as_bytes())?;
    let mut charts = Vec::new();
    let mut notes = Vec::new();
    for &w in &which {
        // Without a font there are no charts; the tables and CSV still are.
        let chart = experiment::chart(&outcome, w);
        match chart.png() {
            Ok(png) => {
                let name = format!("{}.png", w.name());
                write_atomic(&file(&name), &png)?;
                write_atomic(&file(&format!("{}.svg", w.name())), chart.svg()?.as_bytes())?;
                charts.push((w, name));
            }
            Err(e) => notes.push(format!("no {} chart: {e}", w.name())),
        }
    }
    let machine = format!("{} ({} lanes of f32), {threads} threads", info.isa, info.lanes);
    let report = experiment::markdown(&outcome, &machine, &charts);
    write_atomic(&file("REPORT.md"), report.as_bytes())?;
    println!("{report}");
    for n in notes {
        println!("note: {n}");
    }
    println!("wrote {}", a.out.display());
    if outcome.mismatches.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{} renders differed from the homogeneous technique's image (listed in REPORT.md)",
            outcome.mismatches.len()
        ))
    }
}

fn run_gen_spheres(a: &SpheresArgs) -> Result<(), String> {
    require_extension(
        &a.output,
        "csg",
        "random-sphere scenes are written in the scene language (they have ambient light, which NFF cannot say)",
    )?;
    let (scene, achieved) = raytrace::scene::random::spheres(a.count, a.occupancy, a.size, a.seed)?;
    let text = format!(
        "# {} random spheres, seed {}, target occupancy {}, achieved {:.4}\n{}",
        a.count,
        a.seed,
        a.occupancy,
        achieved,
        raytrace::io::scene_lang::write(&scene)
    );
    write_atomic(&a.output, text.as_bytes())?;
    println!(
        "{}: {} spheres, occupancy {:.4} (target {})",
        a.output.display(),
        a.count,
        achieved,
        a.occupancy
    );
    Ok(())
}

/// Refuses an output whose extension is not `ext`, saying `why`.
fn require_extension(path: &std::path::Path, ext: &str, why: &str) -> Result<(), String> {
    let got = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
    if got.as_deref() == Some(ext) {
        Ok(())
    } else {
        Err(format!("{}: {why}; name the file .{ext}", path.display()))
    }
}

fn run_gen_balls(a: &BallsArgs) -> Result<(), String> {
    require_extension(&a.output, "nff", "balls are written as NFF")?;
    let text = raytrace::io::spd::balls(a.level)?;
    write_atomic(&a.output, text.as_bytes())?;
    println!(
        "{}: SPD balls level {}, {} spheres",
        a.output.display(),
        a.level,
        (9u64.pow(a.level + 1) - 1) / 8
    );
    Ok(())
}

fn run_gen_spd(a: &SpdArgs) -> Result<(), String> {
    let db = Database::from_name(&a.database).ok_or_else(|| format!("unknown database '{}'", a.database))?;
    require_extension(&a.output, "nff", "SPD databases are written as NFF")?;
    let size = a.size.unwrap_or_else(|| db.default_size());
    let text = db.generate(size)?;
    write_atomic(&a.output, text.as_bytes())?;
    println!("{}: SPD {} size {size}, {}", a.output.display(), db.name(), db.contents(size));
    Ok(())
}

/// What a scene file's parser returns.
type Parsed = Result<(Scene, Vec<raytrace::io::Diagnostic>), Vec<raytrace::io::Diagnostic>>;

/// The parser of a scene file, chosen by its extension.
fn scene_parser(path: &std::path::Path) -> Result<fn(&str) -> Parsed, String> {
    let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    match ext.as_str() {
        "csg" => Ok(|s: &str| raytrace::io::scene_lang::parse(s).map(|scene| (scene, Vec::new()))),
        "nff" => Ok(raytrace::io::nff::parse_with_warnings),
        _ => Err(format!("{}: unknown scene extension {ext:?}; expected .csg or .nff", path.display())),
    }
}

/// Parses a scene file's bytes, the format chosen by its extension; every diagnostic on its own
/// line, and its warnings printed when `warn`.
fn parse_scene(path: &std::path::Path, bytes: &[u8], warn: bool) -> Result<Scene, String> {
    let parse = scene_parser(path)?;
    let src = raytrace::io::text::decode(bytes).map_err(|d| format!("{}:{d}", path.display()))?;
    let (scene, warnings) = parse(&src).map_err(|errs| {
        errs.iter().map(|d| format!("{}:{d}", path.display())).collect::<Vec<_>>().join("\n")
    })?;
    if warn {
        for w in warnings {
            eprintln!("{}:{}:{}: warning: {}", path.display(), w.line, w.col, w.message);
        }
    }
    Ok(scene)
}

/// `dir/name.png` -> `dir/name-<tag>.png`.
fn suffixed(p: &std::path::Path, tag: &str) -> PathBuf {
    let stem = p.file_stem().map_or_else(|| "render".into(), |s| s.to_string_lossy().into_owned());
    let ext = p.extension().map(|e| format!(".{}", e.to_string_lossy())).unwrap_or_default();
    p.with_file_name(format!("{stem}-{tag}{ext}"))
}

/// Optional outputs beside the PNG.
struct Extra {
    stats: Option<PathBuf>,
    ids: Option<PathBuf>,
    depth: Option<PathBuf>,
}

fn render_one(
    scene: &Scene,
    opts: &Options,
    out: &std::path::Path,
    extra: &Extra,
    info: &multic::IsaInfo,
    renderer: &Renderer<'_>,
) -> Result<(f64, f64, f64), String> {
    // A progress bar on stderr, drawn only when it is a terminal, and only for renders big
    // enough to take a while.
    let pixels = scene.camera.width * scene.camera.height;
    let bar =
        indicatif::ProgressBar::with_draw_target(None, indicatif::ProgressDrawTarget::stderr_with_hz(4));
    if pixels < 1 << 20 {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} tiles {elapsed}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message(opts.technique.name());
    let (frame, stats) = renderer(scene, opts, &|done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })?;
    bar.finish_and_clear();
    write_atomic(out, &png_bytes(&frame)?)?;
    if let Some(p) = &extra.stats {
        write_atomic(p, stats_json(&stats, &frame, info.isa, info.lanes).as_bytes())?;
    }
    if let Some(p) = &extra.ids {
        write_atomic(p, &ids_npy(&frame))?;
    }
    if let Some(p) = &extra.depth {
        write_atomic(p, &depth_npy(&frame))?;
    }
    say!(
        "{} ({}): {}x{} on {} threads{} in {:.1} ms (primary {:.1}, secondary {:.1}); {} primary{}, {} secondary, {} shadow rays ({}); occupancy {:.1}%, {} of {} tiles degenerate{}{} -> {}",
        stats.technique,
        stats.precision,
        frame.width,
        frame.height,
        stats.threads,
        stats.cluster.as_ref().map_or(String::new(), |c| format!(
            " of {} worker ranks (tiles {}; the master idle {:.0}% of the time)",
            c.workers.len(),
            c.workers.iter().map(|w| w.tiles.to_string()).collect::<Vec<_>>().join(", "),
            c.master_idle_share * 100.0
        )),
        stats.time_total_ms,
        stats.time_primary_ms,
        stats.time_secondary_ms,
        stats.rays.primary,
        if stats.rays.deferred > 0 {
            format!(" ({} deferred to the MIMD phase)", stats.rays.deferred)
        } else {
            String::new()
        },
        stats.rays.secondary,
        stats.rays.shadow,
        match stats.lanes {
            Some(l) => format!("in lanes, {:.1}% full", l.occupancy() * 100.0),
            None => stats.secondary.name().to_string(),
        },
        stats.occupancy * 100.0,
        stats.tiles_degenerate,
        stats.tiles_total,
        if stats.handoff_bytes_per_pixel > 0 {
            format!(
                "; hand-off {} B/pixel (the paper's layout: {})",
                stats.handoff_bytes_per_pixel,
                raytrace::render::PAPER_HANDOFF_BYTES
            )
        } else {
            String::new()
        },
        stats.bvh.map_or(String::new(), |b| format!(
            "; BVH over {} objects ({} unbounded beside it): {} nodes, {:.1} KiB, built in {:.1} ms",
            b.objects,
            b.unbounded,
            b.nodes,
            b.bytes as f64 / 1024.0,
            b.build_seconds * 1e3
        )),
        out.display()
    );
    Ok((stats.time_total_ms, stats.time_primary_ms, stats.time_secondary_ms))
}
