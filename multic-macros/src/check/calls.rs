//! Calls: kernels defined earlier (inlined or on the host between passes) and the built-ins of
//! [`crate::builtins`].

use super::*;
use crate::builtins::{self, Builtin, Shape};

impl Checker<'_> {
    pub(super) fn kernel_call(&mut self, k: usize, args: &[Expr], sp: SrcRange) -> IrExpr {
        let sig = &self.earlier[k];
        let (name, params, ret, elemental) =
            (sig.name.clone(), sig.params.clone(), sig.ret.clone(), sig.elemental);
        let vals: Vec<IrExpr> = args.iter().map(|a| self.expr(a)).collect();
        if vals.len() != params.len() {
            self.err(sp, format!("kernel `{name}` takes {} arguments, found {}", params.len(), vals.len()));
            return IrExpr { k: IrKind::Zero, ty: Ty::err(), sp };
        }
        if !elemental {
            return self.host_call(k, &name, &params, ret, vals, sp);
        }
        let args = vals.into_iter().zip(&params).map(|(v, (t, _))| self.coerce(v, t, "passed")).collect();
        let rt = ret.and_then(|r| r.into_iter().next()).unwrap_or_else(Ty::err);
        IrExpr { k: IrKind::Call { kernel: k, args }, ty: rt, sp }
    }

    /// A kernel with passes of its own: hoisted into its own statement, which runs on the host
    /// between the caller's passes.
    pub(super) fn host_call(
        &mut self,
        k: usize,
        name: &str,
        params: &[(Ty, ParamKind)],
        ret: Option<Vec<Ty>>,
        vals: Vec<IrExpr>,
        sp: SrcRange,
    ) -> IrExpr {
        let err = IrExpr { k: IrKind::Zero, ty: Ty::err(), sp };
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
            let IrKind::Var(id) = v.k else {
                if !matches!(v.ty.el, ElemTy::Err) {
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
        let call = |ty: Ty| IrExpr { k: IrKind::HostCall { kernel: k, args, inout }, ty, sp };
        match ret.and_then(|r| r.into_iter().next()) {
            Some(rt) => {
                let id = self.fresh("call", rt.clone(), sp);
                self.pre.push(IrStmt::Let(id, call(rt.clone())));
                IrExpr { k: IrKind::Var(id), ty: rt, sp }
            }
            None => {
                self.pre.push(IrStmt::Eval(call(Ty::err())));
                IrExpr { k: IrKind::Zero, ty: Ty::err(), sp }
            }
        }
    }

    /// A call by name: a kernel defined earlier, or a built-in.
    pub(super) fn call(&mut self, name: &Ident, args: &[Expr], sp: SrcRange) -> IrExpr {
        let n = name.to_string();
        if let Some(k) = self.earlier.iter().position(|s| s.name == n) {
            return self.kernel_call(k, args, sp);
        }
        if let Some(b) = builtins::find(&n)
            && let Shape::Reduction(kind) = b.shape
        {
            return self.reduction_call(b, kind, args, sp);
        }
        let vals: Vec<IrExpr> = args.iter().map(|a| self.expr(a)).collect();
        match builtins::find(&n) {
            Some(b) => self.builtin_call(b, vals, sp),
            None if self.all_names.contains(&n) => {
                self.err(sp, format!("kernel `{n}` is defined later in this `kernel!` block: a kernel can call only the kernels defined before it"));
                IrExpr { k: IrKind::Zero, ty: Ty::err(), sp }
            }
            None => {
                self.err(
                    sp,
                    format!(
                        "cannot find function `{n}`: the built-ins are {}, and the kernels defined earlier in this `kernel!` block",
                        builtins::names()
                    ),
                );
                IrExpr { k: IrKind::Zero, ty: Ty::err(), sp }
            }
        }
    }

    /// `argmax(x)`, `count(b)`, ...: a reduction of one multi value.
    fn reduction_call(&mut self, b: &Builtin, kind: RedKind, args: &[Expr], sp: SrcRange) -> IrExpr {
        let n = b.name;
        if args.len() != 1 {
            self.err(sp, format!("`{n}` takes one multi argument"));
            return IrExpr { k: IrKind::Zero, ty: Ty::err(), sp };
        }
        let v = self.expr(&args[0]);
        if matches!(kind, RedKind::Count | RedKind::Op(_))
            && v.ty.is_multi()
            && v.ty.elem() != Some(Elem::Bool)
            && !matches!(v.ty.el, ElemTy::Err)
        {
            self.err(v.sp, format!("`{n}` needs a multi bool, found {}", v.ty.describe()));
            return IrExpr { k: IrKind::Zero, ty: Ty::err(), sp };
        }
        self.reduction(kind, v, sp)
    }

    /// A built-in other than a reduction, checked by its shape.
    pub(super) fn builtin_call(&mut self, b: &Builtin, vals: Vec<IrExpr>, sp: SrcRange) -> IrExpr {
        let n = b.name;
        let err = IrExpr { k: IrKind::Zero, ty: Ty::err(), sp };
        if vals.len() != b.arity {
            let s = if b.arity == 1 { "" } else { "s" };
            self.err(sp, format!("`{n}` takes {} argument{s}, found {}", b.arity, vals.len()));
            return err;
        }
        let runtime = b.runtime.unwrap_or(("", ""));
        match b.shape {
            Shape::FloatUnary { int_too } => {
                let v = vals.into_iter().next().unwrap();
                let t = v.ty.defaulted();
                let (call, ok) = match t.el {
                    ElemTy::Known(Elem::F32 | Elem::F64) | ElemTy::Opaque(_) | ElemTy::Err => (runtime, true),
                    ElemTy::Known(Elem::I32) if int_too => (builtins::INT_ABS, true),
                    _ => (runtime, false),
                };
                if !ok {
                    self.err(sp, format!("`{n}` needs a float, found {}", t.describe()));
                    return err;
                }
                let v = self.conform(v, t.qual, t.elem().unwrap_or(Elem::F32));
                IrExpr { k: IrKind::Builtin(call.0, call.1, vec![v]), ty: t, sp }
            }
            Shape::SameType { float_only } => {
                let mut el = vals[0].ty.el.clone();
                let mut qual = Qualifier::Uni;
                for v in &vals {
                    qual = combined_qual(&Ty { qual, el: ElemTy::Err }, &v.ty);
                    match unify(&el, &v.ty.el) {
                        Some(u) => el = u,
                        None => {
                            let (a, b) = (vals[0].ty.describe(), v.ty.describe());
                            self.err(sp, format!("`{n}` needs arguments of one type, found {a} and {b}"));
                            return err;
                        }
                    }
                }
                let t = Ty { qual, el }.defaulted();
                let good = match t.el {
                    ElemTy::Known(e) => e.is_float() || (!float_only && e.is_int()),
                    _ => true,
                };
                if !good {
                    self.err(sp, format!("`{n}` cannot apply to {}", t.describe()));
                    return err;
                }
                let e = t.elem().unwrap_or(Elem::F32);
                let args = vals.into_iter().map(|v| self.conform(v, qual, e)).collect();
                IrExpr { k: IrKind::Builtin(runtime.0, runtime.1, args), ty: t, sp }
            }
            Shape::Select => {
                let mut it = vals.into_iter();
                let (c, a, b) = (it.next().unwrap(), it.next().unwrap(), it.next().unwrap());
                let c = self.want_bool(c, "`select`'s condition");
                let qual = combined_qual(&c.ty, &combined_qual(&a.ty, &b.ty).into_ty());
                let Some(el) = unify(&a.ty.el, &b.ty.el) else {
                    let (x, y) = (a.ty.describe(), b.ty.describe());
                    self.err(sp, format!("`select` needs two values of one type, found {x} and {y}"));
                    return err;
                };
                let t = Ty { qual, el }.defaulted();
                let e = t.elem().unwrap_or(Elem::F32);
                let (c, a, b) =
                    (self.conform(c, qual, Elem::Bool), self.conform(a, qual, e), self.conform(b, qual, e));
                IrExpr { k: IrKind::Select(Box::new(c), Box::new(a), Box::new(b)), ty: t, sp }
            }
            Shape::PCoord | Shape::Extent => {
                let a = vals.into_iter().next().unwrap();
                if a.ty.is_multi() {
                    self.err(a.sp, format!("`{n}`'s axis is uni"));
                    return err;
                }
                if b.shape == Shape::PCoord {
                    IrExpr { k: IrKind::PCoord(Box::new(a)), ty: Ty::multi(Elem::I32), sp }
                } else {
                    IrExpr { k: IrKind::Extent(Box::new(a)), ty: Ty::uni(Elem::Usize), sp }
                }
            }
            Shape::VpIndex => IrExpr { k: IrKind::VpIndex, ty: Ty::multi(Elem::I32), sp },
            Shape::Vec3New { double } => {
                let qual = vals
                    .iter()
                    .fold(Qualifier::Uni, |q, x| if x.ty.is_multi() { Qualifier::Multi } else { q });
                // `vec3` of f64 components is a DVec3, as `dvec3` always is.
                let double = double || vals.iter().any(|v| v.ty.elem() == Some(Elem::F64));
                let (comp, vt) = if double { (Elem::F64, Elem::DVec3) } else { (Elem::F32, Elem::Vec3) };
                let mut args = Vec::new();
                for v in vals {
                    if unify(&v.ty.el, &ElemTy::Known(comp)).is_none() {
                        let found = v.ty.describe();
                        self.err(v.sp, format!("`{n}` takes {} components, found {found}", comp.name()));
                    }
                    args.push(self.conform(v, qual, comp));
                }
                IrExpr { k: IrKind::Vec3New(args), ty: Ty { qual, el: ElemTy::Known(vt) }, sp }
            }
            Shape::Vector { to_vector } => {
                let qual = vals
                    .iter()
                    .fold(Qualifier::Uni, |q, x| if x.ty.is_multi() { Qualifier::Multi } else { q });
                let vt =
                    vals.iter().find_map(|v| v.ty.elem().filter(|e| e.is_vector())).unwrap_or(Elem::Vec3);
                for v in &vals {
                    if !matches!(v.ty.el, ElemTy::Opaque(_) | ElemTy::Err) && v.ty.elem() != Some(vt) {
                        let found = v.ty.describe();
                        self.err(v.sp, format!("`{n}` takes {} values, found {found}", vt.name()));
                        return err;
                    }
                }
                let args = vals.into_iter().map(|v| self.conform(v, qual, vt)).collect();
                let out = if to_vector { vt } else { vt.component().unwrap_or(Elem::F32) };
                IrExpr {
                    k: IrKind::Builtin(runtime.0, runtime.1, args),
                    ty: Ty { qual, el: ElemTy::Known(out) },
                    sp,
                }
            }
            // Reductions take the path above; the table keeps them with the rest.
            Shape::Reduction(_) => err,
        }
    }
}
