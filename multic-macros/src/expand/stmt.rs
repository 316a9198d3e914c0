//! Statements: assignments as selects under the current mask, masked `if` / `while` with their
//! "any lane?" skips, loops, `break` / `continue` on the loops' masks.

use super::*;

impl Generator<'_> {
    /// Statements inside a pass (per chunk).
    pub(super) fn stmts(&mut self, stmts: &[IrStmt], cx: &MaskScope, out: &mut TokenStream) {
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

    pub(super) fn stmt(&mut self, s: &IrStmt, cx: &MaskScope, out: &mut TokenStream) {
        let r = rt();
        match s {
            IrStmt::Let(v, IrExpr { k: IrKind::HostCall { kernel, args, inout }, .. }) => {
                let call = self.host_call(*kernel, args, inout, cx);
                let name = if self.k.vars[*v].ty.is_multi() { self.home(*v) } else { self.val(*v) };
                out.extend(quote!(#[allow(unused_mut)] let mut #name = #call;));
            }
            IrStmt::Let(v, IrExpr { k: IrKind::Scan { kind, elem, var, axis, exclusive }, .. }) => {
                let IrKind::Var(src) = var.k else { unreachable!("the checker binds a scan's operand") };
                let (h, name) = (self.home_ref(src), self.home(*v));
                let (et, op) = (uni_ty(*elem), format_ident!("{}", kind.marker()));
                out.extend(quote!(
                    #[allow(unused_mut)]
                    let mut #name = #r::scan_axis::<#et, #r::router::#op>(#h, #axis, #exclusive);
                ));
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
            IrStmt::Send { target, idx, value, at, .. } => {
                let (slot, m) = (format_ident!("__send{}", target), &cx.mask);
                let i = match at {
                    None => {
                        let i = self.expr(idx, cx);
                        quote!(#r::router::Index::lanes(#i))
                    }
                    Some(axes) => {
                        let ax = self.router_axes(axes, cx);
                        let what = self.what(*target);
                        quote!(#r::router::linear(__c, [#(#ax),*], #m, #what))
                    }
                };
                // A uni value is one for every lane: the slot may count it instead of sending.
                if let IrKind::Splat(u) = &value.k {
                    let u = self.expr(u, cx);
                    out.extend(quote!(#slot.send_uni(__c, #i, #u, #m);));
                } else {
                    let v = self.expr(value, cx);
                    out.extend(quote!(#slot.send(__c, #i, #v, #m);));
                }
            }
            IrStmt::SetElem(v, i, e) if i.ty.is_multi() => {
                // A per-VP index: the element's current value gathered (for `a[i] op= x`), the
                // new one scattered, both under the mask.
                let (name, ix, cur) = (self.val(*v), self.id("ix"), self.id("cur"));
                let (m, what) = (cx.mask.clone(), self.what(*v));
                let i = self.expr(i, cx);
                let saved = self.elem_cur.replace(cur.clone());
                let val = self.expr(e, cx);
                self.elem_cur = saved;
                let mut compound = false;
                e.walk(&mut |x| compound |= matches!(x.k, IrKind::Elem(_, None)));
                let get = if compound {
                    quote!(let #cur = #r::router::array_get(&#name, #ix, #m, __c.vp_base(), #what);)
                } else {
                    TokenStream::new()
                };
                out.extend(quote!({
                    let #ix = #r::router::Index::lanes(#i);
                    #get
                    let __val = #val;
                    #r::router::array_set(&mut #name, #ix, __val, #m, __c.vp_base(), #what);
                }));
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
                    let bb = self.uni_loop_body(body, cx);
                    out.extend(quote!(while #c { #bb }));
                }
            }
            IrStmt::For { var, lo, hi, body } => {
                let (l, h) = (self.expr(lo, cx), self.expr(hi, cx));
                let name = self.val(*var);
                let bb = self.uni_loop_body(body, cx);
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
            IrStmt::MaskedContinue(_) => {
                // The lanes taking it leave the iteration's mask; the uni loop goes on.
                let Some(Some((_, body))) = cx.loops.last() else {
                    // Its loop runs on the host, across passes: the planner has reported it.
                    return;
                };
                let m = &cx.mask;
                out.extend(quote!(#body = #body.and_not(#m); #m = #r::Vmask::none_set();));
            }
        }
    }

    /// A uni loop's body: as it is, or, where a `continue` under a multi `if` takes lanes out
    /// of an iteration, under a mask of its own that each iteration starts from the loop's.
    fn uni_loop_body(&mut self, body: &[IrStmt], cx: &MaskScope) -> TokenStream {
        let mut loops = cx.loops.clone();
        let mut bb = TokenStream::new();
        if crate::ir::masked_continue(body).is_none() {
            loops.push(None);
            self.stmts(body, &MaskScope { loops, ..cx.clone() }, &mut bb);
            return bb;
        }
        let bm = self.id("iter");
        loops.push(Some((bm.clone(), bm.clone())));
        self.stmts(body, &MaskScope { mask: bm.clone(), full: false, loops }, &mut bb);
        let (m, r) = (&cx.mask, rt());
        quote! {
            #[allow(unused_mut)]
            let mut #bm: #r::Vmask = #m;
            #bb
        }
    }
}

/// Whether a masked branch is worth skipping when no lane takes it: it loops, calls a kernel,
/// breaks out of a loop, or has more than a few operations.
pub(super) fn worth_skipping(stmts: &[IrStmt]) -> bool {
    let mut nodes = 0;
    let (mut control, mut costly) = (false, false);
    for s in stmts {
        s.walk(
            &mut |s| {
                control |= matches!(
                    s,
                    IrStmt::While { .. }
                        | IrStmt::For { .. }
                        | IrStmt::Break
                        | IrStmt::Continue
                        | IrStmt::MaskedContinue(_)
                )
            },
            &mut |e| {
                nodes += 1;
                costly |= matches!(e.k, IrKind::Call { .. } | IrKind::Shift { .. });
            },
        );
    }
    control || costly || nodes > 12
}

pub(super) fn escapes(s: &IrStmt) -> bool {
    fn go(s: &IrStmt, depth: usize) -> bool {
        match s {
            IrStmt::Break | IrStmt::Continue | IrStmt::MaskedContinue(_) => depth == 0,
            IrStmt::If { then, els, .. } => then.iter().chain(els).any(|s| go(s, depth)),
            IrStmt::While { body, .. } | IrStmt::For { body, .. } => body.iter().any(|s| go(s, depth + 1)),
            _ => false,
        }
    }
    go(s, 0)
}
