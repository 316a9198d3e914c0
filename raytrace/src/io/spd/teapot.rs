//! `teapot`: the Utah teapot's 32 bicubic Bezier patches (Newell's 28 and Crow's bottom),
//! each cut into `size` x `size` quadrilaterals and each of those into two smooth-shaded
//! triangles (normals from the patch's derivatives), on a checkerboard of `size` x `size`
//! squares, two lights. Triangles with two corners on the teapot's axis (at the lid's knob
//! and the bottom's centre, where a patch's edge shrinks to a point) are left out; a
//! triangle with one there takes the axis as that corner's normal.

use super::Nff;
use super::teapot_data::{PATCHES, POINTS};
use crate::math::V3;

/// The cubic Bernstein polynomials at `u` and their derivatives.
fn bernstein(u: f64) -> ([f64; 4], [f64; 4]) {
    let v = 1.0 - u;
    (
        [v * v * v, 3.0 * u * v * v, 3.0 * u * u * v, u * u * u],
        [-3.0 * v * v, 3.0 * v * (v - 2.0 * u), 3.0 * u * (2.0 * v - u), 3.0 * u * u],
    )
}

/// The point of patch `patch` at `(s, t)` (s along its rows of control points, t along its
/// columns) and its normal, `dP/dt x dP/ds` made unit (zero where both derivatives vanish or
/// are parallel).
fn eval(patch: &[u16; 16], s: f64, t: f64) -> (V3<f64>, V3<f64>) {
    let ((bs, ds), (bt, dt)) = (bernstein(s), bernstein(t));
    let (mut p, mut ps, mut pt) = (V3::splat(0.0), V3::splat(0.0), V3::splat(0.0));
    for r in 0..4 {
        for c in 0..4 {
            let g = V3::of(POINTS[usize::from(patch[4 * r + c])]);
            p += g * (bs[r] * bt[c]);
            ps += g * (ds[r] * bt[c]);
            pt += g * (bs[r] * dt[c]);
        }
    }
    let n = pt.cross(ps);
    let len = n.length();
    (p, if len > 0.0 { n * (1.0 / len) } else { V3::splat(0.0) })
}

pub(super) fn generate(size: u32) -> String {
    let n = f64::from(size);
    let mut out = Nff::new(&format!("teapot, size {size}"));
    out.view(V3::new(4.86, 7.2, 5.4), V3::splat(0.0), V3::new(0.0, 0.0, 1.0), 45.0, 1.0);
    out.light(V3::new(-3.1, 9.8, 12.1));
    out.light(V3::new(11.3, 5.1, 8.8));

    // The checkerboard, 8 wide: white squares, then grey.
    for (grey, colour) in [(false, 1.0), (true, 0.5)] {
        out.fill(V3::splat(colour), 0.5, 0.5, 30.0, 0.0, 0.0);
        for i in 0..size {
            for j in 0..size {
                if ((i + j) % 2 == 0) == grey {
                    let x = |k: u32| 4.0 * (2.0 * f64::from(k) / n - 1.0);
                    let (x0, x1, y0, y1) = (x(i), x(i + 1), x(j), x(j + 1));
                    out.polygon(&[
                        V3::new(x0, y0, 0.0),
                        V3::new(x1, y0, 0.0),
                        V3::new(x1, y1, 0.0),
                        V3::new(x0, y1, 0.0),
                    ]);
                }
            }
        }
    }

    out.fill(V3::new(1.0, 0.5, 0.1), 0.75, 0.25, 37.0, 0.0, 0.0);
    // A quadrilateral's corners (steps in s, t): the triangles are corners 0 1 2 and 2 3 0.
    let corners = [(0, 0), (0, 1), (1, 1), (1, 0)];
    for patch in &PATCHES {
        for i in 0..size {
            for j in 0..size {
                for tri in [[0, 1, 2], [2, 3, 0]] {
                    let (mut verts, mut normals) = ([V3::splat(0.0); 3], [V3::splat(0.0); 3]);
                    for (k, &c) in tri.iter().enumerate() {
                        let (di, dj) = corners[c];
                        let s = f64::from(i + di) / n;
                        let t = f64::from(j + dj) / n;
                        (verts[k], normals[k]) = eval(patch, s, t);
                    }
                    let on_axis: Vec<usize> =
                        (0..3).filter(|&k| verts[k].x.abs() <= 1e-4 && verts[k].y.abs() <= 1e-4).collect();
                    match on_axis[..] {
                        [] => {}
                        [k] => normals[k] = V3::new(0.0, 0.0, if verts[k].z > 1.5 { 1.0 } else { -1.0 }),
                        _ => continue,
                    }
                    out.patch(&verts, &normals);
                }
            }
        }
    }
    out.text
}
