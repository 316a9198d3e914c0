//! Conway's game of life on a torus, in the kernel language: each cell counts its eight
//! neighbours with shifts that wrap around the edges, and a reduction counts the living.
//!
//! `cargo run --release --example life` prints a glider and a blinker for a few generations,
//! then checks the glider's period: after 4 generations it has moved one cell down and right.

use multic::{Multi, Space};

multic::kernel! {
    /// One generation: a cell lives on with 2 or 3 neighbours and is born with 3.
    pub fn step(cells: mut multi i32) {
        let n = [.-1][.-1]cells + [.][.-1]cells + [.+1][.-1]cells
            + [.-1][.]cells + [.+1][.]cells
            + [.-1][.+1]cells + [.][.+1]cells + [.+1][.+1]cells;
        cells = select(n == 3 || (cells == 1 && n == 2), 1, 0);
    }

    /// `generations` steps, then the population: each step is a pass over the board (a shift
    /// needs the whole previous generation), run in a loop on the host.
    pub fn run(cells: mut multi i32, generations: uni usize) -> uni i32 {
        for g in 0..generations {
            let n = [.-1][.-1]cells + [.][.-1]cells + [.+1][.-1]cells
                + [.-1][.]cells + [.+1][.]cells
                + [.-1][.+1]cells + [.][.+1]cells + [.+1][.+1]cells;
            cells = select(n == 3 || (cells == 1 && n == 2), 1, 0);
        }
        (+= cells)
    }
}

/// A board with the given live cells.
pub fn board(space: &Space, live: &[(usize, usize)]) -> Multi<i32> {
    let mut m = Multi::splat(space, 0);
    for &(x, y) in live {
        m.set(space.linear([x, y, 0]), 1);
    }
    m
}

/// The board as text, `#` for a live cell.
pub fn picture(space: &Space, cells: &Multi<i32>) -> String {
    let v = cells.to_vec();
    let w = space.extent(0);
    v.chunks(w)
        .map(|row| row.iter().map(|&c| if c == 1 { '#' } else { '.' }).collect::<String>() + "\n")
        .collect()
}

pub const GLIDER: [(usize, usize); 5] = [(1, 0), (2, 1), (0, 2), (1, 2), (2, 2)];
pub const BLINKER: [(usize, usize); 3] = [(12, 5), (13, 5), (14, 5)];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("lanes: {}", multic::isa());
    let space = Space::new_2d(20, 10)?;
    let live: Vec<_> = GLIDER.iter().chain(&BLINKER).copied().collect();
    let mut cells = board(&space, &live);
    for g in 0..4 {
        println!("generation {g}: {} alive\n{}", cells.sum(), picture(&space, &cells));
        step(&space, &mut cells);
    }
    println!("generation 4: {} alive\n{}", cells.sum(), picture(&space, &cells));

    // The glider's period: 4 generations move it by (1, 1); the blinker's is 2.
    let moved: Vec<_> = GLIDER.iter().map(|&(x, y)| (x + 1, y + 1)).chain(BLINKER.iter().copied()).collect();
    let expected = board(&space, &moved);
    println!("after 4 generations the glider has moved by (1, 1): {}", cells == expected);

    // A long run on a bigger torus, with the population reduced at the end.
    let big = Space::new_2d(1000, 1000)?;
    let mut soup = Multi::from_fn(&big, |i| i32::from((i.wrapping_mul(2_654_435_761) >> 7) % 3 == 0));
    let start = std::time::Instant::now();
    let alive = run(&big, &mut soup, 100);
    println!(
        "1000 x 1000 random soup, 100 generations: {alive} alive ({:.1} ms, {} threads)",
        start.elapsed().as_secs_f64() * 1e3,
        big.threads()
    );
    Ok(())
}
