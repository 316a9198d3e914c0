//! Scenes of Eric Haines' Standard Procedural Databases (SPD 3.x), generated here as NFF text
//! (the databases' own output format) so that tests and benchmarks have the classic large
//! scenes without outside files.
//!
//! Each database is written from its published description: the same camera, lights, surfaces
//! and primitives in the same order, so that a scene generated here matches the original
//! generator's NFF output to the printed precision (six digits; balls but for one subtree, see
//! its module). Every database takes a size factor
//! ([`Database::default_size`] is the one the SPD programs default to and timings quote):
//!
//! | database | what | primitives at the default size |
//! |---|---|---|
//! | `balls` | the sphereflake over a floor | 7,381 spheres, 1 polygon (level 4) |
//! | `gears` | a cube of meshed gears, some clear, over a mirror | 9,345 polygons (size 4) |
//! | `mount` | a fractal mountain and four glass spheres | 8,192 triangles, 4 spheres (size 6) |
//! | `rings` | a pyramid of dodecahedral ring sets before a wall | 4,200 cylinders, 4,200 spheres, 1 polygon (size 7) |
//! | `teapot` | the Utah teapot, smooth-shaded triangles, on a checkerboard | 2,256 patches, 36 squares (size 6) |
//! | `tree` | Aono and Kunii's botanical tree over a field | 4,095 cones, 4,095 spheres, 1 polygon (size 11) |

mod balls;
mod gears;
mod mount;
mod rings;
mod teapot;
mod teapot_data;
mod tree;

use std::fmt::Write;

pub use balls::{MAX_BALLS_LEVEL, balls};

use crate::math::V3;

/// One of the Standard Procedural Databases.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Database {
    /// The sphereflake (size: levels of children).
    Balls,
    /// Gears (size: gears along each side of the cube).
    Gears,
    /// The fractal mountain (size: levels of subdivision).
    Mount,
    /// Rings (size: layers of the pyramid).
    Rings,
    /// The teapot (size: each patch's steps along each parameter).
    Teapot,
    /// The tree (size: levels of branching).
    Tree,
}

impl Database {
    /// Every database, in the SPD's order.
    pub const ALL: [Database; 6] = [
        Database::Balls,
        Database::Gears,
        Database::Mount,
        Database::Rings,
        Database::Teapot,
        Database::Tree,
    ];

    /// The database's name, as the SPD program is called.
    pub fn name(self) -> &'static str {
        match self {
            Database::Balls => "balls",
            Database::Gears => "gears",
            Database::Mount => "mount",
            Database::Rings => "rings",
            Database::Teapot => "teapot",
            Database::Tree => "tree",
        }
    }

    /// The database named `name`, if any.
    pub fn from_name(name: &str) -> Option<Database> {
        Database::ALL.into_iter().find(|d| d.name() == name)
    }

    /// The size the SPD program generates when given none (each under 10,000 primitives).
    pub fn default_size(self) -> u32 {
        match self {
            Database::Balls | Database::Gears => 4,
            Database::Mount | Database::Teapot => 6,
            Database::Rings => 7,
            Database::Tree => 11,
        }
    }

    /// The largest size accepted: past it a scene would not fit in memory, or (mount) the
    /// database's hash of grid positions is no longer defined.
    pub fn max_size(self) -> u32 {
        match self {
            Database::Balls => MAX_BALLS_LEVEL,
            Database::Gears => 16,
            Database::Mount => mount::MAX_SIZE,
            Database::Rings => 30,
            Database::Teapot => 64,
            Database::Tree => 18,
        }
    }

    /// The primitives the database holds at `size`, in words (e.g. "4200 cylinders, 4200
    /// spheres and a wall").
    pub fn contents(self, size: u32) -> String {
        let n = u64::from(size);
        match self {
            Database::Balls => format!("{} spheres and a floor", (9u64.pow(size + 1) - 1) / 8),
            Database::Gears => {
                format!("{} gears of {} polygons and a floor", n.pow(3), 2 + 4 * gears::TEETH as u64)
            }
            Database::Mount => format!("{} triangles and 4 spheres", 2 * 4u64.pow(size)),
            Database::Rings => {
                let k = 5 * n * (n + 1) * (2 * n + 1);
                format!("{k} cylinders, {k} spheres and a wall")
            }
            Database::Teapot => format!(
                "{} triangles (fewer where a patch's edge meets a cusp) and {} squares",
                64 * n * n,
                n * n
            ),
            Database::Tree => {
                let k = 2u64.pow(size + 1) - 1;
                format!("{k} cones, {k} spheres and a field")
            }
        }
    }

    /// The database at `size` (1..=[`max_size`](Database::max_size); balls from 0) as NFF.
    ///
    /// # Errors
    /// When the size is out of range.
    pub fn generate(self, size: u32) -> Result<String, String> {
        let least = u32::from(self != Database::Balls);
        if size < least || size > self.max_size() {
            return Err(format!(
                "{} size {size} is outside {least}..={} (the SPD default is {})",
                self.name(),
                self.max_size(),
                self.default_size()
            ));
        }
        Ok(match self {
            Database::Balls => balls(size)?,
            Database::Gears => gears::generate(size),
            Database::Mount => mount::generate(size),
            Database::Rings => rings::generate(size),
            Database::Teapot => teapot::generate(size),
            Database::Tree => tree::generate(size),
        })
    }
}

/// NFF text written entity by entity, in the forms the SPD library prints.
struct Nff {
    text: String,
}

impl Nff {
    /// A scene whose first line is the comment `# SPD <title>`, with the SPD's sky-blue
    /// background.
    fn new(title: &str) -> Nff {
        let mut text = format!("# SPD {title}\n");
        text.push_str("b 0.078 0.361 0.753\n");
        Nff { text }
    }

    /// The viewpoint: `angle` degrees across, 512 x 512 pixels.
    fn view(&mut self, from: V3<f64>, at: V3<f64>, up: V3<f64>, angle: f64, hither: f64) {
        let v = |p: V3<f64>| format!("{} {} {}", p.x, p.y, p.z);
        let _ = writeln!(
            self.text,
            "v\nfrom {}\nat {}\nup {}\nangle {angle}\nhither {hither}\nresolution 512 512",
            v(from),
            v(at),
            v(up)
        );
    }

    fn light(&mut self, p: V3<f64>) {
        let _ = writeln!(self.text, "l {} {} {}", p.x, p.y, p.z);
    }

    /// A surface: diffuse `kd`, specular and mirror `ks`, a highlight whose half-power angle is
    /// `highlight_deg` (0: none, the SPD's power of 100000), transmission `kt` through index
    /// `ior`.
    fn fill(&mut self, colour: V3<f64>, kd: f64, ks: f64, highlight_deg: f64, kt: f64, ior: f64) {
        let a = highlight_deg.to_radians();
        let power = if a <= 0.0 {
            100_000.0
        } else if a >= std::f64::consts::FRAC_PI_2 {
            1.0
        } else {
            0.5f64.ln() / a.cos().ln()
        };
        let c = colour;
        let _ = writeln!(self.text, "f {} {} {} {kd} {ks} {power} {kt} {ior}", c.x, c.y, c.z);
    }

    fn sphere(&mut self, c: V3<f64>, r: f64) {
        let _ = writeln!(self.text, "s {} {} {} {r}", c.x, c.y, c.z);
    }

    /// A cone or cylinder (no end caps in NFF) from `base` (radius `rb`) to `apex` (`ra`).
    fn cone(&mut self, base: V3<f64>, rb: f64, apex: V3<f64>, ra: f64) {
        let _ = writeln!(
            self.text,
            "c\n{} {} {} {rb}\n{} {} {} {ra}",
            base.x, base.y, base.z, apex.x, apex.y, apex.z
        );
    }

    fn polygon(&mut self, verts: &[V3<f64>]) {
        let _ = writeln!(self.text, "p {}", verts.len());
        for p in verts {
            let _ = writeln!(self.text, "{} {} {}", p.x, p.y, p.z);
        }
    }

    /// A polygonal patch: vertices with shading normals.
    fn patch(&mut self, verts: &[V3<f64>], normals: &[V3<f64>]) {
        let _ = writeln!(self.text, "pp {}", verts.len());
        for (p, n) in verts.iter().zip(normals) {
            let _ = writeln!(self.text, "{} {} {} {} {} {}", p.x, p.y, p.z, n.x, n.y, n.z);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Prim;
    use crate::geom::csg::Csg;
    use crate::scene::Scene;

    fn scene(d: Database, size: u32) -> Scene {
        crate::io::nff::parse(&d.generate(size).unwrap()).unwrap_or_else(|e| panic!("{}: {e:?}", d.name()))
    }

    /// (spheres, cones and cylinders, flat polygons, smooth patches) in a scene.
    fn kinds(s: &Scene) -> [usize; 4] {
        let mut k = [0; 4];
        for o in &s.objects {
            let i = match &o.solid {
                Csg::Prim(Prim::Sphere { .. }) => 0,
                Csg::Polygon { .. } if o.normals.is_empty() => 2,
                Csg::Polygon { .. } => 3,
                _ => 1,
            };
            k[i] += 1;
        }
        k
    }

    #[test]
    fn every_database_has_its_published_counts() {
        // The counts the SPD programs' headers give (teapot: 32 * 2 n^2 - 8 n patches, the
        // triangles at the lid's and the bottom's cusps left out).
        let cases: [(Database, u32, [usize; 4]); 12] = [
            (Database::Gears, 1, [0, 0, 2 + 144 + 1, 0]),
            (Database::Gears, 2, [0, 0, 16 + 1152 + 1, 0]),
            (Database::Mount, 1, [4, 0, 8, 0]),
            (Database::Mount, 3, [4, 0, 128, 0]),
            (Database::Rings, 1, [30, 30, 1, 0]),
            (Database::Rings, 3, [420, 420, 1, 0]),
            (Database::Teapot, 2, [0, 0, 4, 240]),
            (Database::Teapot, 3, [0, 0, 9, 552]),
            (Database::Tree, 1, [3, 3, 1, 0]),
            (Database::Tree, 3, [15, 15, 1, 0]),
            (Database::Balls, 1, [10, 0, 1, 0]),
            (Database::Balls, 0, [1, 0, 1, 0]),
        ];
        for (d, size, want) in cases {
            assert_eq!(kinds(&scene(d, size)), want, "{} size {size}", d.name());
        }
    }

    /// An object's numbers in the NFF's order: a sphere's centre and radius, a polygon's
    /// vertices, a patch's vertices each with its normal.
    fn numbers(s: &Scene, i: usize) -> Vec<f64> {
        let o = &s.objects[i];
        match &o.solid {
            Csg::Prim(Prim::Sphere { c, r }) => vec![c.x, c.y, c.z, *r],
            Csg::Polygon { verts, .. } if o.normals.is_empty() => {
                verts.iter().flat_map(|v| [v.x, v.y, v.z]).collect()
            }
            Csg::Polygon { verts, .. } => {
                verts.iter().zip(&o.normals).flat_map(|(v, n)| [v.x, v.y, v.z, n.x, n.y, n.z]).collect()
            }
            other => panic!("object {i} is {other:?}"),
        }
    }

    #[test]
    fn objects_match_the_original_generators_output() {
        // Numbers read off the SPD 3.14 programs' own NFF output at their default sizes (six
        // significant digits, as they print): objects far into each database, so that every
        // step of the generation before them shows.
        let cases: [(Database, usize, &[f64]); 12] = [
            (Database::Gears, 1000, &[0.390674, -0.430964, 1.0, 0.390674, -0.430964, 0.9]),
            (Database::Gears, 9344, &[0.996829, 0.771308, 0.15, 0.998323, 0.754236, 0.15]),
            (Database::Mount, 4, &[-1.0, -1.0, 0.0, -0.96875, -1.0, -0.0160409]),
            (Database::Mount, 5000, &[0.53125, 0.28125, 0.480094, 0.5625, 0.28125, 0.46631]),
            (Database::Mount, 8195, &[-0.96875, 1.0, 0.0324693, -1.0, 1.0, 0.0]),
            (Database::Rings, 1000, &[0.712307, 10.8485, -3.79195, 0.07412]),
            (Database::Rings, 8400, &[6.0, 17.8024, 5.20805, 0.07412]),
            (Database::Teapot, 36, &[1.4, 0.0, 2.4, -0.902861, 0.0, -0.429934]),
            (
                Database::Teapot,
                1201,
                &[
                    2.29012, -0.23071, 1.57202, -0.64585, -0.390219, 0.656206, 2.27037, 0.0, 1.61111,
                    -0.731055, 0.0, 0.682318, 2.0588, 0.0, 1.47639, -0.333935, 0.0, 0.942596,
                ],
            ),
            (Database::Teapot, 2291, &[1.5, 0.0, 0.15, 1.0, 0.0, 0.0]),
            (Database::Tree, 4000, &[0.886388, -0.148483, 2.75128, 0.00183195]),
            (Database::Tree, 8190, &[-0.306913, 0.537715, 3.13626, 0.00122741]),
        ];
        let mut scenes = std::collections::HashMap::new();
        for (d, i, want) in cases {
            let s = scenes.entry(d).or_insert_with(|| scene(d, d.default_size()));
            let got = numbers(s, i);
            for (k, (&g, &w)) in got.iter().zip(want).enumerate() {
                // Half a unit in the sixth digit.
                assert!(
                    (g - w).abs() <= 5e-6 * w.abs() + 1e-9,
                    "{} object {i} number {k}: {g} against {w}",
                    d.name()
                );
            }
        }
    }

    #[test]
    fn sizes_outside_the_range_are_refused() {
        for d in Database::ALL {
            assert!(d.generate(d.max_size() + 1).is_err(), "{}", d.name());
            assert_eq!(d.generate(0).is_err(), d != Database::Balls, "{}", d.name());
            assert_eq!(Database::from_name(d.name()), Some(d));
        }
        assert_eq!(Database::from_name("teapots"), None);
    }
}
