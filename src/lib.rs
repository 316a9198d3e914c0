//! Shared code for the workspace's top-level examples and integration tests.
//!
//! The real code lives in the `multic`, `multic-macros` and `raytrace` crates; this package owns
//! `examples/` and `tests/`, and holds the tour of the runtime that both the `tour` example and
//! its test run.
#![forbid(unsafe_code)]

pub use multic;

use multic::reduce::{ArgMax, Sum};
use multic::{Edge, Multi, Space, Vf32};

/// What the tour computed, each figure checked against plain scalar Rust.
#[derive(Clone, Debug, PartialEq)]
pub struct Tour {
    /// Sum of the masked kernel's output.
    pub sum: f32,
    /// The f64 reference sum.
    pub exact: f64,
    /// The documented error bound of the sum, plus the reference's own rounding.
    pub bound: f64,
    /// The maximum and the VP where it first occurs.
    pub argmax: (f32, usize),
    /// VPs whose x coordinate is even.
    pub evens: u64,
}

/// Runs the tour on `space`: a masked kernel (where x is even, `sqrt(x)`, elsewhere `-x`), a
/// shift by +1 along x with wrap-around, and reductions, each compared with scalar Rust.
///
/// # Errors
/// A line naming the first result that differs from the scalar reference.
pub fn tour(space: &Space) -> Result<Tour, String> {
    let x = space.map(|c| c.pcoord_f32(0));
    let y = space.map(|c| {
        let x = c.load(&x);
        let even = (c.pcoord(0) & 1).eq(0);
        let mut y = Vf32::splat(0.0);
        c.where_(even).assign(&mut y, x.sqrt());
        c.else_(even).assign(&mut y, -x);
        y
    });
    let want: Vec<f32> = (0..space.len())
        .map(|i| space.coord(i)[0] as f32)
        .map(|x| if (x as usize).is_multiple_of(2) { x.sqrt() } else { -x })
        .collect();
    check("masked kernel", y.as_slice() == want.as_slice())?;

    let right = x.shift(&[1], Edge::Wrap);
    let w = space.extent(0);
    check(
        "shift by +1 along x, wrapping",
        (0..space.len()).all(|i| right.as_slice()[i] == ((space.coord(i)[0] + 1) % w) as f32),
    )?;

    let sum = y.reduce(&Sum::<f32>::new());
    let exact: f64 = want.iter().map(|&v| f64::from(v)).sum();
    let abs: f64 = want.iter().map(|&v| f64::from(v).abs()).sum();
    let bound = exact.abs() * 2f64.powi(-24) + (72.0 + want.len() as f64) * 2f64.powi(-53) * abs;
    check("sum within the documented bound", (f64::from(sum) - exact).abs() <= bound)?;

    let argmax = y.reduce(&ArgMax::<f32>::new()).ok_or("empty space")?;
    let scalar_best = want.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let first = want.iter().position(|&v| v == scalar_best);
    check("argmax matches the scalar maximum", argmax.0 == scalar_best && Some(argmax.1) == first)?;

    let evens = Multi::from_fn(space, |i| space.coord(i)[0].is_multiple_of(2)).count();
    let scalar_evens = (0..space.len()).filter(|&i| space.coord(i)[0].is_multiple_of(2)).count() as u64;
    check("count of even x", evens == scalar_evens)?;
    Ok(Tour { sum, exact, bound, argmax, evens })
}

fn check(what: &str, ok: bool) -> Result<(), String> {
    if ok { Ok(()) } else { Err(format!("mismatch: {what}")) }
}
