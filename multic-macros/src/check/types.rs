//! Types: annotations read, element types unified, literals and uni operands made to fit.

use super::*;

pub(super) fn ty_of(t: &TyAst) -> (Ty, Option<Qualifier>) {
    match t {
        TyAst::Multi(e, _) => (Ty::multi(*e), Some(Qualifier::Multi)),
        TyAst::Uni(UniTy::Elem(e), _) => (Ty::uni(*e), Some(Qualifier::Uni)),
        TyAst::Uni(UniTy::Rust(t), _) => {
            (Ty { qual: Qualifier::Uni, el: ElemTy::Opaque(Some(t.to_token_stream())) }, Some(Qualifier::Uni))
        }
        TyAst::Bare(e, _) => (Ty::uni(*e), None),
    }
}

/// Element types of two operands, unified: literals adapt, opaque values trust rustc.
pub(super) fn unify(a: &ElemTy, b: &ElemTy) -> Option<ElemTy> {
    use ElemTy::*;
    Some(match (a, b) {
        (Err, _) | (_, Err) => Err,
        (Known(x), Known(y)) if x == y => Known(*x),
        (Known(x), FloatLit) | (FloatLit, Known(x)) if x.is_float() => Known(*x),
        (Known(x), IntLit) | (IntLit, Known(x)) if x.is_int() => Known(*x),
        (FloatLit, FloatLit) => FloatLit,
        (IntLit, IntLit) => IntLit,
        (Opaque(_), o) | (o, Opaque(_)) => match o {
            FloatLit | IntLit | Opaque(_) => Opaque(None),
            o => o.clone(),
        },
        _ => return None,
    })
}

pub(super) fn combined_qual(a: &Ty, b: &Ty) -> Qualifier {
    if a.is_multi() || b.is_multi() { Qualifier::Multi } else { Qualifier::Uni }
}

/// The runtime's reductions, by operator and element.
pub(super) fn reduction_result(kind: RedKind, e: Elem) -> Option<Ty> {
    use Elem::*;
    use RedOp::*;
    let r = match (kind, e) {
        (RedKind::Count, Bool) => Ty::uni(U64),
        (RedKind::Op(Add | Sub | Mul | Max | Min), F32 | F64 | I32 | U32) => Ty::uni(e),
        (RedKind::Op(Div), F32 | F64) => Ty::uni(e),
        (RedKind::Op(And | Or | Xor), I32 | U32 | Bool) => Ty::uni(e),
        (RedKind::ArgMax | RedKind::ArgMin, F32 | I32) => {
            let t: TokenStream = format!("::core::option::Option<({}, usize)>", e.name()).parse().unwrap();
            Ty { qual: Qualifier::Uni, el: ElemTy::Opaque(Some(t)) }
        }
        _ => return None,
    };
    Some(r)
}

/// `EPS`, `MAX_IT`: the Rust convention for constants.
pub(super) fn is_const_name(s: &str) -> bool {
    s.chars().any(|c| c.is_ascii_uppercase())
        && s.chars().all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_')
}

pub(super) trait IntoTy {
    fn into_ty(self) -> Ty;
}
impl IntoTy for Qualifier {
    fn into_ty(self) -> Ty {
        Ty { qual: self, el: ElemTy::Err }
    }
}

impl Checker<'_> {
    pub(super) fn want_bool(&mut self, c: IrExpr, what: &str) -> IrExpr {
        if !matches!(c.ty.el, ElemTy::Known(Elem::Bool) | ElemTy::Err | ElemTy::Opaque(_)) {
            self.err(c.sp, format!("{what} must be bool, found {}", c.ty.describe()));
        }
        c
    }

    /// `v` as a value of type `want`: broadcast from uni to multi where needed, literals
    /// settled; a multi value where a uni is wanted, or another element type, is an error.
    pub(super) fn coerce(&mut self, v: IrExpr, want: &Ty, what: &str) -> IrExpr {
        if matches!(v.ty.el, ElemTy::Err) || matches!(want.el, ElemTy::Err) {
            return v;
        }
        if v.ty.is_multi() && !want.is_multi() {
            self.err(
                v.sp,
                format!("a multi value {what} as a uni ({} expected, found {}): reduce it first, e.g. `(+= x)`, `(>?= x)`", want.describe(), v.ty.describe()),
            );
            return v;
        }
        if unify(&v.ty.el, &want.el).is_none()
            || matches!((&v.ty.el, &want.el), (ElemTy::Known(a), ElemTy::Known(b)) if a != b)
        {
            self.err(
                v.sp,
                format!("mismatched element types: {} expected, found {}", want.describe(), v.ty.describe()),
            );
            return v;
        }
        let mut v = v;
        if !matches!(want.el, ElemTy::Opaque(_)) {
            v.ty.el = want.el.clone();
        }
        if want.is_multi() && !v.ty.is_multi() {
            let sp = v.sp;
            return IrExpr { k: IrKind::Splat(Box::new(v)), ty: want.clone(), sp };
        }
        v
    }

    /// Settles a literal operand to `e` and broadcasts a uni operand of a multi operation.
    pub(super) fn conform(&mut self, mut v: IrExpr, var: Qualifier, e: Elem) -> IrExpr {
        // An opaque uni operand is taken to be of the other operand's type (rustc checks it).
        if matches!(v.ty.el, ElemTy::FloatLit | ElemTy::IntLit | ElemTy::Opaque(_)) {
            v.ty.el = ElemTy::Known(e);
        }
        if var == Qualifier::Multi && !v.ty.is_multi() {
            let sp = v.sp;
            let ty = Ty { qual: Qualifier::Multi, el: v.ty.el.clone() };
            return IrExpr { k: IrKind::Splat(Box::new(v)), ty, sp };
        }
        v
    }
}

/// The lane element of a uni slice type the router reads or sends into (`&[f32]`,
/// `&mut [u32]`, `&[Vec3; 8]`, `&Vec<i32>`, `Vec<f64>`), and whether it may be written
/// (`&mut`).
pub(super) fn slice_elem(t: &TokenStream) -> Option<(Elem, bool)> {
    let ty: syn::Type = syn::parse2(t.clone()).ok()?;
    let (inner, mutable) = match ty {
        syn::Type::Reference(r) => (*r.elem, r.mutability.is_some()),
        t => (t, false),
    };
    let el = match inner {
        syn::Type::Slice(s) => *s.elem,
        syn::Type::Array(a) => *a.elem,
        syn::Type::Path(p) => {
            let last = p.path.segments.last()?;
            if last.ident != "Vec" {
                return None;
            }
            match &last.arguments {
                syn::PathArguments::AngleBracketed(a) => match a.args.first()? {
                    syn::GenericArgument::Type(t) => t.clone(),
                    _ => return None,
                },
                _ => return None,
            }
        }
        _ => return None,
    };
    let syn::Type::Path(p) = el else { return None };
    let e = Elem::from_ident(&p.path.segments.last()?.ident.to_string())?;
    e.multi_ok().then_some((e, mutable))
}
