//! Communication: whole-array shifts and in-kernel shifted loads against a scalar reference, for
//! every edge mode, along one or several axes, on awkward shapes and thread counts.

mod common;

use common::{Rng, awkward_shapes, shape};
use multic::{Edge, Multi, Space};
use proptest::prelude::*;

/// The scalar meaning of a shift: VP p reads p + offset, wrapped or filled at the border.
fn reference<T: Copy>(s: &Space, v: &[T], off: [isize; 3], edge: Edge<T>) -> Vec<T> {
    (0..s.len())
        .map(|i| {
            let c = s.coord(i);
            let mut src = [0usize; 3];
            for a in 0..3 {
                let e = s.extent(a) as isize;
                let x = c[a] as isize + off[a];
                src[a] = if (0..e).contains(&x) {
                    x as usize
                } else {
                    match edge {
                        Edge::Wrap => x.rem_euclid(e) as usize,
                        Edge::Fill(f) => return f,
                    }
                };
            }
            v[s.linear(src)]
        })
        .collect()
}

fn offsets(r: &mut Rng, s: &Space) -> [isize; 3] {
    let mut off = [0isize; 3];
    for (a, o) in off.iter_mut().enumerate().take(s.rank()) {
        let e = s.extent(a) as isize;
        // Small offsets most of the time, sometimes more than the extent.
        *o = match r.below(4) {
            0 => 0,
            1 | 2 => r.below(5) as isize - 2,
            _ => r.below((3 * e + 1) as u64) as isize - (3 * e) / 2,
        };
    }
    off
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn shifts_match_scalar(shape in shape(6000), seed in any::<u64>()) {
        let s = Space::new(&shape).unwrap();
        let mut r = Rng::new(seed);
        let v: Vec<f32> = (0..s.len()).map(|_| r.f32_any()).collect();
        let m = Multi::from_slice(&s, &v).unwrap();
        let iv: Vec<i32> = (0..s.len()).map(|_| r.i32_any()).collect();
        let mi = Multi::from_slice(&s, &iv).unwrap();
        let bv = r.mask(s.len());
        let mb = Multi::from_slice(&s, &bv).unwrap();
        for _ in 0..4 {
            let off = offsets(&mut r, &s);
            for edge in [Edge::Wrap, Edge::Fill(-9.5)] {
                let want = reference(&s, &v, off, edge);
                let whole = m.shift(&off[..s.rank()], edge).to_vec();
                let fused = s.map(|c| c.shifted(&m, off, edge)).to_vec();
                for i in 0..s.len() {
                    prop_assert!(common::same_f32(whole[i], want[i]), "shift {:?} {:?} VP {}", off, edge, i);
                    prop_assert!(common::same_f32(fused[i], want[i]), "shifted {:?} {:?} VP {}", off, edge, i);
                }
            }
            let edge = Edge::Fill(i32::MIN);
            prop_assert_eq!(mi.shift(&off[..s.rank()], edge).to_vec(), reference(&s, &iv, off, edge));
            prop_assert_eq!(s.map(|c| c.shifted(&mi, off, edge)).to_vec(), reference(&s, &iv, off, edge));
            let edge = Edge::Fill(true);
            prop_assert_eq!(mb.shift(&off[..s.rank()], edge).to_vec(), reference(&s, &bv, off, edge));
            prop_assert_eq!(s.map(|c| c.shifted(&mb, off, Edge::Wrap)).to_vec(), reference(&s, &bv, off, Edge::Wrap));
        }
    }
}

#[test]
fn shifts_do_not_depend_on_threads() {
    let mut r = Rng::new(7);
    for shape in awkward_shapes().into_iter().chain([vec![300, 200], vec![1024, 40]]) {
        let base = Space::new(&shape).unwrap();
        let v: Vec<f32> = (0..base.len()).map(|_| r.f32_any()).collect();
        let off = offsets(&mut r, &base);
        let want = reference(&base, &v, off, Edge::Wrap);
        for t in [1, 2, 4] {
            let s = base.with_threads(t).unwrap();
            let m = Multi::from_slice(&s, &v).unwrap();
            let got = m.shift(&off[..s.rank()], Edge::Wrap).to_vec();
            assert!(got.iter().zip(&want).all(|(a, b)| common::same_f32(*a, *b)), "{shape:?} {t}");
        }
    }
}

#[test]
fn shift_of_a_shift_composes() {
    // Shifting by a then by b equals shifting by a + b under wrap-around.
    let s = Space::new_2d(13, 7).unwrap();
    let m = Multi::from_fn(&s, |i| i as i32);
    let ab = m.shift(&[2, -1], Edge::Wrap).shift(&[-5, 3], Edge::Wrap);
    assert_eq!(ab, m.shift(&[-3, 2], Edge::Wrap));
}

#[test]
fn a_neighbour_from_a_space_of_another_shape_is_refused() {
    // Same number of VPs, another shape: reading it in place would walk off its rows.
    let (a, b) = (multic::Space::new_2d(8, 4).unwrap(), multic::Space::new_2d(4, 8).unwrap());
    let other = multic::Multi::splat(&b, 1.0_f32);
    let nb = other.neighbor([1, 1, 0], multic::Edge::Fill(0.0));
    let err = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| a.map(|c| c.read(&nb))))
        .expect_err("another shape");
    let msg = err.downcast_ref::<&str>().copied().or(err.downcast_ref::<String>().map(String::as_str));
    assert_eq!(msg, Some("a shifted multi value belongs to a space of another shape"));
}
