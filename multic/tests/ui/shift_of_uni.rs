// Shifts read another VP's value: a uni has none of its own to shift.
multic::kernel! {
    fn left(t: multi f32, k: uni f32) -> multi f32 {
        [.-1]k + t
    }
}

fn main() {}
