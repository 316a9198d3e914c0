// A shift needs every VP's value, so it cannot follow an assignment to its operand inside the
// same statement (here, a loop whose next iteration shifts what this one wrote).
multic::kernel! {
    fn f(t: multi f32) -> multi f32 {
        let u = t;
        while u < 10.0 {
            u = [.+1]u + 1.0;
        }
        u
    }
}

fn main() {}
