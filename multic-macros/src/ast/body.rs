//! Parsing a kernel's body: blocks and statements, and expressions (operators by precedence,
//! MultiC's shifts `[.-1][.]t` and reductions `(+= x)`, calls, fields, indexing, if-expressions
//! and array initialisers). Blocks, statements and expressions nest in one another, so they
//! are parsed in one file.

use super::tokens::{
    expect_empty, op_len, parse_type, peek_assign, peek_elem_assign, peek_ident, peek_send_to, punct_run,
};
use super::*;
use proc_macro2::{Delimiter, Span, TokenStream, TokenTree};
use syn::parse::ParseStream;
use syn::{Ident, Token};

pub fn parse_expr(input: ParseStream<'_>) -> syn::Result<Expr> {
    parse_expr_prec(input, 0)
}

pub(super) fn peek_binop(input: ParseStream<'_>) -> Option<(BinOp, usize)> {
    let run = punct_run(input.cursor());
    let ops: [(&str, BinOp); 16] = [
        ("||", BinOp::Or),
        ("&&", BinOp::And),
        ("<=", BinOp::Le),
        (">=", BinOp::Ge),
        ("==", BinOp::Eq),
        ("!=", BinOp::Ne),
        ("<", BinOp::Lt),
        (">", BinOp::Gt),
        ("|", BinOp::BitOr),
        ("^", BinOp::BitXor),
        ("&", BinOp::BitAnd),
        ("+", BinOp::Add),
        ("-", BinOp::Sub),
        ("*", BinOp::Mul),
        ("/", BinOp::Div),
        ("%", BinOp::Rem),
    ];
    // `..` ends an expression (a `for` range); so do `=` and compound assignments.
    if run.starts_with("..") || run.ends_with('=') && !matches!(run.as_str(), "<=" | ">=" | "==" | "!=") {
        return None;
    }
    ops.iter().find(|(t, _)| run.starts_with(t)).map(|(t, op)| (*op, t.len()))
}

pub(super) fn parse_expr_prec(input: ParseStream<'_>, min: u8) -> syn::Result<Expr> {
    let mut lhs = parse_unary(input)?;
    loop {
        if peek_ident(input, "as") {
            if 10 < min {
                break;
            }
            input.parse::<Token![as]>()?;
            let ty = parse_type(input, false)?;
            let sp = lhs.sp.to(ty_sp(&ty));
            lhs = Expr { kind: ExprKind::Cast(Box::new(lhs), ty), sp };
            continue;
        }
        let Some((op, len)) = peek_binop(input) else { break };
        let p = op.prec();
        if p < min.max(1) {
            break;
        }
        for _ in 0..len {
            input.parse::<proc_macro2::Punct>()?;
        }
        // Comparisons do not chain (as in Rust); the rest are left-associative.
        let rhs = parse_expr_prec(input, p + 1)?;
        if op.is_cmp()
            && let Some((op2, _)) = peek_binop(input)
            && op2.is_cmp()
        {
            return Err(input.error("comparison operators cannot be chained: add parentheses"));
        }
        let sp = lhs.sp.to(rhs.sp);
        lhs = Expr { kind: ExprKind::Binary(op, Box::new(lhs), Box::new(rhs)), sp };
    }
    Ok(lhs)
}

pub(super) fn parse_unary(input: ParseStream<'_>) -> syn::Result<Expr> {
    let start = input.span();
    if input.peek(Token![-]) && !input.peek(Token![-=]) {
        input.parse::<Token![-]>()?;
        let e = parse_unary(input)?;
        let sp = SrcRange::one(start).to(e.sp);
        return Ok(Expr { kind: ExprKind::Unary(UnOp::Neg, Box::new(e)), sp });
    }
    if input.peek(Token![!]) {
        input.parse::<Token![!]>()?;
        let e = parse_unary(input)?;
        let sp = SrcRange::one(start).to(e.sp);
        return Ok(Expr { kind: ExprKind::Unary(UnOp::Not, Box::new(e)), sp });
    }
    let mut e = parse_primary(input)?;
    // Postfix: fields, method calls, indexing (of uni values).
    loop {
        if input.peek(Token![.]) && !input.peek(Token![..]) {
            input.parse::<Token![.]>()?;
            let name: Ident = input.parse()?;
            if input.peek(syn::token::Paren) {
                let (args, close) = parse_args(input)?;
                let sp = e.sp.to(SrcRange::one(close));
                e = Expr { kind: ExprKind::Method(Box::new(e), name, args), sp };
            } else {
                let sp = e.sp.to(SrcRange::one(name.span()));
                e = Expr { kind: ExprKind::Field(Box::new(e), name), sp };
            }
        } else if input.peek(syn::token::Bracket) {
            let content;
            let br = syn::bracketed!(content in input);
            let idx = parse_expr(&content)?;
            expect_empty(&content)?;
            let sp = e.sp.to(SrcRange::one(br.span.close()));
            e = Expr { kind: ExprKind::Index(Box::new(e), Box::new(idx)), sp };
        } else {
            break;
        }
    }
    Ok(e)
}

pub(super) fn parse_args(input: ParseStream<'_>) -> syn::Result<(Vec<Expr>, Span)> {
    let content;
    let paren = syn::parenthesized!(content in input);
    let mut args = Vec::new();
    while !content.is_empty() {
        args.push(parse_expr(&content)?);
        if content.is_empty() {
            break;
        }
        content.parse::<Token![,]>()?;
    }
    Ok((args, paren.span.close()))
}

pub(super) fn parse_primary(input: ParseStream<'_>) -> syn::Result<Expr> {
    let start = input.span();
    if input.peek(syn::LitFloat) {
        let l: syn::LitFloat = input.parse()?;
        return Ok(Expr { sp: SrcRange::one(l.span()), kind: ExprKind::Float(l) });
    }
    if input.peek(syn::LitInt) {
        let l: syn::LitInt = input.parse()?;
        return Ok(Expr { sp: SrcRange::one(l.span()), kind: ExprKind::Int(l) });
    }
    if input.peek(syn::LitBool) {
        let l: syn::LitBool = input.parse()?;
        return Ok(Expr { sp: SrcRange::one(l.span), kind: ExprKind::Bool(l.value) });
    }
    if input.peek(Token![if]) {
        let i = parse_if(input)?;
        let sp = i.sp;
        if i.els.is_none() {
            return Err(sp.error("an `if` used as a value needs an `else`"));
        }
        return Ok(Expr { kind: ExprKind::If(Box::new(i)), sp });
    }
    if input.peek(syn::token::Bracket) {
        // `[e; N]` is an array; `[.±k]` a shift; `[i]` (no top-level `;`) a router read.
        let shift = input.cursor().group(Delimiter::Bracket).is_some_and(|(inner, _, _)| {
            inner.punct().is_some_and(|(p, _)| p.as_char() == '.')
                || !inner
                    .token_stream()
                    .into_iter()
                    .any(|t| matches!(t, TokenTree::Punct(p) if p.as_char() == ';'))
        });
        if !shift {
            return parse_repeat(input);
        }
        return parse_shift(input);
    }
    if input.peek(syn::token::Paren) {
        let content;
        let paren = syn::parenthesized!(content in input);
        let sp = SrcRange { lo: paren.span.open(), hi: paren.span.close() };
        // `(op= e)`: a reduction.
        let run = punct_run(content.cursor());
        if let Some(op) = RedOp::from_token(&run) {
            for _ in 0..op.token().len() {
                content.parse::<proc_macro2::Punct>()?;
            }
            if content.is_empty() {
                return Err(sp.error(format!("a reduction needs an operand: `({} value)`", op.token())));
            }
            let e = parse_expr(&content)?;
            if peek_ident(&content, "scan") {
                content.parse::<Ident>()?;
                let exclusive = peek_ident(&content, "exclusive");
                if exclusive {
                    content.parse::<Ident>()?;
                }
                let mut axis = 0;
                if peek_ident(&content, "along") {
                    content.parse::<Ident>()?;
                    let l: syn::LitInt = content.parse().map_err(|_| {
                        syn::Error::new(
                            content.span(),
                            "a scan runs `along 0`, `along 1` or `along 2` (an axis)",
                        )
                    })?;
                    axis = match l.base10_parse::<usize>() {
                        Ok(a @ 0..=2) => a,
                        _ => return Err(syn::Error::new(l.span(), "a scan runs along axis 0, 1 or 2")),
                    };
                }
                if !content.is_empty() {
                    return Err(content
                        .error("a scan is `(op= x scan)`, then optionally `exclusive` and `along AXIS`"));
                }
                return Ok(Expr { kind: ExprKind::Scan { op, operand: Box::new(e), exclusive, axis }, sp });
            }
            let tiles = if peek_ident(&content, "per") {
                content.parse::<Ident>()?;
                let tw = parse_expr(&content)?;
                content.parse::<Token![,]>().map_err(|_| {
                    syn::Error::new(
                        content.span(),
                        "a reduction per tile names both sides: `(|= x per 32, 32)`",
                    )
                })?;
                let th = parse_expr(&content)?;
                Some(Box::new((tw, th)))
            } else {
                None
            };
            expect_empty(&content)?;
            return Ok(Expr { kind: ExprKind::Reduce(op, Box::new(e), tiles), sp });
        }
        if run.ends_with('=') && !run.is_empty() && !matches!(run.as_str(), "==" | "!=" | "<=" | ">=") {
            return Err(sp.error(format!(
                "`{run}` is not a reduction operator: use one of += -= *= /= &= |= ^= >?= <?="
            )));
        }
        let first = parse_expr(&content)?;
        if content.is_empty() {
            return Ok(Expr { kind: ExprKind::Paren(Box::new(first)), sp });
        }
        let mut items = vec![first];
        while !content.is_empty() {
            content.parse::<Token![,]>()?;
            if content.is_empty() {
                break;
            }
            items.push(parse_expr(&content)?);
        }
        return Ok(Expr { kind: ExprKind::Tuple(items), sp });
    }
    if input.peek(Ident) {
        let name: Ident = input.parse()?;
        if input.peek(syn::token::Paren) {
            let (args, close) = parse_args(input)?;
            let sp = SrcRange::one(name.span()).to(SrcRange::one(close));
            return Ok(Expr { kind: ExprKind::Call(name, args), sp });
        }
        return Ok(Expr { sp: SrcRange::one(name.span()), kind: ExprKind::Name(name) });
    }
    Err(syn::Error::new(start, "expected an expression"))
}

/// `[e; N]`: a multi array's initialiser.
pub(super) fn parse_repeat(input: ParseStream<'_>) -> syn::Result<Expr> {
    let content;
    let br = syn::bracketed!(content in input);
    let sp = SrcRange { lo: br.span.open(), hi: br.span.close() };
    if content.peek(Token![+]) {
        return Err(sp.error(
            "malformed shift: an axis starts with `.`, the VP's own coordinate: write `[.+1]x`, not `[+1]x`",
        ));
    }
    let e = parse_expr(&content)?;
    if !content.peek(Token![;]) {
        return Err(sp.error(
            "expected `[value; N]` (a multi array) or a shift `[.±k]name`: a multi array is written `[0.0; 8]`",
        ));
    }
    content.parse::<Token![;]>()?;
    let len: TokenStream = if content.peek(syn::LitInt) {
        let l: syn::LitInt = content.parse()?;
        quote::ToTokens::to_token_stream(&l)
    } else if content.peek(Ident) {
        let i: Ident = content.parse()?;
        quote::ToTokens::to_token_stream(&i)
    } else {
        return Err(syn::Error::new(
            content.span(),
            "a multi array's length is an integer literal or a constant: `[0.0; 8]`",
        ));
    };
    expect_empty(&content)?;
    Ok(Expr { kind: ExprKind::Repeat(Box::new(e), len), sp })
}

/// `[.±k]...[.±k] operand`, the operand a name or `(name else fill)`.
pub(super) fn parse_shift(input: ParseStream<'_>) -> syn::Result<Expr> {
    let mut axes = Vec::new();
    let mut sp: Option<SrcRange> = None;
    while input.peek(syn::token::Bracket) {
        let content;
        let br = syn::bracketed!(content in input);
        let bsp = SrcRange { lo: br.span.open(), hi: br.span.close() };
        sp = Some(sp.map_or(bsp, |s| s.to(bsp)));
        if !content.peek(Token![.]) {
            // `[i]`: a router read at coordinate `i` along this axis.
            if content.is_empty() {
                return Err(bsp.error(
                    "malformed shift: each axis is `[.]`, `[.+k]` or `[.-k]` (the VP's own coordinate, moved by k), or `[i]` (coordinate i)",
                ));
            }
            // `[+k]` / `[-k]`: a shift without its `.` (a negative coordinate is never inside).
            let fork = content.fork();
            let sign = if fork.parse::<Token![+]>().is_ok() {
                Some('+')
            } else if fork.parse::<Token![-]>().is_ok() && fork.peek(syn::LitInt) {
                Some('-')
            } else {
                None
            };
            if let Some(c) = sign {
                let k = fork.parse::<syn::LitInt>().map_or_else(|_| "1".to_string(), |l| l.to_string());
                return Err(bsp.error(format!(
                    "malformed shift: an axis starts with `.`, the VP's own coordinate: write `[.{c}{k}]x`, not `[{c}{k}]x` (`[i]x` alone reads the VP at coordinate i)"
                )));
            }
            let at = parse_expr(&content)?;
            if !content.is_empty() {
                return Err(bsp.error("malformed router read: unexpected tokens after the coordinate"));
            }
            axes.push(ShiftAxis { neg: false, amount: Some(at), at: true });
            continue;
        }
        content.parse::<Token![.]>()?;
        let (neg, amount) = if content.is_empty() {
            (false, None)
        } else if content.peek(Token![+]) || content.peek(Token![-]) {
            let neg = content.peek(Token![-]);
            let sign = if neg { '-' } else { '+' };
            if neg {
                content.parse::<Token![-]>()?;
            } else {
                content.parse::<Token![+]>()?;
            }
            if content.is_empty() {
                return Err(bsp.error(format!(
                    "malformed shift: `.{sign}` needs an offset, a uni integer: `[.{sign}1]x` (or `[.]` for none)"
                )));
            }
            (neg, Some(parse_expr(&content)?))
        } else {
            return Err(bsp.error("malformed shift: after `.` write `+k`, `-k` or nothing"));
        };
        if !content.is_empty() {
            return Err(bsp.error("malformed shift: unexpected tokens after the offset"));
        }
        axes.push(ShiftAxis { neg, amount, at: false });
    }
    let sp = sp.unwrap_or_else(|| SrcRange::one(input.span()));
    if axes.len() > 3 {
        return Err(sp.error("malformed shift: a space has at most 3 axes"));
    }
    if input.peek(syn::token::Paren) {
        let content;
        let paren = syn::parenthesized!(content in input);
        let name: Ident = content.parse().map_err(|_| {
            syn::Error::new(
                paren.span.open(),
                "malformed shift: the operand is a multi variable, `(name else fill)`",
            )
        })?;
        let operand = Expr { sp: SrcRange::one(name.span()), kind: ExprKind::Name(name) };
        if content.is_empty() {
            // `(x)`: the bare operand, parenthesised.
            let full = sp.to(SrcRange::one(paren.span.close()));
            return Ok(Expr {
                kind: ExprKind::Shift { axes, operand: Box::new(operand), fill: None },
                sp: full,
            });
        }
        if !content.peek(Token![else]) {
            return Err(syn::Error::new(
                content.span(),
                "malformed shift: the operand is a multi variable, bare (wrapping at the edge) or as `(name else fill)`; to shift an expression, bind it with `let` first",
            ));
        }
        content.parse::<Token![else]>()?;
        let fill = parse_expr(&content)?;
        expect_empty(&content)?;
        let full = sp.to(SrcRange::one(paren.span.close()));
        return Ok(Expr {
            kind: ExprKind::Shift { axes, operand: Box::new(operand), fill: Some(Box::new(fill)) },
            sp: full,
        });
    }
    if input.peek(Ident) && !peek_ident(input, "as") {
        let name: Ident = input.parse()?;
        let full = sp.to(SrcRange::one(name.span()));
        let operand = Expr { sp: SrcRange::one(name.span()), kind: ExprKind::Name(name) };
        return Ok(Expr { kind: ExprKind::Shift { axes, operand: Box::new(operand), fill: None }, sp: full });
    }
    let found = input.cursor().token_tree().map(|(t, _)| t);
    let at = found.as_ref().map_or(sp, |t| SrcRange::one(t.span()));
    let what = match found {
        Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Brace => "a block".to_string(),
        Some(t) => format!("`{t}`"),
        None => "nothing".to_string(),
    };
    Err(at.error(format!(
        "malformed shift: the shifted operand must be a multi variable (bind an expression with `let` first), found {what}"
    )))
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
        } else if let Some(op) = peek_send_to(&content) {
            let start = content.span();
            let Expr { kind: ExprKind::Shift { axes, operand, fill: None }, .. } = parse_shift(&content)?
            else {
                return Err(syn::Error::new(start, "a send is `[i]y op= value;`"));
            };
            let ExprKind::Name(target) = operand.kind else { unreachable!("a shift's operand is a name") };
            for _ in 0..op_len(op) {
                content.parse::<proc_macro2::Punct>()?;
            }
            let value = parse_expr(&content)?;
            let semi = content.parse::<Token![;]>()?;
            let sp = SrcRange::one(start).to(SrcRange::one(semi.span));
            stmts.push(Stmt::SendTo { axes, target, op, value, sp });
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
