//! The checked kernel: variables resolved to ids, every expression typed, if-expressions and
//! reductions lowered to statements. The checker builds it; the planner and the generator read
//! it.

use proc_macro2::TokenStream;
use syn::Ident;

use crate::ast::{BinOp, Elem, RedOp, Sp, UnOp};

/// Whether a value is per VP or shared.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Var {
    Multi,
    Uni,
}

/// An element type as far as the checker knows it.
#[derive(Clone, Debug)]
pub enum El {
    Known(Elem),
    /// An unsuffixed float literal: becomes whichever float it meets (f32 alone).
    FloatLit,
    /// An unsuffixed integer literal (or a range's loop variable): becomes whichever integer it
    /// meets (i32 alone).
    IntLit,
    /// A uni value of a Rust type the language does not model (`&[Sphere]`, a field of one):
    /// rustc checks its uses.
    Opaque(Option<TokenStream>),
    /// Already reported.
    Err,
}

#[derive(Clone, Debug)]
pub struct Ty {
    pub var: Var,
    pub el: El,
}

impl Ty {
    pub fn multi(e: Elem) -> Ty {
        Ty { var: Var::Multi, el: El::Known(e) }
    }
    pub fn uni(e: Elem) -> Ty {
        Ty { var: Var::Uni, el: El::Known(e) }
    }
    pub fn err() -> Ty {
        Ty { var: Var::Uni, el: El::Err }
    }
    pub fn is_multi(&self) -> bool {
        self.var == Var::Multi
    }
    pub fn elem(&self) -> Option<Elem> {
        match self.el {
            El::Known(e) => Some(e),
            _ => None,
        }
    }
    /// The element a literal defaults to when nothing else decides.
    pub fn defaulted(&self) -> Ty {
        let el = match self.el {
            El::FloatLit => El::Known(Elem::F32),
            El::IntLit => El::Known(Elem::I32),
            ref e => e.clone(),
        };
        Ty { var: self.var, el }
    }
    /// The element, as a name to compare.
    pub fn el_name(&self) -> Option<&'static str> {
        self.elem().map(Elem::name)
    }

    pub fn describe(&self) -> String {
        let v = if self.is_multi() { "multi" } else { "uni" };
        match &self.el {
            El::Known(e) => format!("{v} {}", e.name()),
            El::FloatLit => format!("{v} float"),
            El::IntLit => format!("{v} integer"),
            El::Opaque(Some(t)) => format!("{v} {t}"),
            El::Opaque(None) => format!("{v} value"),
            El::Err => "an erroneous value".into(),
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum ParamKind {
    /// `x: multi T`: read only, in memory.
    In,
    /// `x: mut multi T`: updated in place.
    InOut,
    /// `x: uni T`.
    Uni,
}

pub struct VarInfo {
    pub name: Ident,
    pub ty: Ty,
    pub param: Option<ParamKind>,
    /// For a `let` without a type whose value was uni: its ordinal among the kernel's `let`s,
    /// so that the checker can make it multi when the kernel writes multi values into it.
    pub inferred_let: Option<usize>,
    /// For a multi array (`let a = [e; N];`), its length as written; `ty` is its element's.
    pub array: Option<TokenStream>,
}

/// The reductions, as the runtime names them.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum RedKind {
    Op(RedOp),
    ArgMax,
    ArgMin,
    /// `+=` of a multi bool, `count(b)`.
    Count,
}

pub struct IExpr {
    pub k: IK,
    pub ty: Ty,
    pub sp: Sp,
}

pub enum IK {
    Float(syn::LitFloat),
    Int(syn::LitInt),
    Bool(bool),
    /// The element type's default (zero, false).
    Zero,
    Var(usize),
    /// An UPPER_CASE name the kernel does not define: a Rust constant of the enclosing scope.
    Const(Ident),
    /// A uni value broadcast to every lane.
    Splat(Box<IExpr>),
    Un(UnOp, Box<IExpr>),
    Bin(BinOp, Box<IExpr>, Box<IExpr>),
    Cast(Box<IExpr>, Elem),
    /// A built-in from one of the runtime's traits: `Trait::method(args)`.
    Builtin(&'static str, &'static str, Vec<IExpr>),
    Vec3New(Vec<IExpr>),
    Select(Box<IExpr>, Box<IExpr>, Box<IExpr>),
    PCoord(Box<IExpr>),
    VpIndex,
    Extent(Box<IExpr>),
    Field(Box<IExpr>, Ident),
    Method(Box<IExpr>, Ident, Vec<IExpr>),
    Index(Box<IExpr>, Box<IExpr>),
    /// An element of a multi array variable at a uni index; `None` inside a
    /// [`IStmt::SetElem`]'s value is the element it writes (`a[i] += x`).
    Elem(usize, Option<Box<IExpr>>),
    /// A neighbour's value: `var` read at `offset` along each axis (None: 0).
    Shift {
        var: usize,
        offsets: Vec<Option<(bool, IExpr)>>,
        fill: Option<Box<IExpr>>,
    },
    /// Only ever the whole initialiser of a `Let` of a synthetic uni variable.
    /// With `tiles`, one value per tile of that size (a `Vec`).
    Reduce {
        kind: RedKind,
        elem: Elem,
        operand: Box<IExpr>,
        tiles: Option<Box<(IExpr, IExpr)>>,
    },
    /// A call of an elemental kernel defined earlier in the same invocation.
    Call {
        kernel: usize,
        args: Vec<IExpr>,
    },
    /// A call of a kernel with passes of its own, run on the host between the caller's passes;
    /// only ever the whole initialiser of a `Let` or an `Eval`. Multi arguments are variables;
    /// `inout[i]` says whether argument `i` is updated in place.
    HostCall {
        kernel: usize,
        args: Vec<IExpr>,
        inout: Vec<bool>,
    },
}

pub enum IStmt {
    Let(usize, IExpr),
    Assign(usize, IExpr),
    /// `a[index] = value` for a multi array variable `a`.
    SetElem(usize, IExpr, IExpr),
    If {
        cond: IExpr,
        then: Vec<IStmt>,
        els: Vec<IStmt>,
    },
    While {
        cond: IExpr,
        body: Vec<IStmt>,
    },
    For {
        var: usize,
        lo: IExpr,
        hi: IExpr,
        body: Vec<IStmt>,
    },
    Break,
    Continue,
    Eval(IExpr),
}

pub struct Kernel {
    pub vars: Vec<VarInfo>,
    /// Parameter variable ids, in order.
    pub params: Vec<usize>,
    pub body: Vec<IStmt>,
    /// Result variables (synthetic lets at the end of the body), one per result type.
    pub results: Vec<usize>,
    pub ret: Option<Vec<Ty>>,
    /// One pass, no shifts, no reductions, no `mut` parameters: callable from other kernels'
    /// chunk loops.
    pub elemental: bool,
}

impl IExpr {
    /// Calls `f` on every sub-expression, this one included, outermost first.
    pub fn walk(&self, f: &mut impl FnMut(&IExpr)) {
        f(self);
        match &self.k {
            IK::Float(_) | IK::Int(_) | IK::Bool(_) | IK::Zero | IK::Var(_) | IK::Const(_) | IK::VpIndex => {}
            IK::Splat(e)
            | IK::Un(_, e)
            | IK::Cast(e, _)
            | IK::PCoord(e)
            | IK::Extent(e)
            | IK::Field(e, _)
            | IK::Elem(_, Some(e)) => e.walk(f),
            IK::Elem(_, None) => {}
            IK::Reduce { operand, tiles, .. } => {
                operand.walk(f);
                if let Some(t) = tiles {
                    t.0.walk(f);
                    t.1.walk(f);
                }
            }
            IK::Bin(_, a, b) | IK::Index(a, b) => {
                a.walk(f);
                b.walk(f);
            }
            IK::Select(a, b, c) => {
                a.walk(f);
                b.walk(f);
                c.walk(f);
            }
            IK::Builtin(_, _, args)
            | IK::Vec3New(args)
            | IK::Call { args, .. }
            | IK::HostCall { args, .. } => {
                args.iter().for_each(|a| a.walk(f));
            }
            IK::Method(r, _, args) => {
                r.walk(f);
                args.iter().for_each(|a| a.walk(f));
            }
            IK::Shift { offsets, fill, .. } => {
                for (_, e) in offsets.iter().flatten() {
                    e.walk(f);
                }
                if let Some(e) = fill {
                    e.walk(f);
                }
            }
        }
    }
}

impl IStmt {
    /// Calls `fs` on every statement (this one included, outermost first) and `fe` on every
    /// expression.
    pub fn walk(&self, fs: &mut impl FnMut(&IStmt), fe: &mut impl FnMut(&IExpr)) {
        fs(self);
        match self {
            IStmt::Let(_, e) | IStmt::Assign(_, e) | IStmt::Eval(e) => e.walk(fe),
            IStmt::SetElem(_, i, e) => {
                i.walk(fe);
                e.walk(fe);
            }
            IStmt::If { cond, then, els } => {
                cond.walk(fe);
                then.iter().chain(els).for_each(|s| s.walk(fs, fe));
            }
            IStmt::While { cond, body } => {
                cond.walk(fe);
                body.iter().for_each(|s| s.walk(fs, fe));
            }
            IStmt::For { lo, hi, body, .. } => {
                lo.walk(fe);
                hi.walk(fe);
                body.iter().for_each(|s| s.walk(fs, fe));
            }
            IStmt::Break | IStmt::Continue => {}
        }
    }
}
