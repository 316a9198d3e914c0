//! Expressions: literals, names, operators, conversions, fields and indexing, shifts and
//! if-expressions.

use super::*;

impl Checker<'_> {
    pub(super) fn binary(&mut self, op: BinOp, a: IrExpr, b: IrExpr, sp: SrcRange) -> IrExpr {
        let var = combined_qual(&a.ty, &b.ty);
        let bad = |me: &mut Self, a: &IrExpr, b: &IrExpr| {
            // The usual slips: an integer literal among floats, two integer types side by side.
            let float = |e: &ElemTy| matches!(e, ElemTy::FloatLit | ElemTy::Known(Elem::F32 | Elem::F64));
            let int = |e: &ElemTy| matches!(e, ElemTy::Known(x) if x.is_int());
            let literal = |e: &IrExpr| matches!(e.k, IrKind::Int(_));
            let hint = if (float(&a.ty.el) && literal(b)) || (float(&b.ty.el) && literal(a)) {
                let l = if literal(a) { a } else { b };
                let text = match &l.k {
                    IrKind::Int(i) => i.base10_digits().to_string(),
                    _ => "1".into(),
                };
                format!(" (write the integer literal as a float: `{text}.0`)")
            } else if int(&a.ty.el) && int(&b.ty.el) {
                let name = match a.k {
                    IrKind::Var(v) => me.vars[v].name.to_string(),
                    _ => "x".into(),
                };
                format!(
                    " (integer types do not mix: convert one, e.g. `{name} as {}`)",
                    b.ty.elem().map_or("i32", Elem::name)
                )
            } else {
                String::new()
            };
            me.err(
                sp,
                format!("`{}` cannot combine {} and {}{hint}", op.token(), a.ty.describe(), b.ty.describe()),
            );
            IrExpr { k: IrKind::Zero, ty: Ty::err(), sp }
        };
        if matches!(a.ty.el, ElemTy::Err) || matches!(b.ty.el, ElemTy::Err) {
            return IrExpr { k: IrKind::Zero, ty: Ty::err(), sp };
        }
        // Vectors scale by floats. An opaque uni operand (a field of a Rust struct) beside a vector
        // is taken to be a vector in a sum or difference, a scalar in a product (rustc checks).
        let (mut ae, mut be) = (a.ty.elem(), b.ty.elem());
        // The vector type of the operation (Vec3 or DVec3), if an operand is a vector.
        let vec = [ae, be].into_iter().flatten().find(|e| e.is_vector());
        let opaque = |e: &ElemTy| matches!(e, ElemTy::Opaque(_));
        if let Some(v) = vec
            && matches!(op, BinOp::Add | BinOp::Sub)
        {
            if opaque(&a.ty.el) {
                ae = Some(v);
            }
            if opaque(&b.ty.el) {
                be = Some(v);
            }
        }
        if let Some(v) = vec {
            let comp = v.component().unwrap_or(Elem::F32);
            let scalar = |e: &ElemTy| {
                matches!(e, ElemTy::FloatLit | ElemTy::Opaque(_))
                    || matches!(e, ElemTy::Known(x) if *x == comp)
            };
            let ok = match op {
                BinOp::Add | BinOp::Sub => ae == be,
                BinOp::Mul => (ae == Some(v) && scalar(&b.ty.el)) || (be == Some(v) && scalar(&a.ty.el)),
                BinOp::Div => ae == Some(v) && scalar(&b.ty.el),
                _ => false,
            };
            if !ok {
                return bad(self, &a, &b);
            }
            let (a, b) = (self.conform(a, var, ae.unwrap_or(comp)), self.conform(b, var, be.unwrap_or(comp)));
            return IrExpr {
                k: IrKind::Bin(op, Box::new(a), Box::new(b)),
                ty: Ty { qual: var, el: ElemTy::Known(v) },
                sp,
            };
        }
        let Some(el) = unify(&a.ty.el, &b.ty.el) else {
            if self.adapt_int(&a, &b.ty) || self.adapt_int(&b, &a.ty) {
                return IrExpr { k: IrKind::Zero, ty: Ty::err(), sp };
            }
            return bad(self, &a, &b);
        };
        let e = match &el {
            ElemTy::Known(e) => Some(*e),
            _ => None,
        };
        let is_bool = e == Some(Elem::Bool);
        let ok = match op {
            BinOp::Add | BinOp::Sub | BinOp::Mul => !is_bool,
            BinOp::Div => !(is_bool || var == Qualifier::Multi && e.is_some_and(|e| e.is_int())),
            BinOp::Rem => var == Qualifier::Uni && !is_bool,
            BinOp::BitAnd | BinOp::BitOr | BinOp::BitXor => {
                !e.is_some_and(|e| e.is_float()) && !matches!(el, ElemTy::FloatLit)
            }
            BinOp::And | BinOp::Or => is_bool || matches!(el, ElemTy::Opaque(_)),
            BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge => !is_bool,
            BinOp::Eq | BinOp::Ne => true,
        };
        if !ok {
            if var == Qualifier::Multi
                && matches!(op, BinOp::Div | BinOp::Rem)
                && e.is_some_and(|e| e.is_int() || e.is_float())
            {
                self.err(
                    sp,
                    format!(
                        "`{}` of multi {} is not supported by the lanes (convert to f32 or f64)",
                        op.token(),
                        e.unwrap().name()
                    ),
                );
                return IrExpr { k: IrKind::Zero, ty: Ty::err(), sp };
            }
            return bad(self, &a, &b);
        }
        let default = match el {
            ElemTy::FloatLit => Elem::F32,
            _ => Elem::I32,
        };
        let settled_el = match &el {
            ElemTy::FloatLit | ElemTy::IntLit if var == Qualifier::Multi => ElemTy::Known(default),
            o => o.clone(),
        };
        let (a, b) = if let ElemTy::Known(k) = settled_el {
            (self.conform(a, var, k), self.conform(b, var, k))
        } else {
            (a, b)
        };
        let ty = if op.is_cmp() {
            Ty { qual: var, el: ElemTy::Known(Elem::Bool) }
        } else {
            Ty { qual: var, el: settled_el }
        };
        IrExpr { k: IrKind::Bin(op, Box::new(a), Box::new(b)), ty, sp }
    }

    pub(super) fn expr(&mut self, e: &Expr) -> IrExpr {
        let sp = e.sp;
        match &e.kind {
            ExprKind::Float(l) => self.float_lit(l, sp),
            ExprKind::Int(l) => self.int_lit(l, sp),
            ExprKind::Bool(b) => IrExpr { k: IrKind::Bool(*b), ty: Ty::uni(Elem::Bool), sp },
            ExprKind::Name(n) => self.name(n, sp),
            ExprKind::Paren(inner) => self.expr(inner),
            ExprKind::Unary(op, inner) => self.unary(*op, inner, sp),
            ExprKind::Binary(op, a, b) => {
                let a = self.expr(a);
                let b = self.expr(b);
                self.binary(*op, a, b, sp)
            }
            ExprKind::Cast(inner, t) => self.cast(inner, t, sp),
            ExprKind::Call(name, args) => self.call(name, args, sp),
            ExprKind::Method(recv, name, args) => self.method(recv, name, args, sp),
            ExprKind::Field(recv, name) => self.field(recv, name, sp),
            ExprKind::Index(base, idx)
                if let ExprKind::Name(n) = &base.kind
                    && let Some(id) = self.lookup(&n.to_string())
                    && self.vars[id].array.is_some() =>
            {
                let i = self.array_index(idx, n);
                IrExpr { k: IrKind::Elem(id, Some(Box::new(i))), ty: self.vars[id].ty.clone(), sp }
            }
            ExprKind::Index(base, idx) => self.index(base, idx, sp),
            ExprKind::Shift { axes, operand, fill } => self.shift(axes, operand, fill.as_deref(), sp),
            ExprKind::Reduce(op, inner, None) => {
                let v = self.expr(inner);
                self.reduction(RedKind::Op(*op), v, sp)
            }
            ExprKind::Reduce(op, inner, Some(tiles)) => self.per_tile_reduction(*op, inner, tiles, sp),
            ExprKind::Scan { op, operand, exclusive, axis } => self.scan(*op, operand, *exclusive, *axis, sp),
            ExprKind::If(i) => self.if_value(i, sp),
            ExprKind::Tuple(_) => {
                self.err(sp, "tuples are only a kernel's multiple results");
                IrExpr { k: IrKind::Zero, ty: Ty::err(), sp }
            }
            ExprKind::Repeat(..) => {
                self.err(sp, "a multi array `[x; N]` is only a `let`'s initialiser: `let a = [0.0; 8];`");
                IrExpr { k: IrKind::Zero, ty: Ty::err(), sp }
            }
        }
    }

    /// A float literal: of its suffix's type, or a float that adapts to what it meets.
    fn float_lit(&mut self, l: &syn::LitFloat, sp: SrcRange) -> IrExpr {
        let el = match l.suffix() {
            "f32" => ElemTy::Known(Elem::F32),
            "f64" => ElemTy::Known(Elem::F64),
            _ => ElemTy::FloatLit,
        };
        IrExpr { k: IrKind::Float(l.clone()), ty: Ty { qual: Qualifier::Uni, el }, sp }
    }

    /// An integer literal: of its suffix's type, or an integer that adapts to what it meets.
    fn int_lit(&mut self, l: &syn::LitInt, sp: SrcRange) -> IrExpr {
        let el = match Elem::from_ident(l.suffix()) {
            Some(x) if x.is_int() => ElemTy::Known(x),
            Some(Elem::F32) | Some(Elem::F64) => ElemTy::Known(Elem::from_ident(l.suffix()).unwrap()),
            _ => ElemTy::IntLit,
        };
        IrExpr { k: IrKind::Int(l.clone()), ty: Ty { qual: Qualifier::Uni, el }, sp }
    }

    /// A name: a variable in scope, or an UPPER_CASE Rust constant of the enclosing scope.
    fn name(&mut self, n: &Ident, sp: SrcRange) -> IrExpr {
        match self.lookup(&n.to_string()) {
            Some(id) if self.vars[id].array.is_some() => {
                self.err(sp, format!("`{n}` is a multi array: read one element at a time, `{n}[i]`"));
                IrExpr { k: IrKind::Zero, ty: Ty::err(), sp }
            }
            Some(id) => IrExpr { k: IrKind::Var(id), ty: self.vars[id].ty.clone(), sp },
            None if is_const_name(&n.to_string()) => IrExpr {
                k: IrKind::Const(n.clone()),
                ty: Ty { qual: Qualifier::Uni, el: ElemTy::Opaque(None) },
                sp,
            },
            None => {
                let hint = if self.all_names.iter().any(|s| *n == s) {
                    " (a kernel is called with arguments)"
                } else {
                    " (values from outside a kernel come in as parameters)"
                };
                self.err(sp, format!("cannot find `{n}` in this kernel{hint}"));
                IrExpr { k: IrKind::Zero, ty: Ty::err(), sp }
            }
        }
    }

    /// `-x`, `!x`.
    fn unary(&mut self, op: UnOp, inner: &Expr, sp: SrcRange) -> IrExpr {
        let v = self.expr(inner);
        let ok = matches!(
            (op, &v.ty.el),
            (_, ElemTy::Err | ElemTy::Opaque(_))
                | (
                    UnOp::Neg,
                    ElemTy::Known(Elem::F32 | Elem::F64 | Elem::I32 | Elem::I64 | Elem::Vec3 | Elem::DVec3)
                )
                | (UnOp::Neg, ElemTy::FloatLit | ElemTy::IntLit)
                | (UnOp::Not, ElemTy::Known(Elem::Bool | Elem::I32 | Elem::U32) | ElemTy::IntLit)
        );
        if !ok {
            let t = if op == UnOp::Neg { "-" } else { "!" };
            self.err(sp, format!("`{t}` cannot apply to {}", v.ty.describe()));
        }
        let ty = v.ty.clone();
        IrExpr { k: IrKind::Un(op, Box::new(v)), ty, sp }
    }

    /// `x as T`: element conversions the lanes have, literals written in the target type.
    fn cast(&mut self, inner: &Expr, t: &TyAst, sp: SrcRange) -> IrExpr {
        let v = self.expr(inner);
        let (tt, kind) = ty_of(t);
        if kind.is_some() {
            self.err(ast::ty_sp(t), "`as` converts the element type; write `x as f32`");
        }
        let Some(to) = tt.elem() else { return IrExpr { k: IrKind::Zero, ty: Ty::err(), sp } };
        let from = match v.ty.el {
            ElemTy::Known(f) => Some(f),
            ElemTy::FloatLit => Some(Elem::F64),
            ElemTy::IntLit => Some(Elem::I64),
            _ => None,
        };
        if v.ty.is_multi() {
            let ok = match (from, to) {
                (Some(f), t) if f == t => true,
                (Some(Elem::F32 | Elem::F64), Elem::F32 | Elem::F64 | Elem::I32) => true,
                (Some(Elem::I32), Elem::F32 | Elem::F64 | Elem::U32) => true,
                (Some(Elem::U32), Elem::F32 | Elem::I32) => true,
                (Some(Elem::Bool), Elem::I32 | Elem::U32) => true,
                _ => false,
            };
            if !ok {
                self.err(sp, format!("no lane conversion from {} to {}", v.ty.describe(), to.name()));
            }
        } else if from.is_some_and(Elem::is_vector)
            || to.is_vector()
            || (to == Elem::Bool && from != Some(Elem::Bool))
        {
            self.err(sp, format!("no conversion from {} to {}", v.ty.describe(), to.name()));
        }
        let var = v.ty.qual;
        // A literal (or its negation) is written in the target type directly; another value of
        // a literal's type (`k` of `for k in 0..16`) is converted like any other.
        let literal = |e: &IrExpr| matches!(e.k, IrKind::Int(_) | IrKind::Float(_));
        let is_literal = literal(&v) || matches!(&v.k, IrKind::Un(UnOp::Neg, a) if literal(a));
        let v = if matches!(v.ty.el, ElemTy::FloatLit | ElemTy::IntLit) && is_literal {
            IrExpr { ty: Ty { qual: var, el: ElemTy::Known(to) }, ..v }
        } else {
            v
        };
        if v.ty.elem() == Some(to) {
            return v;
        }
        IrExpr { k: IrKind::Cast(Box::new(v), to), ty: Ty { qual: var, el: ElemTy::Known(to) }, sp }
    }

    /// `r.m(args)`: a method of a uni Rust value.
    fn method(&mut self, recv: &Expr, name: &Ident, args: &[Expr], sp: SrcRange) -> IrExpr {
        let r = self.expr(recv);
        let vals: Vec<IrExpr> = args.iter().map(|a| self.expr(a)).collect();
        if r.ty.is_multi() || vals.iter().any(|v| v.ty.is_multi()) {
            self.err(sp, format!("`.{name}(..)`: methods are for uni Rust values; multi values use the built-in functions (`dot(a, b)`, `length(v)`, `sqrt(x)`, ...)"));
            return IrExpr { k: IrKind::Zero, ty: Ty::err(), sp };
        }
        IrExpr {
            k: IrKind::Method(Box::new(r), name.clone(), vals),
            ty: Ty { qual: Qualifier::Uni, el: ElemTy::Opaque(None) },
            sp,
        }
    }

    /// `r.f`: a vector's component, or a field of a uni Rust value.
    fn field(&mut self, recv: &Expr, name: &Ident, sp: SrcRange) -> IrExpr {
        let r = self.expr(recv);
        match (&r.ty.el, name.to_string().as_str()) {
            (ElemTy::Known(v @ (Elem::Vec3 | Elem::DVec3)), "x" | "y" | "z") => {
                let ty = Ty { qual: r.ty.qual, el: ElemTy::Known(v.component().unwrap_or(Elem::F32)) };
                IrExpr { k: IrKind::Field(Box::new(r), name.clone()), ty, sp }
            }
            (ElemTy::Opaque(_), _) if !r.ty.is_multi() => IrExpr {
                k: IrKind::Field(Box::new(r), name.clone()),
                ty: Ty { qual: Qualifier::Uni, el: ElemTy::Opaque(None) },
                sp,
            },
            (ElemTy::Err, _) => r,
            _ => {
                self.err(sp, format!("{} has no field `{name}`", r.ty.describe()));
                IrExpr { k: IrKind::Zero, ty: Ty::err(), sp }
            }
        }
    }

    /// `b[i]` of a uni Rust value; with a multi `i`, a gather from a uni slice.
    fn index(&mut self, base: &Expr, idx: &Expr, sp: SrcRange) -> IrExpr {
        let b = self.expr(base);
        let i = self.expr(idx);
        if b.ty.is_multi() {
            self.err(sp, format!("indexing is for uni slices and Rust values, found {} (another VP's value is read with the router: `[i](x)`)", b.ty.describe()));
            return IrExpr { k: IrKind::Zero, ty: Ty::err(), sp };
        }
        if i.ty.is_multi() {
            let table = match (&b.k, &b.ty.el) {
                (IrKind::Var(v), ElemTy::Opaque(Some(t))) => slice_elem(t).map(|(e, _)| (*v, e)),
                _ => None,
            };
            let Some((table, elem)) = table else {
                if !matches!(b.ty.el, ElemTy::Err) {
                    self.err(b.sp, format!("a multi index gathers from a uni slice parameter of lane elements (`t: uni &[f32]`, `&[i32]`, `&[Vec3]`, ...), found {}", b.ty.describe()));
                }
                return IrExpr { k: IrKind::Zero, ty: Ty::err(), sp };
            };
            let i = self.router_index(i, "a gather's index");
            return IrExpr { k: IrKind::Gather { table, idx: Box::new(i), elem }, ty: Ty::multi(elem), sp };
        }
        // A uni index is Rust's: a usize (an integer literal or a range's variable becomes one).
        if let ElemTy::Known(e) = i.ty.el
            && e != Elem::Usize
        {
            let hint = if matches!(e, Elem::I32 | Elem::U32 | Elem::I64 | Elem::U64) {
                " (write `i as usize`)"
            } else {
                ""
            };
            self.err(
                i.sp,
                format!("a uni index is a usize, as Rust indexes, found {}{hint}", i.ty.describe()),
            );
            return IrExpr { k: IrKind::Zero, ty: Ty::err(), sp };
        }
        IrExpr {
            k: IrKind::Index(Box::new(b), Box::new(i)),
            ty: Ty { qual: Qualifier::Uni, el: ElemTy::Opaque(None) },
            sp,
        }
    }

    /// A multi router index or coordinate: i32 or u32 lanes (a literal or uni value is
    /// broadcast as i32).
    pub(super) fn router_index(&mut self, i: IrExpr, what: &str) -> IrExpr {
        match (&i.ty.el, i.ty.is_multi()) {
            (ElemTy::Known(Elem::I32 | Elem::U32), true) | (ElemTy::Err, _) => i,
            (ElemTy::IntLit | ElemTy::Known(Elem::I32), false) => {
                self.conform(i, Qualifier::Multi, Elem::I32)
            }
            (ElemTy::Known(Elem::U32 | Elem::Usize | Elem::U64 | Elem::I64) | ElemTy::Opaque(_), false) => {
                let sp = i.sp;
                let c = IrExpr { k: IrKind::Cast(Box::new(i), Elem::I32), ty: Ty::uni(Elem::I32), sp };
                IrExpr { k: IrKind::Splat(Box::new(c)), ty: Ty::multi(Elem::I32), sp }
            }
            _ => {
                self.err(i.sp, format!("{what} is an i32 or u32 integer, found {}", i.ty.describe()));
                IrExpr { k: IrKind::Zero, ty: Ty::err(), sp: i.sp }
            }
        }
    }

    /// One axis of a router read or send (`[i]`: a coordinate; `[.±d]`: an offset) of checked
    /// amount `v`; `what` names the construct in errors ("a router", "a send").
    pub(super) fn router_axis(&mut self, a: &ast::ShiftAxis, v: IrExpr, what: &str) -> GetAxis {
        let part = if a.at { "coordinate" } else { "offset" };
        let v = self.router_index(v, &format!("{what}'s {part}"));
        if a.at { GetAxis::At(v) } else { GetAxis::Rel(a.neg, v) }
    }

    /// `(op= e per tw, th)`: a reduction per tile of a 2-D space.
    fn per_tile_reduction(&mut self, op: RedOp, inner: &Expr, tiles: &(Expr, Expr), sp: SrcRange) -> IrExpr {
        let v = self.expr(inner);
        let (tw, th) = (self.expr(&tiles.0), self.expr(&tiles.1));
        for t in [&tw, &th] {
            let int = matches!(
                t.ty.el,
                ElemTy::IntLit
                    | ElemTy::Known(Elem::Usize | Elem::I32 | Elem::U32 | Elem::U64 | Elem::I64)
                    | ElemTy::Opaque(_)
                    | ElemTy::Err
            );
            if t.ty.is_multi() || !int {
                self.err(t.sp, format!("a tile side is a uni integer, found {}", t.ty.describe()));
            }
        }
        let r = self.reduction(RedKind::Op(op), v, sp);
        self.make_per_tile(r, tw, th, sp)
    }

    pub(super) fn if_value(&mut self, i: &ast::IfAst, sp: SrcRange) -> IrExpr {
        if self.no_hoist {
            self.err(sp, "an `if` value in a loop condition or range: compute it in a variable first");
            return IrExpr { k: IrKind::Zero, ty: Ty::err(), sp };
        }
        let c = self.expr(&i.cond);
        let c = self.want_bool(c, "an `if` condition");
        let multi = c.ty.is_multi();
        let outer_pre = std::mem::take(&mut self.pre);
        if multi {
            self.multi_depth += 1;
        }
        let mut arms = Vec::new();
        let mut tails = Vec::new();
        for b in [Some(&i.then), i.els.as_ref()].into_iter().flatten() {
            self.scopes.push(HashMap::new());
            let mut out = Vec::new();
            let tail = self.block_into(b, &mut out, true);
            let v = match tail {
                Some(t) => {
                    let v = self.expr(t);
                    out.append(&mut self.pre);
                    v
                }
                None => {
                    self.err(b.sp, "this branch must end in a value (an expression without `;`)");
                    IrExpr { k: IrKind::Zero, ty: Ty::err(), sp: b.sp }
                }
            };
            self.scopes.pop();
            arms.push(out);
            tails.push(v);
        }
        if multi {
            self.multi_depth -= 1;
        }
        self.pre = outer_pre;
        let (b, a) = (tails.pop().unwrap(), tails.pop().unwrap());
        let var = if multi { Qualifier::Multi } else { combined_qual(&a.ty, &b.ty) };
        let el = match unify(&a.ty.el, &b.ty.el) {
            Some(el) => el,
            None => {
                self.err(
                    sp,
                    format!("the branches have different types: {} and {}", a.ty.describe(), b.ty.describe()),
                );
                ElemTy::Err
            }
        };
        let ty = Ty { qual: var, el }.defaulted();
        let id = self.fresh("if", ty.clone(), sp);
        self.pre.push(IrStmt::Let(id, IrExpr { k: IrKind::Zero, ty: ty.clone(), sp }));
        let (mut then, mut els) = (arms.remove(0), arms.remove(0));
        let a = self.coerce(a, &ty, "assigned");
        let b = self.coerce(b, &ty, "assigned");
        then.push(IrStmt::Assign(id, a));
        els.push(IrStmt::Assign(id, b));
        self.pre.push(IrStmt::If { cond: c, then, els });
        IrExpr { k: IrKind::Var(id), ty, sp }
    }

    pub(super) fn shift(
        &mut self,
        axes: &[ast::ShiftAxis],
        operand: &Expr,
        fill: Option<&Expr>,
        sp: SrcRange,
    ) -> IrExpr {
        let ExprKind::Name(n) = &operand.kind else { unreachable!("the parser only makes named operands") };
        let Some(id) = self.lookup(&n.to_string()) else {
            self.err(operand.sp, format!("cannot find `{n}` in this kernel"));
            return IrExpr { k: IrKind::Zero, ty: Ty::err(), sp };
        };
        let ty = self.vars[id].ty.clone();
        if !ty.is_multi() {
            self.err(
                sp,
                format!(
                    "a shift reads another VP's value, but `{n}` is {}: every VP already has the same",
                    ty.describe()
                ),
            );
            return IrExpr { k: IrKind::Zero, ty: Ty::err(), sp };
        }
        if ty.elem().is_some_and(Elem::is_vector) {
            self.err(
                sp,
                "a multi vector cannot be shifted yet: shift its components (bind `v.x` etc. with `let`)",
            );
            return IrExpr { k: IrKind::Zero, ty: Ty::err(), sp };
        }
        let amounts: Vec<Option<IrExpr>> =
            axes.iter().map(|a| a.amount.as_ref().map(|e| self.expr(e))).collect();
        let routed = axes.iter().any(|a| a.at) || amounts.iter().flatten().any(|v| v.ty.is_multi());
        let mut offsets = Vec::new();
        let mut get = Vec::new();
        for (a, v) in axes.iter().zip(amounts) {
            match v {
                None => {
                    offsets.push(None);
                    get.push(GetAxis::Same);
                }
                Some(v) if routed => get.push(self.router_axis(a, v, "a router")),
                Some(v) => {
                    if !matches!(
                        v.ty.el,
                        ElemTy::IntLit
                            | ElemTy::Known(Elem::I32 | Elem::Usize | Elem::I64 | Elem::U32 | Elem::U64)
                            | ElemTy::Opaque(_)
                            | ElemTy::Err
                    ) {
                        self.err(v.sp, format!("a shift's offset is an integer, found {}", v.ty.describe()));
                    }
                    offsets.push(Some((a.neg, v)));
                }
            }
        }
        let fill = fill.map(|f| {
            let v = self.expr(f);
            let want = Ty { qual: Qualifier::Uni, el: ty.el.clone() };
            Box::new(self.coerce(v, &want, "used as the fill value"))
        });
        if routed {
            return IrExpr { k: IrKind::Get { var: id, axes: get, fill }, ty, sp };
        }
        IrExpr { k: IrKind::Shift { var: id, offsets, fill }, ty, sp }
    }
}
