//! The kernel language's built-in functions, in one table: the checker looks a call up here and
//! checks it by its [`Shape`], the generator calls the runtime trait method the entry names
//! (`multic::builtins`, through `::multic::__private`), and the tests hold the table against
//! `docs/LANGUAGE.md`'s table of built-ins and against the runtime's traits.

use crate::ast::RedOp;
use crate::ir::RedKind;

/// How a built-in's arguments are checked and what its result is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// One float, result of its type; `int_too`: an i32 as well (`abs`).
    FloatUnary { int_too: bool },
    /// Arguments of one numeric type, result of that type; `float_only`: no integers (`mul_add`,
    /// `pow`).
    SameType { float_only: bool },
    /// `select(c, a, b)`: a bool condition, two values of one type.
    Select,
    /// A uni axis: the VP's coordinate along it (multi i32).
    PCoord,
    /// A uni axis: the space's extent along it (uni usize).
    Extent,
    /// The VP's linear index (multi i32).
    VpIndex,
    /// A vector from three components; `double`: always f64 (`dvec3`), else f64 only when a
    /// component is.
    Vec3New { double: bool },
    /// A vector operation; `to_vector`: the result is a vector (else its component type).
    Vector { to_vector: bool },
    /// A reduction of one multi value to a uni one.
    Reduction(RedKind),
}

/// One built-in function.
#[derive(Clone, Copy, Debug)]
pub struct Builtin {
    /// Its name in kernels.
    pub name: &'static str,
    /// How many arguments it takes.
    pub arity: usize,
    /// How it is checked.
    pub shape: Shape,
    /// The runtime trait and method generated code calls, for those that are calls (the others
    /// become code of their own: selects, coordinates, vectors, reductions).
    pub runtime: Option<(&'static str, &'static str)>,
}

const fn call(name: &'static str, arity: usize, shape: Shape, tr: &'static str) -> Builtin {
    Builtin { name, arity, shape, runtime: Some((tr, name)) }
}

const fn own(name: &'static str, arity: usize, shape: Shape) -> Builtin {
    Builtin { name, arity, shape, runtime: None }
}

/// Every built-in, in the order the error for an unknown function lists them.
pub const BUILTINS: &[Builtin] = &[
    call("sqrt", 1, Shape::FloatUnary { int_too: false }, "Float"),
    call("abs", 1, Shape::FloatUnary { int_too: true }, "Float"),
    call("floor", 1, Shape::FloatUnary { int_too: false }, "Float"),
    call("ceil", 1, Shape::FloatUnary { int_too: false }, "Float"),
    call("trunc", 1, Shape::FloatUnary { int_too: false }, "Float"),
    call("round", 1, Shape::FloatUnary { int_too: false }, "Float"),
    call("min", 2, Shape::SameType { float_only: false }, "MinMax"),
    call("max", 2, Shape::SameType { float_only: false }, "MinMax"),
    call("mul_add", 3, Shape::SameType { float_only: true }, "Float"),
    call("pow", 2, Shape::SameType { float_only: true }, "Float"),
    own("select", 3, Shape::Select),
    own("pcoord", 1, Shape::PCoord),
    own("extent", 1, Shape::Extent),
    own("vp_index", 0, Shape::VpIndex),
    own("vec3", 3, Shape::Vec3New { double: false }),
    own("dvec3", 3, Shape::Vec3New { double: true }),
    call("dot", 2, Shape::Vector { to_vector: false }, "Vector"),
    call("cross", 2, Shape::Vector { to_vector: true }, "Vector"),
    call("length", 1, Shape::Vector { to_vector: false }, "Vector"),
    call("normalize", 1, Shape::Vector { to_vector: true }, "Vector"),
    own("argmax", 1, Shape::Reduction(RedKind::ArgMax)),
    own("argmin", 1, Shape::Reduction(RedKind::ArgMin)),
    own("count", 1, Shape::Reduction(RedKind::Count)),
    own("any", 1, Shape::Reduction(RedKind::Op(RedOp::Or))),
    own("all", 1, Shape::Reduction(RedKind::Op(RedOp::And))),
];

/// The built-in called `name`.
pub fn find(name: &str) -> Option<&'static Builtin> {
    BUILTINS.iter().find(|b| b.name == name)
}

/// The integer variant of a float built-in's runtime trait: `abs` of an i32 is `IntAbs::abs`.
pub const INT_ABS: (&str, &str) = ("IntAbs", "abs");

/// The built-ins' names, for the error of an unknown function.
pub fn names() -> String {
    BUILTINS.iter().map(|b| b.name).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeSet;

    use super::*;

    /// The names in the first column of LANGUAGE.md's table of built-in functions.
    fn documented() -> BTreeSet<String> {
        let doc = include_str!("../../docs/LANGUAGE.md");
        let table = doc.split("## Built-in functions").nth(1).expect("LANGUAGE.md has a built-ins section");
        let mut names = BTreeSet::new();
        for row in
            table.lines().skip_while(|l| !l.starts_with('|')).take_while(|l| l.starts_with('|')).skip(2)
        {
            let first = row.split('|').nth(1).unwrap_or("");
            for code in first.split('`').skip(1).step_by(2) {
                let name: String =
                    code.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
                names.insert(name);
            }
        }
        names
    }

    #[test]
    fn the_table_is_language_md_s() {
        let table: BTreeSet<String> = BUILTINS.iter().map(|b| b.name.to_string()).collect();
        assert_eq!(table.len(), BUILTINS.len(), "a built-in listed twice");
        assert_eq!(documented(), table, "LANGUAGE.md's built-ins and the table differ");
    }

    /// Every runtime call the table names is a method of that trait in `multic::builtins`.
    #[test]
    fn every_runtime_call_exists() {
        let src = include_str!("../../multic/src/builtins.rs");
        let calls = BUILTINS.iter().filter_map(|b| b.runtime).chain([INT_ABS]);
        for (tr, m) in calls {
            let start = src.find(&format!("pub trait {tr}")).unwrap_or_else(|| panic!("no trait {tr}"));
            let body = &src[start..start + src[start..].find("\n}\n").unwrap_or(src.len() - start)];
            assert!(body.contains(&format!("fn {m}(")), "trait {tr} has no method {m}");
        }
    }

    #[test]
    fn arities_fit_their_shapes() {
        for b in BUILTINS {
            let ok = match b.shape {
                Shape::FloatUnary { .. } | Shape::PCoord | Shape::Extent | Shape::Reduction(_) => {
                    b.arity == 1
                }
                Shape::SameType { float_only } => b.arity == 2 || (float_only && b.arity == 3),
                Shape::Select | Shape::Vec3New { .. } => b.arity == 3,
                Shape::VpIndex => b.arity == 0,
                Shape::Vector { .. } => b.arity == 1 || b.arity == 2,
            };
            assert!(ok, "{b:?}");
        }
    }
}
