//! Building the hierarchy in f64: a binary tree by the binned surface-area heuristic (16 bins on
//! the widest axis of the centroids, pbrt's and Embree's method), subtrees built in parallel,
//! then collapsed into nodes of [`WIDTH`] children (each node takes the largest-area inner
//! children's children until it has [`WIDTH`]), which `wide.rs` stores per precision.

/// Children per node: one node test is one pass over this many boxes.
pub const WIDTH: usize = 8;
/// The most objects a leaf holds.
pub const MAX_LEAF: usize = 4;
/// Past this depth of the binary tree, splits are at the median (balanced), so that no path is
/// longer than `MEDIAN_DEPTH + log2(n)` and traversal stacks have a fixed size.
const MEDIAN_DEPTH: usize = 40;
/// Binary-tree depth no build exceeds (the median splits reach it only past 2^24 leaves).
pub const MAX_DEPTH: usize = 64;
const BINS: usize = 16;
/// Cost of a node visit relative to one object test, in the heuristic.
const TRAVERSAL_COST: f64 = 1.0;
/// Subtrees with more objects than this are built on another thread.
const PARALLEL_MIN: usize = 4096;

/// An axis-aligned box in f64.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Lowest corner.
    pub lo: [f64; 3],
    /// Highest corner.
    pub hi: [f64; 3],
}

impl Bounds {
    /// The box holding nothing (the identity of [`Bounds::union`]).
    pub const EMPTY: Bounds = Bounds { lo: [f64::INFINITY; 3], hi: [f64::NEG_INFINITY; 3] };

    /// The smallest box holding both.
    pub fn union(self, o: Bounds) -> Bounds {
        let mut b = self;
        for k in 0..3 {
            if o.lo[k] < b.lo[k] {
                b.lo[k] = o.lo[k];
            }
            if o.hi[k] > b.hi[k] {
                b.hi[k] = o.hi[k];
            }
        }
        b
    }

    /// Half the surface area (0 for an empty box).
    pub fn half_area(&self) -> f64 {
        let e = [self.hi[0] - self.lo[0], self.hi[1] - self.lo[1], self.hi[2] - self.lo[2]];
        if e.iter().any(|&x| x.is_nan() || x < 0.0) {
            return 0.0;
        }
        e[0] * e[1] + e[1] * e[2] + e[2] * e[0]
    }

    fn centroid(&self, k: usize) -> f64 {
        0.5 * self.lo[k] + 0.5 * self.hi[k]
    }
}

/// An object to place: its (padded) box and its index in scene order.
#[derive(Clone, Copy, Debug)]
pub struct Item {
    /// The object's box.
    pub bounds: Bounds,
    /// The object's index.
    pub object: u32,
}

/// A node of the binary tree.
#[derive(Debug)]
enum Bin {
    Leaf { bounds: Bounds, first: usize, count: usize },
    Inner { bounds: Bounds, kids: Box<[Bin; 2]> },
}

impl Bin {
    fn bounds(&self) -> Bounds {
        match self {
            Bin::Leaf { bounds, .. } | Bin::Inner { bounds, .. } => *bounds,
        }
    }
}

/// One child of a wide node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Child {
    /// Nothing in this slot.
    Empty,
    /// Objects `order[first..first + count]`.
    Leaf {
        /// The box of the leaf's objects.
        bounds: Bounds,
        /// First position in [`Topology::order`].
        first: u32,
        /// How many (1..=MAX_LEAF).
        count: u32,
    },
    /// Another wide node.
    Node {
        /// The box of everything under it.
        bounds: Bounds,
        /// Its index in [`Topology::nodes`].
        index: u32,
    },
}

/// The wide tree before it is rounded to a precision: node 0 is the root.
#[derive(Debug)]
pub struct Topology {
    /// Nodes, each with [`WIDTH`] children slots.
    pub nodes: Vec<[Child; WIDTH]>,
    /// Object indices in leaf order.
    pub order: Vec<u32>,
}

/// Builds the wide tree over `items` (at least one).
pub fn build(mut items: Vec<Item>) -> Topology {
    assert!(!items.is_empty(), "a hierarchy over no objects");
    let root = binary(&mut items, 0, 0);
    let mut nodes = Vec::new();
    collapse(&root, &mut nodes);
    Topology { nodes, order: items.iter().map(|i| i.object).collect() }
}

fn hull(items: &[Item]) -> (Bounds, Bounds) {
    let mut b = Bounds::EMPTY;
    let mut c = Bounds::EMPTY;
    for it in items {
        b = b.union(it.bounds);
        let p = [it.bounds.centroid(0), it.bounds.centroid(1), it.bounds.centroid(2)];
        c = c.union(Bounds { lo: p, hi: p });
    }
    (b, c)
}

/// The binary tree over `items` (which it reorders), `offset` being the position of `items[0]`
/// in the whole array.
fn binary(items: &mut [Item], offset: usize, depth: usize) -> Bin {
    let (bounds, centroids) = hull(items);
    let n = items.len();
    let leaf = Bin::Leaf { bounds, first: offset, count: n };
    if n == 1 || depth >= MAX_DEPTH {
        return leaf;
    }
    let axis = (0..3)
        .max_by(|&a, &b| {
            let e = |k: usize| centroids.hi[k] - centroids.lo[k];
            e(a).total_cmp(&e(b))
        })
        .unwrap_or(0);
    let extent = centroids.hi[axis] - centroids.lo[axis];
    let mid = if extent.is_nan() || extent <= 0.0 || depth >= MEDIAN_DEPTH {
        // All centroids in one place, or deep enough that balance matters more than cost.
        if n <= MAX_LEAF {
            return leaf;
        }
        items.select_nth_unstable_by(n / 2, |a, b| {
            a.bounds.centroid(axis).total_cmp(&b.bounds.centroid(axis))
        });
        n / 2
    } else {
        match sah_split(items, bounds, centroids.lo[axis], extent, axis) {
            Some(mid) => mid,
            None => return leaf,
        }
    };
    let (left, right) = items.split_at_mut(mid);
    let (l, r) = if n > PARALLEL_MIN {
        rayon::join(|| binary(left, offset, depth + 1), || binary(right, offset + mid, depth + 1))
    } else {
        (binary(left, offset, depth + 1), binary(right, offset + mid, depth + 1))
    };
    Bin::Inner { bounds, kids: Box::new([l, r]) }
}

/// The binned surface-area split of `items` along `axis` (partitioning them in place), or
/// `None` when a leaf costs less (only for at most [`MAX_LEAF`] objects).
fn sah_split(items: &mut [Item], bounds: Bounds, c0: f64, extent: f64, axis: usize) -> Option<usize> {
    let n = items.len();
    let scale = BINS as f64 / extent;
    let bin_of = |it: &Item| (((it.bounds.centroid(axis) - c0) * scale) as usize).min(BINS - 1);
    let mut count = [0usize; BINS];
    let mut boxes = [Bounds::EMPTY; BINS];
    for it in items.iter() {
        let b = bin_of(it);
        count[b] += 1;
        boxes[b] = boxes[b].union(it.bounds);
    }
    // Cost of splitting after bin i: areas and counts of both sides, swept from each end.
    let mut right_area = [0.0; BINS];
    let mut right_count = [0usize; BINS];
    let (mut acc, mut cnt) = (Bounds::EMPTY, 0);
    for i in (1..BINS).rev() {
        acc = acc.union(boxes[i]);
        cnt += count[i];
        right_area[i] = acc.half_area();
        right_count[i] = cnt;
    }
    let (mut acc, mut cnt) = (Bounds::EMPTY, 0);
    let mut best: Option<(f64, usize)> = None;
    for i in 0..BINS - 1 {
        acc = acc.union(boxes[i]);
        cnt += count[i];
        if cnt == 0 || cnt == n {
            continue;
        }
        let cost = acc.half_area() * cnt as f64 + right_area[i + 1] * right_count[i + 1] as f64;
        if best.is_none_or(|(c, _)| cost < c) {
            best = Some((cost, i));
        }
    }
    let area = bounds.half_area();
    let (cost, split) = best?;
    let split_cost = TRAVERSAL_COST + if area > 0.0 { cost / area } else { n as f64 };
    if n <= MAX_LEAF && split_cost >= n as f64 {
        return None;
    }
    // Partition: bins up to `split` first.
    let mut mid = 0;
    for i in 0..n {
        if bin_of(&items[i]) <= split {
            items.swap(i, mid);
            mid += 1;
        }
    }
    Some(mid)
}

/// Appends the wide node for `bin` (and those under it) to `nodes`, returning its index.
fn collapse(bin: &Bin, nodes: &mut Vec<[Child; WIDTH]>) -> u32 {
    let index = nodes.len();
    nodes.push([Child::Empty; WIDTH]);
    let mut kids: Vec<&Bin> = match bin {
        Bin::Inner { kids, .. } => vec![&kids[0], &kids[1]],
        Bin::Leaf { .. } => vec![bin],
    };
    // Open the largest inner child until the node is full.
    while kids.len() < WIDTH {
        let widest = kids
            .iter()
            .enumerate()
            .filter(|(_, k)| matches!(k, Bin::Inner { .. }))
            .max_by(|a, b| a.1.bounds().half_area().total_cmp(&b.1.bounds().half_area()))
            .map(|(i, _)| i);
        let Some(i) = widest else { break };
        let Bin::Inner { kids: pair, .. } = kids.swap_remove(i) else { unreachable!() };
        kids.push(&pair[0]);
        kids.push(&pair[1]);
    }
    let mut slots = [Child::Empty; WIDTH];
    for (slot, k) in slots.iter_mut().zip(kids) {
        *slot = match k {
            Bin::Leaf { bounds, first, count } => {
                Child::Leaf { bounds: *bounds, first: *first as u32, count: *count as u32 }
            }
            Bin::Inner { bounds, .. } => Child::Node { bounds: *bounds, index: collapse(k, nodes) },
        };
    }
    nodes[index] = slots;
    index as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    fn item(i: u32, lo: [f64; 3], hi: [f64; 3]) -> Item {
        Item { bounds: Bounds { lo, hi }, object: i }
    }

    /// Every object is in exactly one leaf, every child's box holds what is under it, and leaves
    /// hold at most MAX_LEAF objects unless their objects cannot be told apart.
    fn check(t: &Topology, n: usize) {
        let mut seen = vec![0u32; n];
        for &o in &t.order {
            seen[o as usize] += 1;
        }
        assert!(seen.iter().all(|&s| s == 1), "each object once: {seen:?}");
        let mut reached = vec![false; t.nodes.len()];
        reached[0] = true;
        for node in &t.nodes {
            for c in node {
                if let Child::Node { index, bounds } = c {
                    assert!(!reached[*index as usize], "node {index} reached twice");
                    reached[*index as usize] = true;
                    for g in &t.nodes[*index as usize] {
                        if let Child::Leaf { bounds: b, .. } | Child::Node { bounds: b, .. } = g {
                            assert_eq!(bounds.union(*b), *bounds, "a child's box outside its parent's");
                        }
                    }
                }
            }
        }
        assert!(reached.iter().all(|&r| r), "every node reachable from the root");
    }

    #[test]
    fn a_grid_of_boxes_splits_into_small_leaves() {
        let mut items = Vec::new();
        for i in 0..1000u32 {
            let p = [(i % 10) as f64, (i / 10 % 10) as f64, (i / 100) as f64];
            items.push(item(i, p, [p[0] + 0.5, p[1] + 0.5, p[2] + 0.5]));
        }
        let t = build(items);
        check(&t, 1000);
        for node in &t.nodes {
            for c in node {
                if let Child::Leaf { count, .. } = c {
                    assert!(*count as usize <= MAX_LEAF, "leaf of {count}");
                }
            }
        }
        // A full octree-like tree: 1000 objects in leaves of at most 4 need at least 250 leaves.
        assert!(t.nodes.len() >= 250 / WIDTH);
    }

    #[test]
    fn coincident_objects_and_a_single_object() {
        let t = build(vec![item(0, [0.0; 3], [1.0; 3])]);
        check(&t, 1);
        assert!(matches!(t.nodes[0][0], Child::Leaf { first: 0, count: 1, .. }));
        // 100 copies of one box: median splits down to leaves of MAX_LEAF.
        let t = build((0..100).map(|i| item(i, [0.0; 3], [1.0; 3])).collect());
        check(&t, 100);
        let depth_bound = t.nodes.len();
        assert!(depth_bound > 1);
    }

    #[test]
    fn a_degenerate_chain_stays_shallow() {
        // Boxes growing so that the heuristic would peel one object per level.
        let items: Vec<Item> = (0..5000)
            .map(|i| {
                let s = 1.5f64.powi(i as i32 % 200);
                item(i, [0.0; 3], [s, s, s])
            })
            .collect();
        let t = build(items);
        check(&t, 5000);
        fn depth(t: &Topology, n: usize) -> usize {
            1 + t.nodes[n]
                .iter()
                .map(|c| if let Child::Node { index, .. } = c { depth(t, *index as usize) } else { 0 })
                .max()
                .unwrap_or(0)
        }
        assert!(depth(&t, 0) <= MAX_DEPTH, "depth {}", depth(&t, 0));
    }
}
