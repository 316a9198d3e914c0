//! The fused-kernel forms on a space: [`Space::map`], [`Space::update`], [`Space::map_reduce`]
//! and [`Space::reduce`], each one [`Space::run`].

use super::{Ctx, Outputs, Reduction};
use crate::multi::{Elem, Multi};
use crate::space::Space;

impl Space {
    /// Runs a fused kernel over every chunk and collects its outputs into multi values.
    ///
    /// ```
    /// use multic::{Space, Vf32};
    /// let s = Space::new_1d(10)?;
    /// let x = s.map(|c| c.pcoord_f32(0));
    /// let y = s.map(|c| c.load(&x) * 2.0 + 1.0);
    /// assert_eq!(y.to_vec()[9], 19.0);
    /// # Ok::<(), multic::SpaceError>(())
    /// ```
    pub fn map<O: Outputs>(&self, f: impl Fn(&Ctx<'_>) -> O + Sync) -> O::Multi {
        self.run(
            (),
            &(),
            #[inline(always)]
            |c, ()| (f(c), ()),
        )
        .0
    }

    /// Runs a kernel that updates `m` in place, chunk by chunk.
    ///
    /// # Panics
    /// If `m` belongs to a space of another shape.
    pub fn update<T: Elem>(&self, m: &mut Multi<T>, f: impl Fn(&Ctx<'_>, &mut T::Lanes) + Sync) {
        assert!(m.space() == self, "update: the multi belongs to another space");
        self.run(
            m,
            &(),
            #[inline(always)]
            |c, slot| {
                f(c, slot);
                ((), ())
            },
        );
    }

    /// Runs a fused kernel and stores its output into an existing multi value (no allocation):
    /// the in-place counterpart of [`Space::map`] for one output.
    ///
    /// # Panics
    /// If `out` belongs to a space of another shape.
    pub fn map_into<T: Elem>(&self, out: &mut Multi<T>, f: impl Fn(&Ctx<'_>) -> T::Lanes + Sync) {
        self.update(
            out,
            #[inline(always)]
            |c, o| *o = f(c),
        );
    }

    /// Runs a kernel for its side effects on captured state only (no outputs); for a kernel whose
    /// result is a reduction, use [`Space::reduce`].
    pub fn for_each(&self, f: impl Fn(&Ctx<'_>) + Sync) {
        self.run(
            (),
            &(),
            #[inline(always)]
            |c, ()| {
                f(c);
                ((), ())
            },
        );
    }

    /// Runs a fused kernel that stores outputs and feeds a reduction in the same pass. The
    /// kernel returns `(outputs, input)`, where `input` is the reduction's per-chunk input
    /// (for the built-in reductions, a lane value and the mask of lanes that take part; the
    /// space's inactive tail lanes are removed automatically).
    pub fn map_reduce<O: Outputs, R: Reduction>(
        &self,
        red: &R,
        f: impl Fn(&Ctx<'_>) -> (O, R::Input) + Sync,
    ) -> (O::Multi, R::Output) {
        self.run(
            (),
            red,
            #[inline(always)]
            |c, ()| f(c),
        )
    }

    /// Runs a kernel whose only result is a reduction: `f` returns the reduction's per-chunk
    /// input.
    ///
    /// ```
    /// use multic::{Space, reduce::Sum};
    /// let s = Space::new_1d(100)?;
    /// let total = s.reduce(&Sum::<f32>::new(), |c| (c.pcoord_f32(0), c.active()));
    /// assert_eq!(total, 4950.0);
    /// # Ok::<(), multic::SpaceError>(())
    /// ```
    pub fn reduce<R: Reduction>(&self, red: &R, f: impl Fn(&Ctx<'_>) -> R::Input + Sync) -> R::Output {
        self.run(
            (),
            red,
            #[inline(always)]
            |c, ()| ((), f(c)),
        )
        .1
    }
}
