//! Cross-crate check of what the `tour` example shows, on awkward spaces: the masked kernel, the
//! shift and the reductions against plain scalar Rust, through the workspace's root package.

use multic_workspace::multic::reduce::{ArgMax, Sum};
use multic_workspace::multic::{Edge, Multi, Space, Vf32};

fn tour(dims: &[usize], threads: usize) {
    let space = Space::new(dims).unwrap().with_threads(threads).unwrap();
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
    assert_eq!(y.as_slice(), want.as_slice(), "{dims:?}");
    let right = x.shift(&[1], Edge::Wrap);
    let w = space.extent(0);
    assert!((0..space.len()).all(|i| right.as_slice()[i] == ((space.coord(i)[0] + 1) % w) as f32));
    let exact: f64 = want.iter().map(|&v| f64::from(v)).sum();
    let total = f64::from(y.reduce(&Sum::<f32>::new()));
    assert!((total - exact).abs() <= exact.abs() * 2f64.powi(-23) + 1e-6, "{dims:?}: {total} vs {exact}");
    let (best, at) = y.reduce(&ArgMax::<f32>::new()).unwrap();
    assert_eq!(best, want.iter().copied().fold(f32::NEG_INFINITY, f32::max));
    assert_eq!(want[at], best);
    assert_eq!(
        Multi::from_fn(&space, |i| space.coord(i)[0].is_multiple_of(2)).count(),
        (0..space.len()).filter(|&i| space.coord(i)[0].is_multiple_of(2)).count() as u64
    );
}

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
        tour(dims, threads);
    }
}

#[test]
fn isa_report_names_the_lanes() {
    let info = multic_workspace::multic::isa();
    assert_eq!(info.lanes, multic_workspace::multic::LANES);
    assert!(info.to_string().contains(&format!("x{}", info.lanes)));
}
