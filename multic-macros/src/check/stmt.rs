//! Statements: blocks and scopes, `let`s (multi arrays among them), assignments and compound
//! assignments, control flow.

use super::*;

impl Checker<'_> {
    /// Checks a block's statements into `out`; returns its tail expression, unchecked, when
    /// `keep_tail` (the caller decides what the tail means).
    pub(super) fn block_into<'b>(
        &mut self,
        b: &'b Block,
        out: &mut Vec<IrStmt>,
        keep_tail: bool,
    ) -> Option<&'b Expr> {
        for s in &b.stmts {
            let r = self.stmt(s);
            out.append(&mut self.pre);
            out.extend(r);
        }
        if keep_tail {
            b.tail.as_ref()
        } else {
            if let Some(t) = &b.tail {
                self.tail_as_stmt(t, out, "a value is not expected here: add `;`");
            }
            None
        }
    }

    /// A block's final expression where no value is wanted: an `if` / `else` is a statement
    /// (the parser cannot tell), anything else an error.
    pub(super) fn tail_as_stmt(&mut self, t: &Expr, out: &mut Vec<IrStmt>, msg: &str) {
        if let ExprKind::If(i) = &t.kind {
            let s = self.stmt_if(i);
            out.append(&mut self.pre);
            out.extend(s);
        } else {
            self.err(t.sp, msg);
        }
    }

    pub(super) fn scoped_block(&mut self, b: &Block) -> Vec<IrStmt> {
        self.scopes.push(HashMap::new());
        let mut out = Vec::new();
        self.block_into(b, &mut out, false);
        self.scopes.pop();
        out
    }

    pub(super) fn stmt(&mut self, s: &Stmt) -> Option<IrStmt> {
        match s {
            Stmt::Let { name, ty, init: Expr { kind: ExprKind::Repeat(elem, len), .. }, .. } => {
                self.lets += 1;
                self.array_let(name, ty.as_ref(), elem, len)
            }
            Stmt::Let { name, ty, init, sp } => {
                let v = self.expr(init);
                let init_el = v.ty.el.clone();
                let want = ty.as_ref().map(ty_of);
                let annotated = want.is_some();
                let (v, ty) = match want {
                    Some((t, Some(_))) => {
                        let v = self.coerce(v, &t, "assigned");
                        (v, t)
                    }
                    Some((t, None)) => {
                        // A bare element type: the variability follows the value.
                        let t = Ty { qual: v.ty.qual, el: t.el };
                        let v = self.coerce(v, &t, "assigned");
                        (v, t)
                    }
                    None if matches!(v.ty.el, ElemTy::IntLit) && self.retype.contains_key(&self.lets) => {
                        // `let n = 0;` whose uses want another integer type (an earlier round saw).
                        let t = Ty { qual: v.ty.qual, el: ElemTy::Known(self.retype[&self.lets]) };
                        let v = self.coerce(v, &t, "assigned");
                        (v, t)
                    }
                    None => {
                        let t = v.ty.defaulted();
                        (v, t)
                    }
                };
                let _ = sp;
                let int_lit = !annotated && matches!(init_el, ElemTy::IntLit);
                let ordinal = self.lets;
                self.lets += 1;
                let inferred = !annotated && !ty.is_multi();
                let (v, ty) = if inferred && self.promote.contains(&ordinal) {
                    let t = Ty { qual: Qualifier::Multi, el: ty.el };
                    (self.coerce(v, &t, "assigned"), t)
                } else {
                    (v, ty)
                };
                let id = self.declare(name.clone(), ty, None, false);
                if inferred || int_lit {
                    self.vars[id].inferred_let = Some(ordinal);
                }
                self.vars[id].int_lit = int_lit;
                Some(IrStmt::Let(id, v))
            }
            Stmt::Assign { target, op, value, sp } => self.assign(target, *op, value, *sp),
            Stmt::AssignElem { target, index, op, value, sp } => {
                self.assign_elem(target, index, *op, value, *sp)
            }
            Stmt::SendTo { axes, target, op, value, sp } => self.send_to(axes, target, *op, value, *sp),
            Stmt::If(i) => self.stmt_if(i),
            Stmt::While { cond, body } => {
                let saved = std::mem::replace(&mut self.no_hoist, true);
                let c = self.expr(cond);
                self.no_hoist = saved;
                let c = self.want_bool(c, "a `while` condition");
                let multi = c.ty.is_multi();
                if multi {
                    self.multi_depth += 1;
                }
                self.loops.push((multi, self.multi_depth));
                let b = self.scoped_block(body);
                self.loops.pop();
                if multi {
                    self.multi_depth -= 1;
                }
                Some(IrStmt::While { cond: c, body: b })
            }
            Stmt::For { var, lo, hi, body } => {
                let saved = std::mem::replace(&mut self.no_hoist, true);
                let l = self.expr(lo);
                let h = self.expr(hi);
                self.no_hoist = saved;
                let mut el = ElemTy::IntLit;
                for e in [&l, &h] {
                    if e.ty.is_multi() {
                        self.err(e.sp, "a `for` range is uni: every VP runs the same iterations (use `while` on a multi condition for per-VP loops)");
                    } else if !matches!(e.ty.el, ElemTy::Known(x) if x.is_int())
                        && !matches!(e.ty.el, ElemTy::IntLit | ElemTy::Opaque(_) | ElemTy::Err)
                    {
                        self.err(e.sp, format!("a `for` range needs integers, found {}", e.ty.describe()));
                    } else if let Some(u) = unify(&el, &e.ty.el) {
                        el = u;
                    }
                }
                self.scopes.push(HashMap::new());
                let id = self.declare(var.clone(), Ty { qual: Qualifier::Uni, el }, None, false);
                self.loops.push((false, self.multi_depth));
                let mut b = Vec::new();
                self.block_into(body, &mut b, false);
                self.loops.pop();
                self.scopes.pop();
                Some(IrStmt::For { var: id, lo: l, hi: h, body: b })
            }
            Stmt::Break(sp) | Stmt::Continue(sp) => {
                let word = if matches!(s, Stmt::Break(_)) { "break" } else { "continue" };
                match self.loops.last() {
                    None => {
                        self.err(*sp, format!("`{word}` outside a loop"));
                        None
                    }
                    Some(&(false, depth)) if self.multi_depth > depth && word == "continue" => {
                        Some(IrStmt::MaskedContinue(*sp))
                    }
                    Some(&(false, depth)) if self.multi_depth > depth => {
                        self.err(*sp, "`break` of a uni loop under multi control flow: every VP runs a uni loop's iterations together, so a per-VP `if` cannot leave it (make the loop a `while` on a multi condition; a `continue` there is fine)".to_string());
                        None
                    }
                    Some(_) => Some(if word == "break" { IrStmt::Break } else { IrStmt::Continue }),
                }
            }
            Stmt::Expr(e) => {
                let v = self.expr(e);
                // A call of a kernel without a result has already become its own statement.
                if matches!(v.k, IrKind::Zero) {
                    return None;
                }
                Some(IrStmt::Eval(v))
            }
        }
    }

    pub(super) fn stmt_if(&mut self, i: &ast::IfAst) -> Option<IrStmt> {
        let c = self.expr(&i.cond);
        let c = self.want_bool(c, "an `if` condition");
        let multi = c.ty.is_multi();
        if multi {
            self.multi_depth += 1;
        }
        let then = self.scoped_block(&i.then);
        let els = i.els.as_ref().map(|b| self.scoped_block(b)).unwrap_or_default();
        if multi {
            self.multi_depth -= 1;
        }
        Some(IrStmt::If { cond: c, then, els })
    }

    pub(super) fn assign(
        &mut self,
        target: &Ident,
        op: AssignOp,
        value: &Expr,
        sp: SrcRange,
    ) -> Option<IrStmt> {
        let tsp = SrcRange::one(target.span());
        let Some(id) = self.lookup(&target.to_string()) else {
            self.err(tsp, format!("cannot find variable `{target}` in this kernel"));
            let _ = self.expr(value);
            return None;
        };
        let tty = self.vars[id].ty.clone();
        if self.vars[id].array.is_some() {
            self.err(tsp, format!("`{target}` is a multi array: assign its elements, `{target}[i] = x`"));
            let _ = self.expr(value);
            return None;
        }
        if self.vars[id].param == Some(ParamKind::In) {
            self.err(tsp, format!("cannot assign to the multi parameter `{target}`: declare it `{target}: mut multi T` to update it in place"));
        }
        let v = self.expr(value);
        let cur = IrExpr { k: IrKind::Var(id), ty: tty.clone(), sp: tsp };
        if self.adapt_int(&cur, &v.ty) {
            return None;
        }
        let multi_into_uni = !tty.is_multi() && v.ty.is_multi() && op == AssignOp::Set;
        if let Some(ord) = self.vars[id].inferred_let
            && (multi_into_uni || (!tty.is_multi() && self.multi_depth > self.decl_depth[id]))
        {
            // `let n = 0;` later given per-VP values: the variable is multi.
            self.wants_promotion.push(ord);
            return None;
        }
        if !tty.is_multi() && self.multi_depth > self.decl_depth[id] {
            self.err(
                tsp,
                format!("uni variable `{target}` is written under multi control flow: each VP would write it differently (reduce the multi values with an operator such as `(+= x)` outside the `if` / `while`)"),
            );
            return None;
        }
        let new = match op {
            AssignOp::Set => v,
            AssignOp::Op(r) if !tty.is_multi() && v.ty.is_multi() => {
                // `u op= multi`: the C* reduction assignment, for a variable declared uni. One
                // declared without a type could as well be meant per VP: the text says neither.
                if self.vars[id].inferred_let.is_some() && self.vars[id].param.is_none() {
                    let t = tty.elem().map_or("f32", Elem::name);
                    self.err(
                        sp,
                        format!(
                            "`{target} {} ...` with a multi value: a reduction into a uni `{target}` (over every VP), or a per-VP update of a multi `{target}`? `{target}` was declared without a type, which could mean either: declare `let {target}: uni {t} = ...` for the reduction, or `let {target}: multi {t} = ...` for one value per VP",
                            r.token()
                        ),
                    );
                    return None;
                }
                let red = self.reduction(RedKind::Op(r), v, sp);
                let cur = IrExpr { k: IrKind::Var(id), ty: tty.clone(), sp: tsp };
                match r {
                    RedOp::Max | RedOp::Min => {
                        let name = if r == RedOp::Max { "max" } else { "min" };
                        let (tr, m) = crate::builtins::find(name)
                            .and_then(|b| b.runtime)
                            .expect("max and min are calls");
                        IrExpr { k: IrKind::Builtin(tr, m, vec![cur, red]), ty: tty.clone(), sp }
                    }
                    RedOp::Sub => self.binary(BinOp::Add, cur, red, sp),
                    RedOp::Div => {
                        // u /= x divides by the product (the Divide reduction is its reciprocal).
                        let IrExpr { k: IrKind::Var(rv), ty, sp: rsp } = red else { return None };
                        self.retarget_product(rv);
                        let prod = IrExpr { k: IrKind::Var(rv), ty, sp: rsp };
                        self.binary(BinOp::Div, cur, prod, sp)
                    }
                    _ => self.binary(r.binop().unwrap(), cur, red, sp),
                }
            }
            AssignOp::Op(r) => {
                let cur = IrExpr { k: IrKind::Var(id), ty: tty.clone(), sp: tsp };
                self.compound(r, cur, v, sp)
            }
        };
        let new = self.coerce(new, &tty, "assigned");
        Some(IrStmt::Assign(id, new))
    }

    /// `let a = [e; N];`: a multi array of `N` copies of `e`, which stays in registers.
    pub(super) fn array_let(
        &mut self,
        name: &Ident,
        ty: Option<&TyAst>,
        elem: &Expr,
        len: &TokenStream,
    ) -> Option<IrStmt> {
        if let Some(t) = ty {
            self.err(
                ast::ty_sp(t),
                "a multi array's type follows its initialiser: write `let a = [0.0f32; 8];`",
            );
        }
        let v = self.expr(elem);
        let t = v.ty.defaulted();
        let el = match t.el {
            ElemTy::Known(e) if e.multi_ok() => e,
            ElemTy::Err => return None,
            _ => {
                self.err(
                    v.sp,
                    format!(
                        "a multi array holds one of f32, f64, i32, u32, bool, Vec3, DVec3, found {}",
                        t.describe()
                    ),
                );
                return None;
            }
        };
        let v = self.coerce(v, &Ty::multi(el), "stored");
        let id = self.declare(name.clone(), Ty::multi(el), None, false);
        self.vars[id].array = Some(len.clone());
        Some(IrStmt::Let(id, v))
    }

    /// A multi array's index: a uni integer.
    pub(super) fn array_index(&mut self, index: &Expr, name: &Ident) -> IrExpr {
        let i = self.expr(index);
        let int = matches!(
            i.ty.el,
            ElemTy::IntLit
                | ElemTy::Known(Elem::Usize | Elem::I32 | Elem::U32 | Elem::U64 | Elem::I64)
                | ElemTy::Opaque(_)
                | ElemTy::Err
        );
        if i.ty.is_multi() {
            // A per-VP index: a gather / scatter over the array's lanes, for element types stored
            // flat (a Vec3 element is three registers).
            let el = self.lookup(&name.to_string()).and_then(|id| self.vars[id].ty.elem());
            if !matches!(i.ty.el, ElemTy::Known(Elem::I32 | Elem::U32) | ElemTy::Err) {
                self.err(
                    i.sp,
                    format!(
                        "a per-VP index of multi array `{name}` is a multi i32 or u32, found {}",
                        i.ty.describe()
                    ),
                );
            } else if matches!(el, Some(Elem::Vec3 | Elem::DVec3)) {
                self.err(i.sp, format!("multi array `{name}` of vectors is indexed by uni values only (a per-VP index needs one element per lane: keep x, y and z in three arrays)"));
            }
        } else if !int {
            self.err(i.sp, format!("an array index is a uni integer, found {}", i.ty.describe()));
        }
        i
    }

    /// `a[i] = e` / `a[i] op= e`: a (masked) write of one element.
    pub(super) fn assign_elem(
        &mut self,
        target: &Ident,
        index: &Expr,
        op: AssignOp,
        value: &Expr,
        sp: SrcRange,
    ) -> Option<IrStmt> {
        let tsp = SrcRange::one(target.span());
        if let Some(id) = self.lookup(&target.to_string())
            && self.vars[id].array.is_none()
            && let ElemTy::Opaque(Some(t)) = &self.vars[id].ty.el
            && let Some((elem, mutable)) = slice_elem(t)
        {
            return self.send(id, elem, mutable, index, op, value, sp);
        }
        let id = match self.lookup(&target.to_string()) {
            Some(id) if self.vars[id].array.is_some() => id,
            found => {
                let what =
                    if found.is_some() { "is not a multi array" } else { "is not defined in this kernel" };
                self.err(
                    tsp,
                    format!(
                        "`{target}` {what}: only a multi array (`let a = [0.0; 8];`) has elements to assign, and a uni slice parameter (`t: uni &mut [f32]`) elements to send to"
                    ),
                );
                let _ = (self.expr(index), self.expr(value));
                return None;
            }
        };
        let i = self.array_index(index, target);
        let v = self.expr(value);
        let ty = self.vars[id].ty.clone();
        let new = match op {
            AssignOp::Set => v,
            AssignOp::Op(r) => {
                let cur = IrExpr { k: IrKind::Elem(id, None), ty: ty.clone(), sp: tsp };
                self.compound(r, cur, v, sp)
            }
        };
        let new = self.coerce(new, &ty, "assigned");
        Some(IrStmt::SetElem(id, i, new))
    }

    /// `[i]..y op= v` into multi `y` at another VP: a send from every active VP.
    fn send_to(
        &mut self,
        axes: &[ast::ShiftAxis],
        target: &Ident,
        op: AssignOp,
        value: &Expr,
        sp: SrcRange,
    ) -> Option<IrStmt> {
        let tsp = SrcRange::one(target.span());
        let mut at = Vec::new();
        for a in axes {
            at.push(match &a.amount {
                None => GetAxis::Same,
                Some(e) => {
                    let v = self.expr(e);
                    self.router_axis(a, v, "a send")
                }
            });
        }
        let v = self.expr(value);
        let Some(id) = self.lookup(&target.to_string()) else {
            self.err(tsp, format!("cannot find `{target}` in this kernel"));
            return None;
        };
        let info = &self.vars[id];
        let elem = info.ty.elem();
        let ok = info.ty.is_multi()
            && info.array.is_none()
            && info.param != Some(ParamKind::In)
            && matches!(elem, Some(Elem::F32 | Elem::F64 | Elem::I32 | Elem::U32));
        if !ok {
            let why = if !info.ty.is_multi() {
                format!(
                    "`{target}` is {}: a send writes another VP's value of a multi variable",
                    info.ty.describe()
                )
            } else if info.param == Some(ParamKind::In) {
                format!(
                    "`{target}` is a read-only multi parameter: declare it `{target}: mut multi T` to send into it"
                )
            } else {
                format!(
                    "a send into a multi variable is of f32, f64, i32 or u32, and `{target}` is {}",
                    info.ty.describe()
                )
            };
            self.err(tsp, why);
            return None;
        }
        let elem = elem.unwrap_or(Elem::F32);
        let kind = self.send_kind(op, elem, sp)?;
        let v = self.coerce(v, &Ty::multi(elem), "sent");
        let idx = IrExpr { k: IrKind::Zero, ty: Ty::multi(Elem::I32), sp };
        Some(IrStmt::Send { target: id, kind, elem, idx, value: v, at: Some(at), sp })
    }

    /// The combining of `op=` for a send of `elem`, or an error.
    fn send_kind(&mut self, op: AssignOp, elem: Elem, sp: SrcRange) -> Option<SendKind> {
        let kind = match op {
            AssignOp::Set => Some(SendKind::Set),
            AssignOp::Op(RedOp::Add) => Some(SendKind::Add),
            AssignOp::Op(RedOp::Mul) => Some(SendKind::Mul),
            AssignOp::Op(RedOp::Max) => Some(SendKind::Max),
            AssignOp::Op(RedOp::Min) => Some(SendKind::Min),
            AssignOp::Op(RedOp::And) => Some(SendKind::And),
            AssignOp::Op(RedOp::Or) => Some(SendKind::Or),
            AssignOp::Op(RedOp::Xor) => Some(SendKind::Xor),
            AssignOp::Op(_) => None,
        };
        let ok = match (kind, elem) {
            (None, _) | (_, Elem::Vec3 | Elem::DVec3) => false,
            (Some(SendKind::Set), _) => true,
            (Some(SendKind::Add | SendKind::Mul | SendKind::Max | SendKind::Min), e) => e != Elem::Bool,
            (Some(SendKind::And | SendKind::Or | SendKind::Xor), e) => e.is_int() || e == Elem::Bool,
        };
        if !ok {
            let tok = match op {
                AssignOp::Set => "=".to_string(),
                AssignOp::Op(r) => r.token().to_string(),
            };
            let hint = match op {
                AssignOp::Op(RedOp::Sub) => " (send the negated value with `+=`)",
                AssignOp::Op(RedOp::Div) => " (send the reciprocal with `*=`)",
                _ => "",
            };
            self.err(sp, format!("no send `{tok}` of {}{hint}: sends are = for every type, += *= >?= <?= for numbers, &= |= ^= for integers and bools", elem.name()));
            return None;
        }
        kind
    }

    /// `t[i] op= v` into uni slice `t`: a send from every active VP.
    #[allow(clippy::too_many_arguments)]
    fn send(
        &mut self,
        id: usize,
        elem: Elem,
        mutable: bool,
        index: &Expr,
        op: AssignOp,
        value: &Expr,
        sp: SrcRange,
    ) -> Option<IrStmt> {
        let name = self.vars[id].name.clone();
        let i = self.expr(index);
        let v = self.expr(value);
        if !mutable {
            self.err(
                sp,
                format!(
                    "`{name}` is not a mutable slice: a kernel sends into a `uni &mut [{}]` parameter",
                    elem.name()
                ),
            );
            return None;
        }
        if self.vars[id].param.is_none() {
            self.err(sp, format!("a send writes into a uni slice parameter, and `{name}` is not one"));
            return None;
        }
        if !i.ty.is_multi() && !v.ty.is_multi() && self.multi_depth == 0 {
            self.err(sp, format!("`{name}[i] op= v` with a uni index and value is host code: write it outside the kernel, or send a multi value (every active VP sends its own)"));
            return None;
        }
        let kind = self.send_kind(op, elem, sp)?;
        let i = self.router_index(i, "a send's index");
        let v = self.coerce(v, &Ty::multi(elem), "sent");
        Some(IrStmt::Send { target: id, kind, elem, idx: i, value: v, at: None, sp })
    }

    /// `cur op= v` of a multi (or uni) variable or element: `cur op v`, or `max` / `min`.
    pub(super) fn compound(&mut self, r: RedOp, cur: IrExpr, v: IrExpr, sp: SrcRange) -> IrExpr {
        match r.binop() {
            Some(b) => self.binary(b, cur, v, sp),
            None => {
                let m = if r == RedOp::Max { "max" } else { "min" };
                let b = crate::builtins::find(m).expect("max and min are built-ins");
                self.builtin_call(b, vec![cur, v], sp)
            }
        }
    }

    /// Turns the hoisted `/=` reduction into a product (see `assign`).
    pub(super) fn retarget_product(&mut self, rv: usize) {
        if let Some(IrStmt::Let(id, e)) = self.pre.last_mut()
            && *id == rv
            && let IrKind::Reduce { kind, .. } = &mut e.k
        {
            *kind = RedKind::Op(RedOp::Mul);
        }
    }
}
