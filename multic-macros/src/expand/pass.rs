//! Passes: one `Space::run` call per pass with its statements fused into the closure, its homes
//! read, updated or double-buffered, and the host code between passes.

use super::*;

impl Generator<'_> {
    /// One pass: a `Space::run` with the statements fused into its closure.
    pub(super) fn pass(&mut self, stmts: &[&IrStmt], out: &mut TokenStream) {
        let r = rt();
        // What the pass does with each home.
        let mut born = Vec::new();
        let mut reads = HashSet::new();
        let mut shifted = HashSet::new();
        let mut assigned = HashSet::new();
        let mut reductions = Vec::new();
        let mut sends: Vec<(usize, crate::ir::SendKind, Elem)> = Vec::new();
        for s in stmts {
            let t = plan::touch(self.k, s);
            for snd in &t.sends {
                if !sends.iter().any(|(v, ..)| *v == snd.0) {
                    sends.push(*snd);
                }
            }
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
        let mut inputs = Vec::new(); // (var) read through the pass's view
        let mut viewed = Vec::new(); // (var) shifted, through a `Shifted` view
        self.views.clear();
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
            } else if reads.contains(&v) && !assigned.contains(&v) && !shifted.contains(&v) {
                // Read only: through the pass's view of its chunks (see `Updates`).
                inputs.push(v);
                let slot = format_ident!("__in{}", v);
                loads.extend(quote!(#[allow(unused_mut)] let mut #name = #slot;));
            } else if shifted.contains(&v) {
                // Read in place at other VPs: through the pass's view of its chunks. (If the pass
                // also assigns it, the result goes to a fresh value, so the view stays valid.)
                let slot = format_ident!("__view{}", v);
                viewed.push(v);
                self.views.insert(v, slot.clone());
                if reads.contains(&v) || assigned.contains(&v) {
                    loads.extend(quote!(#[allow(unused_mut)] let mut #name = __c.load_view(#slot);));
                }
                if assigned.contains(&v) {
                    outputs.push(v);
                    replaced.push(v);
                }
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
        let mut upd_args: Vec<TokenStream> = updates
            .iter()
            .map(|v| {
                let h = self.home(*v);
                if self.k.vars[*v].param.is_some() { quote!(&mut *#h) } else { quote!(&mut #h) }
            })
            .collect();
        let mut slots: Vec<TokenStream> = updates
            .iter()
            .map(|v| {
                let s = format_ident!("__slot{}", v);
                quote!(#s)
            })
            .collect();
        for &v in &inputs {
            upd_args.push(self.home_ref(v));
            let s = format_ident!("__in{}", v);
            slots.push(quote!(#s));
        }
        for &v in &viewed {
            let h = self.home_ref(v);
            upd_args.push(quote!(#r::Shifted(#h)));
            let s = format_ident!("__view{}", v);
            slots.push(quote!(#s));
        }
        // Slices the pass sends into: one `Sends` each, its slot a block's accumulator.
        for (v, kind, el) in &sends {
            let what = self.what(*v);
            let et = uni_ty(*el);
            let op = format_ident!("{}", kind.marker());
            let target = if self.k.vars[*v].ty.is_multi() {
                let h = self.home(*v);
                quote!((#h).as_mut_slice())
            } else {
                let u = self.val(*v);
                quote!(&mut (#u)[..])
            };
            upd_args.push(quote!(#r::Sends::<#et, #r::router::#op>::new(#target, #what)));
            let s = format_ident!("__send{}", v);
            slots.push(quote!(mut #s));
        }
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
        let (upd_tuple, slot_tuple) = (nested(&upd_args), nested(&slots));
        let red_tuple = nested(&red_objs);
        let out_tuple = nested(&out_vals.iter().map(|v| quote!(#v)).collect::<Vec<_>>());
        let red_val_tuple = nested(&red_vals.iter().map(|v| quote!(#v)).collect::<Vec<_>>());
        // A pass with masked control flow runs its full chunks with a constant active mask (the
        // masks' "any lane?" tests fold to the conditions' own); others keep one call site,
        // which is faster for shift-heavy passes (BENCHMARKS.md, the kernel language section).
        let run = if stmts.iter().any(|s| masked(s)) { quote!(run_split) } else { quote!(run_unsplit) };
        out.extend(quote! {
            #[allow(unused_variables, unused_mut, clippy::let_unit_value)]
            let (#o, #rd) = #r::#run(
                __space,
                #upd_tuple,
                &#red_tuple,
                #[inline(always)] |__c: &#r::Ctx<'_>, #slot_tuple| {
                    let __m0: #r::Vmask = __c.active();
                    #loads
                    #body
                    #(#stores)*
                    (#out_tuple, #red_val_tuple)
                },
            );
        });
        for (i, v) in outputs.iter().enumerate() {
            let idx = nested_path(i, outputs.len());
            let h = self.home(*v);
            if replaced.contains(v) {
                if self.k.vars[*v].param.is_some() {
                    out.extend(quote!(*#h = #o #idx;));
                } else {
                    out.extend(quote!(#h = #o #idx;));
                }
            } else {
                out.extend(quote!(#[allow(unused_mut)] let mut #h = #o #idx;));
            }
        }
        for (i, (v, ..)) in reductions.iter().enumerate() {
            let idx = nested_path(i, reductions.len());
            let n = self.val(*v);
            out.extend(quote!(#[allow(unused_mut)] let mut #n = #rd #idx;));
        }
        self.views.clear();
    }

    /// Host code: uni statements, passes, and uni control flow around passes.
    pub(super) fn items(&mut self, items: &[Item<'_>], out: &mut TokenStream) {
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
