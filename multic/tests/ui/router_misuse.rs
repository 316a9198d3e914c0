// The router misused: gathers from what is not a slice or by a float, sends into a slice that is
// not mutable, with an operator that has no combining, from uni values only, or into a slice the
// same statement reads; sends into a uni value, a read-only multi parameter, a vector.
multic::kernel! {
    fn not_a_slice(i: multi i32, t: uni f32) -> multi f32 {
        t[i]
    }
    fn float_index(x: multi f32, t: uni &[f32]) -> multi f32 {
        t[x]
    }
    fn read_only(v: multi i32, h: uni &[u32]) {
        h[v] += 1;
    }
    fn minus(v: multi i32, h: uni &mut [f32]) {
        h[v] -= 1.0;
    }
    fn all_uni(v: multi i32, h: uni &mut [u32]) {
        h[0] += 1;
    }
    fn reads_what_it_sends(v: multi i32, h: uni &mut [u32]) {
        h[v] += h[v];
    }
    fn bool_sum(v: multi i32, h: uni &mut [bool]) {
        h[v] += true;
    }
    fn into_uni(v: multi i32, u: uni f32) {
        [v]u += 1.0;
    }
    fn into_read_only(v: multi i32, y: multi f32) {
        [v]y += 1.0;
    }
    fn into_vector(v: multi i32, p: mut multi Vec3) {
        [v]p = p;
    }
}

fn main() {}
