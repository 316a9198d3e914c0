//! Code generation: each kernel becomes a Rust function over `::multic::__private` whose passes
//! are `Space::run` calls with the statements fused into one closure per pass.

use std::collections::{HashMap, HashSet};

use proc_macro2::{Span, TokenStream};
use quote::{format_ident, quote};
use syn::Ident;

use crate::ast::{self, BinOp, Elem, KernelFn, RedOp, UnOp};
use crate::ir::{ElemTy, GetAxis, IrExpr, IrKind, IrStmt, Kernel, ParamKind, Qualifier, RedKind, Ty};
use crate::plan::{self, Item, Planner};
mod expr;
mod pass;
mod stmt;

fn rt() -> TokenStream {
    quote!(::multic::__private)
}

pub fn lane_ty(e: Elem) -> TokenStream {
    let r = rt();
    match e {
        Elem::F32 => quote!(#r::Vf32),
        Elem::F64 => quote!(#r::Vf64),
        Elem::I32 => quote!(#r::Vi32),
        Elem::U32 => quote!(#r::Vu32),
        Elem::Bool => quote!(#r::Vmask),
        Elem::Vec3 => quote!(#r::Vec3v),
        Elem::DVec3 => quote!(#r::DVec3v),
        // Uni-only elements never reach lanes (the checker refuses them).
        Elem::Usize | Elem::U64 | Elem::I64 => quote!(()),
    }
}

pub fn uni_ty(e: Elem) -> TokenStream {
    match e {
        Elem::Vec3 => {
            let r = rt();
            quote!(#r::Vec3)
        }
        Elem::DVec3 => {
            let r = rt();
            quote!(#r::DVec3)
        }
        e => {
            let i = Ident::new(e.name(), Span::call_site());
            quote!(#i)
        }
    }
}

fn rust_ty(t: &Ty) -> TokenStream {
    match (&t.el, t.qual) {
        (ElemTy::Known(e), Qualifier::Multi) => lane_ty(*e),
        (ElemTy::Known(e), Qualifier::Uni) => uni_ty(*e),
        (ElemTy::Opaque(Some(t)), _) => t.clone(),
        _ => quote!(_),
    }
}

/// Where the code being generated runs.
#[derive(Clone)]
struct MaskScope {
    /// The current activity mask.
    mask: Ident,
    /// Whether the mask is the pass's whole active set (assignments need no select).
    full: bool,
    /// Enclosing loops, innermost last: `Some((alive, body))` for a multi loop.
    loops: Vec<Option<(Ident, Ident)>>,
}

pub struct Generator<'k> {
    k: &'k Kernel,
    names: &'k [Ident],
    homes: HashSet<usize>,
    fresh: usize,
    /// Inside a multi array element's assignment: the index variable of the element written.
    elem_ix: Option<Ident>,
    /// Inside one by a per-VP index: the element's current value, gathered.
    elem_cur: Option<Ident>,
    /// The activity mask each multi variable of the current pass was declared under.
    decl_mask: HashMap<usize, Ident>,
    /// The kernel's name, for run-time messages.
    kname: String,
    /// In the pass being generated: the slot that shows each shifted variable's chunks.
    views: HashMap<usize, Ident>,
}

impl<'k> Generator<'k> {
    fn id(&mut self, what: &str) -> Ident {
        self.fresh += 1;
        format_ident!("__{}{}", what, self.fresh)
    }

    /// A variable as a register (multi) or plain (uni) value.
    fn val(&self, v: usize) -> Ident {
        let info = &self.k.vars[v];
        let p = if info.ty.qual == Qualifier::Multi { "v" } else { "u" };
        format_ident!("{}{}_{}", p, v, info.name.to_string().trim_start_matches('_'))
    }

    /// Whether an assignment to `v` needs no select: every lane is active, or `v` was declared
    /// under the same mask. (A lane that mask has lost since, by `break` / `continue`, is
    /// inactive for the rest of the scope `v` lives in, so its value of `v` is never read; a
    /// nested `if` or loop has a mask of its own.)
    fn unmasked(&self, v: usize, cx: &MaskScope) -> bool {
        cx.full || self.decl_mask.get(&v) == Some(&cx.mask)
    }

    /// A multi variable's home in memory.
    fn home(&self, v: usize) -> Ident {
        format_ident!("h{}_{}", v, self.k.vars[v].name.to_string().trim_start_matches('_'))
    }

    /// How a run-time message names uni slice `v`.
    fn what(&self, v: usize) -> String {
        format!("`{}` in kernel `{}`", self.k.vars[v].name, self.kname)
    }

    /// `&Multi<T>` of a home.
    fn home_ref(&self, v: usize) -> TokenStream {
        let h = self.home(v);
        if self.k.vars[v].param.is_some() { quote!(&*#h) } else { quote!(&#h) }
    }
}

/// Most members a generated tuple has: the runtime's tuple traits (`Updates`, `Outputs`,
/// `Reduction`) go up to four; longer lists nest, the last member holding the rest.
const TUPLE_MAX: usize = 4;

/// `items` as one tuple (a pattern or an expression), nested past [`TUPLE_MAX`] members.
fn nested(items: &[TokenStream]) -> TokenStream {
    if items.len() <= TUPLE_MAX {
        quote!((#(#items,)*))
    } else {
        let (head, rest) = items.split_at(TUPLE_MAX - 1);
        let rest = nested(rest);
        quote!((#(#head,)* #rest,))
    }
}

/// The field path (`.3.1`) of member `i` of [`nested`]`(items)` with `n` items.
fn nested_path(mut i: usize, mut n: usize) -> TokenStream {
    let mut path = TokenStream::new();
    while n > TUPLE_MAX && i >= TUPLE_MAX - 1 {
        let last = syn::Index::from(TUPLE_MAX - 1);
        path.extend(quote!(.#last));
        i -= TUPLE_MAX - 1;
        n -= TUPLE_MAX - 1;
    }
    let idx = syn::Index::from(i);
    path.extend(quote!(.#idx));
    path
}

/// The host context (outside any pass).
fn host_cx() -> MaskScope {
    MaskScope { mask: format_ident!("__m0"), full: true, loops: Vec::new() }
}

fn reduction_obj(kind: RedKind, e: Elem, tiles: Option<&(TokenStream, TokenStream)>) -> TokenStream {
    let r = rt();
    let t = uni_ty(e);
    if let Some((tw, th)) = tiles {
        let op = match kind {
            RedKind::Count | RedKind::Op(RedOp::Add) => quote!(Sum),
            RedKind::Op(RedOp::Or) => quote!(Or),
            RedKind::Op(RedOp::And) => quote!(And),
            RedKind::Op(RedOp::Xor) => quote!(Xor),
            RedKind::Op(RedOp::Max) => quote!(Max),
            _ => quote!(Min),
        };
        return quote!(#r::per_tile::<#r::reduce::#op<#t>>(__space, (#tw) as usize, (#th) as usize));
    }
    let name = match kind {
        RedKind::Count => return quote!(#r::reduce::Count::new()),
        RedKind::ArgMax => "ArgMax",
        RedKind::ArgMin => "ArgMin",
        RedKind::Op(op) => match op {
            RedOp::Add => "Sum",
            RedOp::Sub => "Subtract",
            RedOp::Mul => "Product",
            RedOp::Div => "Divide",
            RedOp::And => "And",
            RedOp::Or => "Or",
            RedOp::Xor => "Xor",
            RedOp::Max => "Max",
            RedOp::Min => "Min",
        },
    };
    let n = format_ident!("{}", name);
    quote!(#r::reduce::#n::<#t>::new())
}

fn param_ty(t: &Ty, kind: ParamKind) -> TokenStream {
    match (&t.el, kind) {
        (ElemTy::Known(e), ParamKind::In) => {
            let u = uni_ty(*e);
            quote!(&::multic::Multi<#u>)
        }
        (ElemTy::Known(e), ParamKind::InOut) => {
            let u = uni_ty(*e);
            quote!(&mut ::multic::Multi<#u>)
        }
        _ => rust_ty(t),
    }
}

fn ret_ty(t: &Ty) -> TokenStream {
    match (&t.el, t.qual) {
        (ElemTy::Known(e), Qualifier::Multi) => {
            let u = uni_ty(*e);
            quote!(::multic::Multi<#u>)
        }
        _ => rust_ty(t),
    }
}

/// The Rust items for one checked kernel.
pub fn kernel(src: &KernelFn, k: &Kernel, names: &[Ident], errors: &mut Vec<syn::Error>) -> TokenStream {
    let mut planner = Planner { k, errors: Vec::new(), locals: HashSet::new() };
    let items = planner.plan(&k.body);
    errors.append(&mut planner.errors);
    let homes = plan::homes(k, &items);
    for &v in &homes {
        let info = &k.vars[v];
        if info.array.is_some() {
            let n = &info.name;
            errors.push(syn::Error::new(
                n.span(),
                format!("multi array `{n}` is used across a split into passes (a shift of a value assigned before it, a reduction read, or a kernel with passes of its own): a multi array lives in registers, within one pass; use it between the splits"),
            ));
        }
    }
    let mut g = Generator {
        k,
        names,
        homes,
        fresh: 0,
        elem_ix: None,
        elem_cur: None,
        decl_mask: HashMap::new(),
        kname: src.name.to_string(),
        views: HashMap::new(),
    };
    let r = rt();
    let KernelFn { attrs, vis, name, .. } = src;
    let mut params = Vec::new();
    let mut prologue = TokenStream::new();
    for (p, ast::Param { name: pname, .. }) in k.params.iter().zip(&src.params) {
        let info = &k.vars[*p];
        let kind = info.param.unwrap();
        let t = param_ty(&info.ty, kind);
        params.push(quote!(#pname: #t));
        if info.ty.is_multi() {
            let h = g.home(*p);
            let s = pname.to_string();
            prologue.extend(quote!(#r::check_space(__space, &*#pname, #s); let #h = #pname;));
        } else {
            let u = g.val(*p);
            prologue.extend(quote!(#[allow(unused_mut)] let mut #u = #pname;));
        }
    }
    let mut body = TokenStream::new();
    g.items(&items, &mut body);
    let results: Vec<TokenStream> = k
        .results
        .iter()
        .map(|v| {
            if k.vars[*v].ty.is_multi() {
                let h = g.home(*v);
                quote!(#h)
            } else {
                let u = g.val(*v);
                quote!(#u)
            }
        })
        .collect();
    let (ret, value) = match &k.ret {
        None => (quote!(), quote!()),
        Some(tys) if tys.len() == 1 => {
            let t = ret_ty(&tys[0]);
            (quote!(-> #t), quote!(#(#results)*))
        }
        Some(tys) => {
            let ts: Vec<_> = tys.iter().map(ret_ty).collect();
            (quote!(-> (#(#ts),*)), quote!((#(#results),*)))
        }
    };
    // Generated functions document what they check, after the user's own docs.
    let has_multi = k.params.iter().any(|p| k.vars[*p].ty.is_multi());
    let has_arrays = k.vars.iter().any(|v| v.array.is_some());
    let mut panics = TokenStream::new();
    if has_multi || has_arrays {
        panics.extend(quote!(#[doc = ""] #[doc = "# Panics"]));
    }
    if has_multi {
        panics
            .extend(quote!(#[doc = "If a multi argument belongs to a space of another shape than `space`."]));
    }
    if has_arrays {
        panics.extend(quote!(#[doc = "If a multi array is indexed out of its bounds."]));
    }
    let mut code = quote! {
        #(#attrs)*
        #panics
        #[allow(unused_mut, unused_variables, unused_parens, unreachable_code, clippy::all, clippy::pedantic)]
        #vis fn #name(space: &::multic::Space, #(#params),*) #ret {
            let __space: &::multic::Space = space;
            #prologue
            #body
            #value
        }
    };
    if k.elemental {
        code.extend(lanes_fn(&mut g, src, k));
    }
    code
}

/// The per-chunk form of an elemental kernel, which other kernels call inside their passes.
fn lanes_fn(g: &mut Generator<'_>, src: &KernelFn, k: &Kernel) -> TokenStream {
    let r = rt();
    let vis = &src.vis;
    let f = format_ident!("__multic_lanes_{}", src.name);
    let mut params = Vec::new();
    for p in &k.params {
        let info = &k.vars[*p];
        let n = g.val(*p);
        let t = rust_ty(&info.ty);
        params.push(quote!(#n: #t));
    }
    // Everything is in registers here.
    g.homes.clear();
    let cx = MaskScope { mask: format_ident!("__m0"), full: true, loops: Vec::new() };
    let mut body = TokenStream::new();
    g.stmts(&k.body, &cx, &mut body);
    let (ret, value) = match k.results.first() {
        Some(v) => {
            let t = rust_ty(&k.vars[*v].ty);
            let n = g.val(*v);
            (quote!(-> #t), quote!(#n))
        }
        None => (quote!(), quote!()),
    };
    quote! {
        #[doc(hidden)]
        #[inline(always)]
        #[allow(unused_mut, unused_variables, unused_parens, non_snake_case, clippy::all, clippy::pedantic)]
        #vis fn #f(__c: &#r::Ctx<'_>, __m0: #r::Vmask, #(#params),*) #ret {
            let __space: &::multic::Space = __c.space();
            #body
            #value
        }
    }
}

/// Whether a statement has a multi `if` or `while` in it (control flow under a mask).
fn masked(s: &IrStmt) -> bool {
    match s {
        IrStmt::If { cond, then, els } => {
            cond.ty.qual == Qualifier::Multi || then.iter().chain(els).any(masked)
        }
        IrStmt::While { cond, body } => cond.ty.qual == Qualifier::Multi || body.iter().any(masked),
        IrStmt::For { body, .. } => body.iter().any(masked),
        _ => false,
    }
}
