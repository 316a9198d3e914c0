//! The parser's low-level helpers: looking ahead at words and operator runs, types, spans and
//! error messages, shared by the top level (`parse.rs`) and the body (`body.rs`).

use super::*;
use proc_macro2::{Delimiter, Span};
use syn::Ident;
use syn::parse::ParseStream;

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

pub(super) fn expect_empty(content: ParseStream<'_>) -> syn::Result<()> {
    if content.is_empty() { Ok(()) } else { Err(content.error("unexpected tokens")) }
}

/// `[..]...[..] name op=`: a send into a multi value at another VP (the brackets, a name, then
/// `=` or a compound assignment).
pub(super) fn peek_send_to(input: ParseStream<'_>) -> Option<AssignOp> {
    let mut c = input.cursor();
    let mut any = false;
    while let Some((_, _, rest)) = c.group(Delimiter::Bracket) {
        c = rest;
        any = true;
    }
    let (_, rest) = c.ident()?;
    let run = punct_run(rest);
    if !any {
        return None;
    }
    if run == "=" {
        return Some(AssignOp::Set);
    }
    RedOp::from_token(&run).map(AssignOp::Op)
}
