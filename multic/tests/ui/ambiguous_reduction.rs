// `acc += x` with a multi `x` and an `acc` declared without a type: a reduction into a uni
// `acc`, or a per-VP sum? The declaration must say.
multic::kernel! {
    fn sum(x: multi f32) -> uni f32 {
        let acc = 0.0;
        acc += x;
        acc
    }
    fn per_vp(x: multi f32) -> multi f32 {
        let acc = 0.0;
        for k in 0..4 {
            acc += x * (k as f32);
        }
        acc
    }
}

fn main() {}
