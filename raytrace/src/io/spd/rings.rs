//! `rings`: sets of six pentagonal rings, each ring five cylinders joined by five spheres,
//! the rings linking the midpoints of a dodecahedron's edges; the sets stacked in a square
//! pyramid `size` layers deep, seen from its point, before a white wall that takes their
//! shadows. Three lights.

use std::f64::consts::PI;

use super::Nff;
use crate::math::{Affine, V3};

/// The cylinders' and spheres' radius.
const RADIUS: f64 = 0.07412;

/// The 30 points the rings pass through (a ring's five in turn), scaled so that the set with
/// its tubes fits in the unit sphere: one pentagon in the xy plane, the other five turned
/// about x by the angle between a dodecahedron's adjacent faces, then about z by a tenth of a
/// turn plus fifths.
fn ring_points() -> [V3<f64>; 30] {
    let scale = 1.0 / (1.0 + RADIUS);
    let mut v = [V3::splat(0.0); 30];
    for (k, p) in v.iter_mut().take(5).enumerate() {
        let a = k as f64 * 2.0 * PI / 5.0;
        *p = V3::new(scale * a.cos(), scale * a.sin(), 0.0);
    }
    let tilt = 2.0 * ((PI / 3.0).cos() / (PI / 5.0).sin()).acos();
    let tilt = Affine::rotate(V3::new(1.0, 0.0, 0.0), tilt.to_degrees());
    for ring in 1..6 {
        let turn = PI * (2.0 * (ring - 1) as f64 + 1.0) / 5.0;
        let turn = Affine::rotate(V3::new(0.0, 0.0, 1.0), turn.to_degrees()).after(&tilt);
        for k in 0..5 {
            v[5 * ring + k] = turn.vector(v[k]);
        }
    }
    v
}

pub(super) fn generate(size: u32) -> String {
    let spread = 1.0 / (PI / 8.0).sin();
    // Layers step back by `spread` (the original's SPREAD_OUT of 1), sideways by 1.
    let (y_step, xz_step) = (spread, 1.0);
    let from = V3::new(-1.0, -spread, 0.5);
    let mut out = Nff::new(&format!("rings, size {size}"));
    out.view(from, from + V3::new(0.0, 1.0, 0.0), V3::new(0.0, 0.0, 1.0), 45.0, 1.0);
    for l in [[3.0, -spread, 3.0], [-4.0, -spread, 1.0], [2.0, -spread, -4.0]] {
        out.light(V3::of(l));
    }
    // The wall: white, just filling the 45 degree view (plus 1%) behind the last layer.
    out.fill(V3::splat(1.0), 1.0, 0.0, 0.0, 0.0, 0.0);
    let wy = y_step * f64::from(size + 1);
    let w = 1.01 * (wy - from.y) * (PI / 8.0).tan();
    let wall = [[w, w], [-w, w], [-w, -w], [w, -w]].map(|[x, z]| V3::new(x + from.x, wy, z + from.z));
    out.polygon(&wall);

    let colours = [
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 1.0, 1.0],
        [1.0, 0.0, 1.0],
        [1.0, 1.0, 0.0],
    ];
    let points = ring_points();
    for depth in 0..size {
        let oy = y_step * f64::from(depth + 1);
        for iz in 0..=depth {
            let oz = xz_step * (f64::from(2 * iz) - f64::from(depth));
            for ix in 0..=depth {
                let ox = xz_step * (f64::from(2 * ix) - f64::from(depth));
                let offset = V3::new(ox, oy, oz);
                for e in 0..30 {
                    let prev = if e % 5 == 0 {
                        out.fill(V3::of(colours[e / 5]), 0.5, 0.2, 37.0, 0.0, 0.0);
                        e + 4
                    } else {
                        e - 1
                    };
                    let base = points[e] + offset;
                    out.cone(base, RADIUS, points[prev] + offset, RADIUS);
                    out.sphere(base, RADIUS);
                }
            }
        }
    }
    out.text
}
