//! Planar polygons (surfaces, not solids): the crossing-number test in the plane's best 2-D
//! projection, and the normal by Newell's method.

use super::Ray;
use crate::math::{Real, V3};
/// Where the ray crosses a planar polygon beyond `tmin`, by the crossing-number test in the
/// plane's best 2-D projection (any simple polygon, convex or not). The plane's distance is
/// compared with `tmin` before the inside test, which most rays leaving a surface away from the
/// polygon's plane never reach.
pub fn polygon_hit<R: Real>(ray: &Ray<R>, verts: &[V3<R>], n: V3<R>, tmin: R) -> Option<R> {
    let dn = n.dot(ray.d);
    if dn == R::ZERO || verts.len() < 3 {
        return None;
    }
    let t = n.dot(verts[0] - ray.o) / dn;
    if !t.is_finite() || t.partial_cmp(&tmin) != Some(core::cmp::Ordering::Greater) {
        return None;
    }
    let p = ray.o + ray.d * t;
    let (ax, ay) = projection_axes(n);
    let (px, py) = (p.get(ax), p.get(ay));
    let mut inside = false;
    let mut j = verts.len() - 1;
    for i in 0..verts.len() {
        let (xi, yi, xj, yj) = (verts[i].get(ax), verts[i].get(ay), verts[j].get(ax), verts[j].get(ay));
        if (yi > py) != (yj > py) && px < (xj - xi) * (py - yi) / (yj - yi) + xi {
            inside = !inside;
        }
        j = i;
    }
    inside.then_some(t)
}

/// The two axes a polygon with normal `n` is projected on for its inside test: the normal's
/// largest one dropped.
pub fn projection_axes<R: Real>(n: V3<R>) -> (usize, usize) {
    if n.x.abs() >= n.y.abs() && n.x.abs() >= n.z.abs() {
        (1, 2)
    } else if n.y.abs() >= n.z.abs() {
        (0, 2)
    } else {
        (0, 1)
    }
}
/// A polygon's unit normal by Newell's method (robust for any simple polygon), or `None` when
/// it has fewer than 3 vertices or zero area (collinear vertices; a bow-tie whose halves
/// cancel). Computed on the vertices taken relative to the first and scaled to at most 1, so a
/// polygon 1e-200 or 1e200 across gets its normal as one of size 1 does.
pub fn newell_normal(v: &[V3<f64>]) -> Option<V3<f64>> {
    if v.len() < 3 {
        return None;
    }
    let o = v[0];
    let size = v.iter().fold(0.0_f64, |m, p| {
        let d = (*p - o).max_abs();
        if d > m { d } else { m }
    });
    if !(size > 0.0 && size.is_finite()) {
        return None;
    }
    let w: Vec<V3<f64>> = v.iter().map(|p| (*p - o) * (1.0 / size)).collect();
    let mut n = V3::splat(0.0);
    for i in 0..w.len() {
        let (a, b) = (w[i], w[(i + 1) % w.len()]);
        n.x += (a.y - b.y) * (a.z + b.z);
        n.y += (a.z - b.z) * (a.x + b.x);
        n.z += (a.x - b.x) * (a.y + b.y);
    }
    let len = n.length();
    (len > 0.0 && len.is_finite()).then(|| n * (1.0 / len))
}
