// A uni slice indexed by a uni value that is not a usize: a uni index is Rust's, so it is a
// usize (a gather's multi index is i32 or u32), and the error points at the index.
multic::kernel! {
    fn by_i32(t: uni &[f32], k: uni i32) -> multi f32 {
        t[k]
    }
    fn by_sum(t: uni &[f32], k: uni u32) -> multi f32 {
        t[k + 1]
    }
    fn by_float(t: uni &[f32], k: uni f32) -> multi f32 {
        t[k]
    }
    fn by_usize(t: uni &[f32], k: uni i32) -> multi f32 {
        t[k as usize] + t[0]
    }
}

fn main() {}
