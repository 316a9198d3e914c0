//! Name resolution and typing: the syntax tree to the checked kernel, collecting every error
//! with the span of the tokens at fault (a bad statement is reported and skipped, so one
//! mistake does not hide the next).

use std::collections::HashMap;

use proc_macro2::TokenStream;
use quote::ToTokens;
use syn::Ident;

use crate::ast::{self, AssignOp, BinOp, Block, Elem, Expr, ExprKind, RedOp, Sp, Stmt, TyAst, UnOp, UniTy};
use crate::ir::{El, IExpr, IK, IStmt, Kernel, ParamKind, RedKind, Ty, Var, VarInfo};

/// What a kernel that is being checked knows of the kernels before it.
pub struct Sig {
    pub name: String,
    pub params: Vec<(Ty, ParamKind)>,
    pub ret: Option<Vec<Ty>>,
    pub elemental: bool,
}

pub struct Checker<'a> {
    pub errors: &'a mut Vec<syn::Error>,
    earlier: &'a [Sig],
    vars: Vec<VarInfo>,
    /// Multi-control depth at each variable's declaration.
    decl_depth: Vec<usize>,
    scopes: Vec<HashMap<String, usize>>,
    multi_depth: usize,
    /// Enclosing loops: (multi, multi depth at entry).
    loops: Vec<(bool, usize)>,
    /// Statements the current one needs first (if-expressions, reductions).
    pre: Vec<IStmt>,
    /// Inside a loop condition or range, where nothing can be hoisted.
    no_hoist: bool,
    synth: usize,
    /// `let`s seen so far, and those (by ordinal) to make multi.
    lets: usize,
    promote: &'a std::collections::HashSet<usize>,
    /// Unannotated uni `let`s that turned out to need multi: the next round promotes them.
    pub wants_promotion: Vec<usize>,
    /// Every kernel of the invocation, for the "defined later" hint.
    all_names: &'a [String],
}

fn ty_of(t: &TyAst) -> (Ty, Option<Var>) {
    match t {
        TyAst::Multi(e, _) => (Ty::multi(*e), Some(Var::Multi)),
        TyAst::Uni(UniTy::Elem(e), _) => (Ty::uni(*e), Some(Var::Uni)),
        TyAst::Uni(UniTy::Rust(t), _) => {
            (Ty { var: Var::Uni, el: El::Opaque(Some(t.to_token_stream())) }, Some(Var::Uni))
        }
        TyAst::Bare(e, _) => (Ty::uni(*e), None),
    }
}

/// Element types of two operands, unified: literals adapt, opaque values trust rustc.
fn unify(a: &El, b: &El) -> Option<El> {
    use El::*;
    Some(match (a, b) {
        (Err, _) | (_, Err) => Err,
        (Known(x), Known(y)) if x == y => Known(*x),
        (Known(x), FloatLit) | (FloatLit, Known(x)) if x.is_float() => Known(*x),
        (Known(x), IntLit) | (IntLit, Known(x)) if x.is_int() => Known(*x),
        (FloatLit, FloatLit) => FloatLit,
        (IntLit, IntLit) => IntLit,
        (Opaque(_), o) | (o, Opaque(_)) => match o {
            FloatLit | IntLit | Opaque(_) => Opaque(None),
            o => o.clone(),
        },
        _ => return None,
    })
}

fn var_max(a: &Ty, b: &Ty) -> Var {
    if a.is_multi() || b.is_multi() { Var::Multi } else { Var::Uni }
}

/// The runtime's reductions, by operator and element.
fn reduction_result(kind: RedKind, e: Elem) -> Option<Ty> {
    use Elem::*;
    use RedOp::*;
    let r = match (kind, e) {
        (RedKind::Count, Bool) => Ty::uni(U64),
        (RedKind::Op(Add | Sub | Mul | Max | Min), F32 | F64 | I32 | U32) => Ty::uni(e),
        (RedKind::Op(Div), F32 | F64) => Ty::uni(e),
        (RedKind::Op(And | Or | Xor), I32 | U32 | Bool) => Ty::uni(e),
        (RedKind::ArgMax | RedKind::ArgMin, F32 | I32) => {
            let t: TokenStream = format!("::core::option::Option<({}, usize)>", e.name()).parse().unwrap();
            Ty { var: Var::Uni, el: El::Opaque(Some(t)) }
        }
        _ => return None,
    };
    Some(r)
}

impl<'a> Checker<'a> {
    pub fn new(
        errors: &'a mut Vec<syn::Error>,
        earlier: &'a [Sig],
        promote: &'a std::collections::HashSet<usize>,
        all_names: &'a [String],
    ) -> Checker<'a> {
        Checker {
            errors,
            earlier,
            vars: Vec::new(),
            decl_depth: Vec::new(),
            scopes: vec![HashMap::new()],
            multi_depth: 0,
            loops: Vec::new(),
            pre: Vec::new(),
            no_hoist: false,
            synth: 0,
            lets: 0,
            promote,
            wants_promotion: Vec::new(),
            all_names,
        }
    }

    fn err(&mut self, sp: Sp, msg: impl std::fmt::Display) {
        self.errors.push(sp.error(msg));
    }

    fn declare(&mut self, name: Ident, ty: Ty, param: Option<ParamKind>, synthetic: bool) -> usize {
        let id = self.vars.len();
        if !synthetic {
            self.scopes.last_mut().unwrap().insert(name.to_string(), id);
        }
        self.vars.push(VarInfo { name, ty, param, inferred_let: None, array: None });
        self.decl_depth.push(self.multi_depth);
        id
    }

    fn fresh(&mut self, what: &str, ty: Ty, sp: Sp) -> usize {
        self.synth += 1;
        let name = Ident::new(&format!("__{what}{}", self.synth), sp.lo);
        self.declare(name, ty, None, true)
    }

    fn lookup(&self, name: &str) -> Option<usize> {
        self.scopes.iter().rev().find_map(|s| s.get(name).copied())
    }

    /// Checks one kernel.
    /// Checks one kernel; also returns the `let`s the next round should make multi.
    pub fn kernel(mut self, k: &ast::KernelFn) -> (Kernel, Sig, Vec<usize>) {
        let mut params = Vec::new();
        let mut sig_params = Vec::new();
        for p in &k.params {
            let (ty, _) = ty_of(&p.ty);
            let kind = match (&p.ty, p.inout) {
                (TyAst::Multi(..), true) => ParamKind::InOut,
                (TyAst::Multi(..), false) => ParamKind::In,
                _ => ParamKind::Uni,
            };
            if self.lookup(&p.name.to_string()).is_some() {
                self.err(Sp::one(p.name.span()), format!("parameter `{}` is declared twice", p.name));
            }
            sig_params.push((ty.clone(), kind));
            params.push(self.declare(p.name.clone(), ty, Some(kind), false));
        }
        let ret: Option<Vec<Ty>> = k.ret.as_ref().map(|r| r.iter().map(|t| ty_of(t).0).collect());
        let mut body = Vec::new();
        let tail = self.block_into(&k.body, &mut body, true);
        let mut results = Vec::new();
        match (&ret, tail) {
            (None, None) => {}
            (None, Some(t)) => self.tail_as_stmt(
                t,
                &mut body,
                "this kernel has no result type, so its body cannot end in a value: add `-> multi T` or `-> uni T`, or a `;`",
            ),
            (Some(_), None) => {
                self.err(k.body.sp, "this kernel's body must end in its result (an expression without `;`)");
            }
            (Some(tys), Some(t)) => {
                let items: Vec<&Expr> = match &t.kind {
                    ExprKind::Tuple(items) if tys.len() > 1 => items.iter().collect(),
                    _ => vec![t],
                };
                if items.len() != tys.len() {
                    self.err(
                        t.sp,
                        format!("the kernel returns {} values but this has {}", tys.len(), items.len()),
                    );
                } else {
                    for (e, want) in items.into_iter().zip(tys) {
                        let v = self.expr(e);
                        let v = self.coerce(v, want, "returned");
                        body.append(&mut self.pre);
                        let id = self.fresh("result", want.clone(), e.sp);
                        body.push(IStmt::Let(id, v));
                        results.push(id);
                    }
                }
            }
        }
        let mut elemental = sig_params.iter().all(|(_, k)| *k != ParamKind::InOut);
        for s in &body {
            s.walk(&mut |_| {}, &mut |e| {
                if matches!(e.k, IK::Shift { .. } | IK::Reduce { .. }) {
                    elemental = false;
                }
                if let IK::Call { kernel, .. } = e.k
                    && !self.earlier[kernel].elemental
                {
                    elemental = false;
                }
            });
        }
        if ret.as_ref().is_some_and(|r| r.len() != 1) {
            elemental = false;
        }
        let sig = Sig { name: k.name.to_string(), params: sig_params, ret: ret.clone(), elemental };
        (Kernel { vars: self.vars, params, body, results, ret, elemental }, sig, self.wants_promotion)
    }

    /// Checks a block's statements into `out`; returns its tail expression, unchecked, when
    /// `keep_tail` (the caller decides what the tail means).
    fn block_into<'b>(&mut self, b: &'b Block, out: &mut Vec<IStmt>, keep_tail: bool) -> Option<&'b Expr> {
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
    fn tail_as_stmt(&mut self, t: &Expr, out: &mut Vec<IStmt>, msg: &str) {
        if let ExprKind::If(i) = &t.kind {
            let s = self.stmt_if(i);
            out.append(&mut self.pre);
            out.extend(s);
        } else {
            self.err(t.sp, msg);
        }
    }

    fn scoped_block(&mut self, b: &Block) -> Vec<IStmt> {
        self.scopes.push(HashMap::new());
        let mut out = Vec::new();
        self.block_into(b, &mut out, false);
        self.scopes.pop();
        out
    }

    fn stmt(&mut self, s: &Stmt) -> Option<IStmt> {
        match s {
            Stmt::Let { name, ty, init: Expr { kind: ExprKind::Repeat(elem, len), .. }, .. } => {
                self.lets += 1;
                self.array_let(name, ty.as_ref(), elem, len)
            }
            Stmt::Let { name, ty, init, sp } => {
                let v = self.expr(init);
                let want = ty.as_ref().map(ty_of);
                let annotated = want.is_some();
                let (v, ty) = match want {
                    Some((t, Some(_))) => {
                        let v = self.coerce(v, &t, "assigned");
                        (v, t)
                    }
                    Some((t, None)) => {
                        // A bare element type: the variability follows the value.
                        let t = Ty { var: v.ty.var, el: t.el };
                        let v = self.coerce(v, &t, "assigned");
                        (v, t)
                    }
                    None => {
                        let t = v.ty.defaulted();
                        (v, t)
                    }
                };
                let _ = sp;
                let ordinal = self.lets;
                self.lets += 1;
                let inferred = !annotated && !ty.is_multi();
                let (v, ty) = if inferred && self.promote.contains(&ordinal) {
                    let t = Ty { var: Var::Multi, el: ty.el };
                    (self.coerce(v, &t, "assigned"), t)
                } else {
                    (v, ty)
                };
                let id = self.declare(name.clone(), ty, None, false);
                if inferred {
                    self.vars[id].inferred_let = Some(ordinal);
                }
                Some(IStmt::Let(id, v))
            }
            Stmt::Assign { target, op, value, sp } => self.assign(target, *op, value, *sp),
            Stmt::AssignElem { target, index, op, value, sp } => {
                self.assign_elem(target, index, *op, value, *sp)
            }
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
                Some(IStmt::While { cond: c, body: b })
            }
            Stmt::For { var, lo, hi, body } => {
                let saved = std::mem::replace(&mut self.no_hoist, true);
                let l = self.expr(lo);
                let h = self.expr(hi);
                self.no_hoist = saved;
                let mut el = El::IntLit;
                for e in [&l, &h] {
                    if e.ty.is_multi() {
                        self.err(e.sp, "a `for` range is uni: every VP runs the same iterations (use `while` on a multi condition for per-VP loops)");
                    } else if !matches!(e.ty.el, El::Known(x) if x.is_int())
                        && !matches!(e.ty.el, El::IntLit | El::Opaque(_) | El::Err)
                    {
                        self.err(e.sp, format!("a `for` range needs integers, found {}", e.ty.describe()));
                    } else if let Some(u) = unify(&el, &e.ty.el) {
                        el = u;
                    }
                }
                self.scopes.push(HashMap::new());
                let id = self.declare(var.clone(), Ty { var: Var::Uni, el }, None, false);
                self.loops.push((false, self.multi_depth));
                let mut b = Vec::new();
                self.block_into(body, &mut b, false);
                self.loops.pop();
                self.scopes.pop();
                Some(IStmt::For { var: id, lo: l, hi: h, body: b })
            }
            Stmt::Break(sp) | Stmt::Continue(sp) => {
                let word = if matches!(s, Stmt::Break(_)) { "break" } else { "continue" };
                match self.loops.last() {
                    None => {
                        self.err(*sp, format!("`{word}` outside a loop"));
                        None
                    }
                    Some(&(false, depth)) if self.multi_depth > depth => {
                        self.err(*sp, format!("`{word}` of a uni loop under multi control flow: every VP runs a uni loop's iterations together, so a per-VP `if` cannot leave it (make the loop a `while` on a multi condition)"));
                        None
                    }
                    Some(_) => Some(if word == "break" { IStmt::Break } else { IStmt::Continue }),
                }
            }
            Stmt::Expr(e) => {
                let v = self.expr(e);
                // A call of a kernel without a result has already become its own statement.
                if matches!(v.k, IK::Zero) {
                    return None;
                }
                Some(IStmt::Eval(v))
            }
        }
    }

    fn stmt_if(&mut self, i: &ast::IfAst) -> Option<IStmt> {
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
        Some(IStmt::If { cond: c, then, els })
    }

    fn assign(&mut self, target: &Ident, op: AssignOp, value: &Expr, sp: Sp) -> Option<IStmt> {
        let tsp = Sp::one(target.span());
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
                // `u op= multi`: the C* reduction assignment.
                let red = self.reduction(RedKind::Op(r), v, sp);
                let cur = IExpr { k: IK::Var(id), ty: tty.clone(), sp: tsp };
                match r {
                    RedOp::Max | RedOp::Min => {
                        let m = if r == RedOp::Max { "max" } else { "min" };
                        IExpr { k: IK::Builtin("MinMax", m, vec![cur, red]), ty: tty.clone(), sp }
                    }
                    RedOp::Sub => self.binary(BinOp::Add, cur, red, sp),
                    RedOp::Div => {
                        // u /= x divides by the product (the Divide reduction is its reciprocal).
                        let IExpr { k: IK::Var(rv), ty, sp: rsp } = red else { return None };
                        self.retarget_product(rv);
                        let prod = IExpr { k: IK::Var(rv), ty, sp: rsp };
                        self.binary(BinOp::Div, cur, prod, sp)
                    }
                    _ => self.binary(r.binop().unwrap(), cur, red, sp),
                }
            }
            AssignOp::Op(r) => {
                let cur = IExpr { k: IK::Var(id), ty: tty.clone(), sp: tsp };
                self.compound(r, cur, v, sp)
            }
        };
        let new = self.coerce(new, &tty, "assigned");
        Some(IStmt::Assign(id, new))
    }

    /// `let a = [e; N];`: a multi array of `N` copies of `e`, which stays in registers.
    fn array_let(
        &mut self,
        name: &Ident,
        ty: Option<&TyAst>,
        elem: &Expr,
        len: &TokenStream,
    ) -> Option<IStmt> {
        if let Some(t) = ty {
            self.err(
                ast::ty_sp(t),
                "a multi array's type follows its initialiser: write `let a = [0.0f32; 8];`",
            );
        }
        let v = self.expr(elem);
        let t = v.ty.defaulted();
        let el = match t.el {
            El::Known(e) if e.multi_ok() => e,
            El::Err => return None,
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
        Some(IStmt::Let(id, v))
    }

    /// A multi array's index: a uni integer.
    fn array_index(&mut self, index: &Expr, name: &Ident) -> IExpr {
        let i = self.expr(index);
        let int = matches!(
            i.ty.el,
            El::IntLit
                | El::Known(Elem::Usize | Elem::I32 | Elem::U32 | Elem::U64 | Elem::I64)
                | El::Opaque(_)
                | El::Err
        );
        if i.ty.is_multi() {
            self.err(i.sp, format!("multi array `{name}` is indexed by uni values only: every VP reads the same element (a per-VP index would gather; select between elements instead)"));
        } else if !int {
            self.err(i.sp, format!("an array index is a uni integer, found {}", i.ty.describe()));
        }
        i
    }

    /// `a[i] = e` / `a[i] op= e`: a (masked) write of one element.
    fn assign_elem(
        &mut self,
        target: &Ident,
        index: &Expr,
        op: AssignOp,
        value: &Expr,
        sp: Sp,
    ) -> Option<IStmt> {
        let tsp = Sp::one(target.span());
        let id = match self.lookup(&target.to_string()) {
            Some(id) if self.vars[id].array.is_some() => id,
            found => {
                let what =
                    if found.is_some() { "is not a multi array" } else { "is not defined in this kernel" };
                self.err(
                    tsp,
                    format!(
                        "`{target}` {what}: only a multi array (`let a = [0.0; 8];`) has elements to assign"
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
                let cur = IExpr { k: IK::Elem(id, None), ty: ty.clone(), sp: tsp };
                self.compound(r, cur, v, sp)
            }
        };
        let new = self.coerce(new, &ty, "assigned");
        Some(IStmt::SetElem(id, i, new))
    }

    /// `cur op= v` of a multi (or uni) variable or element: `cur op v`, or `max` / `min`.
    fn compound(&mut self, r: RedOp, cur: IExpr, v: IExpr, sp: Sp) -> IExpr {
        match r.binop() {
            Some(b) => self.binary(b, cur, v, sp),
            None => {
                let m = if r == RedOp::Max { "max" } else { "min" };
                self.builtin_call(m, vec![cur, v], sp)
            }
        }
    }

    /// Turns the hoisted `/=` reduction into a product (see `assign`).
    fn retarget_product(&mut self, rv: usize) {
        if let Some(IStmt::Let(id, e)) = self.pre.last_mut()
            && *id == rv
            && let IK::Reduce { kind, .. } = &mut e.k
        {
            *kind = RedKind::Op(RedOp::Mul);
        }
    }

    fn want_bool(&mut self, c: IExpr, what: &str) -> IExpr {
        if !matches!(c.ty.el, El::Known(Elem::Bool) | El::Err | El::Opaque(_)) {
            self.err(c.sp, format!("{what} must be bool, found {}", c.ty.describe()));
        }
        c
    }

    /// `v` as a value of type `want`: broadcast from uni to multi where needed, literals
    /// settled; a multi value where a uni is wanted, or another element type, is an error.
    fn coerce(&mut self, v: IExpr, want: &Ty, what: &str) -> IExpr {
        if matches!(v.ty.el, El::Err) || matches!(want.el, El::Err) {
            return v;
        }
        if v.ty.is_multi() && !want.is_multi() {
            self.err(
                v.sp,
                format!("a multi value {what} as a uni ({} expected, found {}): reduce it first, e.g. `(+= x)`, `(>?= x)`", want.describe(), v.ty.describe()),
            );
            return v;
        }
        if unify(&v.ty.el, &want.el).is_none()
            || matches!((&v.ty.el, &want.el), (El::Known(a), El::Known(b)) if a != b)
        {
            self.err(
                v.sp,
                format!("mismatched element types: {} expected, found {}", want.describe(), v.ty.describe()),
            );
            return v;
        }
        let mut v = v;
        if !matches!(want.el, El::Opaque(_)) {
            v.ty.el = want.el.clone();
        }
        if want.is_multi() && !v.ty.is_multi() {
            let sp = v.sp;
            return IExpr { k: IK::Splat(Box::new(v)), ty: want.clone(), sp };
        }
        v
    }

    /// Hoists a reduction of `v` into a fresh uni variable and returns a read of it.
    fn reduction(&mut self, kind: RedKind, v: IExpr, sp: Sp) -> IExpr {
        if !v.ty.is_multi() {
            if !matches!(v.ty.el, El::Err) {
                self.err(v.sp, format!("a reduction applies to a multi value, found {}: a uni value is already the same on every VP", v.ty.describe()));
            }
            return IExpr { k: IK::Zero, ty: Ty::err(), sp };
        }
        let Some(e) = v.ty.elem() else { return IExpr { k: IK::Zero, ty: Ty::err(), sp } };
        let kind = if kind == RedKind::Op(RedOp::Add) && e == Elem::Bool { RedKind::Count } else { kind };
        let Some(rt) = reduction_result(kind, e) else {
            let what = match kind {
                RedKind::Op(o) => format!("`({} x)`", o.token()),
                RedKind::ArgMax => "`argmax`".into(),
                RedKind::ArgMin => "`argmin`".into(),
                RedKind::Count => "`count`".into(),
            };
            self.err(sp, format!("no reduction {what} for multi {}", e.name()));
            return IExpr { k: IK::Zero, ty: Ty::err(), sp };
        };
        if self.multi_depth > 0 {
            self.err(sp, "a reduction under multi control flow: its uni result would be written per VP; reduce outside the `if` / `while` (a masked value such as `select(c, x, 0.0)` selects the VPs)");
            return IExpr { k: IK::Zero, ty: rt, sp };
        }
        if self.no_hoist {
            self.err(
                sp,
                "a reduction in a loop condition or range: compute it into a uni variable in the loop body",
            );
            return IExpr { k: IK::Zero, ty: rt, sp };
        }
        let id = self.fresh("red", rt.clone(), sp);
        self.pre.push(IStmt::Let(
            id,
            IExpr { k: IK::Reduce { kind, elem: e, operand: Box::new(v), tiles: None }, ty: rt.clone(), sp },
        ));
        IExpr { k: IK::Var(id), ty: rt, sp }
    }

    /// Turns the reduction just hoisted (read as `r`) into a reduction per tile.
    fn make_per_tile(&mut self, r: IExpr, tw: IExpr, th: IExpr, sp: Sp) -> IExpr {
        let IK::Var(rv) = r.k else { return r };
        let Some(IStmt::Let(id, e)) = self.pre.last_mut() else { return r };
        if *id != rv {
            return r;
        }
        let IK::Reduce { kind, elem, tiles, .. } = &mut e.k else { return r };
        let out = match (*kind, *elem) {
            (RedKind::Op(RedOp::Or | RedOp::And | RedOp::Xor), Elem::Bool) => "bool",
            (RedKind::Count, Elem::Bool) => "u64",
            (
                RedKind::Op(RedOp::Add | RedOp::Max | RedOp::Min | RedOp::Or | RedOp::And | RedOp::Xor),
                Elem::I32,
            ) => "i32",
            (RedKind::Op(RedOp::Add | RedOp::Max | RedOp::Min), Elem::U32) => "u32",
            (_, elem) => {
                let elem = elem.name();
                self.err(sp, format!("no reduction per tile of this operator for multi {elem} (per tile: or, and, xor and counts of bool; sums, max, min, or, and, xor of i32; sums, max, min of u32)"));
                return IExpr { k: IK::Zero, ty: Ty::err(), sp };
            }
        };
        *tiles = Some(Box::new((tw, th)));
        let t: TokenStream = format!("::std::vec::Vec<{out}>").parse().unwrap();
        let ty = Ty { var: Var::Uni, el: El::Opaque(Some(t)) };
        e.ty = ty.clone();
        self.vars[rv].ty = ty.clone();
        IExpr { k: IK::Var(rv), ty, sp }
    }

    fn binary(&mut self, op: BinOp, a: IExpr, b: IExpr, sp: Sp) -> IExpr {
        let var = var_max(&a.ty, &b.ty);
        let bad = |me: &mut Self, a: &IExpr, b: &IExpr| {
            me.err(
                sp,
                format!("`{}` cannot combine {} and {}", op.token(), a.ty.describe(), b.ty.describe()),
            );
            IExpr { k: IK::Zero, ty: Ty::err(), sp }
        };
        if matches!(a.ty.el, El::Err) || matches!(b.ty.el, El::Err) {
            return IExpr { k: IK::Zero, ty: Ty::err(), sp };
        }
        // Vectors scale by floats. An opaque uni operand (a field of a Rust struct) beside a vector
        // is taken to be a vector in a sum or difference, a scalar in a product (rustc checks).
        let (mut ae, mut be) = (a.ty.elem(), b.ty.elem());
        // The vector type of the operation (Vec3 or DVec3), if an operand is a vector.
        let vec = [ae, be].into_iter().flatten().find(|e| e.is_vector());
        let opaque = |e: &El| matches!(e, El::Opaque(_));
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
            let scalar =
                |e: &El| matches!(e, El::FloatLit | El::Opaque(_)) || matches!(e, El::Known(x) if *x == comp);
            let ok = match op {
                BinOp::Add | BinOp::Sub => ae == be,
                BinOp::Mul => (ae == Some(v) && scalar(&b.ty.el)) || (be == Some(v) && scalar(&a.ty.el)),
                BinOp::Div => ae == Some(v) && scalar(&b.ty.el),
                _ => false,
            };
            if !ok {
                return bad(self, &a, &b);
            }
            let (a, b) = (self.settle(a, var, ae.unwrap_or(comp)), self.settle(b, var, be.unwrap_or(comp)));
            return IExpr { k: IK::Bin(op, Box::new(a), Box::new(b)), ty: Ty { var, el: El::Known(v) }, sp };
        }
        let Some(el) = unify(&a.ty.el, &b.ty.el) else { return bad(self, &a, &b) };
        let e = match &el {
            El::Known(e) => Some(*e),
            _ => None,
        };
        let is_bool = e == Some(Elem::Bool);
        let ok = match op {
            BinOp::Add | BinOp::Sub | BinOp::Mul => !is_bool,
            BinOp::Div => !(is_bool || var == Var::Multi && e.is_some_and(|e| e.is_int())),
            BinOp::Rem => var == Var::Uni && !is_bool,
            BinOp::BitAnd | BinOp::BitOr | BinOp::BitXor => {
                !e.is_some_and(|e| e.is_float()) && !matches!(el, El::FloatLit)
            }
            BinOp::And | BinOp::Or => is_bool || matches!(el, El::Opaque(_)),
            BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge => !is_bool,
            BinOp::Eq | BinOp::Ne => true,
        };
        if !ok {
            if var == Var::Multi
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
                return IExpr { k: IK::Zero, ty: Ty::err(), sp };
            }
            return bad(self, &a, &b);
        }
        let default = match el {
            El::FloatLit => Elem::F32,
            _ => Elem::I32,
        };
        let settled_el = match &el {
            El::FloatLit | El::IntLit if var == Var::Multi => El::Known(default),
            o => o.clone(),
        };
        let (a, b) = if let El::Known(k) = settled_el {
            (self.settle(a, var, k), self.settle(b, var, k))
        } else {
            (a, b)
        };
        let ty = if op.is_cmp() { Ty { var, el: El::Known(Elem::Bool) } } else { Ty { var, el: settled_el } };
        IExpr { k: IK::Bin(op, Box::new(a), Box::new(b)), ty, sp }
    }

    /// Settles a literal operand to `e` and broadcasts a uni operand of a multi operation.
    fn settle(&mut self, mut v: IExpr, var: Var, e: Elem) -> IExpr {
        // An opaque uni operand is taken to be of the other operand's type (rustc checks it).
        if matches!(v.ty.el, El::FloatLit | El::IntLit | El::Opaque(_)) {
            v.ty.el = El::Known(e);
        }
        if var == Var::Multi && !v.ty.is_multi() {
            let sp = v.sp;
            let ty = Ty { var: Var::Multi, el: v.ty.el.clone() };
            return IExpr { k: IK::Splat(Box::new(v)), ty, sp };
        }
        v
    }

    fn expr(&mut self, e: &Expr) -> IExpr {
        let sp = e.sp;
        match &e.kind {
            ExprKind::Float(l) => {
                let el = match l.suffix() {
                    "f32" => El::Known(Elem::F32),
                    "f64" => El::Known(Elem::F64),
                    _ => El::FloatLit,
                };
                IExpr { k: IK::Float(l.clone()), ty: Ty { var: Var::Uni, el }, sp }
            }
            ExprKind::Int(l) => {
                let el = match Elem::from_ident(l.suffix()) {
                    Some(x) if x.is_int() => El::Known(x),
                    Some(Elem::F32) | Some(Elem::F64) => El::Known(Elem::from_ident(l.suffix()).unwrap()),
                    _ => El::IntLit,
                };
                IExpr { k: IK::Int(l.clone()), ty: Ty { var: Var::Uni, el }, sp }
            }
            ExprKind::Bool(b) => IExpr { k: IK::Bool(*b), ty: Ty::uni(Elem::Bool), sp },
            ExprKind::Name(n) => match self.lookup(&n.to_string()) {
                Some(id) if self.vars[id].array.is_some() => {
                    self.err(sp, format!("`{n}` is a multi array: read one element at a time, `{n}[i]`"));
                    IExpr { k: IK::Zero, ty: Ty::err(), sp }
                }
                Some(id) => IExpr { k: IK::Var(id), ty: self.vars[id].ty.clone(), sp },
                None if is_const_name(&n.to_string()) => {
                    IExpr { k: IK::Const(n.clone()), ty: Ty { var: Var::Uni, el: El::Opaque(None) }, sp }
                }
                None => {
                    let hint = if self.all_names.iter().any(|s| *n == s) {
                        " (a kernel is called with arguments)"
                    } else {
                        " (values from outside a kernel come in as parameters)"
                    };
                    self.err(sp, format!("cannot find `{n}` in this kernel{hint}"));
                    IExpr { k: IK::Zero, ty: Ty::err(), sp }
                }
            },
            ExprKind::Paren(inner) => self.expr(inner),
            ExprKind::Unary(op, inner) => {
                let v = self.expr(inner);
                let ok = matches!(
                    (op, &v.ty.el),
                    (_, El::Err | El::Opaque(_))
                        | (
                            UnOp::Neg,
                            El::Known(
                                Elem::F32 | Elem::F64 | Elem::I32 | Elem::I64 | Elem::Vec3 | Elem::DVec3
                            )
                        )
                        | (UnOp::Neg, El::FloatLit | El::IntLit)
                        | (UnOp::Not, El::Known(Elem::Bool | Elem::I32 | Elem::U32) | El::IntLit)
                );
                if !ok {
                    let t = if *op == UnOp::Neg { "-" } else { "!" };
                    self.err(sp, format!("`{t}` cannot apply to {}", v.ty.describe()));
                }
                let ty = v.ty.clone();
                IExpr { k: IK::Un(*op, Box::new(v)), ty, sp }
            }
            ExprKind::Binary(op, a, b) => {
                let a = self.expr(a);
                let b = self.expr(b);
                self.binary(*op, a, b, sp)
            }
            ExprKind::Cast(inner, t) => {
                let v = self.expr(inner);
                let (tt, kind) = ty_of(t);
                if kind.is_some() {
                    self.err(ast::ty_sp(t), "`as` converts the element type; write `x as f32`");
                }
                let Some(to) = tt.elem() else { return IExpr { k: IK::Zero, ty: Ty::err(), sp } };
                let from = match v.ty.el {
                    El::Known(f) => Some(f),
                    El::FloatLit => Some(Elem::F64),
                    El::IntLit => Some(Elem::I64),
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
                let var = v.ty.var;
                let v = if matches!(v.ty.el, El::FloatLit | El::IntLit) {
                    // A literal is written in the target type directly.
                    IExpr { ty: Ty { var, el: El::Known(to) }, ..v }
                } else {
                    v
                };
                if v.ty.elem() == Some(to) {
                    return v;
                }
                IExpr { k: IK::Cast(Box::new(v), to), ty: Ty { var, el: El::Known(to) }, sp }
            }
            ExprKind::Call(name, args) => {
                let n = name.to_string();
                if let Some(k) = self.earlier.iter().position(|s| s.name == n) {
                    return self.kernel_call(k, args, sp);
                }
                match n.as_str() {
                    "argmax" | "argmin" | "count" | "any" | "all" => {
                        if args.len() != 1 {
                            self.err(sp, format!("`{n}` takes one multi argument"));
                            return IExpr { k: IK::Zero, ty: Ty::err(), sp };
                        }
                        let v = self.expr(&args[0]);
                        let kind = match n.as_str() {
                            "argmax" => RedKind::ArgMax,
                            "argmin" => RedKind::ArgMin,
                            "count" => RedKind::Count,
                            "any" => RedKind::Op(RedOp::Or),
                            _ => RedKind::Op(RedOp::And),
                        };
                        if matches!(kind, RedKind::Count | RedKind::Op(_))
                            && v.ty.is_multi()
                            && v.ty.elem() != Some(Elem::Bool)
                            && !matches!(v.ty.el, El::Err)
                        {
                            self.err(v.sp, format!("`{n}` needs a multi bool, found {}", v.ty.describe()));
                            return IExpr { k: IK::Zero, ty: Ty::err(), sp };
                        }
                        self.reduction(kind, v, sp)
                    }
                    _ => {
                        let vals: Vec<IExpr> = args.iter().map(|a| self.expr(a)).collect();
                        self.builtin_call(&n, vals, sp)
                    }
                }
            }
            ExprKind::Method(recv, name, args) => {
                let r = self.expr(recv);
                let vals: Vec<IExpr> = args.iter().map(|a| self.expr(a)).collect();
                if r.ty.is_multi() || vals.iter().any(|v| v.ty.is_multi()) {
                    self.err(sp, format!("`.{name}(..)`: methods are for uni Rust values; multi values use the built-in functions (`dot(a, b)`, `length(v)`, `sqrt(x)`, ...)"));
                    return IExpr { k: IK::Zero, ty: Ty::err(), sp };
                }
                IExpr {
                    k: IK::Method(Box::new(r), name.clone(), vals),
                    ty: Ty { var: Var::Uni, el: El::Opaque(None) },
                    sp,
                }
            }
            ExprKind::Field(recv, name) => {
                let r = self.expr(recv);
                match (&r.ty.el, name.to_string().as_str()) {
                    (El::Known(v @ (Elem::Vec3 | Elem::DVec3)), "x" | "y" | "z") => {
                        let ty = Ty { var: r.ty.var, el: El::Known(v.component().unwrap_or(Elem::F32)) };
                        IExpr { k: IK::Field(Box::new(r), name.clone()), ty, sp }
                    }
                    (El::Opaque(_), _) if !r.ty.is_multi() => IExpr {
                        k: IK::Field(Box::new(r), name.clone()),
                        ty: Ty { var: Var::Uni, el: El::Opaque(None) },
                        sp,
                    },
                    (El::Err, _) => r,
                    _ => {
                        self.err(sp, format!("{} has no field `{name}`", r.ty.describe()));
                        IExpr { k: IK::Zero, ty: Ty::err(), sp }
                    }
                }
            }
            ExprKind::Index(base, idx)
                if let ExprKind::Name(n) = &base.kind
                    && let Some(id) = self.lookup(&n.to_string())
                    && self.vars[id].array.is_some() =>
            {
                let i = self.array_index(idx, n);
                IExpr { k: IK::Elem(id, Some(Box::new(i))), ty: self.vars[id].ty.clone(), sp }
            }
            ExprKind::Index(base, idx) => {
                let b = self.expr(base);
                let i = self.expr(idx);
                if b.ty.is_multi() || i.ty.is_multi() {
                    self.err(sp, "indexing is for uni Rust values (a per-VP index into memory is a router operation, which the language does not have)");
                    return IExpr { k: IK::Zero, ty: Ty::err(), sp };
                }
                IExpr {
                    k: IK::Index(Box::new(b), Box::new(i)),
                    ty: Ty { var: Var::Uni, el: El::Opaque(None) },
                    sp,
                }
            }
            ExprKind::Shift { axes, operand, fill } => self.shift(axes, operand, fill.as_deref(), sp),
            ExprKind::Reduce(op, inner, None) => {
                let v = self.expr(inner);
                self.reduction(RedKind::Op(*op), v, sp)
            }
            ExprKind::Reduce(op, inner, Some(tiles)) => {
                let v = self.expr(inner);
                let (tw, th) = (self.expr(&tiles.0), self.expr(&tiles.1));
                for t in [&tw, &th] {
                    let int = matches!(
                        t.ty.el,
                        El::IntLit
                            | El::Known(Elem::Usize | Elem::I32 | Elem::U32 | Elem::U64 | Elem::I64)
                            | El::Opaque(_)
                            | El::Err
                    );
                    if t.ty.is_multi() || !int {
                        self.err(t.sp, format!("a tile side is a uni integer, found {}", t.ty.describe()));
                    }
                }
                let r = self.reduction(RedKind::Op(*op), v, sp);
                self.make_per_tile(r, tw, th, sp)
            }
            ExprKind::If(i) => self.if_value(i, sp),
            ExprKind::Tuple(_) => {
                self.err(sp, "tuples are only a kernel's multiple results");
                IExpr { k: IK::Zero, ty: Ty::err(), sp }
            }
            ExprKind::Repeat(..) => {
                self.err(sp, "a multi array `[x; N]` is only a `let`'s initialiser: `let a = [0.0; 8];`");
                IExpr { k: IK::Zero, ty: Ty::err(), sp }
            }
        }
    }

    fn if_value(&mut self, i: &ast::IfAst, sp: Sp) -> IExpr {
        if self.no_hoist {
            self.err(sp, "an `if` value in a loop condition or range: compute it in a variable first");
            return IExpr { k: IK::Zero, ty: Ty::err(), sp };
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
                    IExpr { k: IK::Zero, ty: Ty::err(), sp: b.sp }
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
        let var = if multi { Var::Multi } else { var_max(&a.ty, &b.ty) };
        let el = match unify(&a.ty.el, &b.ty.el) {
            Some(el) => el,
            None => {
                self.err(
                    sp,
                    format!("the branches have different types: {} and {}", a.ty.describe(), b.ty.describe()),
                );
                El::Err
            }
        };
        let ty = Ty { var, el }.defaulted();
        let id = self.fresh("if", ty.clone(), sp);
        self.pre.push(IStmt::Let(id, IExpr { k: IK::Zero, ty: ty.clone(), sp }));
        let (mut then, mut els) = (arms.remove(0), arms.remove(0));
        let a = self.coerce(a, &ty, "assigned");
        let b = self.coerce(b, &ty, "assigned");
        then.push(IStmt::Assign(id, a));
        els.push(IStmt::Assign(id, b));
        self.pre.push(IStmt::If { cond: c, then, els });
        IExpr { k: IK::Var(id), ty, sp }
    }

    fn shift(&mut self, axes: &[ast::ShiftAxis], operand: &Expr, fill: Option<&Expr>, sp: Sp) -> IExpr {
        let ExprKind::Name(n) = &operand.kind else { unreachable!("the parser only makes named operands") };
        let Some(id) = self.lookup(&n.to_string()) else {
            self.err(operand.sp, format!("cannot find `{n}` in this kernel"));
            return IExpr { k: IK::Zero, ty: Ty::err(), sp };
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
            return IExpr { k: IK::Zero, ty: Ty::err(), sp };
        }
        if ty.elem().is_some_and(Elem::is_vector) {
            self.err(
                sp,
                "a multi vector cannot be shifted yet: shift its components (bind `v.x` etc. with `let`)",
            );
            return IExpr { k: IK::Zero, ty: Ty::err(), sp };
        }
        let mut offsets = Vec::new();
        for a in axes {
            match &a.amount {
                None => offsets.push(None),
                Some(e) => {
                    let v = self.expr(e);
                    if v.ty.is_multi() {
                        self.err(v.sp, "a shift's offset is uni: every VP moves by the same amount");
                    } else if !matches!(
                        v.ty.el,
                        El::IntLit
                            | El::Known(Elem::I32 | Elem::Usize | Elem::I64 | Elem::U32 | Elem::U64)
                            | El::Opaque(_)
                            | El::Err
                    ) {
                        self.err(v.sp, format!("a shift's offset is an integer, found {}", v.ty.describe()));
                    }
                    offsets.push(Some((a.neg, v)));
                }
            }
        }
        let fill = fill.map(|f| {
            let v = self.expr(f);
            let want = Ty { var: Var::Uni, el: ty.el.clone() };
            Box::new(self.coerce(v, &want, "used as the fill value"))
        });
        IExpr { k: IK::Shift { var: id, offsets, fill }, ty, sp }
    }

    fn kernel_call(&mut self, k: usize, args: &[Expr], sp: Sp) -> IExpr {
        let sig = &self.earlier[k];
        let (name, params, ret, elemental) =
            (sig.name.clone(), sig.params.clone(), sig.ret.clone(), sig.elemental);
        let vals: Vec<IExpr> = args.iter().map(|a| self.expr(a)).collect();
        if vals.len() != params.len() {
            self.err(sp, format!("kernel `{name}` takes {} arguments, found {}", params.len(), vals.len()));
            return IExpr { k: IK::Zero, ty: Ty::err(), sp };
        }
        if !elemental {
            return self.host_call(k, &name, &params, ret, vals, sp);
        }
        let args = vals.into_iter().zip(&params).map(|(v, (t, _))| self.coerce(v, t, "passed")).collect();
        let rt = ret.and_then(|r| r.into_iter().next()).unwrap_or_else(Ty::err);
        IExpr { k: IK::Call { kernel: k, args }, ty: rt, sp }
    }

    /// A kernel with passes of its own: hoisted into its own statement, which runs on the host
    /// between the caller's passes.
    fn host_call(
        &mut self,
        k: usize,
        name: &str,
        params: &[(Ty, ParamKind)],
        ret: Option<Vec<Ty>>,
        vals: Vec<IExpr>,
        sp: Sp,
    ) -> IExpr {
        let err = IExpr { k: IK::Zero, ty: Ty::err(), sp };
        if self.multi_depth > 0 {
            self.err(sp, format!("kernel `{name}` runs passes of its own (it shifts, reduces or updates in place), so it cannot run under multi control flow"));
            return err;
        }
        if self.no_hoist {
            self.err(
                sp,
                format!(
                    "kernel `{name}` runs passes of its own: call it in the loop body, not in its condition"
                ),
            );
            return err;
        }
        if ret.as_ref().is_some_and(|r| r.len() > 1) {
            self.err(sp, format!("kernel `{name}` returns several values: call it from Rust"));
            return err;
        }
        let mut args = Vec::new();
        let mut inout = Vec::new();
        for (v, (t, kind)) in vals.into_iter().zip(params) {
            if *kind == ParamKind::Uni {
                args.push(self.coerce(v, t, "passed"));
                inout.push(false);
                continue;
            }
            let IK::Var(id) = v.k else {
                if !matches!(v.ty.el, El::Err) {
                    self.err(v.sp, format!("kernel `{name}` runs passes of its own and reads its multi arguments from memory: pass a multi variable (bind this value with `let` first)"));
                }
                return err;
            };
            if !self.vars[id].ty.is_multi() {
                self.err(
                    v.sp,
                    format!(
                        "kernel `{name}` takes a multi value here: pass a multi variable, found {}",
                        v.ty.describe()
                    ),
                );
                return err;
            }
            if self.vars[id].ty.el_name() != t.el_name() {
                self.err(
                    v.sp,
                    format!("mismatched element types: {} expected, found {}", t.describe(), v.ty.describe()),
                );
                return err;
            }
            if *kind == ParamKind::InOut && self.vars[id].param == Some(ParamKind::In) {
                self.err(v.sp, format!("kernel `{name}` updates this argument in place, but it is a read-only multi parameter: declare it `mut multi T`"));
                return err;
            }
            args.push(v);
            inout.push(*kind == ParamKind::InOut);
        }
        let call = |ty: Ty| IExpr { k: IK::HostCall { kernel: k, args, inout }, ty, sp };
        match ret.and_then(|r| r.into_iter().next()) {
            Some(rt) => {
                let id = self.fresh("call", rt.clone(), sp);
                self.pre.push(IStmt::Let(id, call(rt.clone())));
                IExpr { k: IK::Var(id), ty: rt, sp }
            }
            None => {
                self.pre.push(IStmt::Eval(call(Ty::err())));
                IExpr { k: IK::Zero, ty: Ty::err(), sp }
            }
        }
    }

    fn builtin_call(&mut self, n: &str, vals: Vec<IExpr>, sp: Sp) -> IExpr {
        let arity = |me: &mut Self, want: usize| {
            if vals.len() != want {
                me.err(
                    sp,
                    format!(
                        "`{n}` takes {want} argument{}, found {}",
                        if want == 1 { "" } else { "s" },
                        vals.len()
                    ),
                );
                false
            } else {
                true
            }
        };
        let err = IExpr { k: IK::Zero, ty: Ty::err(), sp };
        match n {
            "sqrt" | "floor" | "ceil" | "trunc" | "round" | "abs" => {
                if !arity(self, 1) {
                    return err;
                }
                let v = vals.into_iter().next().unwrap();
                let t = v.ty.defaulted();
                let (tr, ok) = match t.el {
                    El::Known(Elem::F32 | Elem::F64) => ("Float", true),
                    El::Known(Elem::I32) if n == "abs" => ("IntAbs", true),
                    El::Opaque(_) | El::Err => ("Float", true),
                    _ => ("Float", false),
                };
                if !ok {
                    self.err(sp, format!("`{n}` needs a float, found {}", t.describe()));
                    return err;
                }
                let v = self.settle(v, t.var, t.elem().unwrap_or(Elem::F32));
                let name: &'static str = match n {
                    "sqrt" => "sqrt",
                    "floor" => "floor",
                    "ceil" => "ceil",
                    "trunc" => "trunc",
                    "round" => "round",
                    _ => "abs",
                };
                IExpr { k: IK::Builtin(tr, name, vec![v]), ty: t, sp }
            }
            "min" | "max" | "mul_add" => {
                let want = if n == "mul_add" { 3 } else { 2 };
                if !arity(self, want) {
                    return err;
                }
                let mut el = vals[0].ty.el.clone();
                let mut var = Var::Uni;
                for v in &vals {
                    var = var_max(&Ty { var, el: El::Err }, &v.ty);
                    match unify(&el, &v.ty.el) {
                        Some(u) => el = u,
                        None => {
                            self.err(
                                sp,
                                format!(
                                    "`{n}` needs arguments of one type, found {} and {}",
                                    vals[0].ty.describe(),
                                    v.ty.describe()
                                ),
                            );
                            return err;
                        }
                    }
                }
                let t = Ty { var, el }.defaulted();
                let good = match t.el {
                    El::Known(e) => e.is_float() || (n != "mul_add" && e.is_int()),
                    _ => true,
                };
                if !good {
                    self.err(sp, format!("`{n}` cannot apply to {}", t.describe()));
                    return err;
                }
                let e = t.elem().unwrap_or(Elem::F32);
                let args = vals.into_iter().map(|v| self.settle(v, var, e)).collect();
                let (tr, m): (&'static str, &'static str) = match n {
                    "min" => ("MinMax", "min"),
                    "max" => ("MinMax", "max"),
                    _ => ("Float", "mul_add"),
                };
                IExpr { k: IK::Builtin(tr, m, args), ty: t, sp }
            }
            "select" => {
                if !arity(self, 3) {
                    return err;
                }
                let mut it = vals.into_iter();
                let (c, a, b) = (it.next().unwrap(), it.next().unwrap(), it.next().unwrap());
                let c = self.want_bool(c, "`select`'s condition");
                let var = var_max(&c.ty, &var_max(&a.ty, &b.ty).into_ty());
                let Some(el) = unify(&a.ty.el, &b.ty.el) else {
                    self.err(
                        sp,
                        format!(
                            "`select` needs two values of one type, found {} and {}",
                            a.ty.describe(),
                            b.ty.describe()
                        ),
                    );
                    return err;
                };
                let t = Ty { var, el }.defaulted();
                let e = t.elem().unwrap_or(Elem::F32);
                let (c, a, b) =
                    (self.settle(c, var, Elem::Bool), self.settle(a, var, e), self.settle(b, var, e));
                IExpr { k: IK::Select(Box::new(c), Box::new(a), Box::new(b)), ty: t, sp }
            }
            "pcoord" | "extent" => {
                if !arity(self, 1) {
                    return err;
                }
                let a = vals.into_iter().next().unwrap();
                if a.ty.is_multi() {
                    self.err(a.sp, format!("`{n}`'s axis is uni"));
                    return err;
                }
                if n == "pcoord" {
                    IExpr { k: IK::PCoord(Box::new(a)), ty: Ty::multi(Elem::I32), sp }
                } else {
                    IExpr { k: IK::Extent(Box::new(a)), ty: Ty::uni(Elem::Usize), sp }
                }
            }
            "vp_index" => {
                if !arity(self, 0) {
                    return err;
                }
                IExpr { k: IK::VpIndex, ty: Ty::multi(Elem::I32), sp }
            }
            "vec3" | "dvec3" => {
                if !arity(self, 3) {
                    return err;
                }
                let var = vals.iter().fold(Var::Uni, |v, x| if x.ty.is_multi() { Var::Multi } else { v });
                // `vec3` of f64 components is a DVec3, as `dvec3` always is.
                let double = n == "dvec3" || vals.iter().any(|v| v.ty.elem() == Some(Elem::F64));
                let (comp, vt) = if double { (Elem::F64, Elem::DVec3) } else { (Elem::F32, Elem::Vec3) };
                let mut args = Vec::new();
                for v in vals {
                    if unify(&v.ty.el, &El::Known(comp)).is_none() {
                        self.err(
                            v.sp,
                            format!("`{n}` takes {} components, found {}", comp.name(), v.ty.describe()),
                        );
                    }
                    args.push(self.settle(v, var, comp));
                }
                IExpr { k: IK::Vec3New(args), ty: Ty { var, el: El::Known(vt) }, sp }
            }
            "dot" | "cross" | "length" | "normalize" => {
                let want = if matches!(n, "dot" | "cross") { 2 } else { 1 };
                if !arity(self, want) {
                    return err;
                }
                let var = vals.iter().fold(Var::Uni, |v, x| if x.ty.is_multi() { Var::Multi } else { v });
                let vt =
                    vals.iter().find_map(|v| v.ty.elem().filter(|e| e.is_vector())).unwrap_or(Elem::Vec3);
                for v in &vals {
                    if !matches!(v.ty.el, El::Opaque(_) | El::Err) && v.ty.elem() != Some(vt) {
                        self.err(
                            v.sp,
                            format!("`{n}` takes {} values, found {}", vt.name(), v.ty.describe()),
                        );
                        return err;
                    }
                }
                let args = vals.into_iter().map(|v| self.settle(v, var, vt)).collect();
                let comp = vt.component().unwrap_or(Elem::F32);
                let (m, out): (&'static str, Elem) = match n {
                    "dot" => ("dot", comp),
                    "cross" => ("cross", vt),
                    "length" => ("length", comp),
                    _ => ("normalize", vt),
                };
                IExpr { k: IK::Builtin("Vector", m, args), ty: Ty { var, el: El::Known(out) }, sp }
            }
            _ if self.all_names.iter().any(|s| s == n) => {
                self.err(sp, format!("kernel `{n}` is defined later in this `kernel!` block: a kernel can call only the kernels defined before it"));
                err
            }
            _ => {
                self.err(sp, format!("cannot find function `{n}`: the built-ins are sqrt, abs, floor, ceil, trunc, round, min, max, mul_add, select, pcoord, extent, vp_index, vec3, dot, cross, length, normalize, argmax, argmin, count, any, all, and the kernels defined earlier in this `kernel!` block"));
                err
            }
        }
    }
}

/// `EPS`, `MAX_IT`: the Rust convention for constants.
fn is_const_name(s: &str) -> bool {
    s.chars().any(|c| c.is_ascii_uppercase())
        && s.chars().all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_')
}

trait IntoTy {
    fn into_ty(self) -> Ty;
}
impl IntoTy for Var {
    fn into_ty(self) -> Ty {
        Ty { var: self, el: El::Err }
    }
}
