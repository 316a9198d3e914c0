//! Reductions to uni values, and per-tile reductions.

use super::*;

impl Checker<'_> {
    /// Hoists a reduction of `v` into a fresh uni variable and returns a read of it.
    pub(super) fn reduction(&mut self, kind: RedKind, v: IrExpr, sp: SrcRange) -> IrExpr {
        if !v.ty.is_multi() {
            if !matches!(v.ty.el, ElemTy::Err) {
                self.err(v.sp, format!("a reduction applies to a multi value, found {}: a uni value is already the same on every VP", v.ty.describe()));
            }
            return IrExpr { k: IrKind::Zero, ty: Ty::err(), sp };
        }
        let Some(e) = v.ty.elem() else { return IrExpr { k: IrKind::Zero, ty: Ty::err(), sp } };
        let kind = if kind == RedKind::Op(RedOp::Add) && e == Elem::Bool { RedKind::Count } else { kind };
        let Some(rt) = reduction_result(kind, e) else {
            let what = match kind {
                RedKind::Op(o) => format!("`({} x)`", o.token()),
                RedKind::ArgMax => "`argmax`".into(),
                RedKind::ArgMin => "`argmin`".into(),
                RedKind::Count => "`count`".into(),
            };
            self.err(sp, format!("no reduction {what} for multi {}", e.name()));
            return IrExpr { k: IrKind::Zero, ty: Ty::err(), sp };
        };
        if self.multi_depth > 0 {
            self.err(sp, "a reduction under multi control flow: its uni result would be written per VP; reduce outside the `if` / `while` (a masked value such as `select(c, x, 0.0)` selects the VPs)");
            return IrExpr { k: IrKind::Zero, ty: rt, sp };
        }
        if self.no_hoist {
            self.err(
                sp,
                "a reduction in a loop condition or range: compute it into a uni variable in the loop body",
            );
            return IrExpr { k: IrKind::Zero, ty: rt, sp };
        }
        let id = self.fresh("red", rt.clone(), sp);
        self.pre.push(IrStmt::Let(
            id,
            IrExpr {
                k: IrKind::Reduce { kind, elem: e, operand: Box::new(v), tiles: None },
                ty: rt.clone(),
                sp,
            },
        ));
        IrExpr { k: IrKind::Var(id), ty: rt, sp }
    }

    /// Turns the reduction just hoisted (read as `r`) into a reduction per tile.
    pub(super) fn make_per_tile(&mut self, r: IrExpr, tw: IrExpr, th: IrExpr, sp: SrcRange) -> IrExpr {
        let IrKind::Var(rv) = r.k else { return r };
        let Some(IrStmt::Let(id, e)) = self.pre.last_mut() else { return r };
        if *id != rv {
            return r;
        }
        let IrKind::Reduce { kind, elem, tiles, .. } = &mut e.k else { return r };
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
                return IrExpr { k: IrKind::Zero, ty: Ty::err(), sp };
            }
        };
        *tiles = Some(Box::new((tw, th)));
        let t: TokenStream = format!("::std::vec::Vec<{out}>").parse().unwrap();
        let ty = Ty { qual: Qualifier::Uni, el: ElemTy::Opaque(Some(t)) };
        e.ty = ty.clone();
        self.vars[rv].ty = ty.clone();
        IrExpr { k: IrKind::Var(rv), ty, sp }
    }

    /// `(op= e scan [exclusive] [along k])`: hoisted into a host statement between passes.
    pub(super) fn scan(
        &mut self,
        op: RedOp,
        operand: &Expr,
        exclusive: bool,
        axis: usize,
        sp: SrcRange,
    ) -> IrExpr {
        let v = self.expr(operand);
        if matches!(v.ty.el, ElemTy::Err) {
            return IrExpr { k: IrKind::Zero, ty: Ty::err(), sp };
        }
        if !v.ty.is_multi() {
            self.err(v.sp, format!("a scan applies to a multi value, found {}", v.ty.describe()));
            return IrExpr { k: IrKind::Zero, ty: Ty::err(), sp };
        }
        let e = v.ty.elem().unwrap_or(Elem::F32);
        let kind = match op {
            RedOp::Add => Some(SendKind::Add),
            RedOp::Mul => Some(SendKind::Mul),
            RedOp::Max => Some(SendKind::Max),
            RedOp::Min => Some(SendKind::Min),
            RedOp::And if e.is_int() => Some(SendKind::And),
            RedOp::Or if e.is_int() => Some(SendKind::Or),
            RedOp::Xor if e.is_int() => Some(SendKind::Xor),
            _ => None,
        };
        let Some(kind) = kind.filter(|_| matches!(e, Elem::F32 | Elem::F64 | Elem::I32 | Elem::U32)) else {
            self.err(sp, format!("no scan `({} x scan)` of multi {} (scans: += *= >?= <?= of f32, f64, i32, u32; &= |= ^= of i32, u32)", op.token(), e.name()));
            return IrExpr { k: IrKind::Zero, ty: Ty::err(), sp };
        };
        if self.multi_depth > 0 {
            self.err(sp, "a scan under multi control flow: every VP takes part in a scan; scan outside the `if` / `while` (select the values first, e.g. `select(c, x, 0.0)`)");
            return IrExpr { k: IrKind::Zero, ty: Ty::err(), sp };
        }
        if self.no_hoist {
            self.err(sp, "a scan in a loop condition or range: compute it into a variable in the loop body");
            return IrExpr { k: IrKind::Zero, ty: Ty::err(), sp };
        }
        let ty = Ty::multi(e);
        // The operand must be a variable in memory: bind an expression first.
        let var = match v.k {
            IrKind::Var(id) if self.vars[id].array.is_none() => {
                IrExpr { k: IrKind::Var(id), ty: ty.clone(), sp: v.sp }
            }
            _ => {
                let id = self.fresh("scanned", ty.clone(), sp);
                let vsp = v.sp;
                self.pre.push(IrStmt::Let(id, v));
                IrExpr { k: IrKind::Var(id), ty: ty.clone(), sp: vsp }
            }
        };
        let id = self.fresh("scan", ty.clone(), sp);
        self.pre.push(IrStmt::Let(
            id,
            IrExpr {
                k: IrKind::Scan { kind, elem: e, var: Box::new(var), axis, exclusive },
                ty: ty.clone(),
                sp,
            },
        ));
        IrExpr { k: IrKind::Var(id), ty, sp }
    }
}
