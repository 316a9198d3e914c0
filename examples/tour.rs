//! A tour of multic: a solution space set at run time, multi values, a fused kernel with masked
//! control flow, interprocessor shifts and reductions, each checked against plain scalar Rust.
//!
//! `cargo run --release --example tour -- [EXTENTS...] [--threads N]`

use std::process::ExitCode;

use multic::Space;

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
    println!("lanes: {}", multic::isa());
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
    let t = multic_workspace::tour(&space)?;
    println!("ok: masked kernel, shift by +1 along x (wrapping), every result equal to scalar Rust");
    println!("sum of y = {} (f64 reference {}, documented bound {:.3e})", t.sum, t.exact, t.bound);
    println!(
        "max of y = {} at VP {} (coordinate {:?})",
        t.argmax.0,
        t.argmax.1,
        &space.coord(t.argmax.1)[..space.rank()]
    );
    println!("VPs with even x: {} of {}", t.evens, space.len());
    Ok(())
}
