//! Folded-over parts: a corner, an edge (a towel's side, a leg's hem, a cuff) or a whole sleeve
//! laid back over the garment, or tucked under it, before the garment is dropped, as garments
//! are found on a table after a hand has spread them: a corner flipped, a cuff turned back, a
//! sleeve fallen across the body (issue 14's poses; the paper's photographs are of garments
//! "fairly spread", Sec. 1, which these are not quite).
//!
//! The part is the mesh's connected piece beyond a fold line that holds the part's landmarks and
//! no other landmark. It is laid about the line on a half cylinder of radius r (half the layer
//! gap): a particle at distance s beyond the line goes to angle s / r on the cylinder while
//! s < π r and flat on the other layer, the line's mirror side, beyond. The map keeps arc length
//! along the line's normal, so the flat rest mesh is laid without stretch (an isometry) and the
//! cloth starts unstrained; the drop and settle of `crate::spread` do the rest, the layers held
//! apart by the cloth's self-contacts. The crease is a pressed fold: the bending edges that reach
//! it are left out (`FlatLayout::crease`), since bending springs across a half turn push the
//! flap back open, which a pressed or weighed-down fold does not do. A fold that still settles
//! back open (its part's landmarks nearer their unfolded places than their folded ones,
//! [`FoldOver::opened_landmark`]) is rejected and drawn again, so an annotation's fold-over is one
//! the image shows; so is one whose crease the settle stretches past the spread's strain bound,
//! which a 1.25 cm mesh folded by half a turn often does. Landmarks stay their particles, followed through the
//! simulation like every other one: a folded corner's landmark is the corner's cloth, lying on the
//! flap over the garment (or, tucked under, hidden: `LandmarkTruth::visible`), not the
//! silhouette's new corner where the fold line meets the outline.
//!
//! The part's fold line, per kind, in the template frame:
//! - corner: across the corner's bisector at `depth_cm` from the corner, turned by `tilt_deg`;
//! - edge: parallel to the chord between the edge's two landmarks, `depth_cm` inside it, turned by
//!   `tilt_deg` at most as far as keeps both landmarks beyond the line;
//! - sleeve: the armhole seam, through the shoulder and the armpit (a sleeve laid across the body).
//!
//! A drawn line whose piece would hold another landmark (a depth beyond a short sleeve's armpit)
//! is drawn again at half the depth, up to [`DEPTH_HALVINGS`] times; a sleeve whose seam line cuts
//! off more than the sleeve is not laid over. Crossed legs need a turn of one leg about the
//! hip, which no isometry of the flat mesh gives: the simulation carries the leg across
//! ([`crate::leg_cross`]).
//!
//! Cost: O(P + T) for P particles and T triangles (one flood fill over the mesh's edges).

use std::f64::consts::PI;

use garment::Category;
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::cloth_mesh::ClothMesh;
use crate::geometry::{FoldLine, dist, mid, turned_about};
use crate::template::{FamilyWeights, GarmentTemplate, Placement, Range, draw_family};

/// How often a drawn depth is halved before a corner or an edge is left unfolded.
pub const DEPTH_HALVINGS: usize = 3;

/// The spread's folded-over parts: how often, which kinds, how deep (`[spread.fold_over]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FoldOverParams {
    /// The share of garments with a part laid over (0 to 1; 0, the default: none).
    pub share: f64,
    /// The weights of the kinds; a kind the category has no part of (a towel's sleeve) is left
    /// out of its draw.
    pub kinds: FoldOverKinds,
    /// A corner's fold line from the corner, along its bisector, or an edge's inside the edge, cm.
    pub depth_cm: Range,
    /// The fold line's turn from square to the bisector or parallel to the edge, degrees.
    pub tilt_deg: Range,
    /// The share of parts tucked under the garment rather than laid on it (0 to 1).
    pub under_share: f64,
}

impl Default for FoldOverParams {
    fn default() -> Self {
        Self {
            share: 0.0,
            kinds: FoldOverKinds {
                corner: 1.0,
                edge: 1.0,
                sleeve: 1.0,
            },
            depth_cm: Range::new(4.0, 10.0),
            tilt_deg: Range::new(-20.0, 20.0),
            under_share: 0.25,
        }
    }
}

impl FoldOverParams {
    /// Whether no garment has a part laid over (the parameters then leave the sample's stamp as
    /// it was before fold-overs existed).
    pub fn is_off(&self) -> bool {
        self.share == 0.0
    }

    /// Whether a garment of `category` has a part laid over, and of which kind: none at the
    /// share's odds, or when no kind of positive weight has a part in the category (a towel
    /// with only sleeves weighted). Draws nothing from `rng` when the share is 0.
    ///
    /// A sample draws this once, from its own seed, and keeps it through its attempts
    /// (`crate::sample::generate_sample`): a kind whose folds are rejected more often is drawn
    /// again as the same kind, so the accepted garments keep the weights.
    pub fn draw_kind(&self, category: Category, rng: &mut impl Rng) -> Option<FoldOverKind> {
        if self.is_off() || rng.random_range(0.0..1.0) >= self.share {
            return None;
        }
        let weights: Vec<f64> = self
            .kinds
            .weights()
            .iter()
            .zip(FoldOverKind::ALL)
            .map(|(&w, kind)| {
                if kind.parts(category).is_empty() {
                    0.0
                } else {
                    w
                }
            })
            .collect();
        if weights.iter().all(|&w| w <= 0.0) {
            return None;
        }
        Some(FoldOverKind::ALL[draw_family(&weights, rng)])
    }
}

/// The weights of every [`FoldOverKind`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FoldOverKinds {
    #[serde(default)]
    pub corner: f64,
    #[serde(default)]
    pub edge: f64,
    #[serde(default)]
    pub sleeve: f64,
}

impl FamilyWeights for FoldOverKinds {
    fn weights(&self) -> Vec<f64> {
        vec![self.corner, self.edge, self.sleeve]
    }
}

/// What is laid over.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FoldOverKind {
    Corner,
    Edge,
    Sleeve,
}

impl FoldOverKind {
    /// In the order of [`FoldOverKinds::weights`].
    pub const ALL: [Self; 3] = [Self::Corner, Self::Edge, Self::Sleeve];

    /// The parts of this kind a garment of `category` has, each as the landmarks it holds
    /// (indices in landmark order).
    pub fn parts(self, category: Category) -> &'static [&'static [usize]] {
        match (self, category) {
            (Self::Corner, Category::Towel) => &[&[0], &[1], &[2], &[3]],
            // Waist and hem corners; the crotch is a reflex corner.
            (Self::Corner, Category::Pants) => &[&[0], &[1], &[2], &[3], &[5], &[6]],
            // Cuff and bottom corners; shoulders are nearly straight, armpits reflex.
            (Self::Corner, Category::ShortSleeved | Category::LongSleeved) => {
                &[&[2], &[3], &[5], &[6], &[8], &[9]]
            }
            (Self::Edge, Category::Towel) => &[&[0, 1], &[1, 2], &[2, 3], &[3, 0]],
            // A hem turned up.
            (Self::Edge, Category::Pants) => &[&[2, 3], &[5, 6]],
            // A cuff turned back, the hem turned up.
            (Self::Edge, Category::ShortSleeved | Category::LongSleeved) => {
                &[&[2, 3], &[8, 9], &[5, 6]]
            }
            (Self::Sleeve, Category::ShortSleeved | Category::LongSleeved) => &[&[2, 3], &[8, 9]],
            (Self::Sleeve, Category::Towel | Category::Pants) => &[],
        }
    }
}

/// A sleeve's seam, (shoulder, armpit), by the sleeve's cuff corners.
fn armhole_seam(cuff: &[usize]) -> Option<[usize; 2]> {
    match cuff {
        [2, 3] => Some([1, 4]),
        [8, 9] => Some([0, 7]),
        _ => None,
    }
}

/// One garment's folded-over part, in the template frame (recorded in the annotation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FoldOver {
    pub kind: FoldOverKind,
    /// The part's landmarks, in landmark order of the category.
    pub landmarks: Vec<usize>,
    /// The fold line; the part lies on its moving side before the fold.
    pub line: FoldLine,
    /// Tucked under the garment rather than laid on it.
    pub under: bool,
}

/// Why a fold-over cannot be laid on a mesh.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FoldOverError {
    #[error("landmark {0} of the part lies on the fold line or before it")]
    PartNotBeyond(usize),
    #[error("the piece beyond the fold line also holds landmark {0}")]
    OtherLandmark(usize),
}

/// A garment's particles in the table's frame before it is placed and dropped: where each lies
/// on the table plane (X, Z) and how far above the garment's lowest layer, cm.
#[derive(Debug, Clone, PartialEq)]
pub struct FlatLayout {
    pub plane_cm: Vec<[f64; 2]>,
    pub lift_cm: Vec<f64>,
    /// The particles on a fold's crease, where the cloth bends freely
    /// (`crate::cloth_world::ClothWorld::with_creases`).
    pub crease: Vec<bool>,
}

impl FlatLayout {
    /// The mesh as it is cut: flat, one layer.
    pub fn flat(mesh: &ClothMesh) -> Self {
        Self {
            plane_cm: mesh.rest_cm.clone(),
            lift_cm: vec![0.0; mesh.rest_cm.len()],
            crease: vec![false; mesh.rest_cm.len()],
        }
    }
}

impl FoldOver {
    /// Draws a folded-over part of `kind` of `template` by `params` (which part, over or under,
    /// the line's depth and tilt), or none when no line of the kind takes the part alone (a
    /// sleeve whose seam line cuts off more than the sleeve, or a corner or an edge at every
    /// halved depth).
    pub fn sample(
        kind: FoldOverKind,
        template: &GarmentTemplate,
        mesh: &ClothMesh,
        params: &FoldOverParams,
        rng: &mut impl Rng,
    ) -> Option<Self> {
        let parts = kind.parts(template.category);
        if parts.is_empty() {
            return None;
        }
        let landmarks = parts[rng.random_range(0..parts.len())].to_vec();
        let under = rng.random_range(0.0..1.0) < params.under_share;
        let at = template.landmarks_cm();
        let fold_over = |line: FoldLine| Self {
            kind,
            landmarks: landmarks.clone(),
            line,
            under,
        };
        if kind == FoldOverKind::Sleeve {
            let [shoulder, armpit] = armhole_seam(&landmarks)?;
            let line = FoldLine::through(at[shoulder], at[armpit], at[landmarks[0]])?;
            let f = fold_over(line);
            return f.flap(mesh).is_ok().then_some(f);
        }
        let mut depth_cm = params.depth_cm.sample(rng);
        let tilt_rad = params.tilt_deg.sample(rng).to_radians();
        for _ in 0..=DEPTH_HALVINGS {
            let line = match kind {
                FoldOverKind::Corner => corner_line(template, landmarks[0], depth_cm, tilt_rad),
                _ => edge_line(template, [landmarks[0], landmarks[1]], depth_cm, tilt_rad),
            };
            if let Some(f) = line.map(fold_over)
                && f.flap(mesh).is_ok()
            {
                return Some(f);
            }
            depth_cm *= 0.5;
        }
        None
    }

    /// The particles that are laid over: the mesh's connected piece beyond the line that holds
    /// the part's landmarks; an error when a landmark of the part is not beyond the line or the
    /// piece holds another landmark.
    pub fn flap(&self, mesh: &ClothMesh) -> Result<Vec<bool>, FoldOverError> {
        let beyond = |p: u32| self.line.signed_distance_cm(mesh.rest_cm[p as usize]) > 0.0;
        for &l in &self.landmarks {
            if !beyond(mesh.landmark_particles[l]) {
                return Err(FoldOverError::PartNotBeyond(l));
            }
        }
        let n = mesh.rest_cm.len();
        let mut neighbours = vec![Vec::new(); n];
        for t in &mesh.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                if beyond(a) && beyond(b) {
                    neighbours[a as usize].push(b);
                    neighbours[b as usize].push(a);
                }
            }
        }
        let mut flap = vec![false; n];
        let mut stack: Vec<u32> = self
            .landmarks
            .iter()
            .map(|&l| mesh.landmark_particles[l])
            .collect();
        while let Some(p) = stack.pop() {
            if !std::mem::replace(&mut flap[p as usize], true) {
                stack.extend(
                    neighbours[p as usize]
                        .iter()
                        .filter(|&&q| !flap[q as usize]),
                );
            }
        }
        for (l, &p) in mesh.landmark_particles.iter().enumerate() {
            if flap[p as usize] && !self.landmarks.contains(&l) {
                return Err(FoldOverError::OtherLandmark(l));
            }
        }
        Ok(flap)
    }

    /// The mesh with the part laid over: the flap on a half cylinder of radius `layer_gap_cm` / 2
    /// about the line and flat on the mirror side beyond, `layer_gap_cm` above the rest of the
    /// garment or, tucked under, the rest raised by it.
    pub fn layout(&self, mesh: &ClothMesh, layer_gap_cm: f64) -> Result<FlatLayout, FoldOverError> {
        let flap = self.flap(mesh)?;
        let r = 0.5 * layer_gap_cm;
        let n = self.line.normal;
        let (plane_cm, (lift_cm, crease)) = mesh
            .rest_cm
            .iter()
            .zip(&flap)
            .map(|(&p, &moves)| {
                if !moves {
                    return (p, (if self.under { layer_gap_cm } else { 0.0 }, false));
                }
                let s = self.line.signed_distance_cm(p);
                let foot = self.line.foot(p);
                let on_crease = s < PI * r;
                let (along, height) = if on_crease {
                    (r * (s / r).sin(), r * (1.0 - (s / r).cos()))
                } else {
                    (PI * r - s, layer_gap_cm)
                };
                let lift = if self.under {
                    layer_gap_cm - height
                } else {
                    height
                };
                (
                    [foot[0] + along * n[0], foot[1] + along * n[1]],
                    (lift, on_crease),
                )
            })
            .unzip();
        Ok(FlatLayout {
            plane_cm,
            lift_cm,
            crease,
        })
    }

    /// The first of the part's landmarks that the settled cloth `settled_cm` (world frame, the
    /// garment placed by `placement`) holds nearer its unfolded place than its folded one: the
    /// fold fell back open there. `None` when the fold held.
    pub fn opened_landmark(
        &self,
        mesh: &ClothMesh,
        placement: &Placement,
        settled_cm: &[[f64; 3]],
    ) -> Option<usize> {
        self.landmarks.iter().copied().find(|&l| {
            let particle = mesh.landmark_particles[l] as usize;
            let rest = mesh.rest_cm[particle];
            let p = settled_cm[particle];
            let seen = [p[0], p[2]];
            dist(seen, placement.apply(rest)) < dist(seen, placement.apply(self.line.mirror(rest)))
        })
    }
}

/// The gap between a fold's two layers for cloth `thickness_cm` thick meshed `spacing_cm` apart,
/// cm: the particles' contact distance with room to spare, and a crease no tighter than half a
/// circle of a particle spacing's length (the crease is a hinge, `FlatLayout::crease`, so no
/// bending edge resists it).
pub fn layer_gap_cm(thickness_cm: f64, spacing_cm: f64) -> f64 {
    (1.5 * thickness_cm).max(2.0 * spacing_cm / PI)
}

/// How far along the outline the direction of a corner's sides is taken, cm: past a rounded
/// corner's arc, so the bisector is the sides' and not the arc's tangent's.
const SIDE_SPAN_CM: f64 = 6.0;

/// The outline point `span_cm` along the outline from vertex `from`, forwards or backwards,
/// stopping at the next landmark vertex.
fn along_outline(
    template: &GarmentTemplate,
    from: usize,
    span_cm: f64,
    forwards: bool,
) -> [f64; 2] {
    let outline = &template.outline_cm;
    let n = outline.len();
    let step = |i: usize| {
        if forwards {
            (i + 1) % n
        } else {
            (i + n - 1) % n
        }
    };
    let (mut i, mut walked_cm) = (from, 0.0);
    loop {
        let j = step(i);
        let d = dist(outline[i], outline[j]);
        if walked_cm + d >= span_cm {
            let t = (span_cm - walked_cm) / d;
            let (a, b) = (outline[i], outline[j]);
            return [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
        }
        walked_cm += d;
        if template.landmark_vertices.contains(&j) || j == from {
            return outline[j];
        }
        i = j;
    }
}

fn unit(v: [f64; 2]) -> Option<[f64; 2]> {
    let len = v[0].hypot(v[1]);
    (len > 1e-9).then(|| [v[0] / len, v[1] / len])
}

/// The fold line across corner `landmark`'s bisector, `depth_cm` in from the corner, turned by
/// `tilt_rad`; its moving side holds the corner.
fn corner_line(
    template: &GarmentTemplate,
    landmark: usize,
    depth_cm: f64,
    tilt_rad: f64,
) -> Option<FoldLine> {
    let vertex = template.landmark_vertices[landmark];
    let corner = template.outline_cm[vertex];
    let side = |forwards| {
        unit({
            let q = along_outline(template, vertex, SIDE_SPAN_CM, forwards);
            [q[0] - corner[0], q[1] - corner[1]]
        })
    };
    let (a, b) = (side(true)?, side(false)?);
    let inwards = unit([a[0] + b[0], a[1] + b[1]])?;
    let normal = turned_about([-inwards[0], -inwards[1]], [0.0, 0.0], tilt_rad);
    Some(FoldLine {
        point_cm: [
            corner[0] + depth_cm * inwards[0],
            corner[1] + depth_cm * inwards[1],
        ],
        normal,
    })
}

/// The fold line `depth_cm` inside the chord between the edge's landmarks, turned by `tilt_rad`
/// at most as far as leaves both landmarks beyond it by a third of the depth.
fn edge_line(
    template: &GarmentTemplate,
    edge: [usize; 2],
    depth_cm: f64,
    tilt_rad: f64,
) -> Option<FoldLine> {
    let at = template.landmarks_cm();
    let (a, b) = (at[edge[0]], at[edge[1]]);
    let chord = unit([b[0] - a[0], b[1] - a[1]])?;
    let m = mid(a, b);
    let centroid = {
        let o = &template.outline_cm;
        let k = o.len() as f64;
        [
            o.iter().map(|p| p[0]).sum::<f64>() / k,
            o.iter().map(|p| p[1]).sum::<f64>() / k,
        ]
    };
    // The outward normal: away from the garment's centre.
    let mut outwards = [-chord[1], chord[0]];
    if (centroid[0] - m[0]) * outwards[0] + (centroid[1] - m[1]) * outwards[1] > 0.0 {
        outwards = [-outwards[0], -outwards[1]];
    }
    let half_cm = 0.5 * dist(a, b);
    let max_tilt_rad = ((2.0 / 3.0) * depth_cm / half_cm).atan();
    let normal = turned_about(
        outwards,
        [0.0, 0.0],
        tilt_rad.clamp(-max_tilt_rad, max_tilt_rad),
    );
    Some(FoldLine {
        point_cm: [m[0] - depth_cm * outwards[0], m[1] - depth_cm * outwards[1]],
        normal,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::dist3;
    use crate::template::{ShapeRanges, towel};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn towel_mesh() -> (GarmentTemplate, ClothMesh) {
        let t = towel(40.0, 60.0);
        let mesh = ClothMesh::from_template(&t, 1.25).unwrap();
        (t, mesh)
    }

    fn lifted(layout: &FlatLayout) -> Vec<[f64; 3]> {
        layout
            .plane_cm
            .iter()
            .zip(&layout.lift_cm)
            .map(|(p, &h)| [p[0], h, p[1]])
            .collect()
    }

    /// Every mesh edge keeps its rest length within the chord's shortening of an arc: the
    /// layout is an isometry of the flat mesh away from the crease, and shortens (never
    /// stretches) the edges across it.
    fn assert_unstretched(mesh: &ClothMesh, layout: &FlatLayout) {
        let p = lifted(layout);
        for t in &mesh.triangles {
            for k in 0..3 {
                let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
                let rest = dist(mesh.rest_cm[a], mesh.rest_cm[b]);
                let laid = dist3(p[a], p[b]);
                assert!(
                    laid <= rest + 1e-9,
                    "edge {a}-{b} stretched: {laid} > {rest}"
                );
            }
        }
    }

    #[test]
    fn a_corner_fold_mirrors_the_corner_across_the_line_one_gap_up() {
        let (t, mesh) = towel_mesh();
        // The towel's top-left corner, square to its bisector 5 cm in.
        let line = corner_line(&t, 0, 5.0, 0.0).unwrap();
        let f = FoldOver {
            kind: FoldOverKind::Corner,
            landmarks: vec![0],
            line,
            under: false,
        };
        let gap = 0.8;
        let layout = f.layout(&mesh, gap).unwrap();
        let corner = mesh.landmark_particles[0] as usize;
        let rest = mesh.rest_cm[corner];
        // Hand-computed: the corner lies 5 cm beyond the line; flat on the mirror side it lies
        // at the mirror image shifted back towards the line by the crease's π r − 2 r.
        let s = line.signed_distance_cm(rest);
        assert!((s - 5.0).abs() < 1e-9, "{s}");
        let r = 0.5 * gap;
        let expected_s = PI * r - s;
        let got_s = line.signed_distance_cm(layout.plane_cm[corner]);
        assert!((got_s - expected_s).abs() < 1e-9, "{got_s} vs {expected_s}");
        assert!((layout.lift_cm[corner] - gap).abs() < 1e-12);
        // The other three corners and everything before the line stay put, on the lower layer.
        for l in 1..4 {
            let p = mesh.landmark_particles[l] as usize;
            assert_eq!(layout.plane_cm[p], mesh.rest_cm[p]);
            assert_eq!(layout.lift_cm[p], 0.0);
        }
        // The flap is the triangle cut off: every flap particle is beyond the line, and every
        // particle beyond it is in the flap (the towel is convex).
        let flap = f.flap(&mesh).unwrap();
        for (p, &moves) in mesh.rest_cm.iter().zip(&flap) {
            assert_eq!(moves, line.signed_distance_cm(*p) > 0.0);
        }
        assert_unstretched(&mesh, &layout);
    }

    #[test]
    fn a_fold_held_or_fallen_open_is_told_by_where_its_landmarks_settled() {
        let t = towel(30.0, 40.0);
        let mesh = ClothMesh::from_template(&t, 1.25).unwrap();
        let f = FoldOver {
            kind: FoldOverKind::Corner,
            landmarks: vec![0],
            line: corner_line(&t, 0, 5.0, 0.0).unwrap(),
            under: false,
        };
        let gap = 0.8;
        let layout = f.layout(&mesh, gap).unwrap();
        // The crease: the part's particles within the half circle's arc beyond the line.
        let flap = f.flap(&mesh).unwrap();
        for (i, &p) in mesh.rest_cm.iter().enumerate() {
            let s = f.line.signed_distance_cm(p);
            assert_eq!(
                layout.crease[i],
                flap[i] && s < PI * 0.5 * gap,
                "particle {i}"
            );
        }
        assert!(layout.crease.iter().any(|&c| c));
        let placement = Placement {
            rotation_rad: 0.7,
            offset_cm: [3.0, -2.0],
        };
        let placed = |plane: &[[f64; 2]], lift: &[f64]| -> Vec<[f64; 3]> {
            plane
                .iter()
                .zip(lift)
                .map(|(&p, &h)| {
                    let q = placement.apply(p);
                    [q[0], h, q[1]]
                })
                .collect()
        };
        let folded = placed(&layout.plane_cm, &layout.lift_cm);
        assert_eq!(f.opened_landmark(&mesh, &placement, &folded), None);
        let flat = FlatLayout::flat(&mesh);
        let opened = placed(&flat.plane_cm, &flat.lift_cm);
        assert_eq!(f.opened_landmark(&mesh, &placement, &opened), Some(0));
    }

    #[test]
    fn a_part_tucked_under_lies_below_the_garment_which_is_raised_one_gap() {
        let (t, mesh) = towel_mesh();
        let f = FoldOver {
            kind: FoldOverKind::Edge,
            landmarks: vec![1, 2],
            line: edge_line(&t, [1, 2], 6.0, 0.0).unwrap(),
            under: true,
        };
        let gap = 1.0;
        let layout = f.layout(&mesh, gap).unwrap();
        let flap = f.flap(&mesh).unwrap();
        for (i, &moves) in flap.iter().enumerate() {
            if moves {
                assert!(layout.lift_cm[i] <= gap + 1e-12);
            } else {
                assert_eq!(layout.lift_cm[i], gap);
            }
        }
        // The two corners of the turned edge lie flat on the table, 6 cm in, less the crease.
        for l in [1, 2] {
            let p = mesh.landmark_particles[l] as usize;
            assert!(layout.lift_cm[p].abs() < 1e-12);
            let s = f.line.signed_distance_cm(layout.plane_cm[p]);
            assert!((s - (PI * 0.5 * gap - 6.0)).abs() < 1e-9, "{s}");
        }
        assert_unstretched(&mesh, &layout);
    }

    #[test]
    fn an_edge_line_is_parallel_to_its_edge_inside_the_garment() {
        let (t, _) = towel_mesh();
        let at = t.landmarks_cm();
        for edge in [[0, 1], [1, 2], [2, 3], [3, 0]] {
            let line = edge_line(&t, edge, 4.0, 0.0).unwrap();
            for l in edge {
                let s = line.signed_distance_cm(at[l]);
                assert!((s - 4.0).abs() < 1e-9, "edge {edge:?}: {s}");
            }
            // The opposite corners lie well before it.
            for l in (0..4).filter(|l| !edge.contains(l)) {
                assert!(line.signed_distance_cm(at[l]) < -30.0);
            }
        }
    }

    #[test]
    fn a_tilted_edge_line_keeps_both_landmarks_beyond_it() {
        let (t, _) = towel_mesh();
        let at = t.landmarks_cm();
        // 60° of tilt across a 40 cm side at 3 cm depth is clamped.
        for tilt_deg in [-60.0f64, 60.0] {
            let line = edge_line(&t, [0, 1], 3.0, tilt_deg.to_radians()).unwrap();
            for l in [0, 1] {
                assert!(line.signed_distance_cm(at[l]) > 0.9, "{tilt_deg}°");
            }
        }
    }

    #[test]
    fn a_piece_holding_another_landmark_is_refused() {
        let (t, mesh) = towel_mesh();
        // A line 45 cm inside the left edge (corners 3 and 0) of a towel 40 cm wide lies past
        // its right edge: the piece beyond it holds the right corners too.
        let deep = FoldOver {
            kind: FoldOverKind::Edge,
            landmarks: vec![3, 0],
            line: edge_line(&t, [3, 0], 45.0, 0.0).unwrap(),
            under: false,
        };
        assert!(matches!(
            deep.flap(&mesh),
            Err(FoldOverError::OtherLandmark(1 | 2))
        ));
        let behind = FoldOver {
            kind: FoldOverKind::Corner,
            landmarks: vec![2],
            line: corner_line(&t, 0, 5.0, 0.0).unwrap(),
            under: false,
        };
        assert_eq!(behind.flap(&mesh), Err(FoldOverError::PartNotBeyond(2)));
    }

    #[test]
    fn a_sleeve_laid_across_takes_the_sleeve_and_nothing_of_the_body() {
        let ranges = ShapeRanges::default();
        let params = FoldOverParams::default();
        for category in [Category::ShortSleeved, Category::LongSleeved] {
            for seed in 0..8 {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                let t = GarmentTemplate::sample(category, &ranges, &mut rng);
                let mesh = ClothMesh::from_template(&t, 1.25).unwrap();
                let f =
                    FoldOver::sample(FoldOverKind::Sleeve, &t, &mesh, &params, &mut rng).unwrap();
                assert_eq!(f.kind, FoldOverKind::Sleeve);
                let flap = f.flap(&mesh).unwrap();
                let layout = f.layout(&mesh, 0.8).unwrap();
                // The laid sleeve's cuff lies before the seam line, on the body's side of it.
                for &l in &f.landmarks {
                    let p = mesh.landmark_particles[l] as usize;
                    assert!(flap[p]);
                    assert!(f.line.signed_distance_cm(layout.plane_cm[p]) < 0.0);
                }
                // Shoulders, armpits and the hem stay.
                for l in [0, 1, 4, 5, 6, 7] {
                    assert!(
                        !flap[mesh.landmark_particles[l] as usize],
                        "{category} {seed} {l}"
                    );
                }
                assert_unstretched(&mesh, &layout);
            }
        }
    }

    #[test]
    fn no_share_draws_nothing_and_a_full_share_folds_every_garment() {
        let ranges = ShapeRanges::default();
        let all = FoldOverParams {
            share: 1.0,
            ..FoldOverParams::default()
        };
        for category in Category::ALL {
            let mut rng = ChaCha8Rng::seed_from_u64(7);
            let before = rng.clone();
            assert_eq!(
                FoldOverParams::default().draw_kind(category, &mut rng),
                None
            );
            assert_eq!(rng, before, "a share of 0 draws nothing");
            let t = GarmentTemplate::sample(category, &ranges, &mut rng);
            let mesh = ClothMesh::from_template(&t, 1.25).unwrap();
            for seed in 0..16 {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                let kind = all
                    .draw_kind(category, &mut rng)
                    .unwrap_or_else(|| panic!("{category} seed {seed}: no kind drawn"));
                let f = FoldOver::sample(kind, &t, &mesh, &all, &mut rng)
                    .unwrap_or_else(|| panic!("{category} seed {seed}: nothing laid over"));
                assert_eq!(f.kind, kind);
                assert!(f.kind.parts(category).iter().any(|p| *p == f.landmarks));
                assert!(f.layout(&mesh, 0.8).is_ok());
            }
        }
    }

    #[test]
    fn kinds_are_drawn_at_their_weights_among_those_the_category_has() {
        let params = FoldOverParams {
            share: 0.5,
            kinds: FoldOverKinds {
                corner: 1.0,
                edge: 2.0,
                sleeve: 3.0,
            },
            ..FoldOverParams::default()
        };
        const DRAWS: usize = 12_000;
        // A shirt has every kind, a towel no sleeve: its weights are 1 : 2 of what is left.
        for (category, expected) in [
            (Category::LongSleeved, [1.0 / 6.0, 2.0 / 6.0, 3.0 / 6.0]),
            (Category::Towel, [1.0 / 3.0, 2.0 / 3.0, 0.0]),
        ] {
            let mut rng = ChaCha8Rng::seed_from_u64(11);
            let mut counts = [0usize; 3];
            let mut none = 0;
            for _ in 0..DRAWS {
                match params.draw_kind(category, &mut rng) {
                    Some(kind) => {
                        counts[FoldOverKind::ALL.iter().position(|&k| k == kind).unwrap()] += 1
                    }
                    None => none += 1,
                }
            }
            // Binomial counts: within 4 standard deviations of their means.
            let within = |count: usize, n: usize, p: f64| {
                let sd = (n as f64 * p * (1.0 - p)).sqrt();
                (count as f64 - n as f64 * p).abs() <= 4.0 * sd.max(1e-9)
            };
            assert!(
                within(none, DRAWS, 0.5),
                "{category}: {none} of {DRAWS} without"
            );
            let folded = DRAWS - none;
            for (k, (&count, &p)) in counts.iter().zip(&expected).enumerate() {
                assert!(
                    within(count, folded, p),
                    "{category} kind {k}: {count} of {folded}"
                );
            }
        }
        let sleeves_only = FoldOverParams {
            share: 1.0,
            kinds: FoldOverKinds {
                corner: 0.0,
                edge: 0.0,
                sleeve: 1.0,
            },
            ..FoldOverParams::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        assert_eq!(sleeves_only.draw_kind(Category::Pants, &mut rng), None);
    }
}
