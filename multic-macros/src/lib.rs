//! Procedural macros for multic's MultiC-like kernel language. Use them through `multic`
//! (`multic::kernel!`); the language is described in the workspace's `docs/LANGUAGE.md`.
//!
//! The stages follow serde_derive's: `ast` parses, `check` resolves names and types
//! (collecting every error with its span; the built-ins come from one table, `builtins`),
//! `plan` splits kernels into passes, `expand` generates Rust over `::multic::__private`.
#![forbid(unsafe_code)]

mod ast;
mod builtins;
mod check;
mod expand;
mod ir;
mod plan;

use proc_macro::TokenStream;
use quote::quote;

/// Defines data-parallel kernels in the multic language. See `multic::kernel!`.
#[proc_macro]
pub fn kernel(input: TokenStream) -> TokenStream {
    let kernels = syn::parse_macro_input!(input as ast::Kernels);
    let out = expand_all(&kernels);
    // For developers of the language: `MULTIC_EXPAND=1 cargo build` prints what kernels become.
    if std::env::var_os("MULTIC_EXPAND").is_some() {
        eprintln!("{out}");
    }
    out.into()
}

fn expand_all(kernels: &ast::Kernels) -> proc_macro2::TokenStream {
    let mut errors = Vec::new();
    let mut sigs = Vec::new();
    let all_names: Vec<String> = kernels.fns.iter().map(|k| k.name.to_string()).collect();
    let mut checked = Vec::new();
    for k in &kernels.fns {
        if k.params.iter().any(|p| p.name == "space") {
            let p = k.params.iter().find(|p| p.name == "space").unwrap();
            errors.push(syn::Error::new(p.name.span(), "`space` is the name of every kernel's first argument (the space it runs over): rename this parameter"));
        }
        let (kern, sig, errs) = check::check_kernel(k, &sigs, &all_names);
        let ok = errs.is_empty();
        errors.extend(errs);
        sigs.push(sig);
        checked.push((kern, ok));
    }
    let names: Vec<syn::Ident> = kernels.fns.iter().map(|k| k.name.clone()).collect();
    let mut out = proc_macro2::TokenStream::new();
    for ((kern, ok), src) in checked.iter().zip(&kernels.fns) {
        if *ok {
            let before = errors.len();
            let code = expand::kernel(src, kern, &names, &mut errors);
            if errors.len() == before {
                out.extend(code);
                continue;
            }
        }
        out.extend(fallback(src, kern));
    }
    for e in errors {
        out.extend(e.into_compile_error());
    }
    out
}

/// A kernel with errors still gets its signature, so that its callers do not add errors of
/// their own (thiserror's fallback does the same).
fn fallback(src: &ast::KernelFn, k: &ir::Kernel) -> proc_macro2::TokenStream {
    let ast::KernelFn { attrs, vis, name, .. } = src;
    let params: Vec<_> = k
        .params
        .iter()
        .zip(&src.params)
        .map(|(p, sp)| {
            let info = &k.vars[*p];
            let n = &sp.name;
            let t = match (&info.ty.el, info.param) {
                (ir::ElemTy::Known(e), Some(ir::ParamKind::In)) => {
                    let u = expand::uni_ty(*e);
                    quote!(&::multic::Multi<#u>)
                }
                (ir::ElemTy::Known(e), Some(ir::ParamKind::InOut)) => {
                    let u = expand::uni_ty(*e);
                    quote!(&mut ::multic::Multi<#u>)
                }
                (ir::ElemTy::Known(e), _) => expand::uni_ty(*e),
                (ir::ElemTy::Opaque(Some(t)), _) => t.clone(),
                _ => quote!(()),
            };
            quote!(#n: #t)
        })
        .collect();
    let ret = match &k.ret {
        None => quote!(),
        Some(tys) => {
            let ts: Vec<_> = tys
                .iter()
                .map(|t| match (&t.el, t.qual) {
                    (ir::ElemTy::Known(e), ir::Qualifier::Multi) => {
                        let u = expand::uni_ty(*e);
                        quote!(::multic::Multi<#u>)
                    }
                    (ir::ElemTy::Known(e), _) => expand::uni_ty(*e),
                    (ir::ElemTy::Opaque(Some(t)), _) => t.clone(),
                    _ => quote!(()),
                })
                .collect();
            if ts.len() == 1 { quote!(-> #(#ts)*) } else { quote!(-> (#(#ts),*)) }
        }
    };
    quote! {
        #(#attrs)*
        #[allow(unused_variables)]
        #vis fn #name(space: &::multic::Space, #(#params),*) #ret {
            ::core::unreachable!("this kernel did not compile")
        }
    }
}

#[cfg(test)]
mod tests {
    //! The macro never panics: random mixtures of the language's tokens (most of them wrong)
    //! either expand or produce compile errors.

    use proptest::prelude::*;

    const FRAGMENTS: &[&str] = &[
        "fn",
        "k",
        "(",
        ")",
        "{",
        "}",
        "[",
        "]",
        ".",
        "+",
        "-",
        "*",
        "/",
        "%",
        "=",
        "==",
        "<",
        ">",
        ">?=",
        "<?=",
        "+=",
        "-=",
        "&=",
        "|=",
        "^=",
        "&&",
        "||",
        "!",
        ",",
        ";",
        ":",
        "->",
        "multi",
        "uni",
        "mut",
        "f32",
        "i32",
        "bool",
        "Vec3",
        "f64",
        "u32",
        "let",
        "if",
        "else",
        "while",
        "for",
        "in",
        "..",
        "break",
        "continue",
        "return",
        "x",
        "y",
        "t",
        "1",
        "2.0",
        "true",
        "as",
        "sqrt",
        "select",
        "pcoord",
        "(+= x)",
        "[.-1]",
        "[.+1]",
        "[.]",
        "(t else 0.0)",
        "argmax",
        "vec3",
        "dot",
        "k(x)",
        "x.y",
        "x[0]",
        "&[f32]",
        "-> multi f32",
        "-> uni f32",
        "(x: multi f32)",
        "(x: mut multi f32, a: uni f32)",
        "EPS",
        "[0.0; 4]",
        "[x; N]",
        "a[0] = x;",
        "a[1] += 1.0;",
        "let a = [0.0; 2];",
    ];

    fn soup() -> impl Strategy<Value = String> {
        proptest::collection::vec(proptest::sample::select(FRAGMENTS), 0..40).prop_map(|v| v.join(" "))
    }

    /// A valid kernel with one fragment spliced in somewhere.
    fn spliced() -> impl Strategy<Value = String> {
        let base = "fn k(x: multi f32, a: uni f32) -> multi f32 { let y = [.-1](x else 0.0) + a; \
                    if y > 0.0 { y = y * 2.0; } let s = (+= y); while y < s { y += 1.0; } y / s }";
        (0..base.len(), proptest::sample::select(FRAGMENTS)).prop_map(move |(at, frag)| {
            let at = (0..=at).rev().find(|&i| base.is_char_boundary(i)).unwrap_or(0);
            format!("{} {} {}", &base[..at], frag, &base[at..])
        })
    }

    /// Expands `src`; whether it parsed as kernels and expanded without a compile error.
    fn expand(src: &str) -> bool {
        let Ok(ts) = src.parse::<proc_macro2::TokenStream>() else { return false };
        match syn::parse2::<crate::ast::Kernels>(ts) {
            Ok(k) => !crate::expand_all(&k).to_string().contains("compile_error"),
            Err(_) => false,
        }
    }

    #[test]
    fn the_unspliced_kernel_expands_without_errors() {
        let base = "fn k(x: multi f32, a: uni f32) -> multi f32 { let y = [.-1](x else 0.0) + a; \
                    if y > 0.0 { y = y * 2.0; } let s = (+= y); while y < s { y += 1.0; } y / s }";
        let ts: proc_macro2::TokenStream = base.parse().unwrap();
        let k = syn::parse2::<crate::ast::Kernels>(ts).unwrap();
        let out = crate::expand_all(&k).to_string();
        assert!(!out.contains("compile_error"), "{out}");
        assert!(out.contains("run"), "{out}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]
        #[test]
        fn random_tokens_never_panic(src in soup()) {
            expand(&format!("fn k(x: multi f32) -> multi f32 {{ {src} }}"));
            expand(&src);
        }

        #[test]
        fn spliced_kernels_never_panic(src in spliced()) {
            expand(&src);
        }

        #[test]
        fn splicing_whole_statements_keeps_most_kernels_parsing(n in 0usize..8) {
            // The generator is not vacuous: statements spliced at statement boundaries parse and
            // check without an error.
            let stmts = ["let z = x * a;", "y = sqrt(abs(y));", "if x > 1.0 { y = -y; }", "let c = count(x > 0.0);"];
            let body: String = (0..n).map(|i| stmts[i % stmts.len()]).collect::<Vec<_>>().join(" ");
            let src = format!("fn k(x: multi f32, a: uni f32) -> multi f32 {{ let y = x; {body} y }}");
            prop_assert!(expand(&src), "{}", src);
        }
    }
}
