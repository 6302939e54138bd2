//! Fold plans from landmarks: for each category the sequence of folds the paper's robot performs
//! (Stria et al. 2014, Sec. 1, 4), derived from the garment's landmarks on the table plane
//! (recognised, or the ground truth for reference runs). This is the one description of the
//! plan; the code below follows it.
//!
//! A fold is a fold line on the table with the side that moves ([`FoldLine`]) and one or more
//! passes. A pass is one motion of the arms: they grasp, carry the grasped cloth over the line,
//! release, and the cloth settles. A pass lists grasp options in order of preference, each one or
//! two points; the robot takes the first its arms can carry out (`crate::folding` checks reach
//! and crossing) and whose grippers all close on cloth. A flap held at two points `a` and `b` has
//! the *pair options*: `a` and `b`; the inner half of the segment between them (its quarter and
//! three-quarter points: closer together, less reach, fewer crossings); one gripper at its
//! middle.
//!
//! Grasp points lie `inset_cm` inside the garment from the landmark or crease corner they name,
//! towards the garment's centre (the body's for shirts), where a gripper finds cloth even when
//! the landmark is a little off. Later folds are planned on the ideal result of the earlier
//! ones: a landmark on the moving side of a fold line lands at its mirror image.
//!
//! **Towel** (two folds, one pass each):
//! 1. *In half across the long side*: the line joins the midpoints of the two long sides; the
//!    half with the first corner of the first long side (in landmark order) moves, held by the
//!    pair options of its two corners.
//! 2. *In half again*: the folded rectangle likewise, across its own long side, held by the pair
//!    options of the two corners of its moving half.
//!
//! **Pants** (two folds, one pass each):
//! 1. *Left leg onto the right*: the line through the waist's midpoint and the crotch. Options: a
//!    third of the way down the leg's outer side from the waist corner with the outer hem corner,
//!    then the pair options of the waist corner and the outer hem corner. Held at the waist
//!    corner, the long span between the grippers sags, touches down early and leaves the leg
//!    curved; a third of the way down the span is shorter and the leg lies straight.
//! 2. *Hems to the waist*: the folded leg carries both hems; the line crosses the leg halfway
//!    between the folded waist's middle and the hem's middle, perpendicular to the leg's axis.
//!    Options: the pair options of the right hem's corners, inset towards the folded leg's centre.
//!
//! **Shirts** (short- and long-sleeved alike; three folds):
//! 1. *Left side onto the back*: the line runs from the shoulder line to the bottom edge a
//!    quarter of the body width in from the left side; nearer the side, down to an eighth, when a
//!    sleeve reaches out so far that, folded over, its cuff would pass the other side's line and
//!    be lifted from under by the other side's fold. When the folded sleeve's cuff stays off the
//!    bottom's flap (no farther onto it than the inset), one pass, options: the outer cuff corner
//!    with the bottom corner; the outer cuff corner with the shoulder; the pair options of the
//!    shoulder and the bottom corner. A longer sleeve hangs beside the body with its cuff near the
//!    bottom corner, too close for two grippers, and the side folds in two passes: first the
//!    sleeve with its root (options: the cuff's middle with the middle of shoulder and armpit;
//!    the cuff's middle with the middle of the sleeve's top edge, shoulder to outer cuff corner,
//!    an edge where a two-finger gripper can pinch when the root is flat cloth; the cuff's
//!    middle with the point halfway from the root to the cuff; the cuff's middle alone),
//!    then the rest of the side (options: halfway down the side from the armpit with the bottom
//!    corner; the middle of shoulder and armpit with the bottom corner; the shoulder line's point
//!    halfway between the shoulder and the fold line with the bottom corner; the pair options of
//!    the shoulder and the bottom corner; the bottom corner alone).
//! 2. *Right side onto the back*: the same, mirrored.
//! 3. *Bottom up to the shoulders*: the line joins the middles of the two side lines (halfway
//!    between the bottom and the shoulders), and the bottom moves. The folded bottom corners are
//!    where the side lines meet the bottom edge. The options are the pair options of the folded
//!    bottom corners, in one pass, unless both sleeves' *tails* (the points the inset back from
//!    their folded cuffs' middles along their folded axes) lie on the flap, farther onto it than
//!    the inset. Then the bottom folds in two passes: the flap by the pair options of its
//!    corners, then the tails (options: both; the first alone; the second alone). Lifted by its
//!    corners, the flap takes along a cuff that lies near a corner, in the grip; a cuff farther
//!    in lies on flat cloth, where a two-finger gripper finds no edge, and stays on the table as
//!    the flap slides out from under it, alone, its edges free for the second pass (a later pass
//!    whose every option closes on no cloth is left out, `crate::folding`). When both tails lie
//!    beyond the bottom edge by more than the inset, the tails go first (held where they cross
//!    the edge, they would double back under the flap), then the flap by its corners.
//!
//! Cost: O(landmarks) per plan.

use garment::Category;
use serde::{Deserialize, Serialize};

pub use crate::geometry::FoldLine;
use crate::geometry::{dist, lerp, mid};

/// One motion of a fold: the arms grasp, carry the grasped cloth over the line, release, and
/// the cloth settles. The cloth points they may grasp, (X, Z) cm: options in order of
/// preference, each one or two points (the robot takes the first its arms can carry out and
/// whose grippers all close on cloth).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Pass {
    pub grasp_options_cm: Vec<Vec<[f64; 2]>>,
}

/// One fold: its line and its passes, in order (one, or more when two grippers cannot hold
/// everything that moves at once).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fold {
    pub name: String,
    pub line: FoldLine,
    pub passes: Vec<Pass>,
}

impl Fold {
    /// A fold whose passes have these grasp options, in order.
    fn new(name: &str, line: FoldLine, passes: Vec<Vec<Vec<[f64; 2]>>>) -> Self {
        Self {
            name: name.to_string(),
            line,
            passes: passes
                .into_iter()
                .map(|grasp_options_cm| Pass { grasp_options_cm })
                .collect(),
        }
    }

    /// A fold in one pass.
    fn single(name: &str, line: FoldLine, grasp_options_cm: Vec<Vec<[f64; 2]>>) -> Self {
        Self::new(name, line, vec![grasp_options_cm])
    }
}

/// The grasp options of a flap held at `a` and `b`: both, then the inner half of the segment
/// between them (closer together: less reach, fewer crossings), then one gripper in the middle.
fn pair_options(a: [f64; 2], b: [f64; 2]) -> Vec<Vec<[f64; 2]>> {
    vec![
        vec![a, b],
        vec![lerp(a, b, 0.25), lerp(a, b, 0.75)],
        vec![mid(a, b)],
    ]
}

/// The folds of one garment, in order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FoldPlan {
    pub category: Category,
    pub folds: Vec<Fold>,
}

/// Why landmarks give no plan.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error("{category} needs {expected} landmarks, got {got}")]
    LandmarkCount {
        category: Category,
        expected: usize,
        got: usize,
    },
    #[error("the landmarks are degenerate: {0}")]
    Degenerate(&'static str),
}

/// `p` moved `inset_cm` towards `centre`.
fn inset(p: [f64; 2], centre: [f64; 2], inset_cm: f64) -> [f64; 2] {
    let d = dist(p, centre);
    if d <= inset_cm {
        return centre;
    }
    lerp(p, centre, inset_cm / d)
}

fn line(
    a: [f64; 2],
    b: [f64; 2],
    moving: [f64; 2],
    what: &'static str,
) -> Result<FoldLine, PlanError> {
    FoldLine::through(a, b, moving).ok_or(PlanError::Degenerate(what))
}

/// Plans the folds of a `category` garment from its landmarks on the table, (X, Z) cm, in the
/// order of [`Category::landmark_names`].
pub fn plan_folds(
    category: Category,
    landmarks_cm: &[[f64; 2]],
    inset_cm: f64,
) -> Result<FoldPlan, PlanError> {
    let expected = category.landmark_names().len();
    if landmarks_cm.len() != expected {
        return Err(PlanError::LandmarkCount {
            category,
            expected,
            got: landmarks_cm.len(),
        });
    }
    if landmarks_cm
        .iter()
        .any(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        return Err(PlanError::Degenerate("a landmark is not finite"));
    }
    let folds = match category {
        Category::Towel => towel_folds(landmarks_cm, inset_cm)?,
        Category::Pants => pants_folds(landmarks_cm, inset_cm)?,
        Category::ShortSleeved | Category::LongSleeved => shirt_folds(landmarks_cm, inset_cm)?,
    };
    Ok(FoldPlan { category, folds })
}

/// The rectangle `c` (four corners in order) folded in half across its long side, the half of
/// `c[0]` moving: the fold and the folded rectangle's corners in order.
fn half_fold(
    c: [[f64; 2]; 4],
    inset_cm: f64,
    name: &str,
) -> Result<(Fold, [[f64; 2]; 4]), PlanError> {
    // Long sides first: c0c1 and c2c3 when they are the longer pair.
    let long01 = dist(c[0], c[1]) + dist(c[2], c[3]) >= dist(c[1], c[2]) + dist(c[3], c[0]);
    let c = if long01 { c } else { [c[1], c[2], c[3], c[0]] };
    let (m01, m23) = (mid(c[0], c[1]), mid(c[2], c[3]));
    let centre = mid(m01, m23);
    // The line joins the long sides' midpoints; c0 and c3 move onto c1 and c2.
    let fold_line = line(m01, m23, c[0], "a towel side has no length")?;
    let fold = Fold::single(
        name,
        fold_line,
        pair_options(inset(c[0], centre, inset_cm), inset(c[3], centre, inset_cm)),
    );
    Ok((fold, [m01, c[1], c[2], m23]))
}

fn towel_folds(l: &[[f64; 2]], inset_cm: f64) -> Result<Vec<Fold>, PlanError> {
    let corners = [l[0], l[1], l[2], l[3]];
    let (first, folded) = half_fold(corners, inset_cm, "in half across the long side")?;
    let (second, _) = half_fold(folded, inset_cm, "in half again")?;
    Ok(vec![first, second])
}

fn pants_folds(l: &[[f64; 2]], inset_cm: f64) -> Result<Vec<Fold>, PlanError> {
    let [lw, rw, rho, rhi, crotch, lhi, lho] = [l[0], l[1], l[2], l[3], l[4], l[5], l[6]];
    let waist_mid = mid(lw, rw);
    let centre = mid(waist_mid, mid(mid(rho, rhi), mid(lho, lhi)));
    let first_line = line(waist_mid, crotch, lw, "the crotch lies on the waist")?;
    // The leg is held at its outer hem corner and a third of the way down its outer side from
    // the waist corner: held at the waist corner, the long span between the grippers sags,
    // touches down early and leaves the leg curved.
    let (waist_corner, hem_corner) = (inset(lw, centre, inset_cm), inset(lho, centre, inset_cm));
    let mut leg_options = vec![vec![lerp(waist_corner, hem_corner, 1.0 / 3.0), hem_corner]];
    leg_options.extend(pair_options(waist_corner, hem_corner));
    let first = Fold::single("left leg onto the right", first_line, leg_options);
    // After the first fold the right leg carries both hems; fold them up to the folded waist.
    let waist = mid(waist_mid, rw);
    let hem = mid(rho, rhi);
    let half = mid(waist, hem);
    let axis = [hem[0] - waist[0], hem[1] - waist[1]];
    let across = [half[0] - axis[1], half[1] + axis[0]];
    let second_line = line(half, across, hem, "the hem lies on the waist")?;
    let leg_centre = mid(mid(waist, hem), crotch);
    let second = Fold::single(
        "hems to the waist",
        second_line,
        pair_options(
            inset(rho, leg_centre, inset_cm),
            inset(rhi, leg_centre, inset_cm),
        ),
    );
    Ok(vec![first, second])
}

fn shirt_folds(l: &[[f64; 2]], inset_cm: f64) -> Result<Vec<Fold>, PlanError> {
    let [ls, rs, rso, rsi, ra, rb, lb, la, lsi, lso] =
        [l[0], l[1], l[2], l[3], l[4], l[5], l[6], l[7], l[8], l[9]];
    let centre = mid(mid(ls, rs), mid(lb, rb));
    let width = dist(ls, rs);
    if width <= 1e-6 {
        return Err(PlanError::Degenerate("the shirt has no width"));
    }
    // How far a sleeve's cuff reaches out beyond its side of the body.
    let beyond = |top: [f64; 2], bottom: [f64; 2], other: [f64; 2], cuff: [[f64; 2]; 2]| {
        line(top, bottom, other, "a shirt side has no length").map(|side| {
            cuff.map(|c| -side.signed_distance_cm(c))
                .into_iter()
                .fold(0.0, f64::max)
        })
    };
    let reach_cm = beyond(ls, lb, rs, [lso, lsi])?.max(beyond(rs, rb, ls, [rso, rsi])?);
    // The side lines lie a quarter of the body width in from each side; closer to the sides
    // (down to an eighth) when a sleeve reaches out so far that, folded over, its cuff would pass
    // the other side's line and be lifted from under by the other fold: with the lines d in, a
    // cuff e out lands 2d + e from its side, inside the other line while d ≤ (width − e) / 3.
    let side_fraction = ((1.0 - reach_cm / width) / 3.0).clamp(0.125, 0.25);
    let (left_top, left_bottom) = (lerp(ls, rs, side_fraction), lerp(lb, rb, side_fraction));
    let (right_top, right_bottom) = (
        lerp(ls, rs, 1.0 - side_fraction),
        lerp(lb, rb, 1.0 - side_fraction),
    );
    let left_line = line(left_top, left_bottom, ls, "the shirt has no width")?;
    let right_line = line(right_top, right_bottom, rs, "the shirt has no width")?;
    // The folded body spans the side lines; its bottom corners are where they meet the bottom
    // edge.
    let bottom_line = line(
        mid(left_top, left_bottom),
        mid(right_top, right_bottom),
        mid(lb, rb),
        "the shirt has no length",
    )?;
    // A side is held by its sleeve's cuff and the bottom corner, or else by the cuff and the
    // shoulder, or by the shoulder and the bottom. A sleeve long enough to reach, folded over,
    // onto the bottom's flap hangs down beside the body with its cuff near the bottom corner,
    // too close for two grippers, and held at the shoulder instead the side's lower part stays
    // behind. Such a side folds in two passes. First the sleeve with its root, held at its cuff
    // and at the middle of shoulder and armpit: both land where the ideal fold puts them, so
    // the sleeve between lies straight on the back (held at the cuff and halfway along it, its
    // root stays out on the side, and the next pass, lifting the side from under it, drags it
    // back). A two-finger gripper finds no edge at the root, where the sleeve joins the body;
    // the middle of the sleeve's top edge is the next best second point. Then the rest of the side, held at its bottom corner and halfway up its edge, or
    // higher up; the first pass pulls some of the side along, so the options end with the
    // bottom corner alone.
    let side_fold = |name: &str,
                     side: FoldLine,
                     [shoulder, armpit, outer, inner, bottom]: [[f64; 2]; 5],
                     other_shoulder: [f64; 2]| {
        let at = |p: [f64; 2]| inset(p, centre, inset_cm);
        let cuff = mid(outer, inner);
        let side_options = pair_options(at(shoulder), at(bottom));
        if bottom_line.signed_distance_cm(side.mirror(cuff)) <= inset_cm {
            let mut options = vec![vec![at(outer), at(bottom)], vec![at(outer), at(shoulder)]];
            options.extend(side_options);
            return Fold::single(name, side, options);
        }
        let root = at(mid(shoulder, armpit));
        let sleeve = vec![
            vec![at(cuff), root],
            vec![at(cuff), at(mid(shoulder, outer))],
            vec![at(cuff), lerp(root, at(cuff), 0.5)],
            vec![at(cuff)],
        ];
        let top_middle = at(lerp(shoulder, other_shoulder, side_fraction / 2.0));
        let mut rest = vec![
            vec![at(lerp(armpit, bottom, 0.5)), at(bottom)],
            vec![root, at(bottom)],
            vec![top_middle, at(bottom)],
        ];
        rest.extend(side_options);
        rest.push(vec![at(bottom)]);
        Fold::new(name, side, vec![sleeve, rest])
    };
    let left = side_fold(
        "left side onto the back",
        left_line,
        [ls, la, lso, lsi, lb],
        rs,
    );
    let right = side_fold(
        "right side onto the back",
        right_line,
        [rs, ra, rso, rsi, rb],
        ls,
    );
    // The bottom's passes by where the sleeves' tails lie (module doc, fold 3): beyond the
    // bottom edge, tails first; on the flap, the flap by its corners first, then the tails left
    // behind; else the corners alone.
    let folded = |p: [f64; 2]| right_line.fold(left_line.fold(p));
    let tails = [(mid(ls, la), mid(lso, lsi)), (mid(rs, ra), mid(rso, rsi))]
        .map(|(root, cuff)| inset(folded(cuff), folded(root), inset_cm));
    let corner_options = pair_options(
        inset(left_bottom, centre, inset_cm),
        inset(right_bottom, centre, inset_cm),
    );
    let name = "bottom up to the shoulders";
    let edge_cm = bottom_line.signed_distance_cm(mid(lb, rb));
    let tails_beyond = |depth_cm: f64| {
        tails
            .iter()
            .all(|&g| bottom_line.signed_distance_cm(g) > depth_cm)
    };
    let bottom = if tails_beyond(edge_cm + inset_cm) {
        Fold::new(
            name,
            bottom_line,
            vec![vec![tails.to_vec()], corner_options],
        )
    } else if tails_beyond(inset_cm) {
        let tail_options = vec![tails.to_vec(), vec![tails[0]], vec![tails[1]]];
        Fold::new(name, bottom_line, vec![corner_options, tail_options])
    } else {
        Fold::single(name, bottom_line, corner_options)
    };
    Ok(vec![left, right, bottom])
}

impl FoldPlan {
    /// `landmarks_cm` after every fold of the plan, ideally: the points after fold `k` are
    /// element `k`.
    pub fn ideal_landmarks_cm(&self, landmarks_cm: &[[f64; 2]]) -> Vec<Vec<[f64; 2]>> {
        let mut current = landmarks_cm.to_vec();
        self.folds
            .iter()
            .map(|fold| {
                current = current.iter().map(|&p| fold.line.fold(p)).collect();
                current.clone()
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::template::{NeckCut, Placement, Sleeve, pants, shirt, towel};

    fn placed(landmarks: Vec<[f64; 2]>, placement: Placement) -> Vec<[f64; 2]> {
        landmarks.into_iter().map(|p| placement.apply(p)).collect()
    }

    const PLACEMENTS: [Placement; 3] = [
        Placement {
            rotation_rad: 0.0,
            offset_cm: [0.0, 0.0],
        },
        Placement {
            rotation_rad: 0.7,
            offset_cm: [5.0, -3.0],
        },
        Placement {
            rotation_rad: -2.4,
            offset_cm: [-8.0, 4.0],
        },
    ];

    fn close(a: [f64; 2], b: [f64; 2]) -> bool {
        dist(a, b) < 1e-9
    }

    #[test]
    fn a_towel_is_folded_across_its_long_side_then_in_half_again() {
        // 40 wide, 60 high: the long sides are left and right; the first line is horizontal
        // through the middle, the second vertical through the folded rectangle's middle.
        for placement in PLACEMENTS {
            let l = placed(towel(40.0, 60.0).landmarks_cm(), placement);
            let plan = plan_folds(Category::Towel, &l, 0.0).unwrap();
            assert_eq!(plan.folds.len(), 2);
            let first = &plan.folds[0].line;
            // The line passes through the centre and the long sides' midpoints, parallel to the
            // short sides.
            let centre = placement.apply([0.0, 0.0]);
            assert!(first.signed_distance_cm(centre).abs() < 1e-9);
            assert!(first.signed_distance_cm(placement.apply([20.0, 0.0])).abs() < 1e-9);
            // The grasped corners are 30 cm away and land on the other two.
            for g in &plan.folds[0].passes[0].grasp_options_cm[0] {
                assert!((first.signed_distance_cm(*g) - 30.0).abs() < 1e-9);
                let m = first.mirror(*g);
                assert!(l.iter().any(|c| close(*c, m)), "{m:?}");
            }
            // After the first fold the towel is 40 × 30; the second line halves the 40 side.
            let second = &plan.folds[1].line;
            for g in &plan.folds[1].passes[0].grasp_options_cm[0] {
                assert!((second.signed_distance_cm(*g) - 20.0).abs() < 1e-9);
            }
            let ideal = plan.ideal_landmarks_cm(&l);
            // The end: all four corners stacked within a 20 × 30 quarter, each on a corner of it.
            let last = &ideal[1];
            let spread = last
                .iter()
                .flat_map(|a| last.iter().map(move |b| dist(*a, *b)))
                .fold(0.0, f64::max);
            assert!(spread < 1e-9, "{spread}");
            // The second line passes through the centre too.
            assert!(second.signed_distance_cm(centre).abs() < 1e-9);
        }
    }

    #[test]
    fn a_pants_leg_folds_onto_the_other_and_the_hems_reach_the_waist() {
        let t = pants(36.0, 70.0, 22.0, 16.0, 0.0);
        for placement in PLACEMENTS {
            let l = placed(t.landmarks_cm(), placement);
            let plan = plan_folds(Category::Pants, &l, 0.0).unwrap();
            let first = &plan.folds[0].line;
            // The leg is held a third of the way down its outer side and at its outer hem
            // corner, then at the waist corner and the hem corner.
            let options = &plan.folds[0].passes[0].grasp_options_cm;
            assert!(close(options[0][0], lerp(l[0], l[6], 1.0 / 3.0)));
            assert!(close(options[0][1], l[6]) && close(options[1][0], l[0]));
            assert!(
                options
                    .iter()
                    .flatten()
                    .all(|g| first.signed_distance_cm(*g) > 0.0)
            );
            // Straight legs: the left hem lands exactly on the right one.
            let m = first.mirror(l[6]);
            assert!(close(m, l[2]), "{m:?} vs {:?}", l[2]);
            assert!(close(first.mirror(l[0]), l[1]));
            // The second fold brings the hem's middle onto the folded waist's middle.
            let second = &plan.folds[1].line;
            let hem = mid(l[2], l[3]);
            let waist = mid(mid(l[0], l[1]), l[1]);
            assert!(close(second.mirror(hem), waist));
            assert!(second.signed_distance_cm(hem) > 0.0);
        }
    }

    #[test]
    fn shirt_sides_fold_on_the_quarter_lines_and_the_bottom_onto_the_shoulders() {
        // A 40 × 56 cm body with 8 cm sleeves at 0.5 rad: the outer cuff corner is
        // 8 cos 0.5 = 7.0 cm out, less than a quarter of the width, so the lines are the quarters.
        for category in [Category::ShortSleeved, Category::LongSleeved] {
            let t = shirt(
                category,
                40.0,
                56.0,
                Sleeve::straight(8.0, 0.5, 6.0),
                NeckCut::CREW,
            );
            for placement in PLACEMENTS {
                let l = placed(t.landmarks_cm(), placement);
                let plan = plan_folds(category, &l, 0.0).unwrap();
                assert_eq!(plan.folds.len(), 3);
                // Template X = −10 and +10 are the quarter lines of the 40 cm body.
                let (left, right) = (&plan.folds[0].line, &plan.folds[1].line);
                assert!(left.signed_distance_cm(placement.apply([-10.0, 0.0])).abs() < 1e-9);
                assert!(right.signed_distance_cm(placement.apply([10.0, 5.0])).abs() < 1e-9);
                // The left bottom corner moves to X = 0; the sleeve's cuff with it.
                assert!(left.signed_distance_cm(l[6]) > 0.0 && left.signed_distance_cm(l[9]) > 0.0);
                assert!(close(left.mirror(l[6]), placement.apply([0.0, 28.0])));
                // The bottom's fold line is halfway between the bottom (Z = 28) and the shoulders
                // (Z = −28 + 0.07 · 40 = −25.2), and the bottom moves.
                let bottom = &plan.folds[2].line;
                assert!(bottom.signed_distance_cm(placement.apply([3.0, 1.4])).abs() < 1e-9);
                assert!(bottom.signed_distance_cm(l[5]) > 0.0);
                // The cuffs stay above that line, so the grasps are the folded bottom corners on
                // the quarter lines.
                let g = &plan.folds[2].passes[0].grasp_options_cm[0];
                assert!(close(g[0], placement.apply([-10.0, 28.0])));
                assert!(close(g[1], placement.apply([10.0, 28.0])));
            }
        }
    }

    #[test]
    fn a_far_reaching_sleeve_moves_the_side_lines_out_and_holds_the_bottom() {
        // 50 cm sleeves at 1.1 rad from shoulders at X = ±20, Z = −25.2: the outer cuff corner
        // is e = 50 cos 1.1 = 22.68 cm beyond the side, at Z = −25.2 + 50 sin 1.1 = 19.36.
        let e = 50.0 * 1.1_f64.cos();
        let d = (40.0 - e) / 3.0;
        let t = shirt(
            Category::LongSleeved,
            40.0,
            56.0,
            Sleeve::straight(50.0, 1.1, 12.0),
            NeckCut::CREW,
        );
        for placement in PLACEMENTS {
            let l = placed(t.landmarks_cm(), placement);
            let plan = plan_folds(Category::LongSleeved, &l, 0.0).unwrap();
            let (left, right) = (&plan.folds[0].line, &plan.folds[1].line);
            assert!(
                left.signed_distance_cm(placement.apply([-20.0 + d, 3.0]))
                    .abs()
                    < 1e-9
            );
            assert!(
                right
                    .signed_distance_cm(placement.apply([20.0 - d, -7.0]))
                    .abs()
                    < 1e-9
            );
            // Folded over, the outer cuff corner lands on the other line, not beyond it.
            let cuff = left.mirror(l[9]);
            assert!(close(
                cuff,
                placement.apply([20.0 - d, -25.2 + 50.0 * 1.1_f64.sin()])
            ));
            // It lies below the bottom's line: the sleeve hangs beside the body, so the side folds
            // in two passes. First the sleeve with its root, held at its cuff's middle (beside
            // the body: outside its side, from which the right shoulder lies inside) and at the
            // middle of shoulder and armpit (on the side).
            let passes = &plan.folds[0].passes;
            assert_eq!(passes.len(), 2);
            let (cuff_middle, root) = (mid(l[9], l[8]), mid(l[0], l[7]));
            assert_eq!(passes[0].grasp_options_cm[0], vec![cuff_middle, root]);
            let body_side = FoldLine::through(l[0], l[6], l[1]).unwrap();
            assert!(body_side.signed_distance_cm(cuff_middle) < 0.0);
            assert!(body_side.signed_distance_cm(root).abs() < 1e-9);
            // Next the cuff's middle with the middle of the sleeve's top edge (shoulder to outer
            // cuff corner: an edge a two-finger gripper can pinch; no inset here).
            assert_eq!(
                passes[0].grasp_options_cm[1],
                vec![cuff_middle, mid(l[0], l[9])]
            );
            // Then the rest of the side, halfway up its edge and at its bottom corner, else
            // higher up; last the bottom corner alone.
            let rest = &passes[1].grasp_options_cm;
            let same = |a: &[[f64; 2]], b: &[[f64; 2]]| {
                a.len() == b.len() && a.iter().zip(b).all(|(p, q)| close(*p, *q))
            };
            assert!(same(&rest[0], &[mid(l[7], l[6]), l[6]]), "{rest:?}");
            assert!(same(&rest[1], &[root, l[6]]));
            assert!(same(&rest[2], &[lerp(l[0], l[1], d / 40.0 / 2.0), l[6]]));
            assert!(same(&rest[rest.len() - 1], &[l[6]]));
            // Both folded cuffs lie on the bottom's flap, inside its bottom edge: the bottom
            // folds in two passes. First the flap by its folded bottom corners (Z = 28)...
            let bottom = &plan.folds[2];
            assert_eq!(bottom.passes.len(), 2);
            let corners = &bottom.passes[0].grasp_options_cm;
            assert!(close(corners[0][0], placement.apply([-20.0 + d, 28.0])));
            assert!(close(corners[0][1], placement.apply([20.0 - d, 28.0])));
            assert_eq!(corners.len(), 3);
            // ... then the tails (with no inset, the folded cuffs' middles): both, then each
            // alone.
            let tails = [left.mirror(cuff_middle), right.mirror(mid(l[2], l[3]))];
            let edge_cm = bottom.line.signed_distance_cm(l[5]);
            for t in tails {
                let depth_cm = bottom.line.signed_distance_cm(t);
                assert!(depth_cm > 0.0 && depth_cm < edge_cm, "{depth_cm} {edge_cm}");
            }
            let options = &bottom.passes[1].grasp_options_cm;
            assert_eq!(options.len(), 3);
            assert!(same(&options[0], &tails));
            assert!(same(&options[1], &tails[..1]));
            assert!(same(&options[2], &tails[1..]));
        }
        // 70 cm sleeves at 1.3 rad hang past the bottom (the outer cuff corner at
        // Z = −25.2 + 70 sin 1.3 = 42.2): the bottom folds in two passes, the tails first, held at
        // the folded cuffs' middles (beyond the bottom edge), then the flap by its corners.
        let l = shirt(
            Category::LongSleeved,
            40.0,
            56.0,
            Sleeve::straight(70.0, 1.3, 12.0),
            NeckCut::CREW,
        )
        .landmarks_cm();
        let plan = plan_folds(Category::LongSleeved, &l, 0.0).unwrap();
        let (left, right, bottom) = (&plan.folds[0].line, &plan.folds[1].line, &plan.folds[2]);
        assert_eq!(bottom.passes.len(), 2);
        let tails = &bottom.passes[0].grasp_options_cm;
        assert_eq!(tails.len(), 1);
        assert!(close(tails[0][0], left.mirror(mid(l[9], l[8]))));
        assert!(close(tails[0][1], right.mirror(mid(l[2], l[3]))));
        assert!(tails[0].iter().all(|g| g[1] > 28.0), "{tails:?}");
        let corners = &bottom.passes[1].grasp_options_cm[0];
        assert!(
            corners.iter().all(|g| (g[1] - 28.0).abs() < 1e-9),
            "{corners:?}"
        );
        // A sleeve reaching out more than the body is wide: the lines stop at an eighth.
        let t = shirt(
            Category::LongSleeved,
            40.0,
            56.0,
            Sleeve::straight(60.0, 0.2, 12.0),
            NeckCut::CREW,
        );
        let plan = plan_folds(Category::LongSleeved, &t.landmarks_cm(), 0.0).unwrap();
        assert!(plan.folds[0].line.signed_distance_cm([-15.0, 0.0]).abs() < 1e-9);
    }

    #[test]
    fn grasp_options_go_from_the_named_points_inwards_to_one_gripper() {
        let l = towel(40.0, 60.0).landmarks_cm();
        let plan = plan_folds(Category::Towel, &l, 0.0).unwrap();
        let options = &plan.folds[0].passes[0].grasp_options_cm;
        assert_eq!(
            options.iter().map(Vec::len).collect::<Vec<_>>(),
            vec![2, 2, 1]
        );
        let [a, b] = [options[0][0], options[0][1]];
        // The inner pair is half as far apart, centred on the same point, which the single
        // grasp takes; every option is as far from the line as the pair.
        assert!((dist(options[1][0], options[1][1]) - dist(a, b) / 2.0).abs() < 1e-9);
        assert!(close(mid(options[1][0], options[1][1]), mid(a, b)));
        assert!(close(options[2][0], mid(a, b)));
        let line = &plan.folds[0].line;
        for g in options.iter().flatten() {
            assert!((line.signed_distance_cm(*g) - 30.0).abs() < 1e-9);
        }
        // A shirt's side is held by cuff and bottom first, then cuff and shoulder, in one pass
        // when the sleeve is short.
        let t = shirt(
            Category::ShortSleeved,
            40.0,
            56.0,
            Sleeve::straight(8.0, 0.5, 6.0),
            NeckCut::CREW,
        );
        let l = t.landmarks_cm();
        let plan = plan_folds(Category::ShortSleeved, &l, 0.0).unwrap();
        assert_eq!(plan.folds[0].passes.len(), 1);
        let side = &plan.folds[0].passes[0].grasp_options_cm;
        assert_eq!(side[0], vec![l[9], l[6]]);
        assert_eq!(side[1], vec![l[9], l[0]]);
    }

    #[test]
    fn grasps_are_inset_towards_the_centre_and_bad_landmarks_are_errors() {
        let l = towel(40.0, 60.0).landmarks_cm();
        let plan = plan_folds(Category::Towel, &l, 2.0).unwrap();
        for g in &plan.folds[0].passes[0].grasp_options_cm[0] {
            let corner = l.iter().map(|c| dist(*c, *g)).fold(f64::INFINITY, f64::min);
            assert!((corner - 2.0).abs() < 1e-9);
            assert!(g[0].abs() < 20.0 && g[1].abs() < 30.0);
        }
        assert_eq!(
            plan_folds(Category::Towel, &l[..3], 2.0),
            Err(PlanError::LandmarkCount {
                category: Category::Towel,
                expected: 4,
                got: 3
            })
        );
        assert!(matches!(
            plan_folds(Category::Towel, &[[0.0, 0.0]; 4], 2.0),
            Err(PlanError::Degenerate(_))
        ));
        let mut nan = l.clone();
        nan[2][0] = f64::NAN;
        assert!(plan_folds(Category::Towel, &nan, 2.0).is_err());
    }
}
