//! The hierarchy in a precision: nodes of [`WIDTH`] children whose boxes are stored as structure
//! of arrays (one slab test of all children is one pass over eight lanes, which LLVM turns into
//! vector instructions), and the two traversals a ray needs: the nearest hit, and any hit.
//!
//! **Conservative by construction**, so that the hierarchy changes no result of the exhaustive
//! search: every object's box is padded by [`PAD_ULPS`] ulps of the larger of its parameters'
//! magnitude and its box's (what its computed hits' rounding error is a few ulps of), and each
//! slab interval is widened by [`WIDEN_ULPS`] ulps of the distances and of the ray origin's
//! magnitude (what the slab test's own rounding error and the hit distances' are a few ulps
//! of). A box is skipped only when the ray's whole interval in it lies beyond the best hit so
//! far, or outside `tmin..tmax`: a computed hit a few ulps outside the true box is still found.

use super::build::{Bounds, Child, MAX_DEPTH, Topology, WIDTH};
use crate::geom::Ray;
use crate::math::Real;

/// Object boxes grow by this many ulps (of the precision) of their magnitude.
pub const PAD_ULPS: f64 = 64.0;
/// Slab intervals grow by this many ulps of their distances and the ray origin's magnitude.
pub const WIDEN_ULPS: f64 = 64.0;
/// Slots of a traversal stack kept in the stack frame; deeper entries spill to the heap (only
/// for trees far deeper than a balanced tree of the object count).
const INLINE_STACK: usize = 40;

/// The padded box of an object in precision `R`: `b` is its exact (f64) box and `scale` the
/// magnitude of its parameters.
pub fn padded<R: Real>(b: Bounds, scale: f64) -> Bounds {
    let mag = b.lo.iter().chain(&b.hi).fold(scale.abs(), |m, v| if v.abs() > m { v.abs() } else { m });
    let pad = PAD_ULPS * R::EPSILON.f64() * mag.max(1e-30);
    Bounds { lo: b.lo.map(|v| v - pad), hi: b.hi.map(|v| v + pad) }
}

/// One node: its children's boxes by axis and lane, and what each child is.
#[derive(Clone, Debug)]
struct Node<R> {
    lo: [[R; WIDTH]; 3],
    hi: [[R; WIDTH]; 3],
    /// An inner child's node index, or a leaf's first position in `order`.
    link: [u32; WIDTH],
    /// 0 for an inner child (or an empty slot, whose box is empty), else the leaf's size.
    count: [u32; WIDTH],
}

/// A wide bounding volume hierarchy over objects' boxes, in precision `R`.
#[derive(Clone, Debug)]
pub struct Wide<R> {
    nodes: Vec<Node<R>>,
    order: Vec<u32>,
}

/// A stack entry: a child to visit and where the ray enters its box.
#[derive(Clone, Copy)]
struct Entry<R> {
    near: R,
    link: u32,
    count: u32,
}

/// A traversal stack: [`INLINE_STACK`] entries in place, the rest (rarely any) on the heap.
struct Stack<R> {
    inline: [Entry<R>; INLINE_STACK],
    len: usize,
    spill: Vec<Entry<R>>,
}

impl<R: Real> Stack<R> {
    fn new() -> Self {
        let e = Entry { near: R::ZERO, link: 0, count: 0 };
        Stack { inline: [e; INLINE_STACK], len: 0, spill: Vec::new() }
    }
    #[inline]
    fn push(&mut self, e: Entry<R>) {
        if self.len < INLINE_STACK {
            self.inline[self.len] = e;
            self.len += 1;
        } else {
            self.spill.push(e);
        }
    }
    #[inline]
    fn pop(&mut self) -> Option<Entry<R>> {
        if let Some(e) = self.spill.pop() {
            return Some(e);
        }
        if self.len == 0 {
            return None;
        }
        self.len -= 1;
        Some(self.inline[self.len])
    }
}

/// What one ray brings to every box test: its origin, reciprocal direction, near planes and
/// widening.
#[derive(Clone, Copy, Debug)]
pub struct RayBoxes<R> {
    o: [R; 3],
    inv: [R; 3],
    /// Per axis, whether the near plane is the low one (direction not negative).
    lo_near: [bool; 3],
    /// `1 - c` and `1 + c` for the widening `c`, and `c` times the origin's magnitude.
    shrink: R,
    grow: R,
    slack: R,
}

impl<R: Real> RayBoxes<R> {
    /// The ray's terms.
    pub fn new(ray: &Ray<R>) -> Self {
        // A zero component becomes a huge finite reciprocal: the slab test stays free of
        // 0 * inf, and a ray parallel to a slab is inside it or not by its origin, as it should.
        let huge = Self::huge();
        let rcp = |d: R| if d == R::ZERO { huge } else { R::ONE / d };
        let c = Self::widen();
        RayBoxes {
            o: [ray.o.x, ray.o.y, ray.o.z],
            inv: [rcp(ray.d.x), rcp(ray.d.y), rcp(ray.d.z)],
            lo_near: [ray.d.x >= R::ZERO, ray.d.y >= R::ZERO, ray.d.z >= R::ZERO],
            shrink: R::ONE - c,
            grow: R::ONE + c,
            slack: c * ray.o.max_abs(),
        }
    }

    /// The widening's terms `(1 - c, 1 + c, c |o|)`, which depend only on the origin (the SIMD
    /// phase's clip of rays from the eye repeats them).
    pub fn widening(&self) -> (R, R, R) {
        (self.shrink, self.grow, self.slack)
    }

    /// The widening `c` of every ray's intervals: `WIDEN_ULPS` (64) ulps of the precision.
    pub fn widen() -> R {
        R::of(WIDEN_ULPS) * R::EPSILON
    }

    /// What stands in for the reciprocal of a zero direction component.
    pub fn huge() -> R {
        R::of(if R::EPSILON.f64() < 1e-10 { 1e300 } else { 1e30 })
    }

    /// The widened interval `(near, far)` of the ray inside the box `lo..hi`: the same
    /// arithmetic, operation for operation, as the node test's for one child, so that a box
    /// holding another gets an interval holding the other's.
    #[inline]
    pub fn interval(&self, lo: [R; 3], hi: [R; 3]) -> (R, R) {
        let (mut near, mut far) = (R::ZERO, R::ZERO);
        for k in 0..3 {
            let (np, fp) = if self.lo_near[k] { (lo[k], hi[k]) } else { (hi[k], lo[k]) };
            let a = (np - self.o[k]) * self.inv[k];
            let b = (fp - self.o[k]) * self.inv[k];
            if k == 0 {
                near = a;
                far = b;
            } else {
                near = if a > near { a } else { near };
                far = if b < far { b } else { far };
            }
        }
        (near * self.shrink - self.slack, far * self.grow + self.slack)
    }

    /// The widened entry distance into each child's box, and a mask of the children whose
    /// interval meets `tmin..=tmax`.
    #[inline]
    fn test(&self, n: &Node<R>, tmin: R, tmax: R) -> ([R; WIDTH], u32) {
        let mut near = [R::ZERO; WIDTH];
        let mut far = [R::ZERO; WIDTH];
        for k in 0..3 {
            let (np, fp) = if self.lo_near[k] { (&n.lo[k], &n.hi[k]) } else { (&n.hi[k], &n.lo[k]) };
            let (o, inv) = (self.o[k], self.inv[k]);
            for i in 0..WIDTH {
                let a = (np[i] - o) * inv;
                let b = (fp[i] - o) * inv;
                if k == 0 {
                    near[i] = a;
                    far[i] = b;
                } else {
                    near[i] = if a > near[i] { a } else { near[i] };
                    far[i] = if b < far[i] { b } else { far[i] };
                }
            }
        }
        let mut mask = 0u32;
        for i in 0..WIDTH {
            // Entry distances below zero need no widening (they are below tmin already).
            let lo = near[i] * self.shrink - self.slack;
            let hi = far[i] * self.grow + self.slack;
            near[i] = lo;
            let a = if lo > tmin { lo } else { tmin };
            let b = if hi < tmax { hi } else { tmax };
            mask |= u32::from(a <= b) << i;
        }
        (near, mask)
    }
}

impl<R: Real> Wide<R> {
    /// The wide tree with its boxes rounded to `R` (each box holds its f64 original: a
    /// rounding outward of at most half an ulp is within the objects' padding).
    pub fn new(t: &Topology) -> Wide<R> {
        let nodes = t
            .nodes
            .iter()
            .map(|slots| {
                let mut n = Node {
                    lo: [[R::INFINITY; WIDTH]; 3],
                    hi: [[-R::INFINITY; WIDTH]; 3],
                    link: [0; WIDTH],
                    count: [0; WIDTH],
                };
                for (i, c) in slots.iter().enumerate() {
                    let b = match *c {
                        Child::Empty => continue,
                        Child::Leaf { bounds, first, count } => {
                            (n.link[i], n.count[i]) = (first, count);
                            bounds
                        }
                        Child::Node { bounds, index } => {
                            n.link[i] = index;
                            bounds
                        }
                    };
                    for k in 0..3 {
                        n.lo[k][i] = R::of(b.lo[k]);
                        n.hi[k][i] = R::of(b.hi[k]);
                    }
                }
                n
            })
            .collect();
        debug_assert!(t.nodes.len() < u32::MAX as usize && MAX_DEPTH * WIDTH < 1 << 16);
        Wide { nodes, order: t.order.clone() }
    }

    /// How many nodes there are.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Bytes the nodes and the object order take.
    pub fn bytes(&self) -> usize {
        self.nodes.len() * size_of::<Node<R>>() + self.order.len() * 4
    }

    /// The nearest of `hit(object)` over the objects whose boxes the ray meets within
    /// `tmin..=best`, `best` being the distance to beat (with its object, for ties: on equal
    /// distances the lower index wins, as in scene order). Returns the improved best.
    #[inline]
    pub fn nearest<H>(
        &self,
        rb: &RayBoxes<R>,
        tmin: R,
        mut best: Option<(R, u32, H)>,
        mut hit: impl FnMut(u32) -> Option<(R, H)>,
    ) -> Option<(R, u32, H)> {
        let mut stack = Stack::new();
        stack.push(Entry { near: tmin, link: 0, count: 0 });
        while let Some(e) = stack.pop() {
            let bound = best.as_ref().map_or(R::INFINITY, |b| b.0);
            if e.near > bound {
                continue;
            }
            if e.count > 0 {
                for &object in &self.order[e.link as usize..(e.link + e.count) as usize] {
                    if let Some((t, h)) = hit(object)
                        && best.as_ref().is_none_or(|b| t < b.0 || (t == b.0 && object < b.1))
                    {
                        best = Some((t, object, h));
                    }
                }
                continue;
            }
            let node = &self.nodes[e.link as usize];
            let (near, mut mask) = rb.test(node, tmin, bound);
            // Push the children far to near, so the nearest is visited first.
            let mut kids = [(R::ZERO, 0usize); WIDTH];
            let mut k = 0;
            while mask != 0 {
                let i = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let mut j = k;
                while j > 0 && kids[j - 1].0 < near[i] {
                    kids[j] = kids[j - 1];
                    j -= 1;
                }
                kids[j] = (near[i], i);
                k += 1;
            }
            for &(near, i) in &kids[..k] {
                stack.push(Entry { near, link: node.link[i], count: node.count[i] });
            }
        }
        best
    }

    /// Appends to `out` every object whose box `keep(lo, hi)` accepts, descending only into
    /// nodes whose boxes it accepts (a conservative query: `keep` must accept every box that holds
    /// an accepted one).
    pub fn collect(&self, keep: impl Fn([R; 3], [R; 3]) -> bool, out: &mut Vec<u32>) {
        let mut stack = vec![0u32];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            for i in 0..WIDTH {
                let lo = [node.lo[0][i], node.lo[1][i], node.lo[2][i]];
                let hi = [node.hi[0][i], node.hi[1][i], node.hi[2][i]];
                // An empty slot's box is inside out.
                if lo[0] > hi[0] || !keep(lo, hi) {
                    continue;
                }
                let (link, count) = (node.link[i], node.count[i]);
                if count == 0 {
                    stack.push(link);
                } else {
                    out.extend_from_slice(&self.order[link as usize..(link + count) as usize]);
                }
            }
        }
    }

    /// An object whose box the ray meets within `tmin..=tmax` and for which `hit(object)` holds,
    /// if there is one (the first found).
    #[inline]
    pub fn any(&self, rb: &RayBoxes<R>, tmin: R, tmax: R, mut hit: impl FnMut(u32) -> bool) -> Option<u32> {
        let mut stack = Stack::new();
        stack.push(Entry { near: tmin, link: 0, count: 0 });
        while let Some(e) = stack.pop() {
            if e.count > 0 {
                let leaf = &self.order[e.link as usize..(e.link + e.count) as usize];
                if let Some(&o) = leaf.iter().find(|&&o| hit(o)) {
                    return Some(o);
                }
                continue;
            }
            let node = &self.nodes[e.link as usize];
            let (_, mut mask) = rb.test(node, tmin, tmax);
            while mask != 0 {
                let i = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                stack.push(Entry { near: R::ZERO, link: node.link[i], count: node.count[i] });
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn padding_grows_with_the_magnitude() {
        let b = Bounds { lo: [1e4, 0.0, 0.0], hi: [1e4 + 1.0, 1.0, 1.0] };
        let p = padded::<f32>(b, 0.0);
        let pad = 64.0 * f32::EPSILON as f64 * (1e4 + 1.0);
        assert_eq!(p.lo[0], 1e4 - pad);
        assert_eq!(p.hi[1], 1.0 + pad);
        // f64 pads by f64 ulps.
        assert!(padded::<f64>(b, 0.0).lo[0] > 1e4 - 1e-9);
    }
}
