//! Writing outputs whole or not at all: each file is written to a temporary name beside it and
//! renamed into place only when complete.

use std::fs;
use std::io::Write;
use std::path::Path;

use crate::render::{Frame, Stats};

/// Writes `bytes` to `path` atomically (temporary file, then rename).
///
/// # Errors
/// Any I/O error, with the path; the temporary file is removed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let name = path.file_name().ok_or_else(|| format!("{}: not a file name", path.display()))?;
    let tmp = path.with_file_name(format!(".{}.tmp{}", name.to_string_lossy(), std::process::id()));
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = fs::remove_file(&tmp);
        format!("{}: {e}", path.display())
    })
}

/// Linear to sRGB, 8 bits, clamped.
fn srgb8(v: f32) -> u8 {
    let v = v.clamp(0.0, 1.0);
    let s = if v <= 0.003_130_8 { 12.92 * v } else { 1.055 * v.powf(1.0 / 2.4) - 0.055 };
    (s * 255.0 + 0.5) as u8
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
            "{{\"technique\":\"{}\",\"width\":{},\"height\":{},\"objects\":{},\"occupancy\":{:.6},",
            "\"tiles_total\":{},\"tiles_degenerate\":{},\"threads\":{},\"isa\":\"{}\",\"lanes\":{},",
            "\"time_total_ms\":{:.3},\"rays_primary\":{},\"rays_secondary\":{},\"rays_shadow\":{}}}\n"
        ),
        s.technique,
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
        s.rays.primary,
        s.rays.secondary,
        s.rays.shadow,
    )
}
