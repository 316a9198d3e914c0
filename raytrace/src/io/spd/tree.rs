//! `tree`: a tree grown by Aono and Kunii's method (IEEE CG&A, May 1984): every branch, a cone
//! capped by a sphere, bears two smaller branches, each turned, shrunk and set on its parent's
//! tip, `size` times; the tree stands on a square green field under seven lights.

use super::Nff;
use crate::math::{Affine, V3};

/// The two children's branching angles (degrees from the parent's axis).
const BRANCH_ANGLE: [f64; 2] = [40.0, 25.0];
/// Their contractions (length against the parent's).
const CONTRACTION: [f64; 2] = [0.65, 0.70];
/// A child's thickness against its parent's, and the narrowing along a branch.
const DIAMETER: f64 = 0.67;
/// The second child's turn about the parent's axis past the first's (degrees).
const DIVERGENCE: f64 = 140.0;
/// A branch's base radius against its length.
const WIDTH_HEIGHT: f64 = 0.15;

/// The maps from a parent's frame to its children's: turned about x by the branching angle,
/// then about z by the divergence, shrunk, and moved to the parent's tip.
fn children() -> [Affine<f64>; 2] {
    [0, 1].map(|i| {
        let turn = if i == 0 { 90.0 } else { DIVERGENCE + 90.0 };
        let rotate = Affine::rotate(V3::new(0.0, 0.0, 1.0), turn)
            .after(&Affine::rotate(V3::new(1.0, 0.0, 0.0), BRANCH_ANGLE[i]));
        Affine::translate(V3::new(0.0, 0.0, 1.0)).after(&Affine::scale(CONTRACTION[i]).after(&rotate))
    })
}

/// The branch whose frame is `frame` (its axis the frame's unit z) and its descendants.
fn grow(out: &mut Nff, kids: &[Affine<f64>; 2], frame: &Affine<f64>, scale: f64, depth: u32) {
    let base = frame.point(V3::splat(0.0));
    let apex = frame.point(V3::new(0.0, 0.0, 1.0));
    let rb = scale * WIDTH_HEIGHT;
    out.cone(base, rb, apex, rb * DIAMETER);
    out.sphere(apex, rb * DIAMETER);
    if depth > 0 {
        for kid in kids {
            grow(out, kids, &frame.after(kid), scale * DIAMETER, depth - 1);
        }
    }
}

pub(super) fn generate(size: u32) -> String {
    let mut out = Nff::new(&format!("tree, size {size}"));
    out.view(V3::new(4.5, 0.4, 2.0), V3::new(0.0, 0.0, 1.5), V3::new(0.0, 0.0, 1.0), 45.0, 1.0);
    let lights = [
        [-5.0, 5.0, 50.0],
        [30.0, -30.0, 30.0],
        [-40.0, -30.0, 20.0],
        [10.0, 30.0, 40.0],
        [-30.0, 40.0, 10.0],
        [50.0, 25.0, 20.0],
        [-10.0, -60.0, 30.0],
    ];
    for l in lights {
        out.light(V3::of(l));
    }
    // The field: green.
    out.fill(V3::new(0.2, 0.7, 0.2), 1.0, 0.0, 0.0, 0.0, 0.0);
    out.polygon(
        &[[50.0, 50.0], [-50.0, 50.0], [-50.0, -50.0], [50.0, -50.0]].map(|[x, y]| V3::new(x, y, 0.0)),
    );
    // The tree: brown.
    out.fill(V3::new(0.55, 0.4, 0.2), 1.0, 0.0, 0.0, 0.0, 0.0);
    grow(&mut out, &children(), &Affine::identity(), 1.0, size);
    out.text
}
