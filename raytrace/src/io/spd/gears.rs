//! `gears`: `size`^3 gears in a cube, meshed with their neighbours, over a square floor that
//! mirrors them. Each gear is a top and a bottom face (concave polygons of `4 * TEETH`
//! vertices) and `4 * TEETH` rectangles round its edge; one gear in five is clear (refracting),
//! the rest are matte in colours that vary across the cube. Five lights, one just behind the
//! eye.

use std::f64::consts::PI;

use super::Nff;
use crate::math::V3;

/// Teeth on each gear.
pub(super) const TEETH: usize = 36;
/// The teeth's tips: a little inside the full radius, so that meshing gears never touch.
const OUTER_EDGE: f64 = 0.995;
/// The teeth's roots, as a fraction of the full radius.
const INNER_EDGE: f64 = 0.9;
const EDGE_DIFF: f64 = 1.0 - INNER_EDGE;
/// A gear's thickness against its width (at most).
const DEPTH_RATIO: f64 = 0.1;

/// `(r, 0, z)` turned by `angle` radians about +z.
fn turned(r: f64, z: f64, angle: f64) -> V3<f64> {
    let (s, c) = angle.sin_cos();
    V3::new(r * c, r * s, z)
}

/// One face's outline: four points per tooth (two tips, two roots) at height `z` above the
/// centre, going round by `sign` (+1 anticlockwise seen from +z, -1 clockwise, so that both
/// faces point outwards).
fn outline(centre: V3<f64>, offset: f64, outer: f64, inner: f64, z: f64, sign: f64) -> Vec<V3<f64>> {
    let tooth = sign * 2.0 * PI / TEETH as f64;
    let mut pts = Vec::with_capacity(4 * TEETH);
    for k in 0..TEETH {
        let a = offset + sign * 2.0 * PI * k as f64 / TEETH as f64;
        for (r, at) in [(outer, -0.19), (outer, 0.19), (inner, 0.3), (inner, 0.7)] {
            pts.push(centre + turned(r, z, a + at * tooth));
        }
    }
    pts
}

fn gear(out: &mut Nff, centre: V3<f64>, offset: f64, outer: f64, inner: f64, thickness: f64) {
    let top = outline(centre, offset, outer, inner, 0.0, 1.0);
    out.polygon(&top);
    let down = V3::new(0.0, 0.0, thickness);
    for (i, &p) in top.iter().enumerate() {
        let q = top[(i + 1) % top.len()];
        out.polygon(&[p, p - down, q - down, q]);
    }
    out.polygon(&outline(centre, offset, outer, inner, -thickness, -1.0));
}

pub(super) fn generate(size: u32) -> String {
    let n = f64::from(size);
    let mut out = Nff::new(&format!("gears, size {size}"));
    out.view(V3::new(-1.1, -2.1, 2.6), V3::splat(0.0), V3::new(0.0, 0.0, 1.0), 45.0, 1.0);
    for l in [[2.0, 4.0, 4.0], [-2.0, 4.0, 3.0], [2.0, -2.5, 2.5], [-1.0, -4.0, 2.0], [-1.111, -2.121, 2.626]]
    {
        out.light(V3::of(l));
    }
    // The floor: off-white, a third of it mirror.
    out.fill(V3::new(1.0, 0.85, 0.7), 0.3, 0.6, 37.0, 0.0, 0.0);
    out.polygon(&[
        V3::new(2.0, 2.0, 0.0),
        V3::new(-2.0, 2.0, 0.0),
        V3::new(-2.0, -2.0, 0.0),
        V3::new(2.0, -2.0, 0.0),
    ]);

    let radius = 1.0 / (n - (n - 1.0) * EDGE_DIFF / 2.0);
    let first = V3::new(-1.0 + radius, -1.0 + radius, 1.0);
    let step = V3::new(radius * (2.0 - EDGE_DIFF), radius * (2.0 - EDGE_DIFF), -1.0 / n);
    let thickness = DEPTH_RATIO.min(1.0 / (2.0 * n));
    let frac = |x: f64| x - x.trunc();
    for iz in 0..size {
        for iy in 0..size {
            for ix in 0..size {
                let (x, y, z) = (f64::from(ix), f64::from(iy), f64::from(iz));
                let centre = first + V3::new(x * step.x, y * step.y, z * step.z);
                let c = V3::new(
                    0.01 + frac((x * 3.0 + y * 2.0 + z + 1.0) * 5.0 / 7.0),
                    0.01 + frac((y * 3.0 + z * 2.0 + x + 1.0) * 3.0 / 7.0),
                    0.01 + frac((z * 3.0 + x * 2.0 + y + 1.0) * 2.0 / 7.0),
                );
                let m = c.x.max(c.y).max(c.z);
                let c = V3::new(c.x / m, c.y / m, c.z / m);
                if (ix * 4 + iy * 2 + iz) % 5 == 0 {
                    out.fill(c, 0.2, 0.0, 0.0, 0.8, 1.1);
                } else {
                    out.fill(c, 1.0, 0.0, 0.0, 0.0, 0.0);
                }
                // Neighbours turned half a tooth against each other, so that they mesh.
                let offset = PI * f64::from((ix + iy + iz) % 2) / TEETH as f64;
                gear(&mut out, centre, offset, OUTER_EDGE * radius, (1.0 - EDGE_DIFF) * radius, thickness);
            }
        }
    }
    out.text
}
