//! End to end: garments drawn by the simulator's renderer (1280×1024, textured table, sensor
//! noise, anti-aliased edges, contact shadow), rotated, recognised from pixels alone and checked
//! against the exact landmark pixels of the drawing.

use std::f64::consts::PI;

use garment::Category;
use recognizer::{CategoryChoice, Model, Recognizer};
use sim::camera::Camera;
use sim::flat_scene::FlatScene;
use sim::render::{FabricPattern, SensorParams};
use sim::table_texture::{Surface, TableTexture};
use sim::template::{GarmentTemplate, pants, shirt, towel};

/// Mid-range garments of each category, in cm, each within 44 cm of its centre so that it stays
/// inside the 115×92 cm view at any rotation.
fn garments() -> Vec<GarmentTemplate> {
    vec![
        towel(40.0, 64.0),
        pants(36.0, 72.0, 23.0, 16.0, 9f64.to_radians()),
        shirt(
            Category::ShortSleeved,
            44.0,
            60.0,
            17.0,
            25f64.to_radians(),
            15.0,
        ),
        shirt(
            Category::LongSleeved,
            36.0,
            48.0,
            40.0,
            62f64.to_radians(),
            7.0,
        ),
    ]
}

fn scene(template: GarmentTemplate, rotation_rad: f64, seed: u64) -> FlatScene {
    let fabrics = [
        FabricPattern::Solid {
            colour: [0.12, 0.25, 0.65],
        },
        FabricPattern::Stripes {
            colour: [0.92, 0.92, 0.90],
            second: [0.75, 0.12, 0.12],
            period_cm: 3.0,
        },
        FabricPattern::Solid {
            colour: [0.15, 0.50, 0.25],
        },
    ];
    FlatScene {
        camera: Camera::overhead(1280, 1024, 0.09, 150.0, [0.0, 0.0], 0.0, 0.0),
        table: TableTexture::new(Surface::LightWood, seed as u32, 0.15),
        template,
        rotation_rad,
        offset_cm: [0.0, 0.0],
        fabric: fabrics[seed as usize % fabrics.len()],
        sensor: SensorParams::default(),
        seed,
    }
}

/// The largest landmark error in pixels, for the best of the category's equivalent labelings.
fn worst_error_px(category: Category, found: &[recognizer::Landmark], truth: &[[f64; 2]]) -> f64 {
    let found: Vec<[f64; 2]> = found.iter().map(|l| [l.x, l.y]).collect();
    garment::landmark_errors(category, &found, truth, |a, b| {
        (a[0] - b[0]).hypot(a[1] - b[1])
    })
    .into_iter()
    .fold(0.0, f64::max)
}

#[test]
fn every_landmark_within_3_px_and_auto_names_the_category() {
    let recognizer = Recognizer::new(Model::default()).unwrap();
    for (k, template) in garments().into_iter().enumerate() {
        let category = template.category;
        for (r, rotation) in [0.0, 0.6, 0.5 * PI + 0.3, PI + 0.2].into_iter().enumerate() {
            let seed = (10 * k + r) as u64;
            let drawn = scene(template.clone(), rotation, seed).render();
            assert!(
                drawn
                    .landmarks_px
                    .iter()
                    .all(|p| p[0] > 20.0 && p[1] > 20.0 && p[0] < 1260.0 && p[1] < 1004.0)
            );
            let known = recognizer
                .recognize(&drawn.image, CategoryChoice::Known(category))
                .unwrap();
            assert!(known.flags.is_empty(), "{category}: {:?}", known.flags);
            let worst = worst_error_px(category, &known.landmarks, &drawn.landmarks_px);
            assert!(
                worst <= 3.0,
                "{category} rotated {rotation:.2}: a landmark is {worst:.2} px off"
            );
            let auto = recognizer
                .recognize(&drawn.image, CategoryChoice::Auto)
                .unwrap();
            assert_eq!(
                auto.category, category,
                "rotated {rotation:.2}: scores {:?}",
                auto.scores
            );
            assert!(auto.scores.iter().any(|s| s.category == category));
        }
    }
}

#[test]
fn shifting_the_contour_start_by_moving_the_garment_does_not_change_the_labels() {
    // Moving the garment changes where Moore tracing starts; the labels must follow the garment.
    let recognizer = Recognizer::new(Model::default()).unwrap();
    let template = garments().remove(2);
    for (dx, dy) in [(0.0, 0.0), (-9.0, 5.0), (8.0, -6.0)] {
        let mut s = scene(template.clone(), 0.4, 3);
        s.offset_cm = [dx, dy];
        let drawn = s.render();
        let r = recognizer
            .recognize(&drawn.image, CategoryChoice::Known(Category::ShortSleeved))
            .unwrap();
        assert!(worst_error_px(Category::ShortSleeved, &r.landmarks, &drawn.landmarks_px) <= 3.0);
    }
}
