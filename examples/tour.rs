//! A tour of multic: a solution space set at run time, multi values, a fused kernel with masked
//! control flow, interprocessor shifts and reductions, each checked against plain scalar Rust.
//!
//! `cargo run --release --example tour -- [WIDTH HEIGHT] [--threads N]`

use std::process::ExitCode;

use multic::reduce::{ArgMax, Sum};
use multic::{Edge, Multi, Space, Vf32};

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("tour: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), String> {
    let mut dims = Vec::new();
    let mut threads = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--threads" {
            let n = args.next().ok_or("--threads needs a number")?;
            threads = Some(n.parse::<usize>().map_err(|e| format!("--threads {n}: {e}"))?);
        } else {
            dims.push(a.parse::<usize>().map_err(|e| format!("extent {a:?}: {e}"))?);
        }
    }
    if dims.is_empty() {
        dims = vec![1000, 777];
    }
    let info = multic::isa();
    println!("lanes: {info}");
    let mut space = Space::new(&dims).map_err(|e| e.to_string())?;
    if let Some(t) = threads {
        space = space.with_threads(t).map_err(|e| e.to_string())?;
    }
    println!(
        "space {:?}: {} VPs in {} chunks on {} threads, folding factor {} VPs per lane",
        space.extents(),
        space.len(),
        space.chunks(),
        space.threads(),
        space.folding_factor()
    );

    // A multi value from the VP coordinates, then a fused kernel with a masked branch:
    // where x is even, y = sqrt(x); elsewhere y = -x.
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
        .map(|x| if x % 2.0 == 0.0 { x.sqrt() } else { -x })
        .collect();
    check("masked kernel", y.as_slice() == want.as_slice())?;

    // Communication: every VP reads its right-hand neighbour, wrapping around.
    let right = x.shift(&[1], Edge::Wrap);
    let w = space.extent(0);
    let ok = (0..space.len()).all(|i| right.as_slice()[i] == ((space.coord(i)[0] + 1) % w) as f32);
    check("shift by +1 along x, wrapping", ok)?;

    // Reductions to uni values.
    let total = y.reduce(&Sum::<f32>::new());
    let exact: f64 = want.iter().map(|&v| f64::from(v)).sum();
    let abs: f64 = want.iter().map(|&v| f64::from(v).abs()).sum();
    // The documented bound, plus the f64 reference's own rounding (n u64 sum|y|).
    let bound = exact.abs() * 2f64.powi(-24) + (72.0 + want.len() as f64) * 2f64.powi(-53) * abs;
    println!("sum of y = {total} (f64 reference {exact}, bound {bound:.3e})");
    check("sum within the documented bound", (f64::from(total) - exact).abs() <= bound)?;
    let (best, at) = y.reduce(&ArgMax::<f32>::new()).ok_or("empty space")?;
    println!("max of y = {best} at VP {at} (coordinate {:?})", &space.coord(at)[..space.rank()]);
    let scalar_best = want.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    check("argmax matches the scalar maximum", best == scalar_best && want[at] == best)?;
    let evens = Multi::from_fn(&space, |i| space.coord(i)[0].is_multiple_of(2));
    println!("VPs with even x: {} of {}", evens.count(), space.len());
    Ok(())
}

fn check(what: &str, ok: bool) -> Result<(), String> {
    if ok {
        println!("ok: {what}");
        Ok(())
    } else {
        Err(format!("mismatch: {what}"))
    }
}
