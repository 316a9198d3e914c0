// The reduction operators are += -= *= /= &= |= ^= >?= <?=, written `(op= value)`.
multic::kernel! {
    fn f(x: multi f32) -> uni f32 {
        (%= x)
    }
}

fn main() {}
