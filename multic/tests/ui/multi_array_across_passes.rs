// A multi array lives in registers within one pass: reading a reduction splits the kernel.
multic::kernel! {
    fn k(x: multi f32) -> multi f32 {
        let a = [x; 2];
        let s = (+= x);
        a[0] + s
    }
}

fn main() {}
