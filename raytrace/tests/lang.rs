//! The scene language: good and bad inputs as data, with the diagnostics they must give.

use raytrace::io::scene_lang::parse;
use raytrace::scene::Scene;

/// The built-in scene file parses to what it says, object by object (material and the kind of
/// solid), and `Scene::default_scene` is that file.
#[test]
fn the_default_scene_file_parses() {
    use raytrace::geom::Prim;
    use raytrace::geom::csg::Csg;
    fn kind(c: &Csg<f64>) -> String {
        match c {
            Csg::Prim(Prim::Plane { .. }) => "plane".into(),
            Csg::Prim(Prim::Sphere { .. }) => "sphere".into(),
            Csg::Prim(Prim::Cuboid { .. }) => "box".into(),
            Csg::Prim(Prim::Cylinder) => "cylinder".into(),
            Csg::Prim(Prim::Cone) => "cone".into(),
            Csg::Union(a, b) => format!("union({}, {})", kind(a), kind(b)),
            Csg::Intersection(a, b) => format!("intersection({}, {})", kind(a), kind(b)),
            Csg::Difference(a, b) => format!("difference({}, {})", kind(a), kind(b)),
            Csg::Polygon { .. } => "polygon".into(),
            Csg::Transform { solid, .. } => format!("placed {}", kind(solid)),
        }
    }
    let s = parse(raytrace::io::DEFAULT_SCENE).unwrap();
    let c = &s.camera;
    assert_eq!((c.width, c.height, c.fov_deg), (640, 480, 45.0));
    assert_eq!((c.eye.to_f64(), c.look_at.to_f64()), ([0.0, 2.2, 7.0], [0.0, 0.7, 0.0]));
    assert_eq!(s.lights.len(), 2);
    let objects: Vec<(&str, String)> =
        s.objects.iter().map(|o| (s.materials[o.material].name.as_str(), kind(&o.solid))).collect();
    let want = [
        ("floor", "plane"),
        ("mirror", "sphere"),
        ("glass", "sphere"),
        ("red", "intersection(difference(box, sphere), sphere)"),
        ("blue", "union(sphere, sphere)"),
        ("gold", "placed cylinder"),
        ("gold", "placed cone"),
    ];
    assert_eq!(objects, want.map(|(m, k)| (m, k.to_string())));
    assert_eq!(s.materials[2].transmission, 0.85);
    assert_eq!(Scene::default_scene(), s);
}

/// Placed and turned solids hit where the geometry says.
#[test]
fn cylinders_cones_and_rotations_hit_where_expected() {
    use raytrace::geom::Ray;
    use raytrace::math::V3;
    let hit = |solid: &str, o: [f64; 3], d: [f64; 3]| {
        let s = parse(&format!("{HEAD}object m {{ {solid} }}")).unwrap();
        let ray = Ray { o: V3::of(o), d: V3::<f64>::of(d).normalize() };
        s.objects[0].solid.first_hit(&ray, 0.0)
    };
    // f64 distances and normals: measured at most 2.2e-16 off.
    let close = |a: f64, b: f64| (a - b).abs() < 1e-15;
    let (t, n) =
        hit("cylinder { base 0 0 0 top 0 2 0 radius 0.5 }", [-3.0, 1.0, 0.0], [1.0, 0.0, 0.0]).unwrap();
    assert!(close(t, 2.5) && close(n.x, -1.0), "{t} {n:?}");
    let (t, n) =
        hit("cylinder { base 0 0 0 top 0 2 0 radius 0.5 }", [0.1, 5.0, 0.0], [0.0, -1.0, 0.0]).unwrap();
    assert!(close(t, 3.0) && close(n.y, 1.0), "top cap: {t} {n:?}");
    let (t, _) = hit("cone { base 0 0 0 apex 0 2 0 radius 1 }", [-3.0, 1.0, 0.0], [1.0, 0.0, 0.0]).unwrap();
    assert!(close(t, 2.5), "half way up, the radius is 0.5: {t}");
    // A unit cube turned 45 degrees about y is a diamond |x| + |z| <= 0.7071 across.
    let (t, n) =
        hit("box { min -0.5 -0.5 -0.5 max 0.5 0.5 0.5 rotate 0 1 0 45 }", [0.6, 0.0, 2.0], [0.0, 0.0, -1.0])
            .unwrap();
    assert!(close(t, 2.0 - (0.5f64.sqrt() - 0.6)), "{t}");
    assert!(close(n.x, 0.5f64.sqrt()) && close(n.z, 0.5f64.sqrt()), "{n:?}");
    assert!(
        hit("box { min -0.5 -0.5 -0.5 max 0.5 0.5 0.5 rotate 0 1 0 45 }", [0.75, 0.0, 2.0], [0.0, 0.0, -1.0])
            .is_none()
    );
    // Transforms apply in the order written.
    let (t, _) =
        hit("sphere { centre 0 0 0 radius 1 translate 1 0 0 scale 2 }", [-5.0, 0.0, 0.0], [1.0, 0.0, 0.0])
            .unwrap();
    assert!(close(t, 5.0), "centre at 2, radius 2: {t}");
}

const HEAD: &str =
    "camera { eye 0 0 5 look_at 0 0 0 up 0 1 0 fov 40 resolution 64 48 }\nmaterial m { colour 1 0 0 }\n";

/// (scene body after HEAD, expected diagnostics as "line:col: text fragment"). Lines count from
/// the first line of HEAD, which has two lines.
const BAD: &[(&str, &[&str])] = &[
    ("object m { sphere { centre 0 0 0 radius -1 } }", &["3:41: expected a radius > 0, found '-1'"]),
    (
        "object m { sphere { centre 0 0 NaN radius 1 } }",
        &["3:32: expected a finite number for the centre, found 'NaN'"],
    ),
    (
        "object m { sphere { centre 0 0 inf radius 1 } }",
        &["3:32: expected a finite number for the centre, found 'inf'"],
    ),
    (
        "object m { spher { centre 0 0 0 radius 1 } }",
        &[
            "3:12: expected a solid (sphere, plane, box, cylinder, cone, polygon, union, intersection, difference), found 'spher'",
        ],
    ),
    ("objekt m { sphere { centre 0 0 0 radius 1 } }", &["3:1: unknown keyword 'objekt'"]),
    (
        "object m { sphere { centre 0 0 0 radius 1 }",
        &["3:44: expected '}' after the object's solid, found end of file"],
    ),
    ("object m { sphere { centre 0 0 0", &["3:33: expected '}' to close sphere, found end of file"]),
    ("object q { sphere { centre 0 0 0 radius 1 } }", &["3:8: unknown material 'q'"]),
    ("object m { sphere { centre 0 0 0 radius 1 colour 1 } }", &["3:43: unknown keyword 'colour' in sphere"]),
    (
        "object m { union { sphere { centre 0 0 0 radius 1 } } }",
        &["3:12: union needs at least two solids, found 1"],
    ),
    ("object m { box { min 1 1 1 max 0 2 2 } }", &["3:12: box: min must not exceed max"]),
    ("material m2 { diffuse 1.5 }", &["3:23: expected diffuse in [0, 1], found '1.5'"]),
    // One error each, not the missing value or unknown material it would leave behind.
    ("light { position 1 2 nan }", &["3:22: expected a finite number for position, found 'nan'"]),
    (
        "material m2 { diffuse 1.5 }\nobject m2 { sphere { centre 0 0 0 radius 1 } }",
        &["3:23: expected diffuse in [0, 1], found '1.5'"],
    ),
    (
        "object m { sphere { centre 0 0 0 radius 1 scale 1e-200 scale 1e-200 } }",
        &["3:56: 'scale' makes the transforms degenerate"],
    ),
    (
        "object m { cylinder { base 0 0 0 top 0 1e-320 0 radius 1e-320 } }",
        &["3:12: cylinder: its size and transforms make a degenerate solid"],
    ),
    (
        "object m { union { cylinder { base 0 0 0 top 0 1 0 radius 1 scale 1e-200 } sphere { centre 0 0 0 radius 1 } scale 1e-200 } }",
        &["3:1: the object's transforms compose to a degenerate map"],
    ),
    (
        "object m { sphere { centre 0 0 0 radius 1x } }",
        &["3:41: expected a number for the radius, found '1x'"],
    ),
    // A missing number is one error: the '}' or keyword it meets still ends the block or
    // starts the next statement (no errors for every token after it).
    (
        "light { position 1 2 }\nobject m { box { min 0 0 0 max 1 1 } sphere { centre 0 0 0 radius 1 } }",
        &[
            "3:22: expected a number for position, found '}'",
            "4:36: expected a number for the highest corner, found '}'",
        ],
    ),
    (
        "ambient 1 1\nmaterial x { colour 1 1 1 }\nobject x { sphere { centre 0 0 radius 1 } }",
        &[
            "4:1: expected a number for ambient, found 'material'",
            "5:32: expected a number for the centre, found 'radius'",
        ],
    ),
    // An include would drop the file it names: refused, where a plain comment is not.
    (
        "#include \"colors.inc\"\n# include is a word here\n#including this note",
        &["3:1: '#include' is not supported"],
    ),
    // Several errors are all reported, in order.
    (
        "object m { sphere { centre 0 0 0 radius -2 } }\nobject m { plane { normal 0 0 0 } }\nobjekt",
        &["3:41: expected a radius > 0", "4:27: expected a non-zero normal", "5:1: unknown keyword 'objekt'"],
    ),
];

#[test]
fn bad_scenes_give_one_diagnostic_per_error_with_line_and_column() {
    for (body, want) in BAD {
        let src = format!("{HEAD}{body}");
        let errs = parse(&src).expect_err(body);
        let got: Vec<String> = errs.iter().map(|d| format!("{}:{}: {}", d.line, d.col, d.message)).collect();
        assert_eq!(got.len(), want.len(), "{body}\ngot: {got:#?}");
        for (g, w) in got.iter().zip(want.iter()) {
            assert!(
                g.starts_with(w.split(": ").next().unwrap()) && g.contains(&w[w.find(": ").unwrap() + 2..]),
                "{body}\ngot:  {g}\nwant: {w}"
            );
        }
    }
}

#[test]
fn missing_camera_and_bad_resolution_are_refused() {
    let errs = parse("material m { }\nobject m { sphere { centre 0 0 0 radius 1 } }").unwrap_err();
    assert!(errs.iter().any(|d| d.message.contains("no camera")));
    let errs = parse("camera { resolution 0 480 }").unwrap_err();
    assert_eq!(errs[0].message, "expected a whole number of pixels in 1..=32768, found '0'");
    let errs = parse("camera { resolution 100000 480 }").unwrap_err();
    assert!(errs[0].message.contains("1..=32768"));
}

#[test]
fn transforms_scale_then_translate() {
    let src = format!("{HEAD}object m {{ sphere {{ centre 1 0 0 radius 1 scale 2 translate 0 3 0 }} }}");
    let s = parse(&src).unwrap();
    let want = raytrace::geom::csg::Csg::Prim(raytrace::geom::Prim::Sphere {
        c: raytrace::math::V3::of([2.0, 3.0, 0.0]),
        r: 2.0,
    });
    assert_eq!(s.objects[0].solid, want);
}

proptest::proptest! {
    /// Whatever the input, the parser returns (a scene or diagnostics) and never panics; every
    /// diagnostic points inside the text.
    #[test]
    fn the_parser_never_panics(words in proptest::collection::vec(proptest::sample::select(vec![
        "camera", "{", "}", "eye", "1", "-2.5", "nan", "inf", "1e400", "x", "material", "m", "object",
        "sphere", "centre", "radius", "union", "difference", "box", "min", "max", "plane", "normal",
        "light", "position", "\n", "#", "resolution", "0", "99999", "fov", "scale", "translate", "é",
    ]), 0..60)) {
        let src = words.join(" ");
        if let Err(errs) = parse(&src) {
            let lines = src.matches('\n').count() + 1;
            for d in errs {
                proptest::prop_assert!(d.line >= 1 && d.line <= lines && d.col >= 1, "{d:?} in {src:?}");
            }
        }
    }
}

#[test]
fn written_scenes_parse_back_to_the_same_scene() {
    let s = Scene::default_scene();
    let text = raytrace::io::scene_lang::write(&s);
    assert_eq!(parse(&text).unwrap(), s, "{text}");
    let (r, _) = raytrace::scene::random::spheres(25, 0.4, 64, 9).unwrap();
    assert_eq!(parse(&raytrace::io::scene_lang::write(&r)).unwrap(), r);
}

/// Random-sphere scenes reach their target occupancy within the documented half point, and the figure the generator reports is the share of pixels a render
/// of the scene finds an object on.
#[test]
fn random_spheres_reach_their_occupancy() {
    use raytrace::render::{Options, Technique, render};
    for (count, target, seed) in [(10, 0.2, 1), (30, 0.5, 2), (50, 0.8, 3), (1, 0.3, 4)] {
        let (scene, got) = raytrace::scene::random::spheres(count, target, 96, seed).unwrap();
        assert_eq!(scene.objects.len(), count);
        // The documented half point (`random::OCCUPANCY_TOLERANCE`, written out so that a looser
        // constant fails here).
        assert!((got - target).abs() <= 0.005, "{count} spheres: {got} for {target}");
        let (frame, _) =
            render(&scene, &Options { technique: Technique::Reference, ..Options::default() }).unwrap();
        let hits = frame.ids.iter().filter(|id| id.index().is_some()).count();
        assert_eq!(hits as f64 / frame.ids.len() as f64, got, "{count} spheres");
    }
    // Each impossible request is refused by name, before any scene is made.
    let bad = [
        (0, 0.5, 64, "--count 0"),
        (5, 0.0, 64, "--occupancy 0"),
        (5, 1.0, 64, "--occupancy 1"),
        (5, f64::NAN, 64, "--occupancy NaN"),
        (5, 0.5, 2, "--size 2"),
    ];
    for (count, target, size, names) in bad {
        let err = raytrace::scene::random::spheres(count, target, size, 1).unwrap_err();
        assert!(err.starts_with(names), "{count} {target} {size}: {err}");
    }
}

/// A plane normal so large that its length overflows is scaled before it is normalised: it is
/// the unit normal of its direction, not zero (a plane never hit).
#[test]
fn huge_plane_normals_keep_their_direction() {
    let src = format!(
        "{}\nobject floor {{ plane {{ normal 1e300 1e300 0  offset 0 }} }}\n",
        raytrace::io::DEFAULT_SCENE
    );
    let scene = raytrace::io::scene_lang::parse(&src).unwrap();
    match scene.objects.last().map(|o| &o.solid) {
        Some(raytrace::geom::csg::Csg::Prim(raytrace::geom::Prim::Plane { n, .. })) => {
            let h = std::f64::consts::FRAC_1_SQRT_2;
            assert!((n.x - h).abs() < 1e-15 && (n.y - h).abs() < 1e-15 && n.z == 0.0, "{n:?}");
        }
        other => panic!("{other:?}"),
    }
}

/// CSG nested too deep is refused with its position (not a stack overflow), and thousands of
/// solids side by side in one block become a shallow tree: 8,000 spheres in one union render,
/// covering exactly the pixels the same spheres do as separate objects.
#[test]
fn deep_nesting_is_refused_and_wide_unions_render() {
    use raytrace::render::{Options, Technique, render};
    let head = "camera { eye 0 0 30 look_at 0 0 0 up 0 1 0 fov 40 resolution 40 30 }\n\
                light { position 5 5 30 colour 1 1 1 }\nmaterial m { colour 1 1 1 diffuse 1 }\n";
    let mut deep = String::from("sphere { centre 0 0 0 radius 1 }");
    for _ in 0..300 {
        deep = format!("union {{ {deep} sphere {{ centre 1 0 0 radius 1 }} }}");
    }
    let errs = raytrace::io::scene_lang::parse(&format!("{head}object m {{ {deep} }}\n")).unwrap_err();
    assert_eq!(errs.len(), 1, "{errs:?}");
    assert!(errs[0].message.contains("nested deeper than 200 levels") && errs[0].line == 4, "{:?}", errs[0]);
    let spheres: Vec<String> = (0..8000)
        .map(|i| {
            format!(
                "sphere {{ centre {} {} 0 radius 0.09 }}",
                (i % 100) as f64 * 0.2 - 10.0,
                (i / 100) as f64 * 0.2 - 8.0
            )
        })
        .collect();
    let one =
        raytrace::io::scene_lang::parse(&format!("{head}object m {{ union {{ {} }} }}\n", spheres.join(" ")))
            .unwrap();
    let many = raytrace::io::scene_lang::parse(&format!(
        "{head}{}",
        spheres.iter().map(|s| format!("object m {{ {s} }}\n")).collect::<String>()
    ))
    .unwrap();
    assert_eq!((one.objects.len(), many.objects.len()), (1, 8000));
    for technique in [Technique::Homogeneous, Technique::Heterogeneous] {
        let (a, _) = render(&one, &Options { technique, ..Options::default() }).unwrap();
        let (b, _) = render(&many, &Options { technique, ..Options::default() }).unwrap();
        let hit = |f: &raytrace::render::Frame| f.ids.iter().map(|i| i.index().is_some()).collect::<Vec<_>>();
        assert_eq!(hit(&a), hit(&b), "{technique}");
        assert!(hit(&a).iter().any(|&h| h));
    }
}

/// Parameters f32 cannot square: each such object or light is named by `beyond_f32` (the
/// renderer's warning), and the f32 render does lose it where the f64 one keeps it; scenes
/// within reach get no warning and the same hits in both.
#[test]
fn objects_and_lights_beyond_f32_are_named() {
    use raytrace::render::{Options, Precision, Technique, render};
    let light = "light { position 0 4 5 colour 1 1 1 }\n";
    // (body after HEAD, warnings' starts, f32 and f64 render alike)
    let cases: &[(&str, &[&str], bool)] = &[
        ("object m { sphere { centre 0 0 0 radius 1 } }", &[], true),
        ("object m { sphere { centre 0 0 0 radius 1e18 } }", &[], true),
        ("object m { sphere { centre 0 0 0 radius 1e20 } }", &["object id 0 reaches 1.73e20"], false),
        (
            "object m { sphere { centre 0 0 0 radius 1 } }\nobject m { sphere { centre 0 0 -1e30 radius 5e29 } }",
            &["object id 1 reaches"],
            false,
        ),
        ("object m { plane { normal 0 1 0 offset -1e39 } }", &["object id 0 reaches 1.00e39"], false),
        ("object m { plane { normal 0 1 0 offset -1e20 } }", &["object id 0 reaches 1.00e20"], false),
        // Hits on a plane 1e16 below reach at most 1.4e18 here (the lowest row looks 0.42 degrees
        // down); at 1e18 the rows near the horizon already lose their shadow rays.
        ("object m { plane { normal 0 1 0 offset -1e16 } }", &[], true),
        (
            "object m { sphere { centre 0 0 0 radius 1 } }\nlight { position 0 1e25 0 colour 1 1 1 }",
            &["light 1 (counting from 0) is 1.00e25"],
            false,
        ),
    ];
    for &(body, want, alike) in cases {
        let scene = parse(&format!("{HEAD}{light}{body}")).expect(body);
        let got = scene.beyond_f32();
        assert_eq!(got.len(), want.len(), "{body}: {got:?}");
        for (g, w) in got.iter().zip(want) {
            assert!(g.starts_with(w), "{body}\ngot:  {g}\nwant: {w}");
        }
        let run = |precision| {
            let opts = Options { technique: Technique::Homogeneous, precision, ..Options::default() };
            let (frame, stats) = render(&scene, &opts).unwrap();
            (frame.ids.iter().filter(|id| id.is_object()).count(), stats.rays.shadow)
        };
        assert_eq!(run(Precision::F32) == run(Precision::F64), alike, "{body}");
    }
}
