// Operands that do not combine, with the fix named: an integer literal among floats, two
// integer types.
multic::kernel! {
    fn a(x: multi f32) -> multi f32 {
        x + 1
    }
    fn d(n: uni usize) -> uni i32 {
        let k: uni i32 = 3;
        k + n
    }
}

fn main() {}
