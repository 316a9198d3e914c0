//! The checked kernel: variables resolved to ids, every expression typed, if-expressions and
//! reductions lowered to statements. The checker builds it; the planner and the generator read
//! it.

use proc_macro2::TokenStream;
use syn::Ident;

use crate::ast::{BinOp, Elem, RedOp, SrcRange, UnOp};

/// Whether a value is per VP or shared.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Qualifier {
    Multi,
    Uni,
}

/// An element type as far as the checker knows it.
#[derive(Clone, Debug)]
pub enum ElemTy {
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
    pub qual: Qualifier,
    pub el: ElemTy,
}

impl Ty {
    pub fn multi(e: Elem) -> Ty {
        Ty { qual: Qualifier::Multi, el: ElemTy::Known(e) }
    }
    pub fn uni(e: Elem) -> Ty {
        Ty { qual: Qualifier::Uni, el: ElemTy::Known(e) }
    }
    pub fn err() -> Ty {
        Ty { qual: Qualifier::Uni, el: ElemTy::Err }
    }
    pub fn is_multi(&self) -> bool {
        self.qual == Qualifier::Multi
    }
    pub fn elem(&self) -> Option<Elem> {
        match self.el {
            ElemTy::Known(e) => Some(e),
            _ => None,
        }
    }
    /// The element a literal defaults to when nothing else decides.
    pub fn defaulted(&self) -> Ty {
        let el = match self.el {
            ElemTy::FloatLit => ElemTy::Known(Elem::F32),
            ElemTy::IntLit => ElemTy::Known(Elem::I32),
            ref e => e.clone(),
        };
        Ty { qual: self.qual, el }
    }
    /// The element, as a name to compare.
    pub fn el_name(&self) -> Option<&'static str> {
        self.elem().map(Elem::name)
    }

    pub fn describe(&self) -> String {
        let v = if self.is_multi() { "multi" } else { "uni" };
        match &self.el {
            ElemTy::Known(e) => format!("{v} {}", e.name()),
            ElemTy::FloatLit => format!("{v} float"),
            ElemTy::IntLit => format!("{v} integer"),
            ElemTy::Opaque(Some(t)) => format!("{v} {t}"),
            ElemTy::Opaque(None) => format!("{v} value"),
            ElemTy::Err => "an erroneous value".into(),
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
    /// A `let` without a type whose value was an unsuffixed integer (`let n = 0;`): its integer
    /// type follows its first use with another one (`n < extent(0)` makes it usize).
    pub int_lit: bool,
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

pub struct IrExpr {
    pub k: IrKind,
    pub ty: Ty,
    pub sp: SrcRange,
}

pub enum IrKind {
    Float(syn::LitFloat),
    Int(syn::LitInt),
    Bool(bool),
    /// The element type's default (zero, false).
    Zero,
    Var(usize),
    /// An UPPER_CASE name the kernel does not define: a Rust constant of the enclosing scope.
    Const(Ident),
    /// A uni value broadcast to every lane.
    Splat(Box<IrExpr>),
    Un(UnOp, Box<IrExpr>),
    Bin(BinOp, Box<IrExpr>, Box<IrExpr>),
    Cast(Box<IrExpr>, Elem),
    /// A built-in from one of the runtime's traits: `Trait::method(args)`.
    Builtin(&'static str, &'static str, Vec<IrExpr>),
    Vec3New(Vec<IrExpr>),
    Select(Box<IrExpr>, Box<IrExpr>, Box<IrExpr>),
    PCoord(Box<IrExpr>),
    VpIndex,
    Extent(Box<IrExpr>),
    Field(Box<IrExpr>, Ident),
    Method(Box<IrExpr>, Ident, Vec<IrExpr>),
    Index(Box<IrExpr>, Box<IrExpr>),
    /// An element of a multi array variable at a uni index; `None` inside a
    /// [`IrStmt::SetElem`]'s value is the element it writes (`a[i] += x`).
    Elem(usize, Option<Box<IrExpr>>),
    /// A neighbour's value: `var` read at `offset` along each axis (None: 0).
    Shift {
        var: usize,
        offsets: Vec<Option<(bool, IrExpr)>>,
        fill: Option<Box<IrExpr>>,
    },
    /// A router read of another VP's value of `var`, one coordinate per axis of the space.
    Get {
        var: usize,
        axes: Vec<GetAxis>,
        fill: Option<Box<IrExpr>>,
    },
    /// `table[idx]`: a gather from uni slice variable `table` of lane elements `elem` by a multi
    /// index.
    Gather {
        table: usize,
        idx: Box<IrExpr>,
        elem: Elem,
    },
    /// Only ever the whole initialiser of a `Let` of a synthetic uni variable.
    /// With `tiles`, one value per tile of that size (a `Vec`).
    Reduce {
        kind: RedKind,
        elem: Elem,
        operand: Box<IrExpr>,
        tiles: Option<Box<(IrExpr, IrExpr)>>,
    },
    /// A scan of multi variable `var` along `axis` with send operation `kind`; only ever the
    /// whole initialiser of a `Let` of a synthetic multi variable, run on the host between
    /// passes.
    Scan {
        kind: SendKind,
        elem: Elem,
        var: Box<IrExpr>,
        axis: usize,
        exclusive: bool,
    },
    /// A call of an elemental kernel defined earlier in the same invocation.
    Call {
        kernel: usize,
        args: Vec<IrExpr>,
    },
    /// A call of a kernel with passes of its own, run on the host between the caller's passes;
    /// only ever the whole initialiser of a `Let` or an `Eval`. Multi arguments are variables;
    /// `inout[i]` says whether argument `i` is updated in place.
    HostCall {
        kernel: usize,
        args: Vec<IrExpr>,
        inout: Vec<bool>,
    },
}

/// One axis of a router read.
pub enum GetAxis {
    /// The VP's own coordinate.
    Same,
    /// The VP's own coordinate moved by an integer (uni or multi; `true`: down).
    Rel(bool, IrExpr),
    /// This coordinate (uni or multi).
    At(IrExpr),
}

/// How a send combines what meets at one element (the runtime's `router` operations).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum SendKind {
    Set,
    Add,
    Mul,
    Max,
    Min,
    And,
    Or,
    Xor,
}

impl SendKind {
    /// The runtime's marker type.
    pub fn marker(self) -> &'static str {
        match self {
            SendKind::Set => "Set",
            SendKind::Add => "Add",
            SendKind::Mul => "Mul",
            SendKind::Max => "Max",
            SendKind::Min => "Min",
            SendKind::And => "And",
            SendKind::Or => "Or",
            SendKind::Xor => "Xor",
        }
    }
}

pub enum IrStmt {
    Let(usize, IrExpr),
    Assign(usize, IrExpr),
    /// `a[index] = value` for a multi array variable `a`.
    SetElem(usize, IrExpr, IrExpr),
    /// `t[idx] op= value` into uni slice variable `t` from every active VP: a send. With `at`,
    /// `[i]..y op= value` into multi variable `y` at the VP of those coordinates (`idx` unused).
    Send {
        target: usize,
        kind: SendKind,
        elem: Elem,
        idx: IrExpr,
        value: IrExpr,
        at: Option<Vec<GetAxis>>,
        sp: SrcRange,
    },
    If {
        cond: IrExpr,
        then: Vec<IrStmt>,
        els: Vec<IrStmt>,
    },
    While {
        cond: IrExpr,
        body: Vec<IrStmt>,
    },
    For {
        var: usize,
        lo: IrExpr,
        hi: IrExpr,
        body: Vec<IrStmt>,
    },
    Break,
    Continue,
    /// `continue` of a uni loop under multi control flow: the lanes that take it sit out the
    /// rest of the iteration (the loop's body runs under a per-iteration mask).
    MaskedContinue(SrcRange),
    Eval(IrExpr),
}

pub struct Kernel {
    pub vars: Vec<VarInfo>,
    /// Parameter variable ids, in order.
    pub params: Vec<usize>,
    pub body: Vec<IrStmt>,
    /// Result variables (synthetic lets at the end of the body), one per result type.
    pub results: Vec<usize>,
    pub ret: Option<Vec<Ty>>,
    /// One pass, no shifts, no reductions, no `mut` parameters: callable from other kernels'
    /// chunk loops.
    pub elemental: bool,
}

impl IrExpr {
    /// Calls `f` on every sub-expression, this one included, outermost first.
    pub fn walk(&self, f: &mut impl FnMut(&IrExpr)) {
        f(self);
        match &self.k {
            IrKind::Float(_)
            | IrKind::Int(_)
            | IrKind::Bool(_)
            | IrKind::Zero
            | IrKind::Var(_)
            | IrKind::Const(_)
            | IrKind::VpIndex => {}
            IrKind::Splat(e)
            | IrKind::Un(_, e)
            | IrKind::Cast(e, _)
            | IrKind::PCoord(e)
            | IrKind::Extent(e)
            | IrKind::Field(e, _)
            | IrKind::Elem(_, Some(e)) => e.walk(f),
            IrKind::Elem(_, None) => {}
            IrKind::Reduce { operand, tiles, .. } => {
                operand.walk(f);
                if let Some(t) = tiles {
                    t.0.walk(f);
                    t.1.walk(f);
                }
            }
            IrKind::Bin(_, a, b) | IrKind::Index(a, b) => {
                a.walk(f);
                b.walk(f);
            }
            IrKind::Select(a, b, c) => {
                a.walk(f);
                b.walk(f);
                c.walk(f);
            }
            IrKind::Builtin(_, _, args)
            | IrKind::Vec3New(args)
            | IrKind::Call { args, .. }
            | IrKind::HostCall { args, .. } => {
                args.iter().for_each(|a| a.walk(f));
            }
            IrKind::Method(r, _, args) => {
                r.walk(f);
                args.iter().for_each(|a| a.walk(f));
            }
            IrKind::Shift { offsets, fill, .. } => {
                for (_, e) in offsets.iter().flatten() {
                    e.walk(f);
                }
                if let Some(e) = fill {
                    e.walk(f);
                }
            }
            IrKind::Get { axes, fill, .. } => {
                for a in axes {
                    if let GetAxis::Rel(_, e) | GetAxis::At(e) = a {
                        e.walk(f);
                    }
                }
                if let Some(e) = fill {
                    e.walk(f);
                }
            }
            IrKind::Gather { idx, .. } => idx.walk(f),
            IrKind::Scan { var, .. } => var.walk(f),
        }
    }
}

impl IrStmt {
    /// Calls `fs` on every statement (this one included, outermost first) and `fe` on every
    /// expression.
    pub fn walk(&self, fs: &mut impl FnMut(&IrStmt), fe: &mut impl FnMut(&IrExpr)) {
        fs(self);
        match self {
            IrStmt::Let(_, e) | IrStmt::Assign(_, e) | IrStmt::Eval(e) => e.walk(fe),
            IrStmt::SetElem(_, i, e) => {
                i.walk(fe);
                e.walk(fe);
            }
            IrStmt::Send { idx, value, at, .. } => {
                idx.walk(fe);
                value.walk(fe);
                for a in at.iter().flatten() {
                    if let GetAxis::Rel(_, e) | GetAxis::At(e) = a {
                        e.walk(fe);
                    }
                }
            }
            IrStmt::If { cond, then, els } => {
                cond.walk(fe);
                then.iter().chain(els).for_each(|s| s.walk(fs, fe));
            }
            IrStmt::While { cond, body } => {
                cond.walk(fe);
                body.iter().for_each(|s| s.walk(fs, fe));
            }
            IrStmt::For { lo, hi, body, .. } => {
                lo.walk(fe);
                hi.walk(fe);
                body.iter().for_each(|s| s.walk(fs, fe));
            }
            IrStmt::Break | IrStmt::Continue | IrStmt::MaskedContinue(_) => {}
        }
    }
}

/// The first masked `continue` of the loop whose body is `body` (not of a loop nested in it).
pub fn masked_continue(body: &[IrStmt]) -> Option<SrcRange> {
    body.iter().find_map(|s| match s {
        IrStmt::MaskedContinue(sp) => Some(*sp),
        IrStmt::If { then, els, .. } => masked_continue(then).or_else(|| masked_continue(els)),
        _ => None,
    })
}
