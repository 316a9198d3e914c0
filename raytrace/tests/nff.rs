//! NFF: both forms parse alike, the camera follows NFF's angle convention, errors carry line and
//! column, and NFF scenes round-trip through the scene language.

use raytrace::io::nff::parse;

const SAMPLE: &str = include_str!("../scenes/sample.nff");

#[test]
fn one_line_and_multi_line_forms_parse_alike() {
    let multi = parse(SAMPLE).unwrap();
    let one: String = SAMPLE.lines().filter(|l| !l.starts_with('#')).collect::<Vec<_>>().join(" ");
    assert_eq!(parse(&one).unwrap(), multi);
    assert_eq!(multi.objects.len(), 4);
    assert_eq!(multi.materials.len(), 4);
    assert_eq!(multi.lights[1].colour.to_f64(), [0.4, 0.4, 0.5]);
    assert_eq!(multi.lights[0].colour.to_f64(), [1.0 / 2f64.sqrt(); 3], "uncoloured lights share 1/sqrt(n)");
}

#[test]
fn the_angle_spans_the_centres_of_the_edge_pixels() {
    let s = parse(SAMPLE).unwrap();
    // 40 degrees between the centres of rows 0 and 191 of 192.
    let want = 2.0 * ((20f64).to_radians().tan() * 192.0 / 191.0).atan().to_degrees();
    assert_eq!(s.camera.fov_deg, want, "exact (measured)");
    assert_eq!((s.camera.width, s.camera.height), (256, 192));
}

/// An NFF file of spheres and polygons, read, written back as NFF and read again, is the same
/// scene (cones and cylinders become CSG, which NFF cannot write, so they round-trip through the
/// scene language below).
#[test]
fn nff_files_round_trip_through_the_parser() {
    let src = "v from 1 2 9 at 0 0 0 up 0 1 0 angle 35 hither 1 resolution 64 48\nb 0.1 0.2 0.3\nl 4 5 6 0.5 0.5 0.5\nl -3 4 5 0.7 0.7 0.7\nf 1 0 0 0.7 0.3 20 0 1\ns 0 1 0 1\ns 2 0.5 -1 0.5\nf 0.8 0.8 0.8 0.9 0 0 0.5 1.3\np 4 -3 0 -3 -3 0 3 3 0 3 3 0 -3\n";
    let s = parse(src).unwrap();
    let text = raytrace::io::nff::write(&s).unwrap();
    let again = parse(&text).unwrap();
    assert_eq!(again.objects, s.objects);
    assert_eq!(again.materials, s.materials);
    assert_eq!(again.lights, s.lights);
    assert_eq!(again.background, s.background);
    let c = (&again.camera, &s.camera);
    assert_eq!(
        (c.0.eye, c.0.look_at, c.0.up, c.0.width, c.0.height),
        (c.1.eye, c.1.look_at, c.1.up, c.1.width, c.1.height)
    );
    assert_eq!(c.0.fov_deg, c.1.fov_deg, "the angle converts back and forth exactly (measured)");
    assert!(raytrace::io::nff::write(&raytrace::scene::Scene::default_scene()).is_err(), "CSG is refused");
}

#[test]
fn nff_scenes_round_trip_through_the_scene_language() {
    let s = parse(SAMPLE).unwrap();
    let text = raytrace::io::scene_lang::write(&s);
    assert_eq!(raytrace::io::scene_lang::parse(&text).unwrap(), s, "{text}");
}

#[test]
fn bad_nff_gives_located_errors() {
    let head = "v from 0 0 5 at 0 0 0 up 0 1 0 angle 40 hither 1 resolution 10 10\n";
    let cases: &[(&str, &[&str])] = &[
        ("s 0 0 0 1", &["2:1: 's' before any 'f'"]),
        ("f 1 1 1 1 0 0 0 1\ns 0 0 0 -1", &["3:9: expected a radius > 0"]),
        ("f 1 1 1 1 0 0 0 1\ns 0 0 nan 1", &["3:7: expected a finite number for the centre, found 'nan'"]),
        ("f 1 1 1 1 0 0 0 1\nq 1 2 3", &["3:1: unknown keyword 'q'"]),
        ("f 1 1 1 1 0 0 0 1\np 3 0 0 0 1 1 1", &["3:16: expected a number for a vertex, found end of file"]),
        ("v from 0 0 9 at 0 0 0 up 0 1 0 angle 30 hither 1 resolution 4 4", &["2:1: a second viewpoint"]),
        ("f 1 1 1 1 0 0 0.5 0", &["2:19: expected an index of refraction > 0 for a transparent material"]),
    ];
    for (body, want) in cases {
        let errs = parse(&format!("{head}{body}")).expect_err(body);
        let got: Vec<String> = errs.iter().map(|d| format!("{}:{}: {}", d.line, d.col, d.message)).collect();
        assert_eq!(got.len(), want.len(), "{body}: {got:?}");
        for (g, w) in got.iter().zip(want.iter()) {
            let (pos, text) = w.split_once(": ").unwrap();
            assert!(g.starts_with(pos) && g.contains(text), "{body}\ngot:  {g}\nwant: {w}");
        }
    }
    // No viewpoint at all: one error, first; a broken one: its own error only, in file order.
    let errs = parse("f 1 1 1 1 0 0 0 1\ns 0 0 0 1\nq").unwrap_err();
    assert_eq!(errs.len(), 2, "{errs:?}");
    assert!(
        errs[0].message.contains("no viewpoint") && errs[1].message.contains("unknown keyword"),
        "{errs:?}"
    );
    let broken = "v\nfrom 0 0 x\nat 0 0 0\nup 0 1 0\nangle 45\nhither 1\nresolution 10 10\nf 1 0 0 1 0 0 0 0\ns 0 0 0 1";
    let errs = parse(broken).unwrap_err();
    let got: Vec<String> = errs.iter().map(|d| format!("{}:{}: {}", d.line, d.col, d.message)).collect();
    assert_eq!(got, ["2:10: expected a number for from, found 'x'"]);
}

/// Polygons of zero area (collinear vertices; one point repeated, as the SPD teapot's poles are)
/// are skipped, not refused: one warning counts them and points at the first.
#[test]
fn degenerate_polygons_are_skipped_with_one_warning() {
    let head = "v from 0 0 5 at 0 0 0 up 0 1 0 angle 40 hither 1 resolution 10 10\nf 1 1 1 1 0 0 0 1\n";
    let cases: &[(&str, usize, Option<&str>)] = &[
        ("p 3 0 0 0 1 1 1 2 2 2", 0, Some("3:1: skipped 1 degenerate polygon ")),
        (
            "p 3 0 0 0 1 0 0 0 1 0\n  pp 3 1 1 1 0 0 1 1 1 1 0 0 1 1 1 1 0 0 1\np 4 0 0 0 1 0 0 2 0 0 3 0 0",
            1,
            Some("4:3: skipped 2 degenerate polygons "),
        ),
        ("p 3 0 0 0 1 0 0 0 1 0", 1, None),
        // Tiny and huge triangles are not degenerate; a bow-tie whose halves cancel is.
        ("p 3 0 0 0 1e-200 0 0 0 1e-200 0\np 3 0 0 0 1e200 0 0 0 1e200 0", 2, None),
        ("p 4 0 0 0 1 1 0 1 0 0 0 1 0", 0, Some("3:1: skipped 1 degenerate polygon ")),
        // An opaque material's index of refraction is not used: 0 is accepted.
        ("f 1 1 1 1 0 0 0 0\ns 0 0 0 1", 1, None),
    ];
    for &(body, objects, want) in cases {
        let (scene, warnings) = raytrace::io::nff::parse_with_warnings(&format!("{head}{body}")).expect(body);
        assert_eq!(scene.objects.len(), objects, "{body}");
        let got: Vec<String> =
            warnings.iter().map(|d| format!("{}:{}: {}", d.line, d.col, d.message)).collect();
        match want {
            Some(w) => assert!(got.len() == 1 && got[0].starts_with(w), "{body}: {got:?}"),
            None => assert!(got.is_empty(), "{body}: {got:?}"),
        }
    }
}

/// `pp` patches are shaded with their vertex normals interpolated: normals equal to the flat one
/// give the flat polygon's image (within an ulp's worth of colour: the interpolated normal is
/// renormalised), tilted ones change the shading but no object id, and the SIMD techniques still
/// give the homogeneous image bit for bit.
#[test]
fn polygon_patches_are_shaded_with_interpolated_normals() {
    use raytrace::render::{Options, Technique, render};
    let head = "v from 0 0 5 at 0 0 0 up 0 1 0 angle 40 hither 1 resolution 48 48\nl 2 3 6\nf 0.8 0.6 0.4 0.9 0.2 10 0 1\n";
    let tri = |n: [[f64; 3]; 3]| {
        let v = [[-1.5, -1.0, 0.0], [1.5, -1.2, 0.0], [0.0, 1.4, 0.0]];
        let mut s = format!("{head}pp 3\n");
        for i in 0..3 {
            s += &format!("{} {} {} {} {} {}\n", v[i][0], v[i][1], v[i][2], n[i][0], n[i][1], n[i][2]);
        }
        s
    };
    let flat = parse(
        &tri([[0.0, 0.0, 1.0]; 3])
            .replace("pp 3", "p 3")
            .lines()
            .map(|l| {
                let f: Vec<&str> = l.split_whitespace().collect();
                if f.len() == 6 && f[0].parse::<f64>().is_ok() { f[..3].join(" ") } else { l.to_string() }
            })
            .collect::<Vec<_>>()
            .join("\n"),
    )
    .unwrap();
    let same = parse(&tri([[0.0, 0.0, 1.0]; 3])).unwrap();
    let tilted = parse(&tri([[0.6, 0.0, 0.8], [-0.6, 0.0, 0.8], [0.0, 0.6, 0.8]])).unwrap();
    assert_eq!(tilted.objects[0].normals.len(), 3);
    let frame = |s: &raytrace::scene::Scene, technique| {
        render(s, &Options { technique, ..Options::default() }).unwrap().0
    };
    let (f, s, t) = (
        frame(&flat, Technique::Homogeneous),
        frame(&same, Technique::Homogeneous),
        frame(&tilted, Technique::Homogeneous),
    );
    assert_eq!(f.ids, s.ids);
    assert_eq!(f.ids, t.ids, "vertex normals change no id");
    let diff = |a: &raytrace::render::Frame, b: &raytrace::render::Frame| {
        a.rgb
            .iter()
            .zip(&b.rgb)
            .map(|(x, y)| (0..3).map(|k| (x[k] - y[k]).abs()).fold(0.0f32, f32::max))
            .fold(0.0f32, f32::max)
    };
    assert!(diff(&f, &s) <= 1e-6, "equal normals shade as flat: {}", diff(&f, &s));
    assert!(diff(&f, &t) > 0.05, "tilted normals change the shading: {}", diff(&f, &t));
    for technique in [Technique::Heterogeneous, Technique::TiledSimd] {
        let x = frame(&tilted, technique);
        assert_eq!(x.ids, t.ids);
        assert!(x.rgb == t.rgb, "{technique}");
    }
    // Written back as NFF, the patch keeps its normals.
    let again = parse(&raytrace::io::nff::write(&tilted).unwrap()).unwrap();
    assert_eq!(again.objects[0].normals, tilted.objects[0].normals);
}
