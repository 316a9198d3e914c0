// A uni variable a uni loop writes inside a pass lives in that pass: using it after the pass
// ends (here, after a reduction splits the kernel) is refused.
multic::kernel! {
    fn k(x: multi f32) -> multi f32 {
        let a = [0.0; 4];
        let sp = 0;
        for i in 0..3 {
            a[sp] = x * (i as f32);
            sp += 1;
        }
        let s = (+= a[0]);
        x * s + (sp as f32)
    }
}

fn main() {}
