//! MultiC's reduction operators in the kernel language, over a 3-D space of awkward size: sums
//! (compensated: the same bits on every machine), products, minimum and maximum with the VP
//! where they occur, counts, and/or/xor.
//!
//! `cargo run --release --example reductions` prints each result and where the extremes are.

use multic::{Multi, Space};

multic::kernel! {
    /// A bowl-shaped field with a tilt: f(x, y, z) = (x - 18.3)^2 + 2 (y - 7.7)^2 - 3.1 z.
    pub fn field() -> multi f32 {
        let x = pcoord(0) as f32 - 18.3;
        let y = pcoord(1) as f32 - 7.7;
        x * x + 2.0 * y * y - 3.1 * (pcoord(2) as f32)
    }

    /// Sum, mean, minimum and maximum.
    pub fn summary(f: multi f32) -> (uni f32, uni f32, uni f32, uni f32) {
        let total = (+= f);
        let n = (+= (f == f));
        (total, total / (n as f32), (<?= f), (>?= f))
    }

    /// Where the extremes occur: (value, VP index), lowest index on ties.
    pub fn extremes(f: multi f32) -> (uni Option<(f32, usize)>, uni Option<(f32, usize)>) {
        (argmin(f), argmax(f))
    }

    /// Counts and bitwise reductions of the integer part.
    pub fn bits(f: multi f32) -> (uni u64, uni bool, uni bool, uni i32, uni i32, uni i32) {
        let k = f as i32;
        (count(f < 0.0), any(f > 500.0), all(f > -100.0), (&= k), (|= k), (^= k))
    }

    /// The product of a field near 1, and its reciprocal (`/=`).
    pub fn products(f: multi f32) -> (uni f32, uni f32) {
        let g = 1.0 + f * 0.00001;
        ((*= g), (/= g))
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("lanes: {}", multic::isa());
    let space = Space::new_3d(37, 23, 11)?;
    let f: Multi<f32> = field(&space);
    let (total, mean, lo, hi) = summary(&space, &f);
    println!("{} VPs on {:?}: sum {total}, mean {mean}, min {lo}, max {hi}", space.len(), space.extents());
    let (amin, amax) = extremes(&space, &f);
    if let (Some((vmin, imin)), Some((vmax, imax))) = (amin, amax) {
        println!("minimum {vmin} at VP {imin} = {:?}", space.coord(imin));
        println!("maximum {vmax} at VP {imax} = {:?}", space.coord(imax));
    }
    let (neg, big, above, and, or, xor) = bits(&space, &f);
    println!("{neg} negative; any above 500: {big}; all above -100: {above}");
    println!("integer parts: and {and:#x}, or {or:#x}, xor {xor:#x}");
    let (prod, recip) = products(&space, &f);
    println!("product of 1 + f/1e5: {prod}; its reciprocal: {recip}");
    // The same sum on one thread and on two: identical bits.
    let one = summary(&space.with_threads(1)?, &f.clone().on(&space.with_threads(1)?)).0;
    let two = summary(&space.with_threads(2)?, &f.clone().on(&space.with_threads(2)?)).0;
    println!("sum on 1 thread {one:e}, on 2 threads {two:e}: same bits: {}", one.to_bits() == two.to_bits());
    Ok(())
}
