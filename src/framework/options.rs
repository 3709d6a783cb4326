//! A strategy's `perception` clause as perception's parameters. Every option is defined
//! once, in the builtin registry (name, type, default, the parameter it sets); the checker
//! fills in defaults and `--set` values from it, `pile builtins` lists it, and this applies it.

use crate::builtins;
use crate::eval::Interpreter;
use crate::perception::{EvaluateParams, Module};
use crate::vocab::PerceptionKind;

/// Perception's parameters for `interp`'s strategy: the module, every option of its
/// `perception` clause (with params resolved), and the episode's seed.
pub fn evaluate_params(interp: &Interpreter, seed: u64) -> EvaluateParams {
    let mut params = EvaluateParams::default();
    let kind = interp.strategy().perception.kind;
    params.module = match kind {
        PerceptionKind::Shape => Module::Shape,
        PerceptionKind::Sparse | PerceptionKind::None => Module::Sparse,
    };
    if let Some(spec) = builtins::PERCEPTION.iter().find(|p| p.kind == kind) {
        for option in spec.options {
            if let (Some(set), Some(value)) = (option.sets, interp.perception_option(option.name)) {
                (set.apply)(&mut params, value);
            }
        }
    }
    params.rigid.seed = seed;
    params.shape.seed = seed;
    // Only the best candidate's match is evidence: the others may stop early.
    params.stop_losers = true;
    params
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The registry's defaults are perception's: applying every default to the default
    /// parameters changes nothing, so `pile builtins`, the checker and perception agree.
    #[test]
    fn registry_defaults_are_perception_defaults() {
        for spec in builtins::PERCEPTION {
            for option in spec.options {
                let set = option
                    .sets
                    .unwrap_or_else(|| panic!("{}.{} sets nothing", spec.name, option.name));
                let value = crate::check::parse_default(option.default);
                let mut params = EvaluateParams::default();
                (set.apply)(&mut params, value);
                assert_eq!(
                    params,
                    EvaluateParams::default(),
                    "perception {} {{ {} = {} }} differs from {}",
                    spec.name,
                    option.name,
                    option.default,
                    set.param
                );
            }
        }
    }
}
