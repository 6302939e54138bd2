//! Shirts drawn by a generator of their own, independent of the simulator's templates and
//! renderer: a garment-pattern construction (body, sloped shoulders, a front neckline cut V or
//! scoop deep into the body, sleeves set at the shoulder point), filled by point sampling onto
//! a noisy table. The landmarks are the construction's points, with the paper's definitions
//! (Fig. 4): the shoulder is the outer end of the shoulder seam, where the sleeve's top edge
//! begins; the armpit is where the sleeve's lower edge meets the side seam.

use garment::Category;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use recognizer::{CategoryChoice, Model, Recognizer};

/// A drawn shirt: the image and its ten landmarks in the order of `garment`'s names.
struct DrawnShirt {
    image: image::RgbImage,
    landmarks_px: Vec<[f64; 2]>,
    neckline_depth_fraction: f64,
}

const WIDTH_PX: u32 = 1280;
const HEIGHT_PX: u32 = 1024;

/// The shirt's outline and landmark indices in its own frame (cm, y down, centred on the
/// body), then turned, scaled and placed.
fn draw_shirt(category: Category, seed: u64) -> DrawnShirt {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (outline, landmark_indices, depth_fraction) = loop {
        let drawn = draw_outline(category, &mut rng);
        if is_simple(&drawn.0) {
            break drawn;
        }
    };
    place_and_fill(outline, &landmark_indices, depth_fraction, &mut rng)
}

/// A shirt outline in its own frame (cm, y down, centred on the body), the indices of its ten
/// landmarks, and the neckline's depth as a fraction of the body's width. A steep sleeve can
/// cross the side seam: such an outline is not a spread shirt (the sleeve lies on the body and
/// hides its armpit), and [`draw_shirt`] draws again.
fn draw_outline(category: Category, rng: &mut ChaCha8Rng) -> (Vec<[f64; 2]>, Vec<usize>, f64) {
    let body_cm: f64 = rng.random_range(42.0..56.0);
    let length_cm = rng.random_range(62.0..76.0);
    let hem_cm = body_cm * rng.random_range(0.92..1.06);
    let neck_cm = body_cm * rng.random_range(0.32..0.44);
    let depth_fraction = rng.random_range(0.12..0.36);
    let neck_depth_cm = depth_fraction * body_cm;
    let shoulder_drop_cm = rng.random_range(3.0..6.0);
    let shoulder_cm = body_cm * rng.random_range(0.96..1.04);
    let armhole_cm = rng.random_range(20.0..25.0);
    let (sleeve_cm, cuff_cm, sleeve_deg) = match category {
        Category::ShortSleeved => (
            rng.random_range(18.0..26.0),
            rng.random_range(13.0..17.0),
            rng.random_range(20.0..60.0),
        ),
        _ => (
            rng.random_range(55.0..66.0),
            rng.random_range(8.0..11.0),
            rng.random_range(20.0..65.0),
        ),
    };
    let v_neck = rng.random_bool(0.5);
    let top = -length_cm / 2.0;
    let shoulder = [shoulder_cm / 2.0, top + shoulder_drop_cm];
    let armpit = [body_cm / 2.0, shoulder[1] + armhole_cm];
    let bottom = [hem_cm / 2.0, top + length_cm];
    let (s, c) = f64::to_radians(sleeve_deg).sin_cos();
    let outer = [shoulder[0] + sleeve_cm * c, shoulder[1] + sleeve_cm * s];
    // The cuff runs from the outer corner at a right angle to the sleeve's top edge.
    let inner = [outer[0] - cuff_cm * s, outer[1] + cuff_cm * c];
    let mirror = |p: [f64; 2]| [-p[0], p[1]];
    let mut outline = vec![mirror(shoulder)];
    const NECK_POINTS: usize = 17;
    for k in 0..NECK_POINTS {
        let u = 2.0 * k as f64 / (NECK_POINTS - 1) as f64 - 1.0;
        let dip = if v_neck {
            1.0 - u.abs()
        } else {
            (1.0 - u * u).sqrt()
        };
        outline.push([neck_cm / 2.0 * u, top + neck_depth_cm * dip]);
    }
    let right_shoulder = outline.len();
    outline.extend([shoulder, outer, inner, armpit, bottom]);
    outline.extend([mirror(bottom), mirror(armpit), mirror(inner), mirror(outer)]);
    let landmark_indices: Vec<usize> = std::iter::once(0)
        .chain(right_shoulder..right_shoulder + 9)
        .collect();
    (outline, landmark_indices, depth_fraction)
}

/// Whether no two edges of the closed polygon meet except adjacent ones at their common vertex.
fn is_simple(polygon: &[[f64; 2]]) -> bool {
    let n = polygon.len();
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    // Segments ab and cd cross when each one's end points lie strictly on opposite sides of the
    // other's line. Touching counts as not crossing: the outlines' only collinear edges are a V
    // neckline's, which meet end to end.
    let crosses =
        |a, b, c, d| cross(a, b, c) * cross(a, b, d) < 0.0 && cross(c, d, a) * cross(c, d, b) < 0.0;
    (0..n).all(|i| {
        (i + 2..n).filter(|&j| (j + 1) % n != i).all(|j| {
            !crosses(
                polygon[i],
                polygon[(i + 1) % n],
                polygon[j],
                polygon[(j + 1) % n],
            )
        })
    })
}

/// The outline turned, scaled, placed on a 1280×1024 image and filled over a noisy table.
fn place_and_fill(
    outline: Vec<[f64; 2]>,
    landmark_indices: &[usize],
    depth_fraction: f64,
    rng: &mut ChaCha8Rng,
) -> DrawnShirt {
    // Turned by any angle, scaled to 0.09–0.12 cm a pixel (the paper's photos: 0.09), centred.
    let angle = rng.random_range(0.0..std::f64::consts::TAU);
    let (sa, ca) = angle.sin_cos();
    let turned: Vec<[f64; 2]> = outline
        .iter()
        .map(|p| [p[0] * ca - p[1] * sa, p[0] * sa + p[1] * ca])
        .collect();
    let extent = |k: usize| {
        let lo = turned.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
        let hi = turned
            .iter()
            .map(|p| p[k])
            .fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    };
    let ((x0, x1), (y0, y1)) = (extent(0), extent(1));
    let fit_px_per_cm =
        (0.85 * f64::from(WIDTH_PX) / (x1 - x0)).min(0.85 * f64::from(HEIGHT_PX) / (y1 - y0));
    let px_per_cm: f64 = rng.random_range(1.0 / 0.12..1.0 / 0.09);
    let px_per_cm = px_per_cm.min(fit_px_per_cm);
    let centre = [(x0 + x1) / 2.0, (y0 + y1) / 2.0];
    let polygon: Vec<[f64; 2]> = turned
        .iter()
        .map(|p| {
            [
                f64::from(WIDTH_PX) / 2.0 + (p[0] - centre[0]) * px_per_cm,
                f64::from(HEIGHT_PX) / 2.0 + (p[1] - centre[1]) * px_per_cm,
            ]
        })
        .collect();

    let garment: [f64; 3] = [
        rng.random_range(0.05..0.6),
        rng.random_range(0.05..0.6),
        rng.random_range(0.1..0.8),
    ];
    let table: [f64; 3] = [0.78, 0.70, 0.58];
    let coverage = coverage_of(&polygon);
    let image = image::RgbImage::from_fn(WIDTH_PX, HEIGHT_PX, |x, y| {
        let covered = f64::from(coverage[(y * WIDTH_PX + x) as usize]);
        let grain = 0.03 * (f64::from(x) * 0.05 + f64::from(y) * 0.013).sin();
        image::Rgb(std::array::from_fn(|k| {
            let noise = rng.random_range(-0.03..0.03);
            let v = covered * garment[k] + (1.0 - covered) * (table[k] + grain) + noise;
            (v.clamp(0.0, 1.0) * 255.0).round() as u8
        }))
    });
    DrawnShirt {
        image,
        landmarks_px: landmark_indices.iter().map(|&i| polygon[i]).collect(),
        neckline_depth_fraction: depth_fraction,
    }
}

/// Each pixel's share of its 3×3 sub-samples inside the polygon, by scan lines: per sub-sample
/// row, the polygon's edge crossings sorted, and the sub-samples between the odd and even ones.
fn coverage_of(polygon: &[[f64; 2]]) -> Vec<f32> {
    const SUB: u32 = 3;
    let mut coverage = vec![0.0f32; (WIDTH_PX * HEIGHT_PX) as usize];
    for row in 0..HEIGHT_PX * SUB {
        let y = (f64::from(row) + 0.5) / f64::from(SUB);
        let mut crossings: Vec<f64> = (0..polygon.len())
            .filter_map(|i| {
                let (a, b) = (polygon[i], polygon[(i + 1) % polygon.len()]);
                ((a[1] > y) != (b[1] > y))
                    .then(|| a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]))
            })
            .collect();
        crossings.sort_by(f64::total_cmp);
        for span in crossings.chunks_exact(2) {
            let first = (span[0] * f64::from(SUB) - 0.5).ceil().max(0.0) as u32;
            let last = (span[1] * f64::from(SUB) - 0.5)
                .ceil()
                .min(f64::from(WIDTH_PX * SUB)) as u32;
            for column in first..last {
                coverage[((row / SUB) * WIDTH_PX + column / SUB) as usize] +=
                    1.0 / (SUB * SUB) as f32;
            }
        }
    }
    coverage
}

/// The drawings of `seeds` of each shirt category whose every landmark the embedded model finds
/// within 6 px, and how many were drawn; each drawing's errors go to standard error.
fn within_6_px(recognizer: &Recognizer, seeds: std::ops::Range<u64>) -> (usize, usize) {
    let (mut within, mut total) = (0, 0);
    for category in [Category::ShortSleeved, Category::LongSleeved] {
        for seed in seeds.clone() {
            let drawn = draw_shirt(category, 1000 * seed + category as u64);
            total += 1;
            let found = match recognizer.recognize(&drawn.image, CategoryChoice::Known(category)) {
                Ok(found) => found,
                Err(e) => {
                    eprintln!("{category} seed {seed}: {e}");
                    continue;
                }
            };
            let found: Vec<[f64; 2]> = found.landmarks.iter().map(|l| [l.x, l.y]).collect();
            let errors = garment::landmark_errors(category, &found, &drawn.landmarks_px, |a, b| {
                (a[0] - b[0]).hypot(a[1] - b[1])
            });
            let worst = errors.iter().copied().fold(0.0, f64::max);
            if worst <= 6.0 {
                within += 1;
            }
            eprintln!(
                "{category} seed {seed} neckline {:.2} of the body: worst {worst:.1} px",
                drawn.neckline_depth_fraction,
            );
        }
    }
    (within, total)
}

/// Issue 13's target: with the embedded model, every landmark within 6 px on at least 90 % of
/// the drawings. Seeds 0–19 are for development (looking at failures); 100–119 are held out,
/// and the target is asserted on them. `cargo test --release -p recognizer --test
/// independent_shirts -- --nocapture` prints both.
#[test]
fn every_landmark_within_6_px_on_nine_in_ten_independent_deep_neckline_drawings() {
    let recognizer = Recognizer::new(Model::default()).unwrap();
    let (dev_within, dev_total) = within_6_px(&recognizer, 0..20);
    let (within, total) = within_6_px(&recognizer, 100..120);
    eprintln!("development seeds: {dev_within} of {dev_total} within 6 px");
    eprintln!("held-out seeds: {within} of {total} within 6 px");
    assert!(10 * within >= 9 * total, "{within} of {total} within 6 px");
}

#[test]
fn a_crossing_outline_is_not_simple_and_a_notched_one_is() {
    let square = [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]];
    let bow_tie = [[0.0, 0.0], [4.0, 4.0], [4.0, 0.0], [0.0, 4.0]];
    // A V notch cut into the top edge, each arm in three collinear pieces (the first and the
    // third of them touch nowhere, though on one line).
    let notched = [
        [0.0, 0.0],
        [1.0, 0.0],
        [1.25, 1.0],
        [1.5, 2.0],
        [1.75, 3.0],
        [2.0, 2.0],
        [2.25, 1.0],
        [2.5, 0.0],
        [4.0, 0.0],
        [4.0, 4.0],
        [0.0, 4.0],
    ];
    // A spike from the right edge back across the left one.
    let crossing = [
        [0.0, 0.0],
        [4.0, 0.0],
        [4.0, 2.0],
        [-1.0, 2.5],
        [4.0, 3.0],
        [4.0, 4.0],
        [0.0, 4.0],
    ];
    assert!(is_simple(&square));
    assert!(!is_simple(&bow_tie));
    assert!(is_simple(&notched));
    assert!(!is_simple(&crossing));
}
