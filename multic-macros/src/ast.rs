//! The kernel language's syntax tree and its parser (tokens to tree; no typing here).
//!
//! MultiC's notation is not Rust's (`[.-1][.]t` shifts, `(+= x)` reduces), so expressions are
//! parsed by hand from the token stream with syn's cursor helpers; Rust types of uni parameters
//! are parsed by syn.

use proc_macro2::{Delimiter, Span, TokenStream, TokenTree};
use quote::quote_spanned;
use syn::parse::{Parse, ParseStream};
use syn::{Attribute, Ident, Token, Visibility};

/// A source range: the spans of its first and last tokens.
#[derive(Clone, Copy)]
pub struct SrcRange {
    pub lo: Span,
    pub hi: Span,
}

impl SrcRange {
    pub fn one(s: Span) -> SrcRange {
        SrcRange { lo: s, hi: s }
    }
    pub fn to(self, o: SrcRange) -> SrcRange {
        SrcRange { lo: self.lo, hi: o.hi }
    }
    /// An error covering the range.
    pub fn error(self, msg: impl std::fmt::Display) -> syn::Error {
        let (lo, hi) = (self.lo, self.hi);
        let ts: TokenStream = quote_spanned!(lo=> __lo);
        let mut ts2 = ts.clone();
        ts2.extend(quote_spanned!(hi=> __hi));
        syn::Error::new_spanned(ts2, msg)
    }
}

/// Every kernel of one `kernel!` invocation.
pub struct Kernels {
    pub fns: Vec<KernelFn>,
}

pub struct KernelFn {
    pub attrs: Vec<Attribute>,
    pub vis: Visibility,
    pub name: Ident,
    pub params: Vec<Param>,
    /// `None` for a kernel without a result; otherwise one or more result types.
    pub ret: Option<Vec<TyAst>>,
    pub body: Block,
}

pub struct Param {
    pub name: Ident,
    pub ty: TyAst,
    /// `mut multi`: updated in place.
    pub inout: bool,
}

/// Element types of multi values (and of the uni values the checker understands).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Elem {
    F32,
    F64,
    I32,
    U32,
    Bool,
    Vec3,
    DVec3,
    // Uni only.
    Usize,
    U64,
    I64,
}

impl Elem {
    pub fn from_ident(s: &str) -> Option<Elem> {
        Some(match s {
            "f32" => Elem::F32,
            "f64" => Elem::F64,
            "i32" => Elem::I32,
            "u32" => Elem::U32,
            "bool" => Elem::Bool,
            "Vec3" => Elem::Vec3,
            "DVec3" => Elem::DVec3,
            "usize" => Elem::Usize,
            "u64" => Elem::U64,
            "i64" => Elem::I64,
            _ => return None,
        })
    }
    pub fn name(self) -> &'static str {
        match self {
            Elem::F32 => "f32",
            Elem::F64 => "f64",
            Elem::I32 => "i32",
            Elem::U32 => "u32",
            Elem::Bool => "bool",
            Elem::Vec3 => "Vec3",
            Elem::DVec3 => "DVec3",
            Elem::Usize => "usize",
            Elem::U64 => "u64",
            Elem::I64 => "i64",
        }
    }
    pub fn multi_ok(self) -> bool {
        !matches!(self, Elem::Usize | Elem::U64 | Elem::I64)
    }
    pub fn is_float(self) -> bool {
        matches!(self, Elem::F32 | Elem::F64)
    }
    pub fn is_int(self) -> bool {
        matches!(self, Elem::I32 | Elem::U32 | Elem::Usize | Elem::U64 | Elem::I64)
    }
    /// For a vector, the element of its components (`Vec3`: f32, `DVec3`: f64).
    pub fn component(self) -> Option<Elem> {
        match self {
            Elem::Vec3 => Some(Elem::F32),
            Elem::DVec3 => Some(Elem::F64),
            _ => None,
        }
    }
    pub fn is_vector(self) -> bool {
        self.component().is_some()
    }
}

/// A written type: `multi f32`, `uni f32`, `uni &[Sphere]`, or a bare element type (`f32`),
/// whose variability is inferred.
#[derive(Clone)]
pub enum TyAst {
    Multi(Elem, SrcRange),
    Uni(UniTy, SrcRange),
    Bare(Elem, SrcRange),
}

#[derive(Clone)]
pub enum UniTy {
    Elem(Elem),
    /// Any other Rust type: passed through, opaque to the checker.
    Rust(Box<syn::Type>),
}

pub struct Block {
    pub stmts: Vec<Stmt>,
    pub tail: Option<Expr>,
    pub sp: SrcRange,
}

pub enum Stmt {
    Let {
        name: Ident,
        ty: Option<TyAst>,
        init: Expr,
        sp: SrcRange,
    },
    Assign {
        target: Ident,
        op: AssignOp,
        value: Expr,
        sp: SrcRange,
    },
    /// `a[i] = e`, `a[i] op= e`: one element of a multi array.
    AssignElem {
        target: Ident,
        index: Expr,
        op: AssignOp,
        value: Expr,
        sp: SrcRange,
    },
    If(IfAst),
    While {
        cond: Expr,
        body: Block,
    },
    For {
        var: Ident,
        lo: Expr,
        hi: Expr,
        body: Block,
    },
    Break(SrcRange),
    Continue(SrcRange),
    Expr(Expr),
}

pub struct IfAst {
    pub cond: Expr,
    pub then: Block,
    pub els: Option<Block>,
    pub sp: SrcRange,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum AssignOp {
    Set,
    /// `x op= e`: for a multi `x` an update, for a uni `x` and a multi `e` a reduction.
    Op(RedOp),
}

/// The reduction operators (and the compound assignments they share tokens with).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum RedOp {
    Add,
    Sub,
    Mul,
    Div,
    And,
    Or,
    Xor,
    Max,
    Min,
}

impl RedOp {
    pub fn token(self) -> &'static str {
        match self {
            RedOp::Add => "+=",
            RedOp::Sub => "-=",
            RedOp::Mul => "*=",
            RedOp::Div => "/=",
            RedOp::And => "&=",
            RedOp::Or => "|=",
            RedOp::Xor => "^=",
            RedOp::Max => ">?=",
            RedOp::Min => "<?=",
        }
    }
    fn from_token(s: &str) -> Option<RedOp> {
        Some(match s {
            "+=" => RedOp::Add,
            "-=" => RedOp::Sub,
            "*=" => RedOp::Mul,
            "/=" => RedOp::Div,
            "&=" => RedOp::And,
            "|=" => RedOp::Or,
            "^=" => RedOp::Xor,
            ">?=" => RedOp::Max,
            "<?=" => RedOp::Min,
            _ => return None,
        })
    }
    /// The binary operator a compound assignment applies (`None` for max / min).
    pub fn binop(self) -> Option<BinOp> {
        Some(match self {
            RedOp::Add => BinOp::Add,
            RedOp::Sub => BinOp::Sub,
            RedOp::Mul => BinOp::Mul,
            RedOp::Div => BinOp::Div,
            RedOp::And => BinOp::BitAnd,
            RedOp::Or => BinOp::BitOr,
            RedOp::Xor => BinOp::BitXor,
            RedOp::Max | RedOp::Min => return None,
        })
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Rem,
    BitAnd,
    BitOr,
    BitXor,
    And,
    Or,
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
}

impl BinOp {
    pub fn is_cmp(self) -> bool {
        matches!(self, BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge | BinOp::Eq | BinOp::Ne)
    }
    pub fn token(self) -> &'static str {
        match self {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::Rem => "%",
            BinOp::BitAnd => "&",
            BinOp::BitOr => "|",
            BinOp::BitXor => "^",
            BinOp::And => "&&",
            BinOp::Or => "||",
            BinOp::Lt => "<",
            BinOp::Le => "<=",
            BinOp::Gt => ">",
            BinOp::Ge => ">=",
            BinOp::Eq => "==",
            BinOp::Ne => "!=",
        }
    }
    fn prec(self) -> u8 {
        match self {
            BinOp::Or => 1,
            BinOp::And => 2,
            BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge | BinOp::Eq | BinOp::Ne => 3,
            BinOp::BitOr => 4,
            BinOp::BitXor => 5,
            BinOp::BitAnd => 6,
            BinOp::Add | BinOp::Sub => 8,
            BinOp::Mul | BinOp::Div | BinOp::Rem => 9,
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum UnOp {
    Neg,
    Not,
}

/// One axis of a shift: `.` (no move) or `.+k` / `.-k` with a uni `k`.
pub struct ShiftAxis {
    pub neg: bool,
    pub amount: Option<Expr>,
}

pub struct Expr {
    pub kind: ExprKind,
    pub sp: SrcRange,
}

pub enum ExprKind {
    Float(syn::LitFloat),
    Int(syn::LitInt),
    Bool(bool),
    Name(Ident),
    Unary(UnOp, Box<Expr>),
    Binary(BinOp, Box<Expr>, Box<Expr>),
    Cast(Box<Expr>, TyAst),
    Call(Ident, Vec<Expr>),
    Method(Box<Expr>, Ident, Vec<Expr>),
    Field(Box<Expr>, Ident),
    Index(Box<Expr>, Box<Expr>),
    /// `[.-1][.]t` or `[.-1][.](t else 0.0)`.
    Shift {
        axes: Vec<ShiftAxis>,
        operand: Box<Expr>,
        fill: Option<Box<Expr>>,
    },
    /// `(+= e)`, or per tile: `(|= e per tw, th)`.
    Reduce(RedOp, Box<Expr>, Option<Box<(Expr, Expr)>>),
    If(Box<IfAst>),
    Paren(Box<Expr>),
    Tuple(Vec<Expr>),
    /// `[e; N]`: a multi array of `N` copies of `e` (only a `let`'s initialiser). The length
    /// is an integer literal or an UPPER_CASE constant, as written.
    Repeat(Box<Expr>, TokenStream),
}

// ---------------------------------------------------------------------------------------------
// Parsing.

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

fn peek_ident(input: ParseStream<'_>, word: &str) -> bool {
    input.cursor().ident().is_some_and(|(i, _)| i == word)
}

/// `multi E`, `uni T` or (where `need_kind` is false) a bare element type.
fn parse_type(input: ParseStream<'_>, need_kind: bool) -> syn::Result<TyAst> {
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

fn last_span(t: &impl quote::ToTokens) -> Option<Span> {
    t.to_token_stream().into_iter().last().map(|t| t.span())
}

fn e_err(i: &Ident, expected: &str) -> syn::Error {
    syn::Error::new(i.span(), format!("expected {expected}, found `{i}`"))
}

fn parse_block(input: ParseStream<'_>) -> syn::Result<Block> {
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

fn op_len(op: AssignOp) -> usize {
    match op {
        AssignOp::Set => 1,
        AssignOp::Op(r) => r.token().len(),
    }
}

/// The operator characters at the cursor, joined while their spacing is joint.
fn punct_run(c: syn::buffer::Cursor<'_>) -> String {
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
fn peek_assign(input: ParseStream<'_>) -> Option<(Ident, AssignOp)> {
    let (id, rest) = input.cursor().ident()?;
    let run = punct_run(rest);
    if run == "=" {
        return Some((id, AssignOp::Set));
    }
    RedOp::from_token(&run).map(|r| (id, AssignOp::Op(r)))
}

/// `name[...] =`, `name[...] op=` at the cursor.
fn peek_elem_assign(input: ParseStream<'_>) -> Option<AssignOp> {
    let (_, rest) = input.cursor().ident()?;
    let (_, _, rest) = rest.group(Delimiter::Bracket)?;
    let run = punct_run(rest);
    if run == "=" {
        return Some(AssignOp::Set);
    }
    RedOp::from_token(&run).map(AssignOp::Op)
}

fn parse_if(input: ParseStream<'_>) -> syn::Result<IfAst> {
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

pub fn parse_expr(input: ParseStream<'_>) -> syn::Result<Expr> {
    parse_expr_prec(input, 0)
}

fn peek_binop(input: ParseStream<'_>) -> Option<(BinOp, usize)> {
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

fn parse_expr_prec(input: ParseStream<'_>, min: u8) -> syn::Result<Expr> {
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

fn parse_unary(input: ParseStream<'_>) -> syn::Result<Expr> {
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

fn expect_empty(content: ParseStream<'_>) -> syn::Result<()> {
    if content.is_empty() { Ok(()) } else { Err(content.error("unexpected tokens")) }
}

fn parse_args(input: ParseStream<'_>) -> syn::Result<(Vec<Expr>, Span)> {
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

fn parse_primary(input: ParseStream<'_>) -> syn::Result<Expr> {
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
        let shift = input
            .cursor()
            .group(Delimiter::Bracket)
            .is_some_and(|(inner, _, _)| inner.punct().is_some_and(|(p, _)| p.as_char() == '.'));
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
fn parse_repeat(input: ParseStream<'_>) -> syn::Result<Expr> {
    let content;
    let br = syn::bracketed!(content in input);
    let sp = SrcRange { lo: br.span.open(), hi: br.span.close() };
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
fn parse_shift(input: ParseStream<'_>) -> syn::Result<Expr> {
    let mut axes = Vec::new();
    let mut sp: Option<SrcRange> = None;
    while input.peek(syn::token::Bracket) {
        let content;
        let br = syn::bracketed!(content in input);
        let bsp = SrcRange { lo: br.span.open(), hi: br.span.close() };
        sp = Some(sp.map_or(bsp, |s| s.to(bsp)));
        if !content.peek(Token![.]) {
            return Err(bsp.error(
                "malformed shift: each axis is `[.]`, `[.+k]` or `[.-k]` (the VP's own coordinate, moved by a uni k)",
            ));
        }
        content.parse::<Token![.]>()?;
        let (neg, amount) = if content.is_empty() {
            (false, None)
        } else if content.peek(Token![+]) {
            content.parse::<Token![+]>()?;
            (false, Some(parse_expr(&content)?))
        } else if content.peek(Token![-]) {
            content.parse::<Token![-]>()?;
            (true, Some(parse_expr(&content)?))
        } else {
            return Err(bsp.error("malformed shift: after `.` write `+k`, `-k` or nothing"));
        };
        if !content.is_empty() {
            return Err(bsp.error("malformed shift: unexpected tokens after the offset"));
        }
        axes.push(ShiftAxis { neg, amount });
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
