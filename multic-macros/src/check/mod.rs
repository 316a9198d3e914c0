//! Name resolution and typing: the syntax tree to the checked kernel, collecting every error
//! with the span of the tokens at fault (a bad statement is reported and skipped, so one
//! mistake does not hide the next).

use std::collections::HashMap;

use proc_macro2::TokenStream;
use quote::ToTokens;
use syn::Ident;

use crate::ast::{
    self, AssignOp, BinOp, Block, Elem, Expr, ExprKind, RedOp, SrcRange, Stmt, TyAst, UnOp, UniTy,
};
use crate::ir::{
    ElemTy, GetAxis, IrExpr, IrKind, IrStmt, Kernel, ParamKind, Qualifier, RedKind, SendKind, Ty, VarInfo,
};

/// What a kernel that is being checked knows of the kernels before it.
pub struct Sig {
    pub name: String,
    pub params: Vec<(Ty, ParamKind)>,
    pub ret: Option<Vec<Ty>>,
    pub elemental: bool,
}

/// What the next round of a kernel's check changes: `let`s (by ordinal) to make multi, and
/// integer `let`s to give another integer type.
type NextRound = (Vec<usize>, Vec<(usize, Elem)>);

struct Checker<'a> {
    errors: &'a mut Vec<syn::Error>,
    earlier: &'a [Sig],
    vars: Vec<VarInfo>,
    /// Multi-control depth at each variable's declaration.
    decl_depth: Vec<usize>,
    scopes: Vec<HashMap<String, usize>>,
    multi_depth: usize,
    /// Enclosing loops: (multi, multi depth at entry).
    loops: Vec<(bool, usize)>,
    /// Statements the current one needs first (if-expressions, reductions).
    pre: Vec<IrStmt>,
    /// Inside a loop condition or range, where nothing can be hoisted.
    no_hoist: bool,
    synth: usize,
    /// `let`s seen so far, and those (by ordinal) to make multi.
    lets: usize,
    promote: &'a std::collections::HashSet<usize>,
    /// Unannotated uni `let`s that turned out to need multi: the next round promotes them.
    wants_promotion: Vec<usize>,
    /// Unannotated `let`s of integer literals (by ordinal) and the integer type their uses give
    /// them; those met with another integer type this round, for the next.
    retype: &'a HashMap<usize, Elem>,
    wants_retype: Vec<(usize, Elem)>,
    /// Every kernel of the invocation, for the "defined later" hint.
    all_names: &'a [String],
}

mod calls;
mod expr;
mod reduction;
mod stmt;
mod types;

use types::*;

impl<'a> Checker<'a> {
    fn new(
        errors: &'a mut Vec<syn::Error>,
        earlier: &'a [Sig],
        promote: &'a std::collections::HashSet<usize>,
        retype: &'a HashMap<usize, Elem>,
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
            retype,
            wants_retype: Vec::new(),
            all_names,
        }
    }

    /// `v` is an unannotated integer-literal `let` still at its default (i32) met with integer
    /// type `other`: asks the next round to give it that type. Returns whether it did.
    fn adapt_int(&mut self, v: &IrExpr, other: &Ty) -> bool {
        let IrKind::Var(id) = v.k else { return false };
        let info = &self.vars[id];
        let (Some(ord), true, Some(e)) = (info.inferred_let, info.int_lit, other.elem()) else {
            return false;
        };
        if info.ty.elem() != Some(Elem::I32)
            || e == Elem::I32
            || !e.is_int()
            || (info.ty.is_multi() && !e.multi_ok())
            || self.retype.contains_key(&ord)
        {
            return false;
        }
        self.wants_retype.push((ord, e));
        true
    }

    fn err(&mut self, sp: SrcRange, msg: impl std::fmt::Display) {
        self.errors.push(sp.error(msg));
    }

    fn declare(&mut self, name: Ident, ty: Ty, param: Option<ParamKind>, synthetic: bool) -> usize {
        let id = self.vars.len();
        if !synthetic {
            self.scopes.last_mut().unwrap().insert(name.to_string(), id);
        }
        self.vars.push(VarInfo { name, ty, param, inferred_let: None, array: None, int_lit: false });
        self.decl_depth.push(self.multi_depth);
        id
    }

    fn fresh(&mut self, what: &str, ty: Ty, sp: SrcRange) -> usize {
        self.synth += 1;
        let name = Ident::new(&format!("__{what}{}", self.synth), sp.lo);
        self.declare(name, ty, None, true)
    }

    fn lookup(&self, name: &str) -> Option<usize> {
        self.scopes.iter().rev().find_map(|s| s.get(name).copied())
    }

    /// Checks one kernel; also returns the `let`s the next round should make multi.
    /// The checked kernel, its signature, and what the next round should change: `let`s to make
    /// multi, integer `let`s to retype.
    fn kernel(mut self, k: &ast::KernelFn) -> (Kernel, Sig, NextRound) {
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
                self.err(SrcRange::one(p.name.span()), format!("parameter `{}` is declared twice", p.name));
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
                        // A scan's fresh result is returned as it is, not copied by a pass.
                        if let IrKind::Var(x) = v.k
                            && self.vars[x].name.to_string().strip_prefix("__scan").is_some_and(|n| n.bytes().all(|b| b.is_ascii_digit()))
                            && v.ty.is_multi()
                            && !results.contains(&x)
                        {
                            results.push(x);
                            continue;
                        }
                        let id = self.fresh("result", want.clone(), e.sp);
                        body.push(IrStmt::Let(id, v));
                        results.push(id);
                    }
                }
            }
        }
        let mut elemental = sig_params.iter().all(|(_, k)| *k != ParamKind::InOut);
        let mut sends = false;
        for s in &body {
            s.walk(&mut |s| sends |= matches!(s, IrStmt::Send { .. }), &mut |e| {
                if matches!(
                    e.k,
                    IrKind::Shift { .. } | IrKind::Get { .. } | IrKind::Reduce { .. } | IrKind::Scan { .. }
                ) {
                    elemental = false;
                }
                if let IrKind::Call { kernel, .. } = e.k
                    && !self.earlier[kernel].elemental
                {
                    elemental = false;
                }
            });
        }
        if ret.as_ref().is_some_and(|r| r.len() != 1) || sends {
            elemental = false;
        }
        let sig = Sig { name: k.name.to_string(), params: sig_params, ret: ret.clone(), elemental };
        let wants = (self.wants_promotion, self.wants_retype);
        (Kernel { vars: self.vars, params, body, results, ret, elemental }, sig, wants)
    }
}

/// Checks one kernel against the signatures of the kernels before it: its checked form, its
/// signature, and every error found. Unannotated `let`s that the kernel later gives multi values
/// are multi: it is checked again with them promoted until nothing changes (each round promotes
/// at least one, so this ends).
pub fn check_kernel(
    k: &ast::KernelFn,
    earlier: &[Sig],
    all_names: &[String],
) -> (Kernel, Sig, Vec<syn::Error>) {
    let mut promote = std::collections::HashSet::new();
    let mut retype = HashMap::new();
    loop {
        let mut errs = Vec::new();
        let (kern, sig, (wants, retypes)) =
            Checker::new(&mut errs, earlier, &promote, &retype, all_names).kernel(k);
        let before = (promote.len(), retype.len());
        promote.extend(wants);
        for (ord, e) in retypes {
            // The first use decides, so that every round adds and the fix-point ends.
            retype.entry(ord).or_insert(e);
        }
        if (promote.len(), retype.len()) == before {
            return (kern, sig, errs);
        }
    }
}
