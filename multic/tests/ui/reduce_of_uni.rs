// Reductions fold the VPs' values: a uni value is not reduced, nor a reduction put under
// multi control.
multic::kernel! {
    fn total(x: multi f32, k: uni f32) -> uni f32 {
        let a = (+= k);
        let b: uni f32 = 0.0;
        b += k * 2.0; // uni += uni is plain arithmetic, not an error
        if x > 0.0 {
            let c = (+= x);
        }
        a + b
    }
}

fn main() {}
