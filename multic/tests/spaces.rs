//! Spaces of every awkward shape: coordinates, construction, conversion and folding.
#![allow(clippy::type_complexity)]

mod common;

use common::{Rng, awkward_shapes, shape};
use multic::{LANES, Lane, Multi, Space, SpaceError, Vf32};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn pcoord_and_index_match_row_major(shape in shape(6000)) {
        let s = Space::new(&shape).unwrap();
        // Row-major with axis 0 fastest, written out from the extents (not through
        // `Space::coord`): VP i is at (i % w, (i / w) % h, i / (w h)).
        let (w, h) = (shape[0], shape.get(1).copied().unwrap_or(1));
        let row_major = |i: usize| [i % w, (i / w) % h, i / (w * h)];
        for axis in 0..3 {
            let got = Multi::pcoord(&s, axis).to_vec();
            for (i, &g) in got.iter().enumerate() {
                prop_assert_eq!(g as usize, row_major(i)[axis], "axis {} VP {}", axis, i);
                prop_assert_eq!(s.coord(i)[axis], row_major(i)[axis], "coord: axis {} VP {}", axis, i);
            }
        }
        let idx = Multi::vp_index(&s).to_vec();
        prop_assert!(idx.iter().enumerate().all(|(i, &v)| v as usize == i));
        let fx = s.map(|c| c.pcoord_f32(0)).to_vec();
        prop_assert!(fx.iter().enumerate().all(|(i, &v)| v == s.coord(i)[0] as f32));
    }

    #[test]
    fn slices_round_trip(shape in shape(6000), seed in any::<u64>()) {
        let s = Space::new(&shape).unwrap();
        let mut r = Rng::new(seed);
        let v: Vec<f32> = (0..s.len()).map(|_| r.f32_any()).collect();
        let m = Multi::from_slice(&s, &v).unwrap();
        prop_assert_eq!(m.as_slice().len(), s.len());
        prop_assert!(m.as_slice().iter().zip(&v).all(|(a, b)| a.to_bits() == b.to_bits()));
        prop_assert!(m.to_vec().iter().zip(&v).all(|(a, b)| a.to_bits() == b.to_bits()));
        let f = Multi::from_fn(&s, |i| v[i]);
        prop_assert!(f.as_slice().iter().zip(&v).all(|(a, b)| a.to_bits() == b.to_bits()));
        prop_assert_eq!(m.chunks().len(), s.len().div_ceil(LANES));
        let wrong = Multi::<f32>::from_slice(&s, &v[..v.len() - 1]).unwrap_err();
        prop_assert_eq!(wrong.expected, s.len());
        prop_assert_eq!(m.get(s.len()), None);
        prop_assert_eq!(m.get(s.len() - 1).map(f32::to_bits), Some(v[s.len() - 1].to_bits()));
    }

    #[test]
    fn get_and_set_touch_one_vp(shape in shape(3000), seed in any::<u64>()) {
        // Every element type: reads of each VP, then writes at random VPs mirrored on a plain
        // vector; the values (bits, for floats) must be the vector's.
        let s = Space::new(&shape).unwrap();
        let mut r = Rng::new(seed);
        let f32s = |r: &mut Rng| r.f32_any();
        let f64s = |r: &mut Rng| r.f64_any();
        let vec3 = |r: &mut Rng| glam::Vec3::new(r.f32_any(), r.f32_any(), r.f32_any());
        let dvec3 = |r: &mut Rng| glam::DVec3::new(r.f64_any(), r.f64_any(), r.f64_any());
        check_get_set(&s, &mut r, f32s, |v: &f32| v.to_bits().to_string())?;
        check_get_set(&s, &mut r, f64s, |v: &f64| v.to_bits().to_string())?;
        check_get_set(&s, &mut r, Rng::i32_any, i32::to_string)?;
        check_get_set(&s, &mut r, Rng::u32_any, u32::to_string)?;
        check_get_set(&s, &mut r, |r| r.bool(0.5), bool::to_string)?;
        check_get_set(&s, &mut r, vec3, |v: &glam::Vec3| format!("{:?}", v.to_array().map(f32::to_bits)))?;
        check_get_set(&s, &mut r, dvec3, |v: &glam::DVec3| format!("{:?}", v.to_array().map(f64::to_bits)))?;
    }

    #[test]
    fn resize_and_refill_keep_vp_order(a in shape(600), b in shape(600), seed in any::<u64>()) {
        // `resize` against `Vec::resize` in VP order, through a shrink and a growth (the old
        // tail chunk's padding lanes must come back as the fill), then `set_from_fn` against
        // `from_fn`.
        let (sa, sb) = (Space::new(&a).unwrap(), Space::new(&b).unwrap());
        let mut r = Rng::new(seed);
        let mut want: Vec<i32> = (0..sa.len()).map(|_| r.i32_any()).collect();
        let mut m = Multi::from_slice(&sa, &want).unwrap();
        // Padding lanes dirtied as a kernel may leave them.
        let live = sa.len();
        for (c, chunk) in m.chunks_mut().iter_mut().enumerate() {
            for l in (0..LANES).filter(|l| c * LANES + l >= live) {
                chunk.set_lane(l, r.i32_any());
            }
        }
        for (s, fill) in [(&sb, 7), (&sa, -3), (&sb, 11)] {
            m.resize(s, fill);
            want.resize(s.len(), fill);
            prop_assert_eq!(m.space(), s);
            prop_assert_eq!(m.to_vec(), want.clone());
        }
        let f = |i: usize| (i as i32).wrapping_mul(-7919);
        m.set_from_fn(&sa, f);
        prop_assert_eq!(m.to_vec(), Multi::from_fn(&sa, f).to_vec());
        prop_assert_eq!(m.space(), &sa);
        // `fill` against `splat`, from storage of another size.
        m.fill(&sb, 5);
        prop_assert_eq!(m.to_vec(), vec![5; sb.len()]);
        prop_assert_eq!(m.space(), &sb);
    }

    #[test]
    fn reshape_keeps_vp_order(a in shape(600), seed in any::<u64>()) {
        // The same VPs seen as a 1-D list and as every other shape of as many VPs (here: the
        // list, its factor pairs, and back); a space of another size is refused untouched.
        let sa = Space::new(&a).unwrap();
        let n = sa.len();
        let mut r = Rng::new(seed);
        let want: Vec<i32> = (0..n).map(|_| r.i32_any()).collect();
        let mut m = Multi::from_slice(&sa, &want).unwrap();
        let mut shapes = vec![vec![n]];
        shapes.extend((1..=n).filter(|k| n.is_multiple_of(*k)).map(|k| vec![k, n / k]));
        shapes.push(a.clone());
        for shape in &shapes {
            let s = Space::new(shape).unwrap();
            m.reshape(&s).unwrap();
            prop_assert_eq!(m.space(), &s);
            prop_assert_eq!(m.to_vec(), want.clone());
            prop_assert_eq!(m.get(n - 1), Some(want[n - 1]));
        }
        let other = Space::new_1d(n + 1).unwrap();
        let err = m.reshape(&other).unwrap_err();
        prop_assert_eq!((err.expected, err.found), (n + 1, n));
        prop_assert_eq!(m.space(), &sa);
    }
}

/// `Multi::get` and `Multi::set` against a plain vector of `s.len()` values drawn by `draw`,
/// compared by `key` (bits for floats, so NaNs compare).
fn check_get_set<T: multic::Elem>(
    s: &Space,
    r: &mut Rng,
    mut draw: impl FnMut(&mut Rng) -> T,
    key: impl Fn(&T) -> String,
) -> Result<(), TestCaseError> {
    let mut want: Vec<T> = (0..s.len()).map(|_| draw(r)).collect();
    let mut m = Multi::from_slice(s, &want).unwrap();
    for (i, w) in want.iter().enumerate() {
        prop_assert_eq!(m.get(i).map(|g| key(&g)), Some(key(w)), "get VP {}", i);
    }
    prop_assert!(m.get(s.len()).is_none());
    for _ in 0..2 * LANES {
        let (i, v) = (r.below(s.len() as u64) as usize, draw(r));
        m.set(i, v);
        want[i] = v;
    }
    let got: Vec<String> = m.to_vec().iter().map(&key).collect();
    prop_assert_eq!(got, want.iter().map(&key).collect::<Vec<_>>());
    Ok(())
}

#[test]
fn every_awkward_shape_builds_and_computes() {
    for shape in awkward_shapes() {
        let s = Space::new(&shape).unwrap();
        assert_eq!(s.extents(), shape.as_slice());
        assert_eq!(s.len(), shape.iter().product::<usize>());
        // A kernel touching every VP once: each writes its index + 1.
        let out = s.map(|c| c.vp_index().to_f32() + Vf32::splat(1.0));
        let v = out.to_vec();
        assert_eq!(v.len(), s.len());
        assert!(v.iter().enumerate().all(|(i, &x)| x == i as f32 + 1.0), "{shape:?}");
    }
}

#[test]
fn impossible_sizes_are_errors_not_panics() {
    let cases: &[(&[usize], fn(&SpaceError) -> bool)] = &[
        (&[], |e| matches!(e, SpaceError::Rank(0))),
        (&[2, 2, 2, 2], |e| matches!(e, SpaceError::Rank(4))),
        (&[0], |e| matches!(e, SpaceError::ZeroExtent { axis: 0 })),
        (&[5, 3, 0], |e| matches!(e, SpaceError::ZeroExtent { axis: 2 })),
        (&[usize::MAX, usize::MAX], |e| matches!(e, SpaceError::TooLarge { .. })),
        (&[1 << 20, 1 << 20, 1 << 20], |e| matches!(e, SpaceError::TooLarge { .. })),
        (&[multic::MAX_VPS + 1], |e| matches!(e, SpaceError::TooLarge { .. })),
    ];
    for (ext, ok) in cases {
        let e = Space::new(ext).unwrap_err();
        assert!(ok(&e), "{ext:?}: {e:?}");
        assert!(!e.to_string().is_empty());
    }
    assert!(matches!(Space::new_1d(3).unwrap().with_threads(0), Err(SpaceError::ZeroThreads)));
}

#[test]
fn folding_factor_counts_vps_per_lane() {
    let cases = [
        (vec![1], 1, 1),
        (vec![384, 384], 1, (384 * 384usize).div_ceil(LANES)),
        (vec![384, 384], 2, (384 * 384usize).div_ceil(LANES * 2)),
        (vec![7, 3], 4, 21usize.div_ceil(LANES)), // one block: one thread does it all
    ];
    for (shape, threads, want) in cases {
        let s = Space::new(&shape).unwrap().with_threads(threads).unwrap();
        assert_eq!(s.threads(), threads);
        assert_eq!(s.folding_factor(), want, "{shape:?} on {threads}");
    }
}

#[test]
fn results_do_not_depend_on_threads() {
    for shape in awkward_shapes() {
        let base = Space::new(&shape).unwrap();
        let run = |threads: usize| {
            let s = base.with_threads(threads).unwrap();
            // Non-zero on every shape (a product with the third coordinate would be 0 on 1-D and
            // 2-D spaces).
            s.map(|c| (c.pcoord_f32(0) * 0.5 + c.pcoord_f32(1)).sqrt() + c.pcoord_f32(2) * 0.25 + 1.0)
                .to_vec()
        };
        let one = run(1);
        for t in [2, 4] {
            assert!(run(t).iter().zip(&one).all(|(a, b)| a.to_bits() == b.to_bits()), "{shape:?}");
        }
    }
}

#[test]
fn isa_is_reported() {
    let info = multic::isa();
    // The chunk width the runtime really uses: a space of 1 VP has one chunk of that many lanes.
    let s = Space::new_1d(1).unwrap();
    let chunk_lanes = Multi::splat(&s, 0.0_f32).as_flat().len();
    assert_eq!((info.lanes, LANES), (chunk_lanes, chunk_lanes));
    let text = info.to_string();
    assert!(text.contains(info.isa) && text.contains(&format!("x{chunk_lanes} f32 lanes")), "{text}");
}
