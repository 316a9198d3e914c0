//! Object ids: what a primary ray found, as the SIMD phase hands it over and the frame keeps it.

/// What a pixel's primary ray found: no object, an object (its index in scene order), or, from
/// the SIMD phase only, nothing decided yet (the ray may meet an object the lanes do not take,
/// and the MIMD phase traces it in full).
///
/// Four bytes, as the kernels write it: an index as itself, none as -1, deferred as -2
/// ([`ObjectId::lane`], [`ObjectId::from_lane`]).
///
/// (`Zeroable` for a frame's storage in fresh zeroed memory, [`crate::render::Frame::unwritten`],
/// whose every pixel is written before it is read: zero is object 0.)
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, bytemuck::Zeroable)]
#[repr(transparent)]
pub struct ObjectId(i32);

impl ObjectId {
    /// No object.
    pub const NONE: ObjectId = ObjectId(-1);
    /// Left by the SIMD phase to the MIMD phase.
    pub const DEFERRED: ObjectId = ObjectId(-2);

    /// The object at `index` in scene order.
    ///
    /// # Panics
    /// When `index` does not fit an `i32` (scenes are refused long before that).
    #[inline]
    pub fn object(index: usize) -> ObjectId {
        ObjectId(i32::try_from(index).expect("an object index fits an i32"))
    }

    /// The object's index, or `None` for no object or a deferred one.
    #[inline]
    pub fn index(self) -> Option<usize> {
        usize::try_from(self.0).ok()
    }

    /// Whether an object was found.
    #[inline]
    pub fn is_object(self) -> bool {
        self.0 >= 0
    }

    /// Whether the SIMD phase left this pixel to the MIMD phase.
    #[inline]
    pub fn is_deferred(self) -> bool {
        self == ObjectId::DEFERRED
    }

    /// The id as the kernels write it (and as `.npy` id files store it).
    #[inline]
    pub const fn lane(self) -> i32 {
        self.0
    }

    /// The id a kernel wrote.
    ///
    /// # Panics
    /// When `v` is below -2: no kernel writes that.
    #[inline]
    pub fn from_lane(v: i32) -> ObjectId {
        assert!(v >= -2, "object id {v} is not an index, -1 (none) or -2 (deferred)");
        ObjectId(v)
    }
}

#[cfg(test)]
mod tests {
    use super::ObjectId;

    #[test]
    fn ids_round_trip_through_lanes() {
        let cases = [(ObjectId::NONE, -1, None, false), (ObjectId::DEFERRED, -2, None, true)];
        for (id, lane, index, deferred) in cases {
            assert_eq!(
                (id.lane(), id.index(), id.is_deferred(), id.is_object()),
                (lane, index, deferred, false)
            );
            assert_eq!(ObjectId::from_lane(lane), id);
        }
        for i in [0usize, 1, 7, i32::MAX as usize] {
            let id = ObjectId::object(i);
            assert_eq!(
                (id.lane() as usize, id.index(), id.is_deferred(), id.is_object()),
                (i, Some(i), false, true)
            );
            assert_eq!(ObjectId::from_lane(id.lane()), id);
        }
    }

    #[test]
    #[should_panic(expected = "object id -3")]
    fn a_lane_value_below_deferred_is_refused() {
        ObjectId::from_lane(-3);
    }
}
