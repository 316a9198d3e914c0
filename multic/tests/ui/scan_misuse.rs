// Scans misused: of a uni value, under multi control flow, with an operator that has no scan,
// of a type that has none, and along an axis a space does not have.
multic::kernel! {
    fn of_uni(x: multi f32, u: uni f32) -> multi f32 {
        x + (+= u scan)
    }
    fn under_if(x: multi f32) -> multi f32 {
        let r = 0.0;
        if x > 0.0 {
            r = (+= x scan);
        }
        r
    }
    fn minus(x: multi f32) -> multi f32 {
        (-= x scan)
    }
    fn of_bool(b: multi bool) -> multi bool {
        (|= b scan)
    }
}
multic::kernel! {
    fn far_axis(x: multi f32) -> multi f32 {
        (+= x scan along 3)
    }
}

fn main() {}
