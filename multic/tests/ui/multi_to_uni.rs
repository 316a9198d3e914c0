// A multi value where a uni is wanted, without a reduction: as a `let`, as a result, as an
// argument.
multic::kernel! {
    fn total(x: multi f32) -> uni f32 {
        let s: uni f32 = x * 2.0;
        x
    }
    fn scale(x: multi f32, k: uni f32) -> multi f32 {
        x * k
    }
    fn twice(x: multi f32) -> multi f32 {
        scale(x, x)
    }
}

fn main() {}
