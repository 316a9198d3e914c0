//! Parsing kernels, their parameters and types, blocks and statements.

use super::expr::{expect_empty, parse_expr_prec};
use super::*;
use proc_macro2::{Delimiter, Span};
use syn::parse::{Parse, ParseStream};
use syn::{Ident, Token};

impl Parse for Kernels {
    fn parse(input: ParseStream<'_>) -> syn::Result<Kernels> {
        let mut fns = Vec::new();
        while !input.is_empty() {
            fns.push(input.parse()?);
        }
        Ok(Kernels { fns })
    }
}

impl Parse for KernelFn {
    fn parse(input: ParseStream<'_>) -> syn::Result<KernelFn> {
        let attrs = input.call(Attribute::parse_outer)?;
        let vis: Visibility = input.parse()?;
        input.parse::<Token![fn]>()?;
        let name: Ident = input.parse()?;
        let content;
        syn::parenthesized!(content in input);
        let mut params = Vec::new();
        while !content.is_empty() {
            let pname: Ident = content.parse()?;
            content.parse::<Token![:]>()?;
            let inout = content.peek(Token![mut]);
            if inout {
                content.parse::<Token![mut]>()?;
            }
            let ty = parse_type(&content, true)?;
            if inout && !matches!(ty, TyAst::Multi(..)) {
                return Err(syn::Error::new(
                    pname.span(),
                    "only a multi parameter can be `mut`: write `mut multi T`",
                ));
            }
            params.push(Param { name: pname, ty, inout });
            if content.is_empty() {
                break;
            }
            content.parse::<Token![,]>()?;
        }
        let (ret, ret_sp) = if input.peek(Token![->]) {
            let arrow = input.parse::<Token![->]>()?;
            let sp = SrcRange::one(arrow.spans[0]);
            if input.peek(syn::token::Paren) {
                let inner;
                let paren = syn::parenthesized!(inner in input);
                let mut tys = Vec::new();
                while !inner.is_empty() {
                    tys.push(parse_type(&inner, true)?);
                    if inner.is_empty() {
                        break;
                    }
                    inner.parse::<Token![,]>()?;
                }
                (Some(tys), sp.to(SrcRange::one(paren.span.close())))
            } else {
                let t = parse_type(input, true)?;
                let tsp = ty_sp(&t);
                (Some(vec![t]), sp.to(tsp))
            }
        } else {
            (None, SrcRange::one(name.span()))
        };
        let body = parse_block(input)?;
        let _ = ret_sp;
        Ok(KernelFn { attrs, vis, name, params, ret, body })
    }
}

pub fn ty_sp(t: &TyAst) -> SrcRange {
    match t {
        TyAst::Multi(_, s) | TyAst::Uni(_, s) | TyAst::Bare(_, s) => *s,
    }
}

pub(super) fn peek_ident(input: ParseStream<'_>, word: &str) -> bool {
    input.cursor().ident().is_some_and(|(i, _)| i == word)
}

/// `multi E`, `uni T` or (where `need_kind` is false) a bare element type.
pub(super) fn parse_type(input: ParseStream<'_>, need_kind: bool) -> syn::Result<TyAst> {
    let start = input.span();
    if peek_ident(input, "multi") {
        input.parse::<Ident>()?;
        let e: Ident = input.parse()?;
        let sp = SrcRange::one(start).to(SrcRange::one(e.span()));
        return match Elem::from_ident(&e.to_string()) {
            Some(el) if el.multi_ok() => Ok(TyAst::Multi(el, sp)),
            _ => Err(e_err(&e, "a multi element type: one of f32, f64, i32, u32, bool, Vec3, DVec3")),
        };
    }
    if peek_ident(input, "uni") {
        input.parse::<Ident>()?;
        let ty: syn::Type = input.parse()?;
        let end = last_span(&ty).unwrap_or(start);
        let sp = SrcRange::one(start).to(SrcRange::one(end));
        if let syn::Type::Path(p) = &ty
            && p.qself.is_none()
            && let Some(id) = p.path.get_ident()
            && let Some(el) = Elem::from_ident(&id.to_string())
        {
            return Ok(TyAst::Uni(UniTy::Elem(el), sp));
        }
        return Ok(TyAst::Uni(UniTy::Rust(Box::new(ty)), sp));
    }
    let e: Ident = input.parse().map_err(|err| {
        syn::Error::new(
            err.span(),
            if need_kind { "expected `multi T` or `uni T`" } else { "expected a type" },
        )
    })?;
    if need_kind {
        return Err(syn::Error::new(
            e.span(),
            "expected `multi T` or `uni T`: say whether the value is per VP or shared",
        ));
    }
    match Elem::from_ident(&e.to_string()) {
        Some(el) => Ok(TyAst::Bare(el, SrcRange::one(e.span()))),
        None => Err(e_err(
            &e,
            "an element type (f32, f64, i32, u32, bool, Vec3, DVec3, usize, u64, i64), or `uni T`",
        )),
    }
}

pub(super) fn last_span(t: &impl quote::ToTokens) -> Option<Span> {
    t.to_token_stream().into_iter().last().map(|t| t.span())
}

pub(super) fn e_err(i: &Ident, expected: &str) -> syn::Error {
    syn::Error::new(i.span(), format!("expected {expected}, found `{i}`"))
}

pub(super) fn parse_block(input: ParseStream<'_>) -> syn::Result<Block> {
    let content;
    let brace = syn::braced!(content in input);
    let sp = SrcRange { lo: brace.span.open(), hi: brace.span.close() };
    let mut stmts = Vec::new();
    let mut tail = None;
    while !content.is_empty() {
        if content.peek(Token![let]) {
            let kw = content.parse::<Token![let]>()?;
            if content.peek(Token![mut]) {
                content.parse::<Token![mut]>()?;
            }
            let name: Ident = content.parse()?;
            let ty = if content.peek(Token![:]) {
                content.parse::<Token![:]>()?;
                Some(parse_type(&content, false)?)
            } else {
                None
            };
            content.parse::<Token![=]>()?;
            let init = parse_expr(&content)?;
            let semi = content.parse::<Token![;]>()?;
            stmts.push(Stmt::Let { name, ty, init, sp: SrcRange::one(kw.span).to(SrcRange::one(semi.span)) });
        } else if content.peek(Token![if]) {
            let i = parse_if(&content)?;
            if content.is_empty() && i.els.is_some() {
                let sp = i.sp;
                tail = Some(Expr { kind: ExprKind::If(Box::new(i)), sp });
            } else {
                stmts.push(Stmt::If(i));
            }
        } else if content.peek(Token![while]) {
            let kw = content.parse::<Token![while]>()?;
            let cond = parse_expr(&content)?;
            let _ = kw;
            let body = parse_block(&content)?;
            stmts.push(Stmt::While { cond, body });
        } else if content.peek(Token![for]) {
            let kw = content.parse::<Token![for]>()?;
            let var: Ident = content.parse()?;
            content.parse::<Token![in]>()?;
            let lo = parse_expr_prec(&content, 1)?;
            content.parse::<Token![..]>()?;
            let hi = parse_expr(&content)?;
            let _ = kw;
            let body = parse_block(&content)?;
            stmts.push(Stmt::For { var, lo, hi, body });
        } else if content.peek(Token![break]) {
            let kw = content.parse::<Token![break]>()?;
            content.parse::<Token![;]>()?;
            stmts.push(Stmt::Break(SrcRange::one(kw.span)));
        } else if content.peek(Token![continue]) {
            let kw = content.parse::<Token![continue]>()?;
            content.parse::<Token![;]>()?;
            stmts.push(Stmt::Continue(SrcRange::one(kw.span)));
        } else if content.peek(Token![return]) {
            let kw = content.parse::<Token![return]>()?;
            return Err(syn::Error::new(
                kw.span,
                "`return` is not part of the kernel language: a kernel's result is its final expression",
            ));
        } else if let Some(op) = peek_elem_assign(&content) {
            let target: Ident = content.parse()?;
            let br;
            syn::bracketed!(br in content);
            let index = parse_expr(&br)?;
            expect_empty(&br)?;
            for _ in 0..op_len(op) {
                content.parse::<proc_macro2::Punct>()?;
            }
            let value = parse_expr(&content)?;
            let semi = content.parse::<Token![;]>()?;
            let sp = SrcRange::one(target.span()).to(SrcRange::one(semi.span));
            stmts.push(Stmt::AssignElem { target, index, op, value, sp });
        } else if let Some((target, op)) = peek_assign(&content) {
            let target: Ident = {
                let t = content.parse::<Ident>()?;
                debug_assert_eq!(t, target);
                t
            };
            for _ in 0..op_len(op) {
                content.parse::<proc_macro2::Punct>()?;
            }
            let value = parse_expr(&content)?;
            let semi = content.parse::<Token![;]>()?;
            let sp = SrcRange::one(target.span()).to(SrcRange::one(semi.span));
            stmts.push(Stmt::Assign { target, op, value, sp });
        } else {
            let e = parse_expr(&content)?;
            if content.is_empty() {
                tail = Some(e);
            } else {
                content.parse::<Token![;]>()?;
                stmts.push(Stmt::Expr(e));
            }
        }
    }
    Ok(Block { stmts, tail, sp })
}

pub(super) fn op_len(op: AssignOp) -> usize {
    match op {
        AssignOp::Set => 1,
        AssignOp::Op(r) => r.token().len(),
    }
}

/// The operator characters at the cursor, joined while their spacing is joint.
pub(super) fn punct_run(c: syn::buffer::Cursor<'_>) -> String {
    let mut s = String::new();
    let mut c = c;
    while let Some((p, next)) = c.punct() {
        s.push(p.as_char());
        if p.spacing() == proc_macro2::Spacing::Alone {
            break;
        }
        c = next;
    }
    s
}

/// `name =`, `name op=` at the cursor.
pub(super) fn peek_assign(input: ParseStream<'_>) -> Option<(Ident, AssignOp)> {
    let (id, rest) = input.cursor().ident()?;
    let run = punct_run(rest);
    if run == "=" {
        return Some((id, AssignOp::Set));
    }
    RedOp::from_token(&run).map(|r| (id, AssignOp::Op(r)))
}

/// `name[...] =`, `name[...] op=` at the cursor.
pub(super) fn peek_elem_assign(input: ParseStream<'_>) -> Option<AssignOp> {
    let (_, rest) = input.cursor().ident()?;
    let (_, _, rest) = rest.group(Delimiter::Bracket)?;
    let run = punct_run(rest);
    if run == "=" {
        return Some(AssignOp::Set);
    }
    RedOp::from_token(&run).map(AssignOp::Op)
}

pub(super) fn parse_if(input: ParseStream<'_>) -> syn::Result<IfAst> {
    let kw = input.parse::<Token![if]>()?;
    let cond = parse_expr(input)?;
    let then = parse_block(input)?;
    let mut sp = SrcRange::one(kw.span).to(then.sp);
    let els = if input.peek(Token![else]) {
        input.parse::<Token![else]>()?;
        if input.peek(Token![if]) {
            let inner = parse_if(input)?;
            let isp = inner.sp;
            sp = sp.to(isp);
            Some(Block { stmts: vec![Stmt::If(inner)], tail: None, sp: isp })
        } else {
            let b = parse_block(input)?;
            sp = sp.to(b.sp);
            Some(b)
        }
    } else {
        None
    };
    // `else if` chains whose inner `if` has an `else` are values: make the inner one a tail.
    let els = els.map(|mut b| {
        if b.tail.is_none()
            && b.stmts.len() == 1
            && matches!(&b.stmts[0], Stmt::If(i) if i.els.is_some())
            && let Some(Stmt::If(i)) = b.stmts.pop()
        {
            let isp = i.sp;
            b.tail = Some(Expr { kind: ExprKind::If(Box::new(i)), sp: isp });
        }
        b
    });
    Ok(IfAst { cond, then, els, sp })
}
