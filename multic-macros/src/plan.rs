//! Phases: where a kernel's statements split into passes over the space.
//!
//! Statements run fused, chunk by chunk, until one of them needs what the pass is still
//! computing: a shift of a multi value this pass assigns (it needs every VP's value, so the pass
//! must finish and store it), or a read of a reduction this pass feeds. Uni statements that do
//! not interfere with the open pass run on the host before it; uni control flow whose body needs
//! a split (or writes outer uni variables, or leaves a host loop) runs on the host with its body
//! planned the same way. A multi value that more than one pass touches, or that is shifted,
//! lives in memory (a "home"); every other one stays in registers.

use std::collections::HashSet;

use crate::ast::Elem;
use crate::ast::SrcRange;
use crate::ir::{GetAxis, IrKind, IrStmt, Kernel, Qualifier, SendKind};

pub enum Item<'k> {
    Host(&'k IrStmt),
    Pass(Vec<&'k IrStmt>),
    HostIf { stmt: &'k IrStmt, then: Vec<Item<'k>>, els: Vec<Item<'k>> },
    HostLoop { stmt: &'k IrStmt, body: Vec<Item<'k>> },
}

/// What a statement touches.
#[derive(Default)]
pub struct Touch {
    pub multi_reads: HashSet<usize>,
    pub shifted: HashSet<usize>,
    pub assigned: HashSet<usize>,
    pub declared: HashSet<usize>,
    pub uni_reads: HashSet<usize>,
    pub needs_pass: bool,
    pub reduces: bool,
    /// A `break` / `continue` not inside a loop of the statement itself.
    pub escapes: bool,
    /// A call of a kernel with passes of its own.
    pub host_call: bool,
    /// Uni slices sent into, and how.
    pub sends: Vec<(usize, SendKind, Elem)>,
}

pub fn touch(k: &Kernel, s: &IrStmt) -> Touch {
    let mut t = Touch::default();
    touch_into(k, s, &mut t, 0);
    t
}

fn touch_into(k: &Kernel, s: &IrStmt, t: &mut Touch, loops: usize) {
    let expr = |t: &mut Touch, e: &crate::ir::IrExpr| {
        e.walk(&mut |e| {
            if e.ty.qual == Qualifier::Multi {
                t.needs_pass = true;
            }
            match &e.k {
                IrKind::Elem(v, _) => {
                    t.multi_reads.insert(*v);
                }
                IrKind::Var(v) => {
                    if k.vars[*v].ty.qual == Qualifier::Multi {
                        t.multi_reads.insert(*v);
                    } else {
                        t.uni_reads.insert(*v);
                    }
                }
                IrKind::Shift { var, .. } | IrKind::Get { var, .. } => {
                    t.shifted.insert(*var);
                    t.needs_pass = true;
                }
                IrKind::Gather { table, .. } => {
                    t.uni_reads.insert(*table);
                }
                IrKind::Reduce { .. } => {
                    t.reduces = true;
                    t.needs_pass = true;
                }
                IrKind::Call { .. } | IrKind::PCoord(_) | IrKind::VpIndex => t.needs_pass = true,
                // A scan runs on the host between passes, over its operand in memory.
                IrKind::Scan { .. } => t.host_call = true,
                IrKind::HostCall { args, inout, .. } => {
                    t.host_call = true;
                    for (a, io) in args.iter().zip(inout) {
                        if let (IrKind::Var(v), true) = (&a.k, io) {
                            t.assigned.insert(*v);
                        }
                    }
                }
                _ => {}
            }
        });
    };
    match s {
        IrStmt::Let(v, e) => {
            expr(t, e);
            t.declared.insert(*v);
            t.assigned.insert(*v);
            if k.vars[*v].ty.qual == Qualifier::Multi {
                t.needs_pass = true;
            }
        }
        IrStmt::Assign(v, e) => {
            expr(t, e);
            t.assigned.insert(*v);
            if k.vars[*v].ty.qual == Qualifier::Multi {
                t.needs_pass = true;
            }
        }
        IrStmt::SetElem(v, i, e) => {
            expr(t, i);
            expr(t, e);
            t.assigned.insert(*v);
            t.needs_pass = true;
        }
        IrStmt::Send { target, kind, elem, idx, value, at, .. } => {
            expr(t, idx);
            expr(t, value);
            for a in at.iter().flatten() {
                if let GetAxis::Rel(_, e) | GetAxis::At(e) = a {
                    expr(t, e);
                }
            }
            t.sends.push((*target, *kind, *elem));
            t.needs_pass = true;
        }
        IrStmt::Eval(e) => expr(t, e),
        IrStmt::If { cond, then, els } => {
            expr(t, cond);
            then.iter().chain(els).for_each(|s| touch_into(k, s, t, loops));
        }
        IrStmt::While { cond, body } => {
            expr(t, cond);
            body.iter().for_each(|s| touch_into(k, s, t, loops + 1));
        }
        IrStmt::For { var, lo, hi, body } => {
            expr(t, lo);
            expr(t, hi);
            t.declared.insert(*var);
            body.iter().for_each(|s| touch_into(k, s, t, loops + 1));
        }
        IrStmt::Break | IrStmt::Continue => {
            if loops == 0 {
                t.escapes = true;
            }
        }
        IrStmt::MaskedContinue(_) => {}
    }
}

pub struct Planner<'k> {
    pub k: &'k Kernel,
    pub errors: Vec<syn::Error>,
    /// Uni variables that live inside a pass (see [`Planner::pass_locals`]).
    pub locals: HashSet<usize>,
}

/// Whether a statement is uni control flow (a `for`, or an `if` / `while` on a uni condition).
fn uni_control(s: &IrStmt) -> bool {
    match s {
        IrStmt::If { cond, .. } | IrStmt::While { cond, .. } => cond.ty.qual == Qualifier::Uni,
        IrStmt::For { .. } => true,
        _ => false,
    }
}

impl<'k> Planner<'k> {
    /// The uni `let`s of `stmts` whose variable a later uni loop or `if` writes inside a pass
    /// (a stack pointer, a counter): run on the host, that loop would split into a pass per
    /// statement. Such a variable lives in the pass instead, computed alike by every chunk (it
    /// depends on uni values only), and must not be used outside that pass.
    fn pass_locals(&self, stmts: &[IrStmt]) -> HashSet<usize> {
        let mut out = HashSet::new();
        for (i, s) in stmts.iter().enumerate() {
            let IrStmt::Let(v, _) = s else { continue };
            let t = touch(self.k, s);
            if self.k.vars[*v].ty.qual != Qualifier::Uni || t.needs_pass || t.reduces || t.host_call {
                continue;
            }
            // Not a loop that runs on the host anyway, pass after pass (one that shifts what it
            // assigns): there the variable is host code's, read by the loop's passes.
            let written_in_pass = stmts[i + 1..].iter().any(|s2| {
                let t2 = touch(self.k, s2);
                uni_control(s2)
                    && t2.needs_pass
                    && !t2.reduces
                    && !t2.host_call
                    && t2.assigned.contains(v)
                    && self.shift_after_assign(s2).is_empty()
            });
            if written_in_pass {
                out.insert(*v);
            }
        }
        out
    }

    pub fn plan(&mut self, stmts: &'k [IrStmt]) -> Vec<Item<'k>> {
        let mut items = Vec::new();
        let mut cur: Vec<&'k IrStmt> = Vec::new();
        let mut dirty = HashSet::new();
        let mut pending = HashSet::new();
        let mut uni_reads = HashSet::new();
        let locals = self.pass_locals(stmts);
        self.locals.extend(locals.iter().copied());
        // The pass-local variables declared in the open pass.
        let mut live_locals: HashSet<usize> = HashSet::new();
        let flush = |items: &mut Vec<Item<'k>>,
                     cur: &mut Vec<&'k IrStmt>,
                     dirty: &mut HashSet<usize>,
                     pending: &mut HashSet<usize>,
                     uni_reads: &mut HashSet<usize>,
                     live: &mut HashSet<usize>| {
            if !cur.is_empty() {
                items.push(Item::Pass(std::mem::take(cur)));
            }
            dirty.clear();
            pending.clear();
            uni_reads.clear();
            live.clear();
        };
        for s in stmts {
            let t = touch(self.k, s);
            // A pass-local variable used where its pass is not open.
            let mut stray: Vec<usize> = t
                .uni_reads
                .iter()
                .chain(&t.assigned)
                .copied()
                .filter(|v| self.locals.contains(v) && !live_locals.contains(v) && !t.declared.contains(v))
                .collect();
            stray.sort_unstable();
            stray.dedup();
            for v in stray {
                let name = &self.k.vars[v].name;
                self.errors.push(syn::Error::new(
                    name.span(),
                    format!("uni variable `{name}` is written by a uni loop or `if` inside a pass, so it lives in that pass, but it is also used after the pass ends (a shift of a value assigned before it, a reduction read, or host code): compute what is needed after the pass from values outside it"),
                ));
                live_locals.insert(v);
            }
            if let IrStmt::Let(v, _) = s
                && locals.contains(v)
            {
                if !t.uni_reads.is_disjoint(&pending) {
                    flush(&mut items, &mut cur, &mut dirty, &mut pending, &mut uni_reads, &mut live_locals);
                }
                cur.push(s);
                live_locals.insert(*v);
                uni_reads.extend(t.uni_reads.iter().copied());
                continue;
            }
            let uni_writes: HashSet<usize> = t
                .assigned
                .iter()
                .copied()
                .filter(|v| {
                    self.k.vars[*v].ty.qual == Qualifier::Uni
                        && !t.declared.contains(v)
                        && !live_locals.contains(v)
                })
                .collect();
            let on_locals = t.uni_reads.iter().chain(&t.assigned).any(|v| live_locals.contains(v));
            if t.host_call && matches!(s, IrStmt::Let(..) | IrStmt::Eval(..)) {
                // Its multi arguments must be in memory: finish the pass first.
                flush(&mut items, &mut cur, &mut dirty, &mut pending, &mut uni_reads, &mut live_locals);
                items.push(Item::Host(s));
                continue;
            }
            if !t.needs_pass && on_locals && uni_writes.is_empty() && !t.escapes {
                // Uni code on pass-local variables runs in the pass with them.
                cur.push(s);
                uni_reads.extend(t.uni_reads.iter().copied());
                continue;
            }
            if !t.needs_pass {
                let conflict = !uni_writes.is_disjoint(&uni_reads)
                    || !t.uni_reads.is_disjoint(&pending)
                    || !uni_writes.is_disjoint(&pending)
                    || matches!(s, IrStmt::Break | IrStmt::Continue)
                    || t.escapes;
                if conflict {
                    flush(&mut items, &mut cur, &mut dirty, &mut pending, &mut uni_reads, &mut live_locals);
                }
                items.push(Item::Host(s));
                continue;
            }
            let uni_control = uni_control(s);
            let self_split = !self.shift_after_assign(s).is_empty();
            if uni_control && (t.reduces || t.host_call || !uni_writes.is_empty() || t.escapes || self_split)
            {
                flush(&mut items, &mut cur, &mut dirty, &mut pending, &mut uni_reads, &mut live_locals);
                items.push(match s {
                    IrStmt::If { then, els, .. } => {
                        Item::HostIf { stmt: s, then: self.plan(then), els: self.plan(els) }
                    }
                    IrStmt::While { body, .. } | IrStmt::For { body, .. } => {
                        if let Some(sp) = crate::ir::masked_continue(body) {
                            self.errors.push(sp.error(
                                "this `continue` under a multi `if` needs its loop to run inside one pass, but the loop runs on the host: its body reduces, calls a kernel, shifts what it assigns or writes a uni variable the passes read (move that out of the loop, or make the loop a `while` on a multi condition)",
                            ));
                        }
                        Item::HostLoop { stmt: s, body: self.plan(body) }
                    }
                    _ => unreachable!(),
                });
                continue;
            }
            for (v, sp) in self.shift_after_assign(s) {
                let name = &self.k.vars[v].name;
                self.errors.push(sp.error(format!(
                    "`{name}` is shifted after this statement assigns it: a shift needs every VP's value, so assign `{name}` in an earlier statement (outside this `if` / loop) and shift it after"
                )));
            }
            // A slice receives a pass's sends when the pass ends: a pass that sends into it does
            // not read it, and sends into it one way.
            let open_sends: Vec<(usize, SendKind, Elem)> =
                cur.iter().flat_map(|c| touch(self.k, c).sends).collect();
            let open_touches: HashSet<usize> = cur
                .iter()
                .flat_map(|c| {
                    let tc = touch(self.k, c);
                    tc.multi_reads.into_iter().chain(tc.assigned).chain(tc.shifted)
                })
                .collect();
            let send_conflict = t.sends.iter().any(|(v, kind, _)| {
                uni_reads.contains(v)
                    || open_touches.contains(v)
                    || open_sends.iter().any(|(w, k2, _)| w == v && k2 != kind)
            });
            let reads_pending = !t.uni_reads.is_disjoint(&pending)
                || !t.multi_reads.is_disjoint(&pending)
                || !t.assigned.is_disjoint(&pending)
                || !t.shifted.is_disjoint(&pending);
            if !t.shifted.is_disjoint(&dirty) || reads_pending || send_conflict {
                flush(&mut items, &mut cur, &mut dirty, &mut pending, &mut uni_reads, &mut live_locals);
            }
            for (v, kind, _) in &t.sends {
                let touched = t.uni_reads.contains(v)
                    || t.multi_reads.contains(v)
                    || t.assigned.contains(v)
                    || t.shifted.contains(v);
                if touched || t.sends.iter().any(|(w, k2, _)| w == v && k2 != kind) {
                    let name = &self.k.vars[*v].name;
                    let at = send_span(s, *v).unwrap_or(SrcRange::one(name.span()));
                    self.errors.push(at.error(
                        format!("`{name}` is sent into and read (or sent into two ways) in one statement: its elements change only when the pass ends; split the statement"),
                    ));
                }
            }
            pending.extend(t.sends.iter().map(|(v, ..)| *v));
            cur.push(s);
            dirty.extend(t.assigned.iter().copied().filter(|v| self.k.vars[*v].ty.qual == Qualifier::Multi));
            if let IrStmt::Let(v, e) = s
                && matches!(e.k, IrKind::Reduce { .. })
            {
                pending.insert(*v);
            }
            uni_reads.extend(t.uni_reads.iter().copied());
        }
        flush(&mut items, &mut cur, &mut dirty, &mut pending, &mut uni_reads, &mut live_locals);
        items
    }

    /// Shifts inside `s` of a variable `s` has already assigned (in evaluation order; a loop
    /// body counts twice), which no split between statements can serve.
    fn shift_after_assign(&self, s: &IrStmt) -> Vec<(usize, SrcRange)> {
        let mut assigned = HashSet::new();
        let mut bad = Vec::new();
        self.walk_order(s, &mut assigned, &mut bad);
        bad
    }

    fn walk_order(&self, s: &IrStmt, assigned: &mut HashSet<usize>, bad: &mut Vec<(usize, SrcRange)>) {
        let check = |e: &crate::ir::IrExpr, assigned: &HashSet<usize>, bad: &mut Vec<(usize, SrcRange)>| {
            e.walk(&mut |e| {
                if let IrKind::Shift { var, .. } | IrKind::Get { var, .. } = e.k
                    && assigned.contains(&var)
                    && !bad.iter().any(|(v, _)| *v == var)
                {
                    bad.push((var, e.sp));
                }
            });
        };
        match s {
            IrStmt::Let(v, e) | IrStmt::Assign(v, e) => {
                check(e, assigned, bad);
                assigned.insert(*v);
            }
            IrStmt::SetElem(v, i, e) => {
                check(i, assigned, bad);
                check(e, assigned, bad);
                assigned.insert(*v);
            }
            IrStmt::Send { idx, value, at, .. } => {
                check(idx, assigned, bad);
                check(value, assigned, bad);
                for a in at.iter().flatten() {
                    if let GetAxis::Rel(_, e) | GetAxis::At(e) = a {
                        check(e, assigned, bad);
                    }
                }
            }
            IrStmt::Eval(e) => check(e, assigned, bad),
            IrStmt::If { cond, then, els } => {
                check(cond, assigned, bad);
                then.iter().chain(els).for_each(|s| self.walk_order(s, assigned, bad));
            }
            IrStmt::While { cond, body } => {
                for _ in 0..2 {
                    check(cond, assigned, bad);
                    body.iter().for_each(|s| self.walk_order(s, assigned, bad));
                }
            }
            IrStmt::For { lo, hi, body, .. } => {
                check(lo, assigned, bad);
                check(hi, assigned, bad);
                for _ in 0..2 {
                    body.iter().for_each(|s| self.walk_order(s, assigned, bad));
                }
            }
            IrStmt::Break | IrStmt::Continue | IrStmt::MaskedContinue(_) => {}
        }
    }
}

/// Where statement `s` (or one nested in it) sends into `v`.
fn send_span(s: &IrStmt, v: usize) -> Option<SrcRange> {
    let mut at = None;
    s.walk(
        &mut |s| {
            if let IrStmt::Send { target, sp, .. } = s
                && *target == v
                && at.is_none()
            {
                at = Some(*sp);
            }
        },
        &mut |_| {},
    );
    at
}

/// The multi variables that live in memory: parameters, results, shifted values and values that
/// more than one pass touches.
pub fn homes(k: &Kernel, items: &[Item<'_>]) -> HashSet<usize> {
    let mut passes_of: Vec<usize> = vec![0; k.vars.len()];
    let mut homes = HashSet::new();
    fn visit(
        k: &Kernel,
        items: &[Item<'_>],
        passes_of: &mut [usize],
        homes: &mut HashSet<usize>,
        skip: &HashSet<usize>,
    ) {
        for it in items {
            match it {
                Item::Host(s) => {
                    // A called kernel reads and writes its multi arguments in memory.
                    let t = touch(k, s);
                    if t.host_call {
                        homes.extend(t.multi_reads.iter().chain(&t.assigned).copied());
                    }
                }
                Item::Pass(stmts) => {
                    let mut seen = HashSet::new();
                    for s in stmts {
                        let t = touch(k, s);
                        seen.extend(t.multi_reads.iter().chain(&t.shifted).chain(&t.assigned).copied());
                        homes.extend(t.shifted.iter().copied());
                        // A multi value sent into is written in memory, VP by VP.
                        homes.extend(t.sends.iter().map(|(v, ..)| *v));
                        seen.extend(t.sends.iter().map(|(v, ..)| *v));
                    }
                    for v in seen.difference(skip) {
                        passes_of[*v] += 1;
                    }
                }
                Item::HostIf { then, els, .. } => {
                    visit(k, then, passes_of, homes, skip);
                    visit(k, els, passes_of, homes, skip);
                }
                Item::HostLoop { stmt, body } => {
                    // A pass in a loop meets the values earlier iterations left: count it again
                    // for the variables declared outside the loop.
                    visit(k, body, passes_of, homes, skip);
                    let mut inner = touch(k, stmt).declared;
                    inner.extend(skip.iter().copied());
                    visit(k, body, passes_of, homes, &inner);
                }
            }
        }
    }
    visit(k, items, &mut passes_of, &mut homes, &HashSet::new());
    for (v, n) in passes_of.iter().enumerate() {
        if *n > 1 {
            homes.insert(v);
        }
    }
    homes.extend(k.params.iter().copied().filter(|p| k.vars[*p].ty.qual == Qualifier::Multi));
    homes.extend(k.results.iter().copied().filter(|r| k.vars[*r].ty.qual == Qualifier::Multi));
    homes.retain(|v| k.vars[*v].ty.qual == Qualifier::Multi);
    homes
}
