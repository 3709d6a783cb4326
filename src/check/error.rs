//! Check errors: every mistake the checker finds, each with a code, a labelled span and help.

use miette::{Diagnostic, SourceSpan};
use thiserror::Error;

/// One problem found by the checker.
#[derive(Debug, Clone, PartialEq, Error, Diagnostic)]
#[allow(missing_docs)] // the fields are the message's parts; each variant's message says it
pub enum CheckError {
    #[error("unknown name `{name}`")]
    #[diagnostic(code(pile::check::unknown_name))]
    UnknownName {
        name: String,
        #[label("not defined here")]
        span: SourceSpan,
        #[help]
        help: Option<String>,
    },

    #[error("unknown function `{name}`")]
    #[diagnostic(code(pile::check::unknown_function))]
    UnknownFunction {
        name: String,
        #[label("no such function or action")]
        span: SourceSpan,
        #[help]
        help: Option<String>,
    },

    #[error("{ty} has no field `{field}`")]
    #[diagnostic(code(pile::check::unknown_field))]
    UnknownField {
        field: String,
        ty: String,
        #[label("unknown field")]
        span: SourceSpan,
        #[help]
        help: Option<String>,
    },

    #[error("unknown module `{module}`")]
    #[diagnostic(code(pile::check::unknown_module))]
    UnknownModule {
        module: String,
        #[label("no such module")]
        span: SourceSpan,
        #[help]
        help: Option<String>,
    },

    #[error("cannot read module `{module}` ({file}): {message}")]
    #[diagnostic(code(pile::check::unreadable_module))]
    UnreadableModule {
        module: String,
        file: String,
        message: String,
        #[label("imported here")]
        span: SourceSpan,
    },

    #[error("modules use each other in a cycle: {chain}")]
    #[diagnostic(
        code(pile::check::module_cycle),
        help("move the definitions both need into a module that uses neither")
    )]
    ModuleCycle {
        module: String,
        chain: String,
        #[label("this `use` closes the cycle back to {module}")]
        span: SourceSpan,
    },

    #[error("module `{module}` has no definition `{name}`")]
    #[diagnostic(code(pile::check::unknown_import))]
    UnknownImport {
        module: String,
        name: String,
        #[label("not in `{module}`")]
        span: SourceSpan,
        #[help]
        help: Option<String>,
    },

    #[error("unknown type `{name}`")]
    #[diagnostic(code(pile::check::unknown_type))]
    UnknownType {
        name: String,
        #[label("not a type")]
        span: SourceSpan,
        #[help]
        help: Option<String>,
    },

    #[error("expected {expected}, found {found}")]
    #[diagnostic(code(pile::check::type_mismatch))]
    TypeMismatch {
        expected: String,
        found: String,
        #[label("this is {found}")]
        span: SourceSpan,
        #[help]
        help: Option<String>,
    },

    #[error("`{op}` cannot combine {left} and {right}")]
    #[diagnostic(code(pile::check::operands))]
    BadOperands {
        op: String,
        left: String,
        right: String,
        #[label("{left} {op} {right}")]
        span: SourceSpan,
        #[help]
        help: Option<String>,
    },

    #[error("`{func}` takes {expected} argument{plural}, found {found}", plural = if *expected == 1 { "" } else { "s" })]
    #[diagnostic(code(pile::check::arity))]
    Arity {
        func: String,
        expected: usize,
        found: usize,
        #[label("in this call")]
        span: SourceSpan,
        #[help]
        help: Option<String>,
    },

    #[error("`{func}` has no argument `{name}`")]
    #[diagnostic(code(pile::check::unknown_argument))]
    UnknownArgument {
        func: String,
        name: String,
        #[label("unknown argument")]
        span: SourceSpan,
        #[help]
        help: Option<String>,
    },

    #[error("argument `{name}` given twice")]
    #[diagnostic(code(pile::check::duplicate_argument))]
    DuplicateArgument {
        name: String,
        #[label("again here")]
        span: SourceSpan,
        #[label("first here")]
        first: SourceSpan,
    },

    #[error("`{func}` needs its `{name}` argument")]
    #[diagnostic(code(pile::check::missing_argument))]
    MissingArgument {
        func: String,
        name: String,
        #[label("`{name}` missing")]
        span: SourceSpan,
    },

    #[error("option `{name}` of `{func}` must be named")]
    #[diagnostic(code(pile::check::positional_option))]
    PositionalOption {
        func: String,
        name: String,
        #[label("positional")]
        span: SourceSpan,
        #[help]
        help: Option<String>,
    },

    #[error("a lambda can only be the last argument of min_by, max_by, filter, any or all")]
    #[diagnostic(code(pile::check::lambda))]
    MisplacedLambda {
        #[label("not allowed here")]
        span: SourceSpan,
        #[help]
        help: Option<String>,
    },

    #[error("`{root}` is not a value on its own")]
    #[diagnostic(code(pile::check::root_value))]
    RootValue {
        root: String,
        #[label("needs a field")]
        span: SourceSpan,
        #[help]
        help: Option<String>,
    },

    #[error("`target` is not available in `{clause}`")]
    #[diagnostic(code(pile::check::no_target))]
    TargetUnavailable {
        clause: String,
        #[label("used here")]
        span: SourceSpan,
        #[help]
        help: Option<String>,
    },

    #[error("strategy `{strategy}` has no `{clause}` clause")]
    #[diagnostic(code(pile::check::missing_clause))]
    MissingClause {
        strategy: String,
        clause: String,
        #[label("in this strategy")]
        span: SourceSpan,
        #[help]
        help: Option<String>,
    },

    #[error("`{clause}` given twice")]
    #[diagnostic(code(pile::check::duplicate_clause))]
    DuplicateClause {
        clause: String,
        #[label("again here")]
        span: SourceSpan,
        #[label("first here")]
        first: SourceSpan,
    },

    #[error("`{first_clause}` and `{second_clause}` cannot both be given")]
    #[diagnostic(code(pile::check::conflicting_clauses))]
    ConflictingClauses {
        first_clause: String,
        second_clause: String,
        #[label("{second_clause}")]
        span: SourceSpan,
        #[label("{first_clause}")]
        first: SourceSpan,
        #[help]
        help: Option<String>,
    },

    #[error("`{name}` is defined twice")]
    #[diagnostic(code(pile::check::duplicate_definition))]
    DuplicateDefinition {
        name: String,
        #[label("defined again here")]
        span: SourceSpan,
        #[label("first defined here")]
        first: SourceSpan,
    },

    #[error("`{name}` is a builtin name and cannot be redefined")]
    #[diagnostic(code(pile::check::reserved_name))]
    ReservedName {
        name: String,
        #[label("already means {meaning}")]
        span: SourceSpan,
        meaning: String,
        #[help]
        help: Option<String>,
    },

    #[error("`{name}` calls itself: {chain}")]
    #[diagnostic(
        code(pile::check::recursion),
        help("pile functions cannot recurse, so that every decision terminates")
    )]
    Recursion {
        name: String,
        chain: String,
        #[label("recursive call")]
        span: SourceSpan,
    },

    #[error("{what} nests {depth} levels deep when evaluated, over the limit of {limit}")]
    #[diagnostic(
        code(pile::check::too_deep),
        help(
            "calls of defs, uses of lets, `let`s in blocks and operators all nest; pile evaluates at most {limit} levels so that no decision can overflow its stack: flatten the chain"
        )
    )]
    TooDeep {
        what: String,
        depth: usize,
        limit: usize,
        #[label("too deep")]
        span: SourceSpan,
    },

    #[error("{what} must be a literal")]
    #[diagnostic(code(pile::check::not_literal))]
    NotLiteral {
        what: String,
        #[label("not a literal")]
        span: SourceSpan,
        #[help]
        help: Option<String>,
    },

    #[error("unknown perception module `{name}`")]
    #[diagnostic(code(pile::check::unknown_perception))]
    UnknownPerception {
        name: String,
        #[label("no such module")]
        span: SourceSpan,
        #[help]
        help: Option<String>,
    },

    #[error("perception `{module}` has no option `{name}`")]
    #[diagnostic(code(pile::check::unknown_option))]
    UnknownOption {
        module: String,
        name: String,
        #[label("unknown option")]
        span: SourceSpan,
        #[help]
        help: Option<String>,
    },

    #[error("{what} is {value}, out of range")]
    #[diagnostic(code(pile::check::option_range))]
    OptionRange {
        what: String,
        value: String,
        #[label("must be {expected}")]
        span: SourceSpan,
        expected: String,
        #[help]
        help: Option<String>,
    },

    #[error("{what} must be a whole number of at least 1")]
    #[diagnostic(code(pile::check::bad_count))]
    BadCount {
        what: String,
        #[label("not a positive whole number")]
        span: SourceSpan,
    },

    #[error("`{query}` needs motion evidence, but the strategy has `perception none`")]
    #[diagnostic(
        code(pile::check::needs_perception),
        help("choose `perception sparse` or `perception shape`, or drop the query")
    )]
    NeedsPerception {
        query: String,
        #[label("evidence query")]
        span: SourceSpan,
        #[label("no perception")]
        perception: SourceSpan,
    },

    #[error("strategy `{strategy}` has no param `{name}`")]
    #[diagnostic(code(pile::set::unknown_param))]
    UnknownParam {
        name: String,
        strategy: String,
        #[label("unknown param")]
        span: SourceSpan,
        #[help]
        help: Option<String>,
    },

    #[error("`--set` takes `name=value`")]
    #[diagnostic(
        code(pile::set::syntax),
        help("for example `--set ratio=4.0` or `--set max=3cm`")
    )]
    SetSyntax {
        #[label("no `=` here")]
        span: SourceSpan,
    },
}
