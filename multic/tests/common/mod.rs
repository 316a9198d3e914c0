//! Shared helpers for multic's tests: awkward shapes, random values with special cases, masks,
//! and comparison of lane results with scalar references.
#![allow(dead_code)]

use multic::{Multi, Space};
use proptest::prelude::*;

/// Extents that are awkward for 4, 8 and 16 lanes: 1, primes, powers of two and their
/// neighbours, and one larger than a block.
pub const AWKWARD: &[usize] = &[1, 2, 3, 5, 7, 8, 13, 15, 16, 17, 31, 33, 64, 97, 1025];

/// Shapes of rank 1 to 3 drawn from `AWKWARD`, at most `max_vps` VPs.
pub fn shape(max_vps: usize) -> impl Strategy<Value = Vec<usize>> {
    (1usize..=3)
        .prop_flat_map(|rank| proptest::collection::vec(proptest::sample::select(AWKWARD), rank))
        .prop_filter("too many VPs", move |s| s.iter().product::<usize>() <= max_vps)
}

/// Fixed shapes every determinism test covers, including 1 x N, N x 1 and multi-block spaces.
pub fn awkward_shapes() -> Vec<Vec<usize>> {
    vec![
        vec![1],
        vec![7],
        vec![17],
        vec![1021],
        vec![4099],
        vec![1, 37],
        vec![37, 1],
        vec![1, 1],
        vec![13, 17],
        vec![64, 33],
        vec![5, 7, 11],
        vec![3, 1, 1025],
        vec![101, 103],
    ]
}

/// A small deterministic generator (SplitMix64).
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed ^ 0x9e37_79b9_7f4a_7c15)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    pub fn below(&mut self, n: u64) -> u64 {
        self.next_u64() % n
    }
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn bool(&mut self, p: f64) -> bool {
        self.unit() < p
    }
    /// A float drawn from specials one time in eight, else log-uniform over many magnitudes
    /// with a random sign.
    pub fn f64_any(&mut self) -> f64 {
        const SPECIAL: &[f64] = &[
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            2.5,
            -2.5,
            f64::MIN_POSITIVE,
            1e-310,
            f64::MAX,
            3.0e9,
            -3.0e9,
        ];
        if self.below(8) == 0 {
            return SPECIAL[self.below(SPECIAL.len() as u64) as usize];
        }
        let mag = 10f64.powf(self.unit() * 24.0 - 12.0);
        if self.bool(0.5) { mag } else { -mag }
    }
    pub fn f32_any(&mut self) -> f32 {
        const SPECIAL: &[f32] = &[
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            2.5,
            -2.5,
            f32::MIN_POSITIVE,
            1e-40,
            f32::MAX,
            3.0e9,
            -3.0e9,
        ];
        if self.below(8) == 0 {
            return SPECIAL[self.below(SPECIAL.len() as u64) as usize];
        }
        let mag = 10f32.powf((self.unit() * 16.0 - 8.0) as f32);
        if self.bool(0.5) { mag } else { -mag }
    }
    pub fn i32_any(&mut self) -> i32 {
        match self.below(6) {
            0 => [i32::MIN, i32::MAX, 0, -1, 1][self.below(5) as usize],
            1 | 2 => self.below(200) as i32 - 100,
            _ => self.next_u64() as i32,
        }
    }
    pub fn u32_any(&mut self) -> u32 {
        match self.below(6) {
            0 => [u32::MAX, 0, 1, 1 << 31][self.below(4) as usize],
            1 | 2 => self.below(200) as u32,
            _ => self.next_u64() as u32,
        }
    }
    /// A mask whose density is itself random (all, none, sparse, dense).
    pub fn mask(&mut self, n: usize) -> Vec<bool> {
        let p = [0.0, 1.0, 0.05, 0.5, 0.95][self.below(5) as usize];
        (0..n).map(|_| self.bool(p)).collect()
    }
}

/// Same value: equal bits, or both NaN.
pub fn same_f32(a: f32, b: f32) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}
pub fn same_f64(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// Exact-ish sum of f64 values: Shewchuk's non-overlapping partials, added from the largest
/// (within one ulp of the exact sum). Returns NaN or infinity as IEEE addition would.
pub fn exact_sum(xs: impl IntoIterator<Item = f64>) -> f64 {
    let mut partials: Vec<f64> = Vec::new();
    let mut special = 0.0;
    for mut x in xs {
        if !x.is_finite() {
            special += x;
            continue;
        }
        let mut i = 0;
        for j in 0..partials.len() {
            let mut y = partials[j];
            if x.abs() < y.abs() {
                std::mem::swap(&mut x, &mut y);
            }
            let hi = x + y;
            let lo = y - (hi - x);
            if lo != 0.0 {
                partials[i] = lo;
                i += 1;
            }
            x = hi;
        }
        partials.truncate(i);
        partials.push(x);
    }
    if special != 0.0 || special.is_nan() {
        return special;
    }
    partials.iter().rev().fold(0.0, |acc, &p| acc + p)
}

// The documented association of the float reductions, written per VP without lanes (the
// references of tests/reductions.rs and tests/lang.rs).

use multic::BLOCK_VPS;

/// Virtual lanes of the canonical order.
pub const VLANES: usize = multic::reduce::REDUCE_LANES;

pub fn tree(v: &[f64], op: fn(f64, f64) -> f64, id: f64) -> f64 {
    match v.len() {
        0 => id,
        1 => v[0],
        n => {
            let mid = n.next_power_of_two() / 2;
            op(tree(&v[..mid], op, id), tree(&v[mid..], op, id))
        }
    }
}

pub fn neumaier(s: &mut f64, c: &mut f64, x: f64) {
    let t = *s + x;
    *c += if s.abs() >= x.abs() { (*s - t) + x } else { (x - t) + *s };
    *s = t;
}
pub fn finish(s: f64, c: f64) -> f64 {
    if s.is_finite() { s + c } else { s }
}

/// The documented association of `Sum<f32>`, written per VP without lanes.
pub fn canonical_sum_f32(v: &[f32], m: &[bool]) -> f32 {
    let (mut s, mut c) = (0.0, 0.0);
    for (bv, bm) in v.chunks(BLOCK_VPS).zip(m.chunks(BLOCK_VPS)) {
        let mut lanes = [0.0f64; VLANES];
        for (i, (&x, &a)) in bv.iter().zip(bm).enumerate() {
            lanes[i % VLANES] += if a { f64::from(x) } else { 0.0 };
        }
        neumaier(&mut s, &mut c, tree(&lanes, |a, b| a + b, 0.0));
    }
    finish(s, c) as f32
}

/// The documented association of `Sum<f64>`.
pub fn canonical_sum_f64(v: &[f64], m: &[bool]) -> f64 {
    fn pair_tree(s: &[f64], c: &[f64]) -> (f64, f64) {
        if s.len() == 1 {
            return (s[0], c[0]);
        }
        let mid = s.len() / 2;
        let (s1, c1) = pair_tree(&s[..mid], &c[..mid]);
        let (s2, c2) = pair_tree(&s[mid..], &c[mid..]);
        let (mut t, mut e) = (s1, c1 + c2);
        neumaier(&mut t, &mut e, s2);
        (t, e)
    }
    let (mut s, mut c) = (0.0, 0.0);
    for (bv, bm) in v.chunks(BLOCK_VPS).zip(m.chunks(BLOCK_VPS)) {
        let (mut ls, mut lc) = ([0.0f64; VLANES], [0.0f64; VLANES]);
        for (i, (&x, &a)) in bv.iter().zip(bm).enumerate() {
            neumaier(&mut ls[i % VLANES], &mut lc[i % VLANES], if a { x } else { 0.0 });
        }
        let (ps, pc) = pair_tree(&ls, &lc);
        neumaier(&mut s, &mut c, ps);
        c += pc;
    }
    finish(s, c)
}

/// The documented association of `Product` (f32 terms multiplied in f64).
pub fn canonical_product(v: &[f64], m: &[bool]) -> f64 {
    let mut p = 1.0;
    for (bv, bm) in v.chunks(BLOCK_VPS).zip(m.chunks(BLOCK_VPS)) {
        let mut lanes = [1.0f64; VLANES];
        for (i, (&x, &a)) in bv.iter().zip(bm).enumerate() {
            lanes[i % VLANES] *= if a { x } else { 1.0 };
        }
        p *= tree(&lanes, |a, b| a * b, 1.0);
    }
    p
}

// Helpers of the kernel-language tests (lang.rs, lang_arrays.rs).

/// Every awkward shape, on one thread and on two.
pub fn spaces() -> Vec<Space> {
    let mut out = Vec::new();
    for sh in awkward_shapes() {
        let s = Space::new(&sh).unwrap();
        out.push(s.with_threads(2).unwrap());
        out.push(s);
    }
    out
}

/// Values uniform in `lo..hi`.
pub fn random_f32(s: &Space, rng: &mut Rng, lo: f32, hi: f32) -> Multi<f32> {
    Multi::from_fn(s, |_| lo + (hi - lo) * rng.unit() as f32)
}

/// `got` equals `want` VP by VP, bit for bit (NaN equal to NaN).
pub fn assert_same(got: &[f32], want: &[f32], what: &str) {
    assert_eq!(got.len(), want.len());
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(same_f32(*g, *w), "{what}: VP {i}: got {g}, want {w}");
    }
}
