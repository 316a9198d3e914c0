// A shift is `[.]`, `[.+k]` or `[.-k]` per axis before a multi variable, or before
// `(name else fill)`.
multic::kernel! {
    fn f(t: multi f32) -> multi f32 {
        [.-1][.](t * 2.0)
    }
}

fn main() {}
