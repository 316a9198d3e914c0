//! The heat equation on a plate with cold edges, in the kernel language: an explicit 5-point
//! stencil written with shifts that read 0 beyond the border, and a reduction of the total heat
//! in the same pass.
//!
//! `cargo run --release --example heat` prints the total heat and the hottest point as the plate
//! cools, and a coarse map of the temperature.

use multic::{Multi, Space};

multic::kernel! {
    /// One explicit step, `t += alpha * laplacian(t)` (stable for alpha <= 1/4); returns the total
    /// heat after the step.
    pub fn step(t: mut multi f32, alpha: uni f32) -> uni f32 {
        let lap = [.-1][.](t else 0.0) + [.+1][.](t else 0.0)
            + [.][.-1](t else 0.0) + [.][.+1](t else 0.0) - 4.0 * t;
        t = t + alpha * lap;
        (+= t)
    }

    /// The hottest point's temperature.
    pub fn hottest(t: multi f32) -> uni f32 {
        (>?= t)
    }
}

/// A square plate of side `n`, cold but for a hot square in the middle.
pub fn plate(space: &Space) -> Multi<f32> {
    let (w, h) = (space.extent(0), space.extent(1));
    Multi::from_fn(space, |i| {
        let c = space.coord(i);
        let near = |v: usize, n: usize| v.abs_diff(n / 2) < n / 8;
        if near(c[0], w) && near(c[1], h) { 100.0 } else { 0.0 }
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("lanes: {}", multic::isa());
    let space = Space::new_2d(96, 96)?;
    let mut t = plate(&space);
    let alpha = 0.2;
    println!("step 0: total heat {:.1}, hottest {:.2}", t.sum(), hottest(&space, &t));
    for s in 1..=400 {
        let total = step(&space, &mut t, alpha);
        if s % 80 == 0 {
            println!("step {s}: total heat {total:.1}, hottest {:.2}", hottest(&space, &t));
        }
    }
    // A coarse map: one character per 8 x 8 cells, by temperature.
    let v = t.to_vec();
    let shades = [' ', '.', ':', '-', '=', '+', '*', '#', '%', '@'];
    let top = hottest(&space, &t);
    for by in 0..12 {
        let row: String = (0..12)
            .map(|bx| {
                let x = v[(by * 8 + 4) * 96 + bx * 8 + 4] / top;
                shades[((x * 9.0) as usize).min(9)]
            })
            .collect();
        println!("  {row}");
    }
    Ok(())
}
