//! `balls` (the sphereflake): a sphere of radius 1/2 at the origin; each sphere blooms nine
//! children of a third of its radius, touching it, six around its equator and three on its
//! top, each child's own top pointing away from its parent; `level` levels of children
//! give `(9^(level+1) - 1) / 8` spheres (10, 91, 820, 7381 for levels 1-4), mirrored, over a
//! beige square floor 24 wide half a unit below the centre, lit by three lights, seen from
//! (2.1, 1.3, 1.7) at 45 degrees on 512 x 512 pixels, as the database places them.
//!
//! One difference from the original's output: where a sphere's axis points straight down, the
//! twist of its children about that axis hangs on rounding (the original turns them about the
//! normalised cross product of two nearly opposite vectors), and this arithmetic lands
//! elsewhere: at level 4 one subtree of 90 spheres (of 7,381) sits turned about its parent's
//! axis against the original's, every sphere still touching its parent.

use std::fmt::Write;

use crate::math::{Affine, V3};

/// The deepest `balls` level accepted (8: 48 million spheres would not fit in memory).
pub const MAX_BALLS_LEVEL: u32 = 6;

/// The nine child directions of a sphere whose top is +z: three unit vectors, tilted so that
/// the first trio lies about the top and equator, turned by 0, 120 and 240 degrees about z.
fn child_directions() -> [V3<f64>; 9] {
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let trio = [V3::new(h, h, 0.0), V3::new(h, 0.0, -h), V3::new(0.0, h, -h)];
    // Tilt the trio about (1, -1, 0) so its mean points up (the angle whose sine is 2 / sqrt 6).
    let tilt = Affine::rotate(V3::new(1.0, -1.0, 0.0).normalize(), (2.0 / 6f64.sqrt()).asin().to_degrees());
    let mut out = [V3::splat(0.0); 9];
    for set in 0..3 {
        let turn = Affine::rotate(V3::new(0.0, 0.0, 1.0), 120.0 * set as f64);
        for (k, d) in trio.iter().enumerate() {
            out[set * 3 + k] = turn.vector(tilt.vector(*d));
        }
    }
    out
}

/// The map taking +z to the unit vector `up` (a rotation about their common normal).
fn frame_for(up: V3<f64>) -> Affine<f64> {
    let z = V3::new(0.0, 0.0, 1.0);
    if up.z >= 1.0 {
        Affine::identity()
    } else if up.z <= -1.0 {
        Affine::rotate(V3::new(0.0, 1.0, 0.0), 180.0)
    } else {
        Affine::rotate(z.cross(up).normalize(), up.z.clamp(-1.0, 1.0).acos().to_degrees())
    }
}

fn flake(out: &mut String, dirs: &[V3<f64>; 9], centre: V3<f64>, r: f64, up: V3<f64>, level: u32) {
    let _ = writeln!(out, "s {} {} {} {}", centre.x, centre.y, centre.z, r);
    if level == 0 {
        return;
    }
    let frame = frame_for(up);
    for d in dirs {
        let dir = frame.vector(*d).normalize();
        // Touching the parent: centres a parent's plus a child's radius apart.
        flake(out, dirs, centre + dir * (r * (1.0 + 1.0 / 3.0)), r / 3.0, dir, level - 1);
    }
}

/// The `balls` database at `level` (0..=[`MAX_BALLS_LEVEL`]) as NFF text.
///
/// # Errors
/// When the level is out of range.
pub fn balls(level: u32) -> Result<String, String> {
    if level > MAX_BALLS_LEVEL {
        return Err(format!("balls level {level} is above {MAX_BALLS_LEVEL}"));
    }
    let mut s = String::new();
    let spheres = (9u64.pow(level + 1) - 1) / 8;
    let _ = writeln!(s, "# SPD balls (sphereflake), level {level}: {spheres} spheres and a floor");
    s.push_str("b 0.078 0.361 0.753\n");
    s.push_str("v\nfrom 2.1 1.3 1.7\nat 0 0 0\nup 0 0 1\nangle 45\nhither 0.01\nresolution 512 512\n");
    s.push_str("l 4 3 2\nl 1 -4 4\nl -3 1 5\n");
    // The floor: beige, matte.
    s.push_str("f 1 0.75 0.33 0.8 0 0 0 1\n");
    s.push_str("p 4\n12 12 -0.5\n-12 12 -0.5\n-12 -12 -0.5\n12 -12 -0.5\n");
    // The spheres: mirrored, with a highlight whose half-power angle is 37 degrees.
    let shine = 0.5f64.ln() / 37f64.to_radians().cos().ln();
    let _ = writeln!(s, "f 1 0.9 0.7 0.5 0.5 {shine:.4} 0 1");
    flake(&mut s, &child_directions(), V3::splat(0.0), 0.5, V3::new(0.0, 0.0, 1.0), level);
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Prim;
    use crate::geom::csg::Csg;

    #[test]
    fn balls_have_the_databases_counts_and_touching_children() {
        for (level, spheres) in [(0, 1), (1, 10), (2, 91), (3, 820)] {
            let scene = crate::io::nff::parse(&balls(level).unwrap()).unwrap();
            assert_eq!(scene.objects.len(), spheres + 1, "level {level}: spheres and the floor");
        }
        let scene = crate::io::nff::parse(&balls(1).unwrap()).unwrap();
        let sphere = |i: usize| match scene.objects[i].solid {
            Csg::Prim(Prim::Sphere { c, r }) => (c, r),
            ref other => panic!("object {i} is {other:?}"),
        };
        let (c0, r0) = sphere(1);
        assert_eq!((c0, r0), (V3::splat(0.0), 0.5));
        let (mut above, mut equator) = (0, 0);
        for i in 2..11 {
            let (c, r) = sphere(i);
            assert!((r - r0 / 3.0).abs() < 1e-15);
            // Touching the parent (distance of centres = sum of radii) within rounding.
            assert!(((c - c0).length() - (r0 + r)).abs() < 1e-15, "child {i} at {c:?}");
            above += usize::from(c.z > 1e-9);
            equator += usize::from(c.z.abs() < 1e-15);
        }
        // Six children around the equator, three on the top (the database's layout).
        assert_eq!((equator, above), (6, 3));
        assert!(balls(MAX_BALLS_LEVEL + 1).is_err());
    }
}
