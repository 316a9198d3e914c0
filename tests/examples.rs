//! The kernel-language examples, checked: each example's kernels are compiled here from the
//! example's own source and compared with hand-written scalar versions on awkward sizes.

use multic::{Multi, Space};

#[path = "../examples/life.rs"]
#[allow(dead_code)]
mod life;

#[path = "../examples/heat.rs"]
#[allow(dead_code)]
mod heat;

#[path = "../examples/mandelbrot.rs"]
#[allow(dead_code)]
mod mandelbrot;

#[path = "../examples/reductions.rs"]
#[allow(dead_code)]
mod reductions;

fn spaces_2d() -> Vec<Space> {
    [(1, 1), (3, 5), (17, 9), (37, 23), (64, 33)]
        .iter()
        .flat_map(|&(w, h)| {
            let s = Space::new_2d(w, h).unwrap();
            [s.with_threads(1).unwrap(), s.with_threads(2).unwrap()]
        })
        .collect()
}

/// Scalar life on a torus.
fn life_reference(w: usize, h: usize, cells: &[i32]) -> Vec<i32> {
    let at = |x: isize, y: isize| {
        cells[(y.rem_euclid(h as isize) * w as isize + x.rem_euclid(w as isize)) as usize]
    };
    (0..w * h)
        .map(|i| {
            let (x, y) = ((i % w) as isize, (i / w) as isize);
            let mut n = 0;
            for dy in -1..=1 {
                for dx in -1..=1 {
                    if (dx, dy) != (0, 0) {
                        n += at(x + dx, y + dy);
                    }
                }
            }
            i32::from(n == 3 || (cells[i] == 1 && n == 2))
        })
        .collect()
}

#[test]
fn life_matches_scalar_life_and_the_glider_moves() {
    for s in spaces_2d() {
        let (w, h) = (s.extent(0), s.extent(1));
        let mut seed = 12345_u64 + w as u64;
        let soup: Vec<i32> = (0..s.len())
            .map(|_| {
                seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
                i32::from((seed >> 33).is_multiple_of(3))
            })
            .collect();
        let mut cells = Multi::from_slice(&s, &soup).unwrap();
        let mut want = soup.clone();
        for _ in 0..6 {
            life::step(&s, &mut cells);
            want = life_reference(w, h, &want);
            assert_eq!(cells.to_vec(), want, "life on {w} x {h}");
        }
        let mut again = Multi::from_slice(&s, &soup).unwrap();
        let alive = life::run(&s, &mut again, 6);
        assert_eq!(again, cells, "run and repeated steps differ on {w} x {h}");
        assert_eq!(alive, want.iter().sum::<i32>());
    }
    let s = Space::new_2d(20, 10).unwrap();
    let mut cells = life::board(&s, &life::GLIDER);
    for _ in 0..4 {
        life::step(&s, &mut cells);
    }
    let moved: Vec<_> = life::GLIDER.iter().map(|&(x, y)| (x + 1, y + 1)).collect();
    assert_eq!(cells, life::board(&s, &moved));
}

#[test]
fn heat_matches_the_scalar_stencil_bit_for_bit() {
    for s in spaces_2d() {
        let (w, h) = (s.extent(0), s.extent(1));
        let mut t = heat::plate(&s);
        let mut want = t.to_vec();
        for _ in 0..20 {
            let total = heat::step(&s, &mut t, 0.2);
            let at = |x: isize, y: isize| {
                if x < 0 || y < 0 || x >= w as isize || y >= h as isize {
                    0.0
                } else {
                    want[y as usize * w + x as usize]
                }
            };
            want = (0..s.len())
                .map(|i| {
                    let (x, y) = ((i % w) as isize, (i / w) as isize);
                    let c = want[i];
                    let lap = at(x - 1, y) + at(x + 1, y) + at(x, y - 1) + at(x, y + 1) - 4.0 * c;
                    c + 0.2 * lap
                })
                .collect();
            assert_eq!(t.to_vec(), want, "heat on {w} x {h}");
            // An f32 sum accumulated in f64: the f32 nearest the exact sum (half an ulp, plus the
            // f64 reference's own rounding).
            let exact: f64 = want.iter().map(|&v| f64::from(v)).sum();
            let half_ulp = 0.5 * f64::from(f32::EPSILON) * exact.abs();
            assert!((f64::from(total) - exact).abs() <= half_ulp * 1.0001 + 1e-9, "{total} vs {exact}");
        }
        let hottest = want.iter().fold(f32::NEG_INFINITY, |m, &v| m.max(v));
        assert_eq!(heat::hottest(&s, &t), hottest);
    }
}

#[test]
fn mandelbrot_matches_the_scalar_iteration() {
    for s in spaces_2d() {
        let (w, h) = (s.extent(0), s.extent(1));
        let (x0, y0, dx, dy) = mandelbrot::view(w, h);
        let n = mandelbrot::escape(&s, x0, y0, dx, dy, mandelbrot::MAX_IT);
        let want: Vec<i32> = (0..s.len())
            .map(|i| {
                let (cr, ci) = ((i % w) as f32 * dx + x0, (i / w) as f32 * dy + y0);
                let (mut zr, mut zi, mut k) = (0.0_f32, 0.0_f32, 0);
                while zr * zr + zi * zi <= 4.0 && k < mandelbrot::MAX_IT {
                    let t = zr * zr - zi * zi + cr;
                    zi = 2.0 * zr * zi + ci;
                    zr = t;
                    k += 1;
                }
                k
            })
            .collect();
        assert_eq!(n.to_vec(), want, "mandelbrot on {w} x {h}");
        let (total, inside) = mandelbrot::census(&s, &n, mandelbrot::MAX_IT);
        assert_eq!(total, want.iter().sum::<i32>());
        assert_eq!(inside, want.iter().filter(|&&k| k == mandelbrot::MAX_IT).count() as u64);
    }
}

#[test]
fn reductions_match_scalar_folds() {
    for ext in [[37, 23, 11], [1, 1, 1], [16, 1, 3], [5, 7, 2]] {
        let s = Space::new(&ext).unwrap();
        let f = reductions::field(&s);
        let v = f.to_vec();
        let want: Vec<f32> = (0..s.len())
            .map(|i| {
                let c = s.coord(i);
                let (x, y) = (c[0] as f32 - 18.3, c[1] as f32 - 7.7);
                x * x + 2.0 * y * y - 3.1 * c[2] as f32
            })
            .collect();
        assert_eq!(v, want);
        let (total, mean, lo, hi) = reductions::summary(&s, &f);
        let exact: f64 = v.iter().map(|&x| f64::from(x)).sum();
        // The f32 nearest the exact sum (half an ulp, plus the f64 reference's own rounding).
        let half_ulp = 0.5 * f64::from(f32::EPSILON) * exact.abs();
        assert!((f64::from(total) - exact).abs() <= half_ulp * 1.0001 + 1e-9, "{total} vs {exact}");
        assert_eq!(mean, total / s.len() as f32);
        let (vmin, vmax) = (
            v.iter().copied().fold(f32::INFINITY, f32::min),
            v.iter().copied().fold(f32::NEG_INFINITY, f32::max),
        );
        assert_eq!((lo, hi), (vmin, vmax));
        let (amin, amax) = reductions::extremes(&s, &f);
        assert_eq!(amin, Some((vmin, v.iter().position(|&x| x == vmin).unwrap())));
        assert_eq!(amax, Some((vmax, v.iter().position(|&x| x == vmax).unwrap())));
        let (neg, big, above, and, or, xor) = reductions::bits(&s, &f);
        let k: Vec<i32> = v.iter().map(|&x| x as i32).collect();
        assert_eq!(neg, v.iter().filter(|&&x| x < 0.0).count() as u64);
        assert_eq!(big, v.iter().any(|&x| x > 500.0));
        assert_eq!(above, v.iter().all(|&x| x > -100.0));
        assert_eq!(and, k.iter().fold(!0, |a, &b| a & b));
        assert_eq!(or, k.iter().fold(0, |a, &b| a | b));
        assert_eq!(xor, k.iter().fold(0, |a, &b| a ^ b));
        let (prod, recip) = reductions::products(&s, &f);
        let p: f64 = v.iter().map(|&x| f64::from(1.0 + x * 0.00001)).product();
        // f32 results of an f64 product: within an f32 ulp (measured: 4.2e-8 and 3.0e-8 at most).
        assert!((f64::from(prod) / p - 1.0).abs() <= f64::from(f32::EPSILON), "{prod} vs {p}");
        assert!((f64::from(recip) * p - 1.0).abs() <= f64::from(f32::EPSILON), "{recip} vs 1/{p}");
    }
}
