//! The traits every lane type implements: [`Lane`] (lane values of one element type) and
//! [`FlatLane`] (lanes stored as a flat slice of elements).

use core::fmt;

use super::{LANES, Vi32, Vmask};

/// A chunk of lane values of one element type: the register form of a [`crate::Multi`].
pub trait Lane: Copy + Send + Sync + Default + fmt::Debug + 'static {
    /// The element type of one lane.
    type Elem: Copy + Send + Sync + Default + fmt::Debug + PartialEq + 'static;
    /// All lanes equal to `e`.
    fn splat(e: Self::Elem) -> Self;
    /// Lanes from an array, lane 0 first.
    fn from_array(a: [Self::Elem; LANES]) -> Self;
    /// The lanes as an array, lane 0 first.
    fn to_array(self) -> [Self::Elem; LANES];
    /// Per lane, `if_true` where `mask` is set and `if_false` elsewhere.
    fn select(mask: Vmask, if_true: Self, if_false: Self) -> Self;
    /// Lane `i` (panics if `i >= LANES`).
    #[inline(always)]
    fn extract(self, i: usize) -> Self::Elem {
        self.to_array()[i]
    }
    /// Lane `i` read where the chunk is stored, without copying the chunk (panics if
    /// `i >= LANES`).
    #[inline(always)]
    fn get_lane(&self, i: usize) -> Self::Elem {
        self.extract(i)
    }
    /// Sets lane `i` where the chunk is stored, leaving the other lanes (panics if
    /// `i >= LANES`).
    #[inline(always)]
    fn set_lane(&mut self, i: usize, e: Self::Elem) {
        let mut a = self.to_array();
        a[i] = e;
        *self = Self::from_array(a);
    }
    /// Lanes from a function of the lane index.
    #[inline(always)]
    fn from_fn(f: impl FnMut(usize) -> Self::Elem) -> Self {
        Self::from_array(core::array::from_fn(f))
    }
    /// A copy of the chunk at `r`, as whole-register loads. (A plain copy of `wide`'s 64-byte
    /// vectors can go through the stack in two halves and stall on the reload.)
    #[inline(always)]
    fn load_ref(r: &Self) -> Self {
        *r
    }
}

/// A lane type whose memory layout is exactly `[Elem; LANES]`, so a run of chunks can be viewed as
/// a flat slice of elements (VP order).
///
/// # Safety
/// Implementors must be `#[repr(transparent)]` or `#[repr(C)]` over vectors whose layout is
/// `[Self::Elem; LANES]` with no padding, and every bit pattern must be valid.
pub unsafe trait FlatLane: Lane + bytemuck::Pod {
    /// The element as stored in memory (`bool` masks are stored as `i32` 0 / -1).
    type Stored: bytemuck::Pod + Copy + Send + Sync + PartialEq + fmt::Debug;
    /// Converts an element to its stored form.
    fn store_elem(e: Self::Elem) -> Self::Stored;
    /// Converts a stored element back.
    fn load_elem(s: Self::Stored) -> Self::Elem;
    /// Loads a chunk from the first `LANES` stored elements of `s` (unaligned).
    ///
    /// # Panics
    /// If `s` holds fewer than `LANES` elements.
    fn load_unaligned(s: &[Self::Stored]) -> Self;
    /// Lane `l` from `s[start + l]` where bit `l` of `bits` is set, and from `fill` elsewhere;
    /// lanes not selected are not read where they lie outside `s`, so `start` may lie outside
    /// `s`.
    ///
    /// # Panics
    /// If a selected lane's index lies outside `s`.
    #[inline(always)]
    fn load_masked(s: &[Self::Stored], start: isize, bits: u32, fill: Self) -> Self {
        let bits = bits & ((1_u64 << LANES) - 1) as u32;
        if bits == 0 {
            return fill;
        }
        if let Some(chunk) = usize::try_from(start).ok().and_then(|i| s.get(i..i + LANES)) {
            // Every lane's element lies inside `s`, the unselected ones too (a shifted read at a
            // row's end: the next row's values): one load and a select, vectors in every
            // backend, where a masked load is lane by lane in the dispatching one.
            return Vmask::from_bitmask(bits).select(Self::load_unaligned(chunk), fill);
        }
        let lo = start + bits.trailing_zeros() as isize;
        let hi = start + bits.ilog2() as isize;
        assert!(lo >= 0 && (hi as usize) < s.len(), "load_masked: lanes {lo}..={hi} outside 0..{}", s.len());
        // SAFETY: every selected lane lies in `lo..=hi`, inside `s`, as just checked.
        unsafe { Self::load_masked_unchecked(s.as_ptr().wrapping_offset(start), bits, fill) }
    }
    /// [`FlatLane::load_masked`] without the bounds check.
    ///
    /// # Safety
    /// `p + l` must be readable for every lane `l` selected by `bits`.
    unsafe fn load_masked_unchecked(p: *const Self::Stored, bits: u32, fill: Self) -> Self;
    /// Lane `l` from `*p.add(idx[l])` where bit `l` of `bits` is set, and from `fill`
    /// elsewhere: a gather. Lanes not selected are not read. The 32-bit lane types use the
    /// build's gather instruction (AVX-512F, AVX2); other types and builds go lane by lane.
    ///
    /// # Safety
    /// `idx[l]` must be non-negative and `p.add(idx[l])` readable for every selected lane `l`.
    #[inline(always)]
    unsafe fn gather_unchecked(p: *const Self::Stored, idx: Vi32, bits: u32, fill: Self) -> Self {
        let (i, f) = (idx.to_array(), fill.to_array());
        Self::from_fn(|l| {
            if bits >> l & 1 != 0 {
                // SAFETY: a selected lane; the caller guarantees its element is readable.
                Self::load_elem(unsafe { *p.add(i[l] as usize) })
            } else {
                f[l]
            }
        })
    }
    /// Stores lane `l` at `*p.add(idx[l])` for every lane `l` set in `bits`: a scatter. Where
    /// two selected lanes name one element, the higher lane's value is the one left. The 32-bit
    /// lane types use AVX-512F's scatter instruction; other types and builds go lane by lane.
    ///
    /// # Safety
    /// `idx[l]` must be non-negative and `p.add(idx[l])` writable for every selected lane `l`.
    #[inline(always)]
    unsafe fn scatter_unchecked(self, p: *mut Self::Stored, idx: Vi32, bits: u32) {
        let (i, v) = (idx.to_array(), self.to_array());
        for l in 0..LANES {
            if bits >> l & 1 != 0 {
                // SAFETY: a selected lane; the caller guarantees its element is writable.
                unsafe { *p.add(i[l] as usize) = Self::store_elem(v[l]) };
            }
        }
    }
}
