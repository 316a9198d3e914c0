// A `continue` under a multi `if` in a uni loop that runs on the host (its body reduces): the
// lanes it takes out could not be carried from pass to pass.
multic::kernel! {
    fn host_loop(x: multi f32) -> uni f32 {
        let total: uni f32 = 0.0;
        for k in 0..4 {
            if x > (k as f32) {
                continue;
            }
            total = total + (+= x);
        }
        total
    }
}

fn main() {}
