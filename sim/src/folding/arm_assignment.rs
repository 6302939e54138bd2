//! Which grasp options the arms can carry out: for every pass of every fold, each grasp option of
//! the plan (in its order of preference) with an arm for each grasp point such that every gripper
//! point of the pass's g-fold trajectory is within reach and the arms never cross. A plan with a
//! pass that has no such option is rejected before any step.
//!
//! Cost: O(options · assignments · samples) poses and crossing tests per pass (48 samples of the
//! trajectory, two assignments of arms to grippers).

use garment::Category;

use crate::arm::{ARM_NAMES, arms_cross};
use crate::fold_plan::{Fold, FoldLine, FoldPlan, Pass};

use super::failure::FoldFailure;
use super::params::FoldingParams;

/// How one pass is carried out: the grasp points of one of the pass's options and the arm
/// driving each.
#[derive(Debug, Clone, PartialEq)]
pub struct Grasping {
    pub grasps_cm: Vec<[f64; 2]>,
    pub arms: Vec<usize>,
}

/// The options of one pass that the arms can carry out, in the plan's order of preference; at
/// least one.
#[derive(Debug, Clone, PartialEq)]
pub struct PassOptions {
    pub options: Vec<Grasping>,
}

/// The feasible options of each pass of one fold, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct FeasiblePasses {
    pub passes: Vec<PassOptions>,
}

/// For each fold of `plan` (in order), the feasible options of each of its passes; or why a
/// pass has none (its first option's failure). With two grasps both assignments of
/// the arms are tried, with one both arms (the idle one parked).
pub fn assign_arms(
    plan: &FoldPlan,
    params: &FoldingParams,
) -> Result<Vec<FeasiblePasses>, FoldFailure> {
    plan.folds
        .iter()
        .enumerate()
        .map(|(k, fold)| assign_fold(plan.category, k, fold, params))
        .collect()
}

/// The feasible options of each pass of `fold`, fold `k` of a `category` garment's plan; or why
/// a pass has none.
pub fn assign_fold(
    category: Category,
    k: usize,
    fold: &Fold,
    params: &FoldingParams,
) -> Result<FeasiblePasses, FoldFailure> {
    let passes = fold
        .passes
        .iter()
        .map(|pass| assign_pass(category, k, fold.line, pass, params))
        .collect::<Result<_, _>>()?;
    Ok(FeasiblePasses { passes })
}

fn assign_pass(
    category: Category,
    k: usize,
    line: FoldLine,
    pass: &Pass,
    params: &FoldingParams,
) -> Result<PassOptions, FoldFailure> {
    let mut first_failure = None;
    let mut options = Vec::new();
    for grasps in &pass.grasp_options_cm {
        match assign_option(category, k, line, grasps, params) {
            Ok(arms) => options.push(Grasping {
                grasps_cm: grasps.clone(),
                arms,
            }),
            Err(e) => {
                first_failure.get_or_insert(e);
            }
        }
    }
    if options.is_empty() {
        return Err(first_failure.unwrap_or(FoldFailure::Unreachable {
            fold: k,
            reason: "the fold has no grasp points".to_string(),
        }));
    }
    Ok(PassOptions { options })
}

/// The arms for one set of grasp points of fold `k` of a `category` garment.
fn assign_option(
    category: Category,
    k: usize,
    line: FoldLine,
    grasps_cm: &[[f64; 2]],
    params: &FoldingParams,
) -> Result<Vec<usize>, FoldFailure> {
    const SAMPLES: usize = 48;
    let arms = params.arms();
    let starts: Vec<[f64; 3]> = grasps_cm.iter().map(|g| [g[0], 0.0, g[1]]).collect();
    let motion = params.g_fold(category, k, line, starts);
    let candidates: Vec<Vec<usize>> = match grasps_cm.len() {
        1 => vec![vec![0], vec![1]],
        2 => vec![vec![0, 1], vec![1, 0]],
        n => {
            return Err(FoldFailure::Unreachable {
                fold: k,
                reason: format!("{n} grasp points for two arms"),
            });
        }
    };
    let check = |assignment: &[usize]| -> Result<(), FoldFailure> {
        for i in 0..=SAMPLES {
            let t = motion.duration_secs * i as f64 / SAMPLES as f64;
            let mut targets = [params.parked_cm(0), params.parked_cm(1)];
            for (g, &arm) in assignment.iter().enumerate() {
                targets[arm] = motion.position_cm(g, t);
            }
            let pose = |arm: usize| {
                arms[arm]
                    .pose(targets[arm])
                    .map_err(|e| FoldFailure::Unreachable {
                        fold: k,
                        reason: format!("{} arm: {e}", ARM_NAMES[arm]),
                    })
            };
            let (left, right) = (pose(0)?, pose(1)?);
            if arms_cross(&left, &right, params.arm_clearance_cm) {
                return Err(FoldFailure::ArmsCross {
                    fold: k,
                    clearance_cm: params.arm_clearance_cm,
                });
            }
        }
        Ok(())
    };
    let mut first_failure = None;
    for candidate in candidates {
        match check(&candidate) {
            Ok(()) => return Ok(candidate),
            Err(e) => {
                first_failure.get_or_insert(e);
            }
        }
    }
    Err(first_failure.expect("at least one candidate"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cloth_world::Table;
    use crate::fabric::FabricPreset;
    use crate::fold_plan::plan_folds;
    use crate::folding::fixtures::flat_towel;
    use crate::folding::{NoObserver, OpenLoop, execute};
    use garment::Category;

    #[test]
    fn a_grasp_beyond_the_arms_reach_fails_the_plan_as_unreachable() {
        let (mesh, start, landmarks) = flat_towel(30.0, 45.0, 1.25);
        let params = FoldingParams {
            arm_bases_cm: [[-20.0, 120.0], [20.0, 120.0]],
            reach_cm: 100.0,
            ..FoldingParams::default()
        };
        let plan = plan_folds(Category::Towel, &landmarks, params.grasp_inset_cm).unwrap();
        let run = execute(
            &mesh,
            &FabricPreset::Terry.physics(),
            Table::default(),
            &start,
            &plan,
            &params,
            0,
            &mut NoObserver,
            &mut OpenLoop,
        );
        assert!(
            matches!(run.failure, Some(FoldFailure::Unreachable { fold: 0, .. })),
            "{:?}",
            run.failure
        );
        assert!(run.folds.is_empty() && run.steps == 0);
        // Within reach, the same plan is accepted.
        let accepted = assign_arms(&plan, &FoldingParams::default());
        assert!(accepted.is_ok(), "{accepted:?}");
    }
}
