// A uni variable written under multi control flow, and a uni loop left from inside a multi `if`.
multic::kernel! {
    fn flag(x: multi f32) -> uni i32 {
        let n: uni i32 = 0;
        if x > 0.0 {
            n = 1;
        }
        while x < 10.0 {
            x = x + 1.0;
            n += 1;
        }
        for i in 0..4 {
            if x > 3.0 { break; }
        }
        n
    }
}

fn main() {}
