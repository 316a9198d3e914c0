// A multi array is read and written one element at a time, at uni indices, and is only made by
// a `let`.
multic::kernel! {
    fn k(x: multi f32, i: multi i32) -> multi f32 {
        let a = [0.0; 4];
        a[i] = x;
        let b = a;
        a = x;
        let c = [x; 2] + x;
        a[0] + c
    }
}

fn main() {}
