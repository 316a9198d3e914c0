// Each axis of a shift starts with `.`: the VP's own coordinate.
multic::kernel! {
    fn f(t: multi f32) -> multi f32 {
        [-1][.]t
    }
}

fn main() {}
