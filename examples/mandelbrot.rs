//! The Mandelbrot set in the kernel language: a `while` on a multi condition runs each pixel's
//! iteration until that pixel escapes, with the finished pixels masked off, until none is left.
//!
//! `cargo run --release --example mandelbrot` prints the set as text and the total iterations.

use multic::{Multi, Space};

multic::kernel! {
    /// Iterations before `z = z^2 + c` leaves the disc of radius 2 (at most `max_it`), for the
    /// pixel grid over `[x0, x0 + w * dx] x [y0, y0 + h * dy]`.
    pub fn escape(x0: uni f32, y0: uni f32, dx: uni f32, dy: uni f32, max_it: uni i32) -> multi i32 {
        let cr = (pcoord(0) as f32) * dx + x0;
        let ci = (pcoord(1) as f32) * dy + y0;
        let zr = 0.0;
        let zi = 0.0;
        let n = 0;
        while zr * zr + zi * zi <= 4.0 {
            if n >= max_it { break; }
            let t = zr * zr - zi * zi + cr;
            zi = 2.0 * zr * zi + ci;
            zr = t;
            n += 1;
        }
        n
    }

    /// Total iterations, and how many pixels are in the set (never escaped).
    pub fn census(n: multi i32, max_it: uni i32) -> (uni i32, uni u64) {
        ((+= n), count(n == max_it))
    }
}

pub const MAX_IT: i32 = 500;

/// The view of the whole set on a `w` x `h` grid: (x0, y0, dx, dy).
pub fn view(w: usize, h: usize) -> (f32, f32, f32, f32) {
    (-2.2, -1.2, 3.2 / w as f32, 2.4 / h as f32)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("lanes: {}", multic::isa());
    let (w, h) = (78, 32);
    let space = Space::new_2d(w, h)?;
    let (x0, y0, dx, dy) = view(w, h);
    let n: Multi<i32> = escape(&space, x0, y0, dx, dy, MAX_IT);
    let v = n.to_vec();
    for row in v.chunks(w) {
        let line: String = row
            .iter()
            .map(|&k| match k {
                k if k == MAX_IT => '#',
                k if k > 20 => '+',
                k if k > 8 => '.',
                _ => ' ',
            })
            .collect();
        println!("{line}");
    }
    let (total, inside) = census(&space, &n, MAX_IT);
    println!("{w} x {h} pixels: {total} iterations, {inside} pixels in the set");

    let big = Space::new_2d(2048, 2048)?;
    let (x0, y0, dx, dy) = view(2048, 2048);
    let start = std::time::Instant::now();
    let n = escape(&big, x0, y0, dx, dy, MAX_IT);
    let ms = start.elapsed().as_secs_f64() * 1e3;
    let (total, inside) = census(&big, &n, MAX_IT);
    println!(
        "2048 x 2048 pixels: {total} iterations, {inside} in the set ({ms:.1} ms, {} threads)",
        big.threads()
    );
    Ok(())
}
