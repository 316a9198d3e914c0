//! Code generation: each kernel becomes a Rust function over `::multic::__private` whose passes
//! are `Space::run` calls with the statements fused into one closure per pass.

use std::collections::{HashMap, HashSet};

use proc_macro2::{Span, TokenStream};
use quote::{format_ident, quote};
use syn::Ident;

use crate::ast::{self, BinOp, Elem, KernelFn, RedOp, UnOp};
use crate::ir::{ElemTy, IrExpr, IrKind, IrStmt, Kernel, ParamKind, Qualifier, RedKind, Ty};
use crate::plan::{self, Item, Planner};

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
    /// The activity mask each multi variable of the current pass was declared under.
    decl_mask: HashMap<usize, Ident>,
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

    /// `&Multi<T>` of a home.
    fn home_ref(&self, v: usize) -> TokenStream {
        let h = self.home(v);
        if self.k.vars[v].param.is_some() { quote!(&*#h) } else { quote!(&#h) }
    }

    fn expr(&mut self, e: &IrExpr, cx: &MaskScope) -> TokenStream {
        let r = rt();
        match &e.k {
            IrKind::Float(l) => match &e.ty.el {
                ElemTy::Known(x @ (Elem::F32 | Elem::F64)) => {
                    // `1.` is a float literal, but `1.f32` is not: write `1.0f32`.
                    let digits = l.base10_digits();
                    let zero = if digits.ends_with('.') { "0" } else { "" };
                    let lit = syn::LitFloat::new(&format!("{digits}{zero}{}", x.name()), l.span());
                    quote!(#lit)
                }
                _ => quote!(#l),
            },
            IrKind::Int(l) => match &e.ty.el {
                ElemTy::Known(x) if x.is_int() || x.is_float() => {
                    let digits = l.base10_digits();
                    if x.is_float() {
                        let lit = syn::LitFloat::new(&format!("{digits}.0{}", x.name()), l.span());
                        quote!(#lit)
                    } else {
                        let lit = syn::LitInt::new(&format!("{digits}{}", x.name()), l.span());
                        quote!(#lit)
                    }
                }
                _ => quote!(#l),
            },
            IrKind::Bool(b) => quote!(#b),
            IrKind::Zero => quote!(::core::default::Default::default()),
            IrKind::Var(v) => {
                let i = self.val(*v);
                quote!(#i)
            }
            IrKind::Const(c) => quote!(#c),
            IrKind::Elem(v, Some(i)) => {
                let (a, i) = (self.val(*v), self.expr(i, cx));
                quote!(#a[(#i) as usize])
            }
            IrKind::Elem(v, None) => {
                let a = self.val(*v);
                let i = self.elem_ix.clone().expect("an element read without its assignment");
                quote!(#a[#i])
            }
            IrKind::Splat(inner) => {
                let v = self.expr(inner, cx);
                let lt = rust_ty(&e.ty);
                quote!(<#lt as #r::Lane>::splat(#v))
            }
            IrKind::Un(op, a) => {
                let a = self.expr(a, cx);
                match op {
                    UnOp::Neg => quote!((-(#a))),
                    UnOp::Not => quote!((!(#a))),
                }
            }
            IrKind::Bin(op, a, b) => {
                let multi = a.ty.is_multi() || b.ty.is_multi();
                let is_bool = a.ty.elem() == Some(Elem::Bool);
                let (a, b) = (self.expr(a, cx), self.expr(b, cx));
                if multi {
                    match op {
                        BinOp::Add => quote!((#a + #b)),
                        BinOp::Sub => quote!((#a - #b)),
                        BinOp::Mul => quote!((#a * #b)),
                        BinOp::Div => quote!((#a / #b)),
                        BinOp::Rem => quote!((#a % #b)),
                        BinOp::BitAnd | BinOp::And => quote!((#a & #b)),
                        BinOp::BitOr | BinOp::Or => quote!((#a | #b)),
                        BinOp::BitXor => quote!((#a ^ #b)),
                        BinOp::Eq if is_bool => quote!((!(#a ^ #b))),
                        BinOp::Ne if is_bool => quote!((#a ^ #b)),
                        BinOp::Lt => quote!((#a).lt(#b)),
                        BinOp::Le => quote!((#a).le(#b)),
                        BinOp::Gt => quote!((#a).gt(#b)),
                        BinOp::Ge => quote!((#a).ge(#b)),
                        BinOp::Eq => quote!((#a).eq(#b)),
                        BinOp::Ne => quote!((#a).ne(#b)),
                    }
                } else {
                    let o: TokenStream = op.token().parse().unwrap();
                    quote!((#a #o #b))
                }
            }
            IrKind::Cast(a, to) => {
                let multi = a.ty.is_multi();
                let from = rust_ty(&a.ty);
                let a = self.expr(a, cx);
                if multi {
                    let lt = lane_ty(*to);
                    quote!(<#from as #r::CastTo<#lt>>::cast_to(#a))
                } else {
                    let t = uni_ty(*to);
                    quote!(((#a) as #t))
                }
            }
            IrKind::Builtin(tr, m, args) => {
                let tr = format_ident!("{}", tr);
                let m = format_ident!("{}", m);
                let args: Vec<_> = args.iter().map(|a| self.expr(a, cx)).collect();
                quote!(#r::#tr::#m(#(#args),*))
            }
            IrKind::Vec3New(args) => {
                let args: Vec<_> = args.iter().map(|a| self.expr(a, cx)).collect();
                let double = e.ty.elem() == Some(Elem::DVec3);
                match (e.ty.is_multi(), double) {
                    (true, false) => quote!(#r::Vec3v::new(#(#args),*)),
                    (false, false) => quote!(#r::Vec3::new(#(#args),*)),
                    (true, true) => quote!(#r::DVec3v::new(#(#args),*)),
                    (false, true) => quote!(#r::DVec3::new(#(#args),*)),
                }
            }
            IrKind::Select(c, a, b) => {
                let (c, a, b) = (self.expr(c, cx), self.expr(a, cx), self.expr(b, cx));
                if e.ty.is_multi() {
                    let lt = rust_ty(&e.ty);
                    quote!(<#lt as #r::Lane>::select(#c, #a, #b))
                } else {
                    quote!((if #c { #a } else { #b }))
                }
            }
            IrKind::PCoord(a) => {
                let a = self.expr(a, cx);
                quote!(__c.pcoord((#a) as usize))
            }
            IrKind::VpIndex => quote!(__c.vp_index()),
            IrKind::Extent(a) => {
                let a = self.expr(a, cx);
                quote!(__space.extent((#a) as usize))
            }
            IrKind::Field(a, f) => {
                let a = self.expr(a, cx);
                quote!((#a).#f)
            }
            IrKind::Method(a, m, args) => {
                let a = self.expr(a, cx);
                let args: Vec<_> = args.iter().map(|a| self.expr(a, cx)).collect();
                quote!((#a).#m(#(#args),*))
            }
            IrKind::Index(a, i) => {
                let (a, i) = (self.expr(a, cx), self.expr(i, cx));
                quote!((#a)[#i])
            }
            IrKind::Shift { var, offsets, fill } => {
                let h = self.home_ref(*var);
                let mut offs = Vec::new();
                for a in 0..3 {
                    offs.push(match offsets.get(a) {
                        Some(Some((neg, amount))) => {
                            let amt = match &amount.k {
                                IrKind::Int(l) => {
                                    let lit =
                                        syn::LitInt::new(&format!("{}isize", l.base10_digits()), l.span());
                                    quote!(#lit)
                                }
                                _ => {
                                    let a = self.expr(amount, cx);
                                    quote!(((#a) as isize))
                                }
                            };
                            if *neg { quote!(-#amt) } else { amt }
                        }
                        _ => quote!(0isize),
                    });
                }
                let edge = match fill {
                    Some(f) => {
                        let f = self.expr(f, cx);
                        quote!(#r::Edge::Fill(#f))
                    }
                    None => quote!(#r::Edge::Wrap),
                };
                quote!(__c.shifted(#h, [#(#offs),*], #edge))
            }
            // Both are whole statements (see `stmt`).
            IrKind::Reduce { .. } | IrKind::HostCall { .. } => quote!(::core::unreachable!()),
            IrKind::Call { kernel, args } => {
                let f = format_ident!("__multic_lanes_{}", self.names[*kernel]);
                let m = &cx.mask;
                let args: Vec<_> = args.iter().map(|a| self.expr(a, cx)).collect();
                quote!(#f(__c, #m, #(#args),*))
            }
        }
    }

    /// A call of a kernel with passes of its own, from host code: multi arguments by reference
    /// to their homes.
    fn host_call(&mut self, kernel: usize, args: &[IrExpr], inout: &[bool], cx: &MaskScope) -> TokenStream {
        let f = &self.names[kernel];
        let mut vals = Vec::new();
        for (a, io) in args.iter().zip(inout) {
            vals.push(match (&a.k, io) {
                (IrKind::Var(v), true) => {
                    let h = self.home(*v);
                    if self.k.vars[*v].param.is_some() { quote!(&mut *#h) } else { quote!(&mut #h) }
                }
                (IrKind::Var(v), false) if self.k.vars[*v].ty.is_multi() => self.home_ref(*v),
                _ => self.expr(a, cx),
            });
        }
        quote!(#f(__space, #(#vals),*))
    }

    /// Statements inside a pass (per chunk).
    fn stmts(&mut self, stmts: &[IrStmt], cx: &MaskScope, out: &mut TokenStream) {
        for s in stmts {
            self.stmt(s, cx, out);
            // A `break` / `continue` inside took lanes out of the loop: narrow this level too.
            if let Some(Some((_, body))) = cx.loops.last()
                && *body != cx.mask
                && escapes(s)
            {
                let m = &cx.mask;
                out.extend(quote!(#m = #m & #body;));
            }
        }
    }

    fn stmt(&mut self, s: &IrStmt, cx: &MaskScope, out: &mut TokenStream) {
        let r = rt();
        match s {
            IrStmt::Let(v, IrExpr { k: IrKind::HostCall { kernel, args, inout }, .. }) => {
                let call = self.host_call(*kernel, args, inout, cx);
                let name = if self.k.vars[*v].ty.is_multi() { self.home(*v) } else { self.val(*v) };
                out.extend(quote!(#[allow(unused_mut)] let mut #name = #call;));
            }
            IrStmt::Eval(IrExpr { k: IrKind::HostCall { kernel, args, inout }, .. }) => {
                let call = self.host_call(*kernel, args, inout, cx);
                out.extend(quote!(#call;));
            }
            IrStmt::Let(v, e) => {
                let name = self.val(*v);
                if let IrKind::Reduce { operand, .. } = &e.k {
                    let val = self.expr(operand, cx);
                    let m = &cx.mask;
                    out.extend(quote!(let #name = (#val, #m);));
                    return;
                }
                let val = self.expr(e, cx);
                let t = rust_ty(&self.k.vars[*v].ty);
                self.decl_mask.insert(*v, cx.mask.clone());
                if let Some(len) = &self.k.vars[*v].array {
                    out.extend(quote!(let mut #name: [#t; #len] = [#val; #len];));
                } else {
                    out.extend(quote!(let mut #name: #t = #val;));
                }
            }
            IrStmt::SetElem(v, i, e) => {
                let (name, ix) = (self.val(*v), self.id("ix"));
                let i = self.expr(i, cx);
                let saved = self.elem_ix.replace(ix.clone());
                let val = self.expr(e, cx);
                self.elem_ix = saved;
                let t = rust_ty(&self.k.vars[*v].ty);
                let store = if self.unmasked(*v, cx) {
                    quote!(#name[#ix] = #val;)
                } else {
                    let m = &cx.mask;
                    quote!(#name[#ix] = <#t as #r::Lane>::select(#m, #val, #name[#ix]);)
                };
                out.extend(quote!({ let #ix: usize = (#i) as usize; #store }));
            }
            IrStmt::Assign(v, e) => {
                let name = self.val(*v);
                let val = self.expr(e, cx);
                if self.k.vars[*v].ty.is_multi() && !self.unmasked(*v, cx) {
                    let m = &cx.mask;
                    let t = rust_ty(&self.k.vars[*v].ty);
                    out.extend(quote!(#name = <#t as #r::Lane>::select(#m, #val, #name);));
                } else {
                    out.extend(quote!(#name = #val;));
                }
            }
            IrStmt::Eval(e) => {
                let val = self.expr(e, cx);
                out.extend(quote!(let _ = #val;));
            }
            IrStmt::If { cond, then, els } => {
                let c = self.expr(cond, cx);
                if cond.ty.is_multi() {
                    let (cv, mt, me) = (self.id("cond"), self.id("m"), self.id("m"));
                    let m = &cx.mask;
                    let mut tb = TokenStream::new();
                    self.stmts(
                        then,
                        &MaskScope { mask: mt.clone(), full: false, loops: cx.loops.clone() },
                        &mut tb,
                    );
                    let mut eb = TokenStream::new();
                    self.stmts(
                        els,
                        &MaskScope { mask: me.clone(), full: false, loops: cx.loops.clone() },
                        &mut eb,
                    );
                    // A branch is skipped when no lane of the chunk takes it, unless it is so short
                    // that its selects cost less than a (mispredicted) test.
                    let guard = |b: &[IrStmt], body: TokenStream, m: &Ident| {
                        if worth_skipping(b) { quote!(if #m.any() { #body }) } else { body }
                    };
                    let tg = guard(then, tb, &mt);
                    let mut code = quote! {
                        let #cv: #r::Vmask = #c;
                        #[allow(unused_mut)]
                        let mut #mt = #m & #cv;
                        #tg
                    };
                    if !els.is_empty() {
                        let eg = guard(els, eb, &me);
                        code.extend(quote! {
                            #[allow(unused_mut)]
                            let mut #me = #m.and_not(#cv);
                            #eg
                        });
                    }
                    out.extend(quote!({ #code }));
                } else {
                    let mut tb = TokenStream::new();
                    self.stmts(then, cx, &mut tb);
                    let mut eb = TokenStream::new();
                    self.stmts(els, cx, &mut eb);
                    out.extend(quote!(if #c { #tb } else { #eb }));
                }
            }
            IrStmt::While { cond, body } => {
                if cond.ty.is_multi() {
                    let (alive, bm) = (self.id("alive"), self.id("body"));
                    let m = &cx.mask;
                    let mut loops = cx.loops.clone();
                    loops.push(Some((alive.clone(), bm.clone())));
                    let c = self.expr(cond, cx);
                    let mut bb = TokenStream::new();
                    self.stmts(body, &MaskScope { mask: bm.clone(), full: false, loops }, &mut bb);
                    out.extend(quote! {{
                        let mut #alive: #r::Vmask = #m;
                        loop {
                            #alive = #alive & #c;
                            if !#alive.any() { break; }
                            #[allow(unused_mut)]
                            let mut #bm = #alive;
                            #bb
                        }
                    }});
                } else {
                    let c = self.expr(cond, cx);
                    let mut loops = cx.loops.clone();
                    loops.push(None);
                    let mut bb = TokenStream::new();
                    self.stmts(body, &MaskScope { loops, ..cx.clone() }, &mut bb);
                    out.extend(quote!(while #c { #bb }));
                }
            }
            IrStmt::For { var, lo, hi, body } => {
                let (l, h) = (self.expr(lo, cx), self.expr(hi, cx));
                let name = self.val(*var);
                let mut loops = cx.loops.clone();
                loops.push(None);
                let mut bb = TokenStream::new();
                self.stmts(body, &MaskScope { loops, ..cx.clone() }, &mut bb);
                out.extend(quote!(for #name in (#l)..(#h) { #bb }));
            }
            IrStmt::Break | IrStmt::Continue => match cx.loops.last() {
                Some(Some((alive, body))) => {
                    let m = &cx.mask;
                    let none = quote!(#r::Vmask::none_set());
                    if matches!(s, IrStmt::Break) {
                        out.extend(quote!(#alive = #alive.and_not(#m);));
                    }
                    if *body == *m {
                        out.extend(quote!(#body = #none;));
                    } else {
                        out.extend(quote!(#body = #body.and_not(#m); #m = #none;));
                    }
                }
                _ => out.extend(if matches!(s, IrStmt::Break) { quote!(break;) } else { quote!(continue;) }),
            },
        }
    }

    /// One pass: a `Space::run` with the statements fused into its closure.
    fn pass(&mut self, stmts: &[&IrStmt], out: &mut TokenStream) {
        let r = rt();
        // What the pass does with each home.
        let mut born = Vec::new();
        let mut reads = HashSet::new();
        let mut shifted = HashSet::new();
        let mut assigned = HashSet::new();
        let mut reductions = Vec::new();
        for s in stmts {
            let t = plan::touch(self.k, s);
            reads.extend(t.multi_reads);
            shifted.extend(t.shifted);
            assigned.extend(t.assigned.iter().copied());
            if let IrStmt::Let(v, e) = s {
                if self.homes.contains(v) {
                    born.push(*v);
                }
                if let IrKind::Reduce { kind, elem, tiles, .. } = &e.k {
                    let tiles =
                        tiles.as_ref().map(|t| (self.expr(&t.0, &host_cx()), self.expr(&t.1, &host_cx())));
                    reductions.push((*v, *kind, *elem, tiles));
                }
            }
        }
        let mut touched: Vec<usize> = reads
            .iter()
            .chain(&shifted)
            .chain(&assigned)
            .copied()
            .filter(|v| self.homes.contains(v))
            .collect();
        touched.sort_unstable();
        touched.dedup();
        let mut updates = Vec::new(); // (var) updated in place
        let mut outputs = born.clone(); // fresh multi values, then replaced
        let mut replaced = Vec::new();
        let mut loads = TokenStream::new();
        for &v in &touched {
            if born.contains(&v) {
                continue;
            }
            let name = self.val(v);
            if assigned.contains(&v) && !shifted.contains(&v) {
                updates.push(v);
                let slot = format_ident!("__slot{}", v);
                loads.extend(quote!(let mut #name = *#slot;));
            } else {
                let h = self.home_ref(v);
                if reads.contains(&v) || assigned.contains(&v) {
                    loads.extend(quote!(#[allow(unused_mut)] let mut #name = __c.load(#h);));
                }
                if assigned.contains(&v) {
                    outputs.push(v);
                    replaced.push(v);
                }
            }
        }
        let cx = MaskScope { mask: format_ident!("__m0"), full: true, loops: Vec::new() };
        let mut body = TokenStream::new();
        for s in stmts {
            self.stmt(s, &cx, &mut body);
        }
        let upd_args: Vec<TokenStream> = updates
            .iter()
            .map(|v| {
                let h = self.home(*v);
                if self.k.vars[*v].param.is_some() { quote!(&mut *#h) } else { quote!(&mut #h) }
            })
            .collect();
        let slots: Vec<Ident> = updates.iter().map(|v| format_ident!("__slot{}", v)).collect();
        let stores: Vec<TokenStream> = updates
            .iter()
            .map(|v| {
                let (s, n) = (format_ident!("__slot{}", v), self.val(*v));
                quote!(*#s = #n;)
            })
            .collect();
        let out_vals: Vec<Ident> = outputs.iter().map(|v| self.val(*v)).collect();
        let red_vals: Vec<Ident> = reductions.iter().map(|(v, ..)| self.val(*v)).collect();
        let red_objs: Vec<TokenStream> =
            reductions.iter().map(|(_, k, e, tiles)| reduction_obj(*k, *e, tiles.as_ref())).collect();
        let (o, rd) = (self.id("out"), self.id("red"));
        // A pass with masked control flow runs its full chunks with a constant active mask (the
        // masks' "any lane?" tests fold to the conditions' own); others keep one call site,
        // which measured faster for shift-heavy passes (the stencil).
        let run = if stmts.iter().any(|s| masked(s)) { quote!(run_split) } else { quote!(run_unsplit) };
        out.extend(quote! {
            #[allow(unused_variables, unused_mut, clippy::let_unit_value)]
            let (#o, #rd) = #r::#run(
                __space,
                (#(#upd_args,)*),
                &(#(#red_objs,)*),
                #[inline(always)] |__c: &#r::Ctx<'_>, (#(#slots,)*)| {
                    let __m0: #r::Vmask = __c.active();
                    #loads
                    #body
                    #(#stores)*
                    ((#(#out_vals,)*), (#(#red_vals,)*))
                },
            );
        });
        for (i, v) in outputs.iter().enumerate() {
            let idx = syn::Index::from(i);
            let h = self.home(*v);
            if replaced.contains(v) {
                if self.k.vars[*v].param.is_some() {
                    out.extend(quote!(*#h = #o.#idx;));
                } else {
                    out.extend(quote!(#h = #o.#idx;));
                }
            } else {
                out.extend(quote!(#[allow(unused_mut)] let mut #h = #o.#idx;));
            }
        }
        for (i, (v, ..)) in reductions.iter().enumerate() {
            let idx = syn::Index::from(i);
            let n = self.val(*v);
            out.extend(quote!(#[allow(unused_mut)] let mut #n = #rd.#idx;));
        }
    }

    /// Host code: uni statements, passes, and uni control flow around passes.
    fn items(&mut self, items: &[Item<'_>], out: &mut TokenStream) {
        let host = MaskScope { mask: format_ident!("__m0"), full: true, loops: Vec::new() };
        for it in items {
            match it {
                Item::Host(s) => self.stmt(s, &host, out),
                Item::Pass(stmts) => self.pass(stmts, out),
                Item::HostIf { stmt: IrStmt::If { cond, .. }, then, els } => {
                    let c = self.expr(cond, &host);
                    let (mut tb, mut eb) = (TokenStream::new(), TokenStream::new());
                    self.items(then, &mut tb);
                    self.items(els, &mut eb);
                    out.extend(quote!(if #c { #tb } else { #eb }));
                }
                Item::HostLoop { stmt, body } => {
                    let mut bb = TokenStream::new();
                    self.items(body, &mut bb);
                    match stmt {
                        IrStmt::While { cond, .. } => {
                            let c = self.expr(cond, &host);
                            out.extend(quote!(while #c { #bb }));
                        }
                        IrStmt::For { var, lo, hi, .. } => {
                            let (l, h) = (self.expr(lo, &host), self.expr(hi, &host));
                            let name = self.val(*var);
                            out.extend(quote!(for #name in (#l)..(#h) { #bb }));
                        }
                        _ => unreachable!(),
                    }
                }
                Item::HostIf { .. } => unreachable!(),
            }
        }
    }
}

/// Whether a masked branch is worth skipping when no lane takes it: it loops, calls a kernel,
/// breaks out of a loop, or has more than a few operations.
fn worth_skipping(stmts: &[IrStmt]) -> bool {
    let mut nodes = 0;
    let (mut control, mut costly) = (false, false);
    for s in stmts {
        s.walk(
            &mut |s| {
                control |=
                    matches!(s, IrStmt::While { .. } | IrStmt::For { .. } | IrStmt::Break | IrStmt::Continue)
            },
            &mut |e| {
                nodes += 1;
                costly |= matches!(e.k, IrKind::Call { .. } | IrKind::Shift { .. });
            },
        );
    }
    control || costly || nodes > 12
}

fn escapes(s: &IrStmt) -> bool {
    fn go(s: &IrStmt, depth: usize) -> bool {
        match s {
            IrStmt::Break | IrStmt::Continue => depth == 0,
            IrStmt::If { then, els, .. } => then.iter().chain(els).any(|s| go(s, depth)),
            IrStmt::While { body, .. } | IrStmt::For { body, .. } => body.iter().any(|s| go(s, depth + 1)),
            _ => false,
        }
    }
    go(s, 0)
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
    let mut g = Generator { k, names, homes, fresh: 0, elem_ix: None, decl_mask: HashMap::new() };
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
