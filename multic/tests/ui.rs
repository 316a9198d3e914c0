//! Compile-time errors of the kernel language: one case per class of mistake, each with the
//! messages rustc prints (committed `.stderr` files). `TRYBUILD=overwrite` regenerates them.

#[test]
fn kernel_language_errors() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*.rs");
}
