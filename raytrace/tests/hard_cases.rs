//! The numerically hard cases, each against the naive method it replaces, so the reason for
//! every robust formula stays visible and cannot silently regress.

use raytrace::geom::csg::Csg;
use raytrace::geom::{Prim, Ray, offset_origin, sphere_roots, surface_error};
use raytrace::math::{Real, V3};

/// The textbook roots: `b^2 - 4ac` with the quadratic formula, for comparison only.
fn naive_roots<R: Real>(ray: &Ray<R>, c: V3<R>, r: R) -> Option<(R, R)> {
    let f = ray.o - c;
    let b = R::of(2.0) * f.dot(ray.d);
    let cc = f.dot(f) - r * r;
    let disc = b * b - R::of(4.0) * cc;
    if disc < R::ZERO {
        return None;
    }
    let sq = disc.sqrt();
    Some(((-b - sq) * R::of(0.5), (-b + sq) * R::of(0.5)))
}

fn ray<R: Real>(o: [f64; 3], d: [f64; 3]) -> Ray<R> {
    let d = V3::<f64>::of(d).normalize();
    Ray { o: V3::of(o), d: V3::of(d.to_f64()) }
}

/// Hit / miss of rays fanned across a unit sphere 1e4 away: the f32 robust test agrees with f64
/// on every ray not within a hair (1e-3 of the radius) of the silhouette; the naive f32 test
/// misclassifies many.
#[test]
fn small_sphere_far_away_is_classified_exactly() {
    let (c, r) = ([0.0, 0.0, -1e4], 1.0);
    let (mut robust_bad, mut naive_bad, mut checked) = (0, 0, 0);
    for i in 0..=200 {
        for j in 0..=20 {
            // Directions whose closest approach ranges over 0..2 radii.
            let x = (i as f64 / 100.0) * r;
            let y = (j as f64 / 10.0 - 1.0) * 0.01;
            let d = [x / 1e4, y / 1e4, -1.0];
            let exact = {
                let rr = ray::<f64>([0.0; 3], d);
                let f = rr.o - V3::of(c);
                let g = f - rr.d * f.dot(rr.d);
                g.length() - r
            };
            if exact.abs() < 1e-3 * r {
                continue; // on the silhouette: either answer is right to f32 precision
            }
            checked += 1;
            let want = exact < 0.0;
            let rf = ray::<f32>([0.0; 3], d);
            robust_bad += usize::from(sphere_roots(&rf, V3::of(c), 1.0f32).is_some() != want);
            naive_bad += usize::from(naive_roots(&rf, V3::of(c), 1.0f32).is_some() != want);
        }
    }
    assert!(checked > 3000);
    eprintln!(
        "small sphere 1e4 away: misclassified rays, robust {robust_bad} / naive {naive_bad} of {checked}"
    );
    assert_eq!(robust_bad, 0, "robust f32 misclassified {robust_bad} of {checked}");
    assert!(naive_bad > checked / 20, "the naive test should fail here; it missed only {naive_bad}");
}

/// A huge sphere (r = 1e4) just under the eye: the robust hit points lie on the surface to f32
/// precision of the distance travelled; the naive ones are off by orders of magnitude more.
#[test]
fn huge_sphere_under_the_eye_hits_on_the_surface() {
    let (c, r) = ([0.0, -1e4 - 1.0, 0.0], 1e4);
    let (mut worst_robust, mut worst_naive) = (0.0f64, 0.0f64);
    for i in 1..100 {
        let d = [0.0, -1.0, -(i as f64) * 0.2];
        let rf = ray::<f32>([0.0; 3], d);
        let surf = |t: f32| {
            let p = V3::<f64>::of(rf.o.to_f64()) + V3::<f64>::of(rf.d.to_f64()) * f64::from(t);
            ((p - V3::of(c)).length() - r).abs() / f64::from(t)
        };
        let (t0, _) = sphere_roots(&rf, V3::of(c), 1e4f32).expect("hits");
        let (n0, _) = naive_roots(&rf, V3::of(c), 1e4f32).expect("hits");
        worst_robust = worst_robust.max(surf(t0));
        worst_naive = worst_naive.max(surf(n0));
    }
    eprintln!(
        "huge sphere under the eye: worst surface error per unit distance, robust {worst_robust:.2e} / naive {worst_naive:.2e}"
    );
    // Measured 5.2e-7 (the naive form: 2.6e-4).
    assert!(worst_robust < 2e-6, "robust: surface error {worst_robust} per unit distance");
    assert!(worst_naive > 100.0 * worst_robust, "naive should be far worse: {worst_naive}");
}

/// Shadow rays from a sphere far from the origin, towards a light on the lit side, must not hit
/// the sphere itself: the scaled offset gives no self-shadowing; a fixed 1e-4 offset does.
#[test]
fn no_self_shadowing_far_from_the_origin() {
    let c = V3::<f32>::of([1e4, 1e4, 1e4]);
    let r = 1.0f32;
    let light = c + V3::of([0.0, 10.0, 0.0]);
    let (mut robust, mut naive, mut lit) = (0, 0, 0);
    for i in 0..40 {
        for j in 0..40 {
            let d = V3::<f64>::of([i as f64 / 40.0 - 0.5, -1.0, j as f64 / 40.0 - 0.5]).normalize();
            let eye = c - V3::of((d * 5.0).to_f64());
            let rr = Ray { o: eye, d: V3::of(d.to_f64()) };
            let Some((t0, _)) = sphere_roots(&rr, c, r) else { continue };
            let p = rr.o + rr.d * t0;
            let n = (p - c).normalize();
            let l = (light - p).normalize();
            if n.dot(l) <= 0.1 {
                continue;
            }
            lit += 1;
            let blocked = |o: V3<f32>| {
                sphere_roots(&Ray { o, d: l }, c, r)
                    .is_some_and(|(a, b)| (a > 0.0 && a < 1e3) || (b > 0.0 && b < 1e3))
            };
            let err = surface_error(p, c.max_abs() + r);
            robust += usize::from(blocked(offset_origin(p, n, err)));
            naive += usize::from(blocked(p + n * 1e-4));
        }
    }
    assert!(lit > 100);
    eprintln!("sphere at 1e4: self-shadowed points, robust {robust} / naive {naive} of {lit}");
    assert_eq!(robust, 0, "self-shadowed with the scaled offset: {robust} of {lit}");
    assert!(naive > 0, "a fixed offset should self-shadow at 1e4 (got 0 of {lit})");
}

/// Shadow rays from a huge sphere (r = 1e4, the ground of the hard-case scene) seen close up
/// must not hit the sphere itself. Its surface is only known to an ulp of 1e4 (|o - c| is about
/// 1e4), so an offset of 16 ulps of the hit point's coordinates alone (about 1) leaves the
/// shadow ray's origin inside that error and it finds the sphere again; the offset of 16 ulps of
/// the object's scale (`surface_error`) does not, in either precision. Returns the self-shadowed
/// points (robust, naive) and the points tested.
fn huge_sphere_self_shadowing<R: Real>() -> (usize, usize, usize) {
    let (c, r) = (V3::<R>::of([0.0, -1e4, 0.0]), R::of(1e4));
    let eye = V3::<R>::of([0.0, 1.0, 0.0]);
    let light = V3::<R>::of([4.0, 8.0, 2.0]);
    let (mut robust, mut naive, mut lit) = (0, 0, 0);
    for i in 0..60 {
        for j in 0..40 {
            let d = V3::<f64>::of([i as f64 / 30.0 - 1.0, -0.05 - j as f64 / 80.0, -1.0]).normalize();
            let ray = Ray { o: eye, d: V3::<R>::of(d.to_f64()) };
            let Some((t0, _)) = sphere_roots(&ray, c, r) else { continue };
            let p = ray.o + ray.d * t0;
            let n = (p - c).normalize();
            let to_l = light - p;
            let dist = to_l.length();
            let l = to_l * (R::ONE / dist);
            if n.dot(l) <= R::of(0.1) {
                continue;
            }
            lit += 1;
            // As the tracer's shadow ray: hits beyond `tmin`, nearer than the light.
            let blocked = |err: R| {
                let o = offset_origin(p, n, err);
                sphere_roots(&Ray { o, d: l }, c, r)
                    .is_some_and(|(a, b)| (a > err && a < dist) || (b > err && b < dist))
            };
            robust += usize::from(blocked(surface_error(p, c.max_abs() + r)));
            naive += usize::from(blocked(surface_error(p, R::ZERO)));
        }
    }
    (robust, naive, lit)
}

#[test]
fn no_self_shadowing_on_a_huge_sphere() {
    let (r32, n32, lit32) = huge_sphere_self_shadowing::<f32>();
    let (r64, n64, lit64) = huge_sphere_self_shadowing::<f64>();
    eprintln!(
        "huge sphere: self-shadowed points, f32 robust {r32} / naive {n32} of {lit32}; f64 robust {r64} / naive {n64} of {lit64}"
    );
    assert!(lit32 > 1000 && lit64 > 1000, "{lit32} {lit64}");
    assert_eq!((r32, r64), (0, 0), "self-shadowed with the object-scale offset");
    assert!(n32 > 0 && n64 > 0, "the point-only offset should self-shadow (got {n32}, {n64})");
}

/// A ray starting inside a sphere finds the exit.
#[test]
fn ray_inside_a_sphere_hits_the_exit() {
    let s = Csg::Prim(Prim::Sphere { c: V3::<f32>::of([0.0, 0.0, -2.0]), r: 3.0 });
    let (t, n) = s.first_hit(&ray::<f32>([0.0; 3], [0.0, 0.0, -1.0]), 0.0).unwrap();
    // Exact here (measured): the exit distance and the normal need no rounding.
    assert_eq!(t, 5.0);
    assert_eq!(n.to_f64(), [0.0, 0.0, -1.0], "outward normal at the exit");
}

/// A tangent ray: the same classification and distance in f32 and f64.
#[test]
fn tangent_rays_classify_alike_in_both_precisions() {
    let cases = [
        ([1.0, 0.0, 0.0], [0.0, 0.0, -1.0]),
        ([0.0, 1.0, 0.0], [0.0, 0.0, -1.0]),
        ([-1.0, 0.0, 3.0], [0.0, 0.0, -1.0]),
    ];
    for (o, d) in cases {
        let a = sphere_roots(&ray::<f32>(o, d), V3::of([0.0, 0.0, -5.0]), 1.0f32);
        let b = sphere_roots(&ray::<f64>(o, d), V3::of([0.0, 0.0, -5.0]), 1.0f64);
        assert_eq!(a.is_some(), b.is_some(), "{o:?}");
        let (a, b) = (a.unwrap(), b.unwrap());
        assert_eq!(a.0, a.1, "tangent: both roots equal");
        // The same distance: f32's is f64's rounded to f32 (measured: they differ by 8.9e-16).
        assert_eq!(a.0, b.0 as f32, "{o:?}");
    }
}

/// A CSG difference whose cut shares faces with the solid: no zero-length slivers, the cut face
/// found with the flipped normal.
#[test]
fn csg_difference_with_coincident_faces() {
    let cube = |lo: [f64; 3], hi: [f64; 3]| {
        Box::new(Csg::Prim(Prim::Cuboid { lo: V3::<f64>::of(lo), hi: V3::of(hi) }))
    };
    let s = Csg::Difference(cube([0.0; 3], [1.0; 3]), cube([0.0, 0.0, 0.5], [1.0, 1.0, 1.0]));
    let r = ray::<f64>([0.5, 0.5, 2.0], [0.0, 0.0, -1.0]);
    let mut spans = Vec::new();
    s.spans(&r, &mut spans);
    assert_eq!(spans.len(), 1, "{spans:?}");
    assert_eq!((spans[0].t0, spans[0].t1), (1.5, 2.0));
    assert_eq!(spans[0].n0, V3::of([0.0, 0.0, 1.0]), "the cut face faces the ray");
    // Grazing along the shared side face (x = 0): no sliver either.
    let g = ray::<f64>([0.0, 0.5, 2.0], [0.0, 0.0, -1.0]);
    let mut spans = Vec::new();
    s.spans(&g, &mut spans);
    assert!(spans.iter().all(|sp| sp.t1 > sp.t0), "{spans:?}");
}

/// The textbook CSG difference: boundaries taken one at a time in order of distance, so that
/// coincident ones open and close a zero-length span (for comparison only). The first boundary
/// beyond 0.
fn naive_difference_hit(a: &Csg<f64>, b: &Csg<f64>, ray: &Ray<f64>) -> Option<f64> {
    let (mut sa, mut sb) = (Vec::new(), Vec::new());
    a.spans(ray, &mut sa);
    b.spans(ray, &mut sb);
    let mut ev: Vec<(f64, bool, bool)> = Vec::new();
    for (list, from_b) in [(&sa, false), (&sb, true)] {
        for s in list {
            ev.push((s.t0, from_b, true));
            ev.push((s.t1, from_b, false));
        }
    }
    ev.sort_by(|x, y| x.0.total_cmp(&y.0));
    let (mut ia, mut ib) = (false, false);
    for (t, from_b, entering) in ev {
        let before = ia && !ib;
        if from_b {
            ib = entering
        } else {
            ia = entering
        }
        if before != (ia && !ib) && t > 0.0 && t.is_finite() {
            return Some(t);
        }
    }
    None
}

/// Rays straight down on a cube with its upper half cut away by a box sharing five of its faces:
/// every ray must find the cut face at height 0.5. Applying coincident boundaries together
/// (`csg::combine`) does; taking them one at a time finds the removed top face instead (a
/// zero-length sliver there).
#[test]
fn csg_coincident_faces_misclassify_no_ray() {
    let cube = |lo: [f64; 3], hi: [f64; 3]| Csg::Prim(Prim::Cuboid { lo: V3::<f64>::of(lo), hi: V3::of(hi) });
    let (a, b) = (cube([0.0; 3], [1.0; 3]), cube([0.0, 0.0, 0.5], [1.0, 1.0, 1.0]));
    let s = Csg::Difference(Box::new(a.clone()), Box::new(b.clone()));
    let (mut robust, mut naive, mut rays) = (0, 0, 0);
    for i in 0..=40 {
        for j in 0..=40 {
            // The edges of the cut (x or y at 0 or 1) included: they graze the shared faces.
            let r = ray::<f64>([i as f64 / 40.0, j as f64 / 40.0, 3.0], [0.0, 0.0, -1.0]);
            rays += 1;
            let want = Some(2.5);
            robust += usize::from(s.first_hit(&r, 0.0).map(|h| h.0) != want);
            naive += usize::from(naive_difference_hit(&a, &b, &r) != want);
        }
    }
    eprintln!("coincident faces: misclassified rays, robust {robust} / naive {naive} of {rays}");
    assert_eq!(robust, 0, "{robust} of {rays} rays missed the cut face");
    assert!(naive > rays / 2, "one boundary at a time should find the removed face ({naive} of {rays})");
}

/// Grazing rays: rays passing 0.1% to 1% of the radius inside or outside the silhouette of a
/// unit sphere 1000 away (tilted a little, so that no coordinate is exact) are classified (hit or
/// miss) as in f64 by the f32 geometric discriminant; the textbook `b^2 - 4ac` in f32 loses the
/// difference to cancellation.
#[test]
fn grazing_rays_are_classified_exactly() {
    let c = [0.3, -0.2, -1000.0];
    let (mut robust, mut naive, mut rays) = (0, 0, 0);
    for k in 0..2000 {
        // Offsets from the silhouette, spread over +-[1e-3, 1e-2] of the radius, around it.
        let u = k as f64 / 2000.0;
        let off = (1e-3 + 9e-3 * (u * 7.0).fract()) * if k % 2 == 0 { 1.0 } else { -1.0 };
        let angle = u * std::f64::consts::TAU;
        let d_perp = 1.0 + off;
        let o = [0.3 + d_perp * angle.cos(), -0.2 + d_perp * angle.sin(), 0.0];
        let (r64, r32) = (ray::<f64>(o, [0.0, 0.0, -1.0]), ray::<f32>(o, [0.0, 0.0, -1.0]));
        let want = sphere_roots(&r64, V3::of(c), 1.0).is_some();
        assert_eq!(want, off < 0.0, "the f64 classification is the geometric one");
        rays += 1;
        robust += usize::from(sphere_roots(&r32, V3::of(c), 1.0f32).is_some() != want);
        naive += usize::from(naive_roots(&r32, V3::of(c), 1.0f32).is_some() != want);
    }
    eprintln!("grazing rays: misclassified, robust {robust} / naive {naive} of {rays}");
    assert_eq!(robust, 0);
    assert!(naive > rays / 20, "the textbook discriminant should misclassify grazing rays ({naive})");
}

/// Total internal reflection inside glass gives a finite colour (no NaN from the square root),
/// and beyond the critical angle the glass shades as a mirror whose reflection is the glass's
/// transmission (the transmitted share is reflected), bit for bit; below it, it does not.
#[test]
fn total_internal_reflection_has_no_nan() {
    use raytrace::scene::{Camera, Light, Material, Object, Scene};
    use raytrace::trace::{Hit, Limits, RayCount, Tracer};
    let glass = Material {
        name: "glass".into(),
        colour: V3::splat(1.0),
        diffuse: 0.1,
        specular: 0.5,
        shininess: 50.0,
        reflection: 0.0,
        transmission: 0.9,
        ior: 1.5,
    };
    let scene = Scene {
        camera: Camera {
            eye: V3::new(0.0, 0.0, 5.0),
            look_at: V3::splat(0.0),
            up: V3::new(0.0, 1.0, 0.0),
            fov_deg: 40.0,
            width: 8,
            height: 8,
        },
        lights: vec![Light { pos: V3::new(3.0, 3.0, 3.0), colour: V3::splat(1.0) }],
        ambient: V3::splat(0.1),
        background: V3::splat(0.2),
        materials: vec![glass],
        objects: vec![Object::new(Csg::Prim(Prim::Sphere { c: V3::of([0.0; 3]), r: 1.0 }), 0)],
    };
    let tr = Tracer::<f32>::new(&scene, Limits { max_depth: 8, threshold: 0.0 });
    let mut mirror_scene = scene.clone();
    (mirror_scene.materials[0].reflection, mirror_scene.materials[0].transmission) = (0.9, 0.0);
    let mirror = Tracer::<f32>::new(&mirror_scene, Limits { max_depth: 8, threshold: 0.0 });
    let (mut as_mirror, mut beyond) = (0, 0);
    // From inside, straight down -z at heights 0..1: beyond y = 1 / 1.5 the ray meets the
    // surface past the critical angle (41.8 deg), where Snell's `k = 1 - eta^2 (1 - cos^2)` is
    // negative and the textbook `sqrt(k)` is NaN.
    let (mut robust, mut naive, mut rays) = (0, 0, 0);
    for i in 0..100 {
        let r = Ray { o: V3::of([0.0, i as f64 / 100.0, 0.0]), d: V3::of([0.0, 0.0, -1.0]) };
        let (t, n) = scene_hit(&tr, &r);
        let mut count = RayCount::default();
        let c = tr.shade(&r, &Hit { t, object: 0, normal: n }, 0, 1.0, &mut count);
        let m = mirror.shade(&r, &Hit { t, object: 0, normal: n }, 0, 1.0, &mut RayCount::default());
        let same = c.x.to_bits() == m.x.to_bits()
            && c.y.to_bits() == m.y.to_bits()
            && c.z.to_bits() == m.z.to_bits();
        // Inside a sphere every bounce meets the surface at the same angle, so a ray past the
        // critical angle (sin > 1 / 1.5; a margin for rounding) stays totally reflected.
        let sin = i as f64 / 100.0;
        if sin > 0.7 {
            beyond += 1;
            as_mirror += usize::from(same);
        } else if sin < 0.6 {
            assert!(!same, "below the critical angle at {sin} the glass refracts");
        }
        rays += 1;
        robust += usize::from(!(c.x.is_finite() && c.y.is_finite() && c.z.is_finite()));
        assert!(count.secondary > 0);
        let cosi = n.dot(r.d).abs();
        let k = 1.0 - 1.5f32 * 1.5 * (1.0 - cosi * cosi);
        naive += usize::from(k.sqrt().is_nan());
    }
    eprintln!("total internal reflection: NaN pixels, robust {robust} / naive {naive} of {rays}");
    assert_eq!(robust, 0);
    assert!(naive > 20, "{naive}");
    assert_eq!(as_mirror, beyond, "totally reflected rays shade as the mirror");
    fn scene_hit(tr: &Tracer<f32>, r: &Ray<f32>) -> (f32, V3<f32>) {
        let h = tr.scene.objects.nearest(r, 0.0).expect("inside the sphere");
        (h.t, h.normal)
    }
}

/// A placed cone seen from 4,500 units away: its quadratic, solved in the cone's own frame where
/// the ray's origin is 9,000 radii out, reports boundaries hundreds of units from the solid
/// (measured: 16 of 4,096 pixels of this view in f32). Hits are clipped to the object's padded
/// box (`Aggregate::clip_box`), so the scalar tracer reports none of them, and the SIMD phase's
/// kernel, which clips the same way, agrees pixel for pixel.
#[test]
fn far_spurious_hits_of_a_placed_cone_are_clipped() {
    let src = "camera { eye -4570.541 0.30871764 -228.9233 look_at -4571.53973936 0.30887352105 -228.973496826 \
               up 0 1 0 fov 0.12 resolution 64 64 }\n\
               light { position 0 10 0 colour 1 1 1 }\nmaterial m { colour 1 1 1 diffuse 1 }\n\
               object m { cone { base -2.9 0 1.6  apex -2.9 1.4 1.6  radius 0.5 } }\n";
    let scene = raytrace::io::scene_lang::parse(src).unwrap();
    let c = raytrace::scene::Compiled::<f32>::new(&scene);
    let solid = &c.objects.solids()[0];
    let (mut raw, mut clipped) = (0, 0);
    for y in 0..64 {
        for x in 0..64 {
            let ray = Ray { o: c.eye, d: c.primary_dir(x, y) };
            raw += usize::from(solid.first_hit(&ray, 0.0).is_some());
            clipped += usize::from(c.objects.nearest(&ray, 0.0).is_some());
        }
    }
    assert!(raw > 0, "the view no longer shows the cone's spurious roots");
    assert_eq!(clipped, 0);
    let ids = raytrace::simd_phase::primary(&c, Some(1), 8).unwrap();
    assert!(ids.ids.to_vec().iter().all(|&i| i == -1), "the kernel reports a spurious hit");
}

/// A ray straight at a placed cone's tip: the side has no normal there (its gradient vanishes),
/// and the hit gets the axis, out of the tip, in both precisions, scalar and in packets. (The
/// side's formula gave NaN there, and the NaN secondary rays made of it once sent the
/// hierarchy's traversal round its empty slots for ever.)
#[test]
fn a_cone_tip_has_a_normal() {
    use raytrace::aggregate::{Accel, Aggregate};
    use raytrace::math::Affine;
    fn check<R: raytrace::aggregate::PacketReal>() {
        // Cones from (4, 4, 0) along +x to the tip (6, 4, 0), and along +y to (0, 6, 0).
        let solids = [
            Csg::Prim(Prim::Cone).moved(&Affine::axis_frame(
                V3::new(4.0, 4.0, 0.0),
                V3::new(2.0, 0.0, 0.0),
                2.0,
            )),
            Csg::Prim(Prim::Cone).moved(&Affine::axis_frame(
                V3::new(0.0, 4.0, 0.0),
                V3::new(0.0, 2.0, 0.0),
                2.0,
            )),
        ];
        for (object, o, d, axis) in [
            (0, [6.0, 3.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]),
            (0, [9.0, 4.0, 0.0], [-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
            (1, [0.0, 9.0, 0.0], [0.0, -1.0, 0.0], [0.0, 1.0, 0.0]),
        ] {
            let r = ray::<R>(o, d);
            for accel in [Accel::Exhaustive, Accel::Bvh] {
                let objects = Aggregate::<R>::new(&solids, accel);
                let packet = [(r, R::ZERO, R::INFINITY); 3];
                let mut hits = Vec::new();
                objects.nearest_packet(&packet, &mut hits);
                for h in [objects.nearest(&r, R::ZERO), hits[1]] {
                    let h = h.expect("the tip is hit");
                    assert_eq!(h.object, object);
                    assert_eq!([h.normal.x, h.normal.y, h.normal.z].map(Real::f64), axis, "{accel:?}, {r:?}");
                }
            }
        }
    }
    check::<f32>();
    check::<f64>();
}

/// A ray with a NaN or an infinite coordinate meets nothing, by exhaustive search and through
/// the hierarchy alike, one at a time or in packets beside ordinary rays, and every search
/// returns (a hierarchy's box tests cannot place such a ray: every comparison fails).
#[test]
fn rays_that_are_not_finite_meet_nothing() {
    use raytrace::aggregate::{Accel, Aggregate};
    let solids: Vec<Csg<f64>> = (0..40)
        .map(|i| Csg::Prim(Prim::Sphere { c: V3::new(f64::from(i % 8), f64::from(i / 8), -5.0), r: 0.4 }))
        .chain([Csg::Prim(Prim::Plane { n: V3::new(0.0, 1.0, 0.0), k: -1.0 })])
        .collect();
    let good = ray::<f32>([3.0, 2.0, 0.0], [0.0, 0.0, -1.0]);
    let nan = f64::NAN;
    let bad = [
        ray::<f32>([3.0, 2.0, 0.0], [nan, nan, nan]),
        ray::<f32>([nan, 2.0, 0.0], [0.0, 0.0, -1.0]),
        Ray { o: V3::new(f32::INFINITY, 2.0, 0.0), d: V3::new(-1.0, 0.0, 0.0) },
        Ray { o: V3::new(3.0, 2.0, 0.0), d: V3::new(0.0, f32::NEG_INFINITY, 0.0) },
    ];
    for accel in [Accel::Exhaustive, Accel::Bvh] {
        let objects = Aggregate::<f32>::new(&solids, accel);
        assert!(objects.nearest(&good, 0.0).is_some() && objects.occluded(&good, 0.0, f32::INFINITY));
        for r in bad {
            assert!(objects.nearest(&r, 0.0).is_none(), "{accel:?}: {r:?}");
            assert!(!objects.occluded(&r, 0.0, f32::INFINITY), "{accel:?}: {r:?}");
            let packet = [(good, 0.0, f32::INFINITY), (r, 0.0, f32::INFINITY), (good, 0.0, f32::INFINITY)];
            let mut hits = Vec::new();
            objects.nearest_packet(&packet, &mut hits);
            assert!(hits[0].is_some() && hits[1].is_none() && hits[2].is_some(), "{accel:?}: {r:?}");
            for hint in [None, Some(0), Some(40)] {
                assert_eq!(objects.occluded_packet(&packet, hint).0, 0b101, "{accel:?}: {r:?}, {hint:?}");
            }
        }
    }
}
