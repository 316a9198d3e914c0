//! The tour of the runtime (what the `tour` example shows) on awkward spaces and thread counts.

use multic_workspace::multic::{LANES, Space};

#[test]
fn tour_on_awkward_spaces() {
    let cases: &[(&[usize], usize)] = &[
        (&[1], 1),
        (&[7], 3),
        (&[1000, 777], 2),
        (&[1, 33], 1),
        (&[33, 1], 2),
        (&[5, 3, 17], 4),
        (&[4099], 2),
    ];
    for &(dims, threads) in cases {
        let space = Space::new(dims).unwrap().with_threads(threads).unwrap();
        let t = multic_workspace::tour(&space).unwrap_or_else(|e| panic!("{dims:?}: {e}"));
        assert!((f64::from(t.sum) - t.exact).abs() <= t.bound);
    }
}

#[test]
fn isa_report_names_the_lanes() {
    let info = multic_workspace::multic::isa();
    // The lanes a chunk really holds: a space of 1 VP is one chunk.
    let s = Space::new_1d(1).unwrap();
    let per_chunk = multic_workspace::multic::Multi::splat(&s, 0_i32).as_flat().len();
    assert_eq!((info.lanes, LANES), (per_chunk, per_chunk));
    assert!(info.to_string().contains(&format!("x{per_chunk}")));
}
