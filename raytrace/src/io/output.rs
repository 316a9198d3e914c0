//! Writing outputs whole or not at all: each file is written to a temporary name beside it and
//! renamed into place only when complete.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, PoisonError};

use crate::render::{Frame, Stats};

/// The temporary files being written now; a write holds the lock from creating its temporary
/// file to renaming it, so [`stop_writing`] finds each one either not yet made or listed.
static WRITING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn writing() -> MutexGuard<'static, Vec<PathBuf>> {
    WRITING.lock().unwrap_or_else(PoisonError::into_inner)
}

/// For a signal handler about to end the process: waits for a write in progress to finish (so an
/// output is whole or absent), removes any temporary file left, and returns a guard under which
/// no further write starts. Exit while holding it.
pub fn stop_writing() -> impl Drop {
    let mut guard = writing();
    for p in guard.drain(..) {
        let _ = fs::remove_file(p);
    }
    guard
}

/// Writes `bytes` to `path` atomically (temporary file, then rename). A symbolic link is
/// followed (the file it names is replaced, the link kept), and an existing file that is not a
/// regular one (a FIFO, `/dev/stdout`, `/dev/null`) is written to directly, never replaced.
///
/// # Errors
/// Any I/O error, with the path; the temporary file is removed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    if let Ok(meta) = fs::metadata(path) {
        if !meta.is_file() {
            if meta.is_dir() {
                return Err(format!("{}: is a directory", path.display()));
            }
            let mut f = fs::OpenOptions::new()
                .write(true)
                .open(path)
                .map_err(|e| format!("{}: {e}", path.display()))?;
            return f.write_all(bytes).map_err(|e| format!("{}: {e}", path.display()));
        }
        if fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) {
            let target = fs::canonicalize(path).map_err(|e| format!("{}: {e}", path.display()))?;
            return write_atomic(&target, bytes);
        }
    }
    let name = path.file_name().ok_or_else(|| format!("{}: not a file name", path.display()))?;
    let tmp = path.with_file_name(format!(".{}.tmp{}", name.to_string_lossy(), std::process::id()));
    let mut listed = writing();
    listed.push(tmp.clone());
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    listed.retain(|p| *p != tmp);
    result.map_err(|e| format!("{}: {e}", path.display()))
}

/// Checks, before any work, that `outputs` (each with the option that names it) can be written
/// and that none would overwrite another or one of `inputs`: distinct paths, none an input, each
/// in an existing directory where a file can be created (a probe file is made and removed), or
/// an existing special file (a FIFO, a device), which is written to directly.
///
/// # Errors
/// The first problem, naming the path and the options.
pub fn check_outputs(outputs: &[(&Path, &str)], inputs: &[&Path]) -> Result<(), String> {
    // Paths compared as the files they would replace: the directory resolved, the name kept.
    let resolve = |p: &Path| -> std::path::PathBuf {
        if let Ok(c) = fs::canonicalize(p) {
            return c;
        }
        let dir = p.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        match (fs::canonicalize(dir), p.file_name()) {
            (Ok(d), Some(n)) => d.join(n),
            _ => p.to_path_buf(),
        }
    };
    let special = |p: &Path| fs::metadata(p).is_ok_and(|m| !m.is_file() && !m.is_dir());
    let inputs: Vec<_> = inputs.iter().map(|p| resolve(p)).collect();
    let mut seen: Vec<(std::path::PathBuf, &str)> = Vec::new();
    for &(p, what) in outputs {
        let r = resolve(p);
        if inputs.contains(&r) {
            return Err(format!("{} ({what}): is the input scene; name another output", p.display()));
        }
        // Two outputs into one file, or one stream, would leave only the last whole (or a
        // stream of several images); only a sink may take several.
        if r != Path::new("/dev/null")
            && let Some((_, other)) = seen.iter().find(|(q, _)| *q == r)
        {
            return Err(format!("{}: named for two outputs ({other} and {what})", p.display()));
        }
        seen.push((r, what));
        if special(p) {
            // Not opened here: opening a FIFO would take its reader's end-of-file.
            continue;
        }
        if fs::metadata(p).is_ok_and(|m| m.is_dir()) {
            return Err(format!("{} ({what}): is a directory", p.display()));
        }
        let target = resolve(p);
        let dir = target.parent().unwrap_or(Path::new("."));
        let probe = dir.join(format!(".raytrace-probe{}", std::process::id()));
        let mut listed = writing();
        listed.push(probe.clone());
        let made = fs::File::create(&probe);
        let _ = fs::remove_file(&probe);
        listed.retain(|q| *q != probe);
        drop(listed);
        made.map_err(|e| format!("{} ({what}): cannot write in {}: {e}", p.display(), dir.display()))?;
    }
    Ok(())
}

/// Linear to sRGB, 8 bits, clamped (NaN to 0): the definition, one `powf` a call. The PNG
/// writer reads [`srgb8`] instead, made from this.
fn srgb8_exact(v: f32) -> u8 {
    let v = v.clamp(0.0, 1.0);
    let s = if v <= 0.003_130_8 { 12.92 * v } else { 1.055 * v.powf(1.0 / 2.4) - 0.055 };
    (s * 255.0 + 0.5) as u8
}

/// [`srgb8_exact`]'s steps, made from it once: per code `k` of 1 to 255, the least `f32` it
/// takes to `k` or more (`steps[k - 1]`; `steps[255]` is infinite), found by bisection over the
/// bit patterns of the floats in [0, 1] (which order as the floats do); and per bucket of the
/// floats in [0, 1) that share their top 16 bits, the code of the bucket's least float (a bucket
/// spans 1/128 of its binade, less than a code's width anywhere: a bucket holds one step at most,
/// tested).
struct SrgbTable {
    steps: [f32; 256],
    start: Vec<u8>,
}

/// The bits below a bucket's.
const SRGB_BUCKET_SHIFT: u32 = 16;

fn srgb_table() -> &'static SrgbTable {
    static TABLE: std::sync::OnceLock<SrgbTable> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let mut steps = [f32::INFINITY; 256];
        for (k, step) in (1..=255u8).zip(&mut steps) {
            // srgb8_exact(lo) < k <= srgb8_exact(hi) throughout.
            let (mut lo, mut hi) = (0.0f32.to_bits(), 1.0f32.to_bits());
            while hi - lo > 1 {
                let mid = lo + (hi - lo) / 2;
                if srgb8_exact(f32::from_bits(mid)) >= k { hi = mid } else { lo = mid }
            }
            *step = f32::from_bits(hi);
        }
        let buckets = 1.0f32.to_bits() >> SRGB_BUCKET_SHIFT;
        let start = (0..buckets)
            .map(|b| {
                let least = f32::from_bits(b << SRGB_BUCKET_SHIFT);
                steps[..255].partition_point(|&s| s <= least) as u8
            })
            .collect();
        SrgbTable { steps, start }
    })
}

/// [`srgb8_exact`] by its table: how many of its steps `v` reaches (none for NaN), that is its
/// bucket's first code, and one more if `v` reaches the bucket's step. The same code for every
/// `f32`, since `srgb8_exact` does not decrease on [0, 1] (checked for every float with glibc's
/// `powf` when this was written: BENCHMARKS.md, "The PNG writer's sRGB table").
#[inline]
fn srgb8(v: f32) -> u8 {
    // (NaN, zeros and negatives.)
    if v.is_nan() || v <= 0.0 {
        return 0;
    }
    if v >= 1.0 {
        return 255;
    }
    let t = srgb_table();
    let code = t.start[(v.to_bits() >> SRGB_BUCKET_SHIFT) as usize];
    code + u8::from(v >= t.steps[usize::from(code)])
}

/// The frame as PNG bytes (sRGB, 8 bits per channel).
///
/// # Errors
/// If the encoder fails.
pub fn png_bytes(frame: &Frame) -> Result<Vec<u8>, String> {
    let mut img = image::RgbImage::new(frame.width as u32, frame.height as u32);
    for (i, p) in img.pixels_mut().enumerate() {
        let c = frame.rgb[i];
        *p = image::Rgb([srgb8(c[0]), srgb8(c[1]), srgb8(c[2])]);
    }
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).map_err(|e| format!("PNG encoding: {e}"))?;
    Ok(out.into_inner())
}

/// The stats as a JSON object.
pub fn stats_json(s: &Stats, frame: &Frame, isa: &str, lanes: usize) -> String {
    format!(
        concat!(
            "{{\"technique\":\"{}\",\"precision\":\"{}\",\"width\":{},\"height\":{},\"objects\":{},\"occupancy\":{:.6},",
            "\"tiles_total\":{},\"tiles_degenerate\":{},\"threads\":{},\"isa\":\"{}\",\"lanes\":{},",
            "\"time_total_ms\":{:.3},\"time_primary_ms\":{:.3},\"time_secondary_ms\":{:.3},",
            "\"rays_primary\":{},\"rays_secondary\":{},\"rays_shadow\":{},\"rays_deferred\":{},",
            "\"rays_refraction\":{},\"handoff_bytes_per_pixel\":{},\"paper_handoff_bytes_per_pixel\":{},",
            "\"secondary\":\"{}\",{}{},{}{}}}\n"
        ),
        s.technique,
        s.precision,
        frame.width,
        frame.height,
        s.objects,
        s.occupancy,
        s.tiles_total,
        s.tiles_degenerate,
        s.threads,
        isa,
        lanes,
        s.time_total_ms,
        s.time_primary_ms,
        s.time_secondary_ms,
        s.rays.primary,
        s.rays.secondary,
        s.rays.shadow,
        s.rays.deferred,
        s.rays.refraction,
        s.handoff_bytes_per_pixel,
        crate::render::PAPER_HANDOFF_BYTES,
        s.secondary.name(),
        match s.lanes {
            Some(l) => format!(
                "\"secondary_lane_rays\":{},\"secondary_lane_occupancy\":{:.4},\"secondary_kernel_calls\":{},\"secondary_deferred\":{},",
                l.rays,
                l.occupancy(),
                l.calls,
                l.deferred
            ),
            None => String::new(),
        },
        match s.bvh {
            Some(b) => format!(
                "\"accel\":\"bvh\",\"bvh_nodes\":{},\"bvh_objects\":{},\"bvh_unbounded\":{},\"bvh_bytes\":{},\"bvh_build_ms\":{:.3}",
                b.nodes,
                b.objects,
                b.unbounded,
                b.bytes,
                b.build_seconds * 1e3
            ),
            None => "\"accel\":\"exhaustive\"".to_string(),
        },
        cluster_json(s.cluster.as_ref()),
        peak_memory_bytes().map_or_else(String::new, |b| format!(",\"peak_memory_bytes\":{b}")),
    )
}

/// The ranks of a farmed render: how many, each worker's threads, tiles and busy time, and the
/// master's idle share (`"ranks":1` alone for a render in one process).
fn cluster_json(c: Option<&crate::render::ClusterStats>) -> String {
    let Some(c) = c else { return "\"ranks\":1".into() };
    let list = |f: &dyn Fn(&crate::render::RankLoad) -> String| {
        c.workers.iter().map(f).collect::<Vec<_>>().join(",")
    };
    format!(
        "\"ranks\":{},\"worker_threads\":[{}],\"worker_tiles\":[{}],\"worker_busy_ms\":[{}],\"master_idle_share\":{:.4}",
        c.ranks,
        list(&|w| w.threads.to_string()),
        list(&|w| w.tiles.to_string()),
        list(&|w| format!("{:.3}", w.busy_ms)),
        c.master_idle_share
    )
}

/// The process's peak resident memory so far, bytes (Linux's `VmHWM`; `None` where the system
/// does not say).
pub fn peak_memory_bytes() -> Option<u64> {
    let status = fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.trim_start_matches("VmHWM:").trim().trim_end_matches("kB").trim().parse().ok()?;
    Some(kb * 1024)
}

/// A 2-D `.npy` array (NumPy format 1.0, little-endian, C order) of `i4` or `f4` values, given
/// as their bytes (written straight into the file's buffer, no copy of the array on the side).
fn npy(descr: &str, shape: (usize, usize), data: impl ExactSizeIterator<Item = [u8; 4]>) -> Vec<u8> {
    let mut header =
        format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': ({}, {}), }}", shape.0, shape.1);
    // Magic (6) + version (2) + header length (2) + header, padded with spaces to a multiple of
    // 64 and ended by a newline.
    let total = 10 + header.len() + 1;
    header.push_str(&" ".repeat(total.next_multiple_of(64) - total));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + 4 * data.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for v in data {
        out.extend_from_slice(&v);
    }
    out
}

/// The object ids as an int32 `.npy` of shape (height, width); -1 where nothing is hit.
pub fn ids_npy(frame: &Frame) -> Vec<u8> {
    npy("<i4", (frame.height, frame.width), frame.ids.iter().map(|v| v.lane().to_le_bytes()))
}

/// The primary hit distances as a float32 `.npy` of shape (height, width); +inf where nothing is
/// hit.
pub fn depth_npy(frame: &Frame) -> Vec<u8> {
    npy("<f4", (frame.height, frame.width), frame.depth.iter().map(|v| v.to_le_bytes()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The table gives the definition's code at each step and just below it, at the cases a
    /// clamp or a NaN decides, and at every 4099th float of [0, 1] and 1.1 beyond; no bucket
    /// holds two steps.
    #[test]
    fn srgb_table_matches_its_definition() {
        for (k, &s) in (1..=255u8).zip(&srgb_table().steps) {
            let below = f32::from_bits(s.to_bits() - 1);
            assert_eq!((srgb8(s), srgb8_exact(s)), (k, k), "step {k} at {s:e}");
            assert_eq!((srgb8(below), srgb8_exact(below)), (k - 1, k - 1), "below step {k}, {below:e}");
        }
        let cases: [(f32, u8); 10] = [
            (0.0, 0),
            (-0.0, 0),
            (-1.0, 0),
            (f32::NEG_INFINITY, 0),
            (f32::NAN, 0),
            (0.5, 188),
            (0.003_130_8, 10),
            (1.0, 255),
            (2.0, 255),
            (f32::INFINITY, 255),
        ];
        for (v, code) in cases {
            assert_eq!((srgb8(v), srgb8_exact(v)), (code, code), "{v}");
        }
        // Each bucket's first code against the next one's (1.0's, 255, after the last).
        let starts: Vec<u8> = srgb_table().start.iter().copied().chain([255]).collect();
        assert!(starts.windows(2).all(|w| w[1] - w[0] <= 1), "a bucket holds more than one step");
        for bits in (0..=1.1f32.to_bits()).step_by(4099) {
            let v = f32::from_bits(bits);
            assert_eq!(srgb8(v), srgb8_exact(v), "{v:e}");
        }
    }

    /// A temporary file listed as being written is removed by `stop_writing`, and nothing is
    /// left listed.
    #[test]
    fn stop_writing_removes_the_temporaries() {
        let tmp = std::env::temp_dir().join(format!(".raytrace-stop-test{}", std::process::id()));
        fs::write(&tmp, b"partial").unwrap();
        writing().push(tmp.clone());
        drop(stop_writing());
        assert!(!tmp.exists());
        assert!(writing().is_empty());
    }

    #[test]
    fn npy_header_is_aligned_and_parsable() {
        let frame = Frame {
            width: 3,
            height: 2,
            rgb: vec![[0.0; 3]; 6],
            ids: [-1, 0, 1, 2, 3, 4].map(crate::scene::ObjectId::from_lane).to_vec(),
            depth: vec![1.5; 6],
        };
        let b = ids_npy(&frame);
        assert_eq!(&b[..8], b"\x93NUMPY\x01\x00");
        let hlen = u16::from_le_bytes([b[8], b[9]]) as usize;
        assert_eq!((10 + hlen) % 64, 0);
        let header = std::str::from_utf8(&b[10..10 + hlen]).unwrap();
        assert!(header.contains("'shape': (2, 3)") && header.contains("<i4") && header.ends_with('\n'));
        assert_eq!(b.len(), 10 + hlen + 6 * 4);
        assert_eq!(i32::from_le_bytes(b[10 + hlen..14 + hlen].try_into().unwrap()), -1);
        assert_eq!(depth_npy(&frame).len(), 10 + hlen + 6 * 4);
    }
}
