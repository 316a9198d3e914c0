//! Expressions: lane or uni code for each IR expression, and calls of kernels on the host.

use super::*;

impl Generator<'_> {
    pub(super) fn expr(&mut self, e: &IrExpr, cx: &MaskScope) -> TokenStream {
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
            IrKind::Elem(v, Some(i)) if i.ty.is_multi() => {
                let (a, i, m, what) = (self.val(*v), self.expr(i, cx), &cx.mask, self.what(*v));
                quote!(#r::router::array_get(&#a, #r::router::Index::lanes(#i), #m, __c.vp_base(), #what))
            }
            IrKind::Elem(v, Some(i)) => {
                let (a, i) = (self.val(*v), self.expr(i, cx));
                quote!(#a[(#i) as usize])
            }
            IrKind::Elem(_, None) if self.elem_cur.is_some() => {
                let cur = self.elem_cur.clone();
                quote!(#cur)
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
            IrKind::Gather { table, idx, elem } => {
                let (t, i, et) = (self.val(*table), self.expr(idx, cx), uni_ty(*elem));
                let (m, what) = (&cx.mask, self.what(*table));
                quote!(<#et as #r::Table>::gather(&(#t)[..], #r::router::Index::lanes(#i), #m, __c.vp_base(), #what))
            }
            IrKind::Get { var, axes, fill } => {
                let h = self.home_ref(*var);
                let ax = self.router_axes(axes, cx);
                let fill = match fill {
                    Some(f) => {
                        let f = self.expr(f, cx);
                        quote!(::core::option::Option::Some(#f))
                    }
                    None => quote!(::core::option::Option::None),
                };
                let m = &cx.mask;
                quote!(#r::router::get(__c, #h, [#(#ax),*], #m, #fill))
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
                match self.views.get(var) {
                    Some(view) => quote!(__c.shifted_view(#view, [#(#offs),*], #edge)),
                    None => quote!(__c.shifted(#h, [#(#offs),*], #edge)),
                }
            }
            // Both are whole statements (see `stmt`).
            IrKind::Reduce { .. } | IrKind::HostCall { .. } | IrKind::Scan { .. } => {
                quote!(::core::unreachable!())
            }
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
    pub(super) fn host_call(
        &mut self,
        kernel: usize,
        args: &[IrExpr],
        inout: &[bool],
        cx: &MaskScope,
    ) -> TokenStream {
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

    /// A router read's or send's three axes as the runtime takes them: `(sign, lanes)`, sign 0
    /// for a coordinate, 1 or -1 for an offset from the VP's own.
    pub(super) fn router_axes(&mut self, axes: &[GetAxis], cx: &MaskScope) -> Vec<TokenStream> {
        let r = rt();
        (0..3)
            .map(|a| match axes.get(a) {
                Some(GetAxis::Rel(neg, e)) => {
                    let v = self.expr(e, cx);
                    let sign = if *neg { quote!(-1i8) } else { quote!(1i8) };
                    quote!((#sign, #r::router::Index::lanes(#v)))
                }
                Some(GetAxis::At(e)) => {
                    let v = self.expr(e, cx);
                    quote!((0i8, #r::router::Index::lanes(#v)))
                }
                _ => quote!((1i8, #r::Vi32::splat(0))),
            })
            .collect()
    }
}
