//! The kernel language's syntax tree (this file) and its parser (tokens to tree; no typing here):
//! the top level in `parse.rs`, blocks, statements and expressions in `body.rs`, token helpers in
//! `tokens.rs`.
//!
//! MultiC's notation is not Rust's (`[.-1][.]t` shifts, `(+= x)` reduces), so expressions are
//! parsed by hand from the token stream with syn's cursor helpers; Rust types of uni parameters
//! are parsed by syn.

use proc_macro2::{Span, TokenStream};
use quote::quote_spanned;
use syn::{Attribute, Ident, Visibility};

mod body;
mod parse;
mod tokens;

pub use tokens::ty_sp;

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
    /// `[i]y op= e`, `[i][j]y op= e`: a send into multi `y` at another VP.
    SendTo {
        axes: Vec<ShiftAxis>,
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

/// One axis of a shift: `.` (no move) or `.+k` / `.-k` with a uni `k`; or of a router read,
/// also a multi `k`, or a coordinate `i` written alone (`at`).
pub struct ShiftAxis {
    pub neg: bool,
    pub amount: Option<Expr>,
    /// `[i]`: the coordinate itself, not an offset from the VP's own.
    pub at: bool,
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
    /// `(+= e scan)`, `(+= e scan exclusive along 1)`: a prefix combination along an axis.
    Scan {
        op: RedOp,
        operand: Box<Expr>,
        exclusive: bool,
        axis: usize,
    },
    If(Box<IfAst>),
    Paren(Box<Expr>),
    Tuple(Vec<Expr>),
    /// `[e; N]`: a multi array of `N` copies of `e` (only a `let`'s initialiser). The length
    /// is an integer literal or an UPPER_CASE constant, as written.
    Repeat(Box<Expr>, TokenStream),
}
