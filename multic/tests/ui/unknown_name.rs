// Names are resolved in the kernel: variables, parameters, built-ins and earlier kernels.
multic::kernel! {
    fn f(x: multi f32) -> multi f32 {
        let y = x + z;
        w = 3.0;
        later(y) + sine(x)
    }
    fn later(x: multi f32) -> multi f32 {
        x
    }
}

fn main() {}
