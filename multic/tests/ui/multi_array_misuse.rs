// A multi array is read and written one element at a time (at a uni index, or at a per-VP
// multi i32 / u32 index for arrays of scalars), and is only made by a `let`.
multic::kernel! {
    fn k(x: multi f32, i: multi i32, p: multi Vec3) -> multi f32 {
        let a = [0.0; 4];
        a[i] = x;
        a[x] = x;
        let v = [p; 2];
        v[i] = p;
        let b = a;
        a = x;
        let c = [x; 2] + x;
        a[0] + c
    }
}

fn main() {}
