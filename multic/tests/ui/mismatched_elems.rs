// Element types must match: no silent conversion between f32, i32, bool or f64.
multic::kernel! {
    fn mix(x: multi f32, i: multi i32, d: multi f64, b: multi bool) -> multi f32 {
        let a = x + i;
        let c: multi f32 = d;
        let e = b * 2;
        if x { a = 1.0; }
        x + sqrt(i)
    }
}

fn main() {}
