//! The execution engine: kernels run pass by pass, chunk by chunk, on registers.
//!
//! A kernel is a closure called once per chunk with a [`Ctx`]: it reads its inputs with
//! [`Ctx::load`] (or a neighbour's with [`Ctx::shifted`]), computes on lane values, and returns
//! its outputs (a lane value or a tuple of them), which the runtime stores into fresh
//! [`crate::Multi`]s ([`Outputs`]). Nothing is allocated inside the chunk loop, and each output is
//! written once, so a ten-statement kernel costs one read of its inputs and one write of its
//! outputs. [`crate::Space::run`] is one pass (in-place [`Updates`], outputs and a [`Reduction`]
//! at once): what the `kernel!` language generates, one call per pass, and what
//! [`crate::Space::map`], `update`, `map_reduce` and `reduce` are forms of.
//!
//! Blocks of [`crate::BLOCK_VPS`] VPs run on the space's threads; within a block the chunks run
//! in VP order on one thread (`walk.rs`).

mod ctx;
mod forms;
mod outputs;
mod pass;
mod walk;

pub use ctx::{Ctx, Neighbor};
pub use outputs::{OutBuf, Outputs};
pub use pass::{SharedChunks, Shifted, Updates, View, check_space, run_split, run_unsplit};

/// A reduction the runtime can run over a space, block by block.
///
/// Implement it to fuse a custom reduction into a kernel; the built-ins below cover MultiC's
/// operators. The runtime calls [`Reduction::init`] once per block, then
/// [`Reduction::accumulate`] for each chunk of the block in VP order (`slot` counts chunks from
/// 0 within the block), [`Reduction::finish_block`] at the block's end, and
/// [`Reduction::combine`] once with the partials of every block in block order.
pub trait Reduction: Sync {
    /// What a kernel hands over per chunk.
    type Input;
    /// Per-block state.
    type Acc: Send;
    /// A finished block.
    type Partial: Send;
    /// The uni result.
    type Output;
    /// A fresh accumulator.
    fn init(&self) -> Self::Acc;
    /// Adds one chunk. Implementations must ignore lanes outside `ctx.active()`.
    fn accumulate(&self, acc: &mut Self::Acc, slot: usize, ctx: &Ctx<'_>, input: Self::Input);
    /// Condenses a block.
    fn finish_block(&self, acc: Self::Acc) -> Self::Partial;
    /// Condenses all blocks, given in block order.
    fn combine(&self, partials: &[Self::Partial]) -> Self::Output;
}
