// Shifts written as other languages would: an offset left out, an axis without its `.`.
multic::kernel! {
    fn b(x: multi f32) -> multi f32 {
        [.+](x else 0.0)
    }
}
multic::kernel! {
    fn c(x: multi f32) -> multi f32 {
        [+1]x
    }
}

fn main() {}
