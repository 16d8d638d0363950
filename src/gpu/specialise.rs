//! A stage specialised to one pipeline before the driver sees it: naga sets the
//! pipeline-overridable constants (`shaders/shared/features.wgsl`), then this module
//! drops the branches they rule out and the functions only those branches called.
//!
//! wgpu hands the driver every function the entry point can reach, dead branches and
//! all, with the constants as values only; lavapipe inlines every call before it folds
//! the constants, so it translates and optimises the dead code too (on Mesa 22.3, 0.7 to
//! 1.0 s of example.toml's pipeline creation against 0.15 to 0.22 s specialised, which
//! Mesa's shader cache does not save: it caches the compiled code, keyed by the optimised
//! IR). Cutting the dead
//! branches here makes that work proportional to what the scene uses
//! (docs/performance.md, sixteenth stop).

use std::collections::{HashMap, HashSet};

use naga::{BinaryOperator, Block, Expression, Function, Handle, Literal, Module, Statement, UnaryOperator};

/// `module` with `constants` set and reduced to the entry point `entry`: its branches
/// whose condition the constants decide are replaced by the branch taken, statements
/// after an unconditional `return`, `break` or `continue` are dropped, and so are the
/// functions, globals and types no longer used. The result declares no overrides.
pub fn specialise(module: &Module, entry: &str, constants: &[(&str, f64)]) -> Result<Module, String> {
    let info = validate(module)?;
    let constants: naga::back::PipelineConstants =
        constants.iter().map(|&(name, value)| (name.to_string(), value)).collect();
    let stage = module
        .entry_points
        .iter()
        .find(|ep| ep.name == entry)
        .map(|ep| ep.stage)
        .ok_or_else(|| format!("the stage has no entry point `{entry}`"))?;
    let (set, _) = naga::back::pipeline_constants::process_overrides(module, &info, Some((stage, entry)), &constants)
        .map_err(|e| format!("setting the constants: {e}"))?;
    let mut out = set.into_owned();
    let (constants, globals) = (&out.constants, &out.global_expressions);
    for (_, f) in out.functions.iter_mut() {
        fold_function(f, constants, globals);
    }
    for ep in out.entry_points.iter_mut() {
        fold_function(&mut ep.function, constants, globals);
    }
    naga::compact::compact(&mut out, naga::compact::KeepUnused::No);
    validate(&out).map_err(|e| format!("the specialised stage: {e}"))?;
    Ok(out)
}

/// naga's validation of `module` with every capability (the device's are checked by wgpu).
fn validate(module: &Module) -> Result<naga::valid::ModuleInfo, String> {
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
        .validate(module)
        .map_err(|e| format!("{:?}", e.into_inner()))
}

/// Fold `f`'s body (see [`specialise`]).
fn fold_function(f: &mut Function, constants: &naga::Arena<naga::Constant>, globals: &naga::Arena<Expression>) {
    let body = std::mem::take(&mut f.body);
    let folder = Folder {
        exprs: &f.expressions,
        locals: &f.local_variables,
        constants,
        globals,
    };
    f.body = folder.fold_block(body, &mut Known::new());
    // The names of expressions the folded body no longer evaluates go too: naga's
    // compaction keeps every named expression, and one naming the result of a call
    // dropped with its branch would keep a reference to a function no longer there.
    let mut live = HashSet::new();
    evaluated(&f.body, &mut live);
    let exprs = &f.expressions;
    f.named_expressions.retain(|h, _| exprs[*h].needs_pre_emit() || live.contains(h));
}

/// The values the constants gave naga's unnamed boolean locals so far: the temporaries
/// of `&&` and `||`, which naga lowers to branches that store into one (so that
/// `if A && B` is `if A { t = B } else { t = false }; if t`).
type Known = HashMap<Handle<naga::LocalVariable>, bool>;

/// One function's arenas, for folding its body.
struct Folder<'a> {
    exprs: &'a naga::Arena<Expression>,
    locals: &'a naga::Arena<naga::LocalVariable>,
    constants: &'a naga::Arena<naga::Constant>,
    globals: &'a naga::Arena<Expression>,
}

impl Folder<'_> {
    /// The value of boolean expression `e` where the constants decide it (expressions
    /// have no side effects in naga: calls are statements, so `false && x` is false
    /// whatever `x` is).
    fn decided(&self, e: Handle<Expression>, known: &Known) -> Option<bool> {
        let of = |e| self.decided(e, known);
        match self.exprs[e] {
            Expression::Literal(Literal::Bool(b)) => Some(b),
            Expression::Constant(c) => match self.globals[self.constants[c].init] {
                Expression::Literal(Literal::Bool(b)) => Some(b),
                _ => None,
            },
            Expression::Load { pointer } => self.temporary(pointer).and_then(|v| known.get(&v).copied()),
            Expression::Unary {
                op: UnaryOperator::LogicalNot,
                expr,
            } => of(expr).map(|b| !b),
            Expression::Binary {
                op: op @ (BinaryOperator::LogicalAnd | BinaryOperator::LogicalOr),
                left,
                right,
            } => {
                // The value that decides `&&` (false) or `||` (true) by one side alone.
                let absorbing = op == BinaryOperator::LogicalOr;
                match (of(left), of(right)) {
                    (Some(a), _) | (_, Some(a)) if a == absorbing => Some(absorbing),
                    (Some(_), Some(_)) => Some(!absorbing),
                    _ => None,
                }
            }
            _ => None,
        }
    }

    /// The case a switch over `selector` takes where the constants decide it and that
    /// case can stand in for the switch: no fall-through into it or out of it, and no
    /// `break` of the switch in it.
    fn chosen_case(&self, selector: Handle<Expression>, cases: &[naga::SwitchCase]) -> Option<usize> {
        let value = match self.exprs[selector] {
            Expression::Literal(l) => l,
            Expression::Constant(c) => match self.globals[self.constants[c].init] {
                Expression::Literal(l) => l,
                _ => return None,
            },
            _ => return None,
        };
        let matches = |v: &naga::SwitchValue| match (*v, value) {
            (naga::SwitchValue::U32(a), Literal::U32(b)) => a == b,
            (naga::SwitchValue::I32(a), Literal::I32(b)) => a == b,
            _ => false,
        };
        let k = cases
            .iter()
            .position(|c| matches(&c.value))
            .or_else(|| cases.iter().position(|c| c.value == naga::SwitchValue::Default))?;
        let into = k > 0 && cases[k - 1].fall_through;
        (!into && !cases[k].fall_through && !breaks(&cases[k].body)).then_some(k)
    }

    /// The unnamed local that `pointer` is, if it is one (see [`Known`]).
    fn temporary(&self, pointer: Handle<Expression>) -> Option<Handle<naga::LocalVariable>> {
        match self.exprs[pointer] {
            Expression::LocalVariable(v) if self.locals[v].name.is_none() => Some(v),
            _ => None,
        }
    }

    /// `block` with its decided branches folded, recursively, and cut after a statement
    /// that always leaves it; `known` holds the temporaries' values on entry and on return.
    fn fold_block(&self, block: Block, known: &mut Known) -> Block {
        let mut out = Block::with_capacity(block.len());
        for (statement, span) in block.span_into_iter() {
            let statement = match statement {
                Statement::If {
                    condition,
                    accept,
                    reject,
                } => match self.decided(condition, known) {
                    // Straight on: the branch taken runs with what is known here.
                    Some(taken) => Statement::Block(self.fold_block(if taken { accept } else { reject }, known)),
                    None => {
                        let accept = self.fold_block(accept, &mut known.clone());
                        let reject = self.fold_block(reject, &mut known.clone());
                        self.forget_stores(&accept, known);
                        self.forget_stores(&reject, known);
                        Statement::If {
                            condition,
                            accept,
                            reject,
                        }
                    }
                },
                Statement::Block(b) => Statement::Block(self.fold_block(b, known)),
                Statement::Loop {
                    body,
                    continuing,
                    break_if,
                } => {
                    // What the loop stores is unknown from its first pass on.
                    self.forget_stores(&body, known);
                    self.forget_stores(&continuing, known);
                    let mut inside = known.clone();
                    Statement::Loop {
                        body: self.fold_block(body, &mut inside),
                        continuing: self.fold_block(continuing, &mut inside),
                        break_if,
                    }
                }
                Statement::Switch { selector, cases } if self.chosen_case(selector, &cases).is_some() => {
                    let k = self.chosen_case(selector, &cases).unwrap_or_default();
                    let body = cases.into_iter().nth(k).map(|c| c.body).unwrap_or_default();
                    Statement::Block(self.fold_block(body, known))
                }
                Statement::Switch { selector, cases } => {
                    let cases: Vec<_> = cases
                        .into_iter()
                        .map(|c| naga::SwitchCase {
                            body: self.fold_block(c.body, &mut known.clone()),
                            ..c
                        })
                        .collect();
                    cases.iter().for_each(|c| self.forget_stores(&c.body, known));
                    Statement::Switch { selector, cases }
                }
                Statement::Store { pointer, value } => {
                    if let Some(v) = self.temporary(pointer) {
                        match self.decided(value, known) {
                            Some(b) => known.insert(v, b),
                            None => known.remove(&v),
                        };
                    }
                    Statement::Store { pointer, value }
                }
                s => s,
            };
            let leaves = always_leaves(&statement);
            out.push(statement, span);
            if leaves {
                break;
            }
        }
        out
    }

    /// Remove from `known` every temporary that `block` stores to, anywhere in it.
    fn forget_stores(&self, block: &Block, known: &mut Known) {
        for statement in block.iter() {
            match statement {
                Statement::Store { pointer, .. } => {
                    if let Some(v) = self.temporary(*pointer) {
                        known.remove(&v);
                    }
                }
                Statement::Block(b) => self.forget_stores(b, known),
                Statement::If { accept, reject, .. } => {
                    self.forget_stores(accept, known);
                    self.forget_stores(reject, known);
                }
                Statement::Loop { body, continuing, .. } => {
                    self.forget_stores(body, known);
                    self.forget_stores(continuing, known);
                }
                Statement::Switch { cases, .. } => cases.iter().for_each(|c| self.forget_stores(&c.body, known)),
                _ => {}
            }
        }
    }
}

/// Add the expressions that `block` evaluates (its `Emit`s) and the results of the calls
/// it makes to `out`, recursively.
fn evaluated(block: &Block, out: &mut HashSet<Handle<Expression>>) {
    for statement in block.iter() {
        match statement {
            Statement::Emit(range) => out.extend(range.clone()),
            Statement::Call { result: Some(r), .. } => {
                out.insert(*r);
            }
            Statement::Block(b) => evaluated(b, out),
            Statement::If { accept, reject, .. } => {
                evaluated(accept, out);
                evaluated(reject, out);
            }
            Statement::Loop { body, continuing, .. } => {
                evaluated(body, out);
                evaluated(continuing, out);
            }
            Statement::Switch { cases, .. } => cases.iter().for_each(|c| evaluated(&c.body, out)),
            _ => {}
        }
    }
}

/// Whether `block` has a `break` that leaves the statement around it (not one of a loop
/// or switch inside it).
fn breaks(block: &Block) -> bool {
    block.iter().any(|s| match s {
        Statement::Break => true,
        Statement::Block(b) => breaks(b),
        Statement::If { accept, reject, .. } => breaks(accept) || breaks(reject),
        _ => false,
    })
}

/// Whether control never passes `s` to the statement after it.
fn always_leaves(s: &Statement) -> bool {
    match s {
        Statement::Return { .. } | Statement::Kill | Statement::Break | Statement::Continue => true,
        Statement::Block(b) => b.last().is_some_and(always_leaves),
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(src: &str) -> Module {
        naga::front::wgsl::parse_str(src).unwrap()
    }

    const SRC: &str = "
override FAST: bool = true;
override SLOW: bool = false;
@group(0) @binding(0) var<storage, read_write> out: array<u32>;
fn fast(x: u32) -> u32 { return x + 1u; }
fn slow(x: u32) -> u32 { var s = 0u; for (var i = 0u; i < x; i++) { s += i; } return s; }
fn pick(x: u32) -> u32 {
    if FAST && !SLOW {
        return fast(x);
    }
    return slow(x);
}
@compute @workgroup_size(1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    out[id.x] = pick(id.x);
}
@compute @workgroup_size(1)
fn other(@builtin(global_invocation_id) id: vec3<u32>) {
    out[id.x] = slow(id.x);
}
";

    fn function_names(m: &Module) -> Vec<String> {
        m.functions.iter().filter_map(|(_, f)| f.name.clone()).collect()
    }

    #[test]
    fn decided_branches_and_the_functions_only_they_call_go() {
        let m = specialise(&parse(SRC), "main", &[]).unwrap();
        assert_eq!(function_names(&m), ["fast", "pick"]);
        assert!(m.overrides.is_empty());
        assert_eq!(m.entry_points.len(), 1);
    }

    #[test]
    fn the_constants_given_decide_the_branch() {
        let m = specialise(&parse(SRC), "main", &[("SLOW", 1.0)]).unwrap();
        assert_eq!(function_names(&m), ["slow", "pick"]);
        let m = specialise(&parse(SRC), "other", &[("SLOW", 1.0)]).unwrap();
        assert_eq!(function_names(&m), ["slow"]);
    }

    #[test]
    fn undecided_branches_stay() {
        let src = SRC.replace("if FAST && !SLOW", "if FAST && x > 3u");
        let m = specialise(&parse(&src), "main", &[]).unwrap();
        assert_eq!(function_names(&m), ["fast", "slow", "pick"]);
        let m = specialise(&parse(&src), "main", &[("FAST", 0.0)]).unwrap();
        assert_eq!(function_names(&m), ["slow", "pick"]);
    }

    #[test]
    fn or_is_decided_too() {
        let src = SRC.replace("if FAST && !SLOW", "if !(SLOW || !FAST)");
        let m = specialise(&parse(&src), "main", &[]).unwrap();
        assert_eq!(function_names(&m), ["fast", "pick"]);
        let m = specialise(&parse(&src), "main", &[("SLOW", 1.0)]).unwrap();
        assert_eq!(function_names(&m), ["slow", "pick"]);
    }

    #[test]
    fn a_decided_switch_is_its_case() {
        let src = SRC
            .replace("override SLOW: bool = false;", "override KIND: u32 = 0u;")
            .replace(
                "if FAST && !SLOW {\n        return fast(x);\n    }\n    return slow(x);",
                "switch KIND { case 1u, 2u: { return fast(x); } case 3u: { return slow(x); } default: { return x; } }",
            )
            .replace("slow(id.x)", "x_of(id.x)")
            .replace("fn pick", "fn x_of(x: u32) -> u32 { return x; }\nfn pick");
        let m = specialise(&parse(&src), "main", &[]).unwrap();
        assert_eq!(function_names(&m), ["pick"]);
        let m = specialise(&parse(&src), "main", &[("KIND", 3.0)]).unwrap();
        assert_eq!(function_names(&m), ["slow", "pick"]);
        // Case 2 shares its body with case 1 (fall-through in naga): kept as a switch.
        let m = specialise(&parse(&src), "main", &[("KIND", 2.0)]).unwrap();
        assert_eq!(function_names(&m), ["fast", "slow", "pick"]);
    }

    #[test]
    fn unknown_constants_and_entry_points_are_errors() {
        assert!(specialise(&parse(SRC), "main", &[("NOPE", 1.0)]).is_err());
        assert!(specialise(&parse(SRC), "nope", &[]).is_err());
    }
}
