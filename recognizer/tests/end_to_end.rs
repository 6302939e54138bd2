//! End to end: garments drawn by the simulator's renderer (1280×1024, textured table, sensor
//! noise, anti-aliased edges, contact shadow), rotated, recognised from pixels alone and checked
//! against the exact landmark pixels of the drawing.

use std::f64::consts::PI;

use garment::Category;
use recognizer::region_of_interest::RegionOfInterest;
use recognizer::{CategoryChoice, Model, Recognizer};
use sim::camera::Camera;
use sim::flat_scene::FlatScene;
use sim::render::{FabricPattern, SensorParams};
use sim::table_texture::{Surface, TableTexture};
use sim::template::{GarmentTemplate, NeckCut, Sleeve, pants, shirt, towel};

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
            Sleeve::straight(17.0, 25f64.to_radians(), 15.0),
            NeckCut::CREW,
        ),
        shirt(
            Category::LongSleeved,
            36.0,
            48.0,
            Sleeve::straight(40.0, 62f64.to_radians(), 7.0),
            NeckCut::CREW,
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

/// The render framed by a room of a uniform dark colour, `margin` px on each side.
fn in_a_room(image: &image::RgbImage, margin: [u32; 2]) -> image::RgbImage {
    let (w, h) = image.dimensions();
    image::RgbImage::from_fn(w + 2 * margin[0], h + 2 * margin[1], |x, y| {
        let (ix, iy) = (x.wrapping_sub(margin[0]), y.wrapping_sub(margin[1]));
        if ix < w && iy < h {
            *image.get_pixel(ix, iy)
        } else {
            image::Rgb([40 + (x * 7 + y * 13) as u8 % 9, 52, 70])
        }
    })
}

#[test]
fn a_rectangular_region_gives_the_landmarks_of_the_cropped_image_plus_its_offset() {
    let recognizer = Recognizer::new(Model::default()).unwrap();
    for (k, template) in garments().into_iter().enumerate().skip(1).step_by(2) {
        let drawn = scene(template, 0.3 * k as f64, 40 + k as u64).render();
        let margin = [96 + 16 * k as u32, 64 + 8 * k as u32];
        let room = in_a_room(&drawn.image, margin);
        let (w, h) = drawn.image.dimensions();
        let roi = RegionOfInterest::rectangle(
            f64::from(margin[0]),
            f64::from(margin[1]),
            f64::from(margin[0] + w),
            f64::from(margin[1] + h),
            room.width() as usize,
            room.height() as usize,
        )
        .unwrap();
        let cropped = recognizer
            .recognize(&drawn.image, CategoryChoice::Auto)
            .unwrap();
        let framed = recognizer
            .recognize_in(&room, Some(&roi), CategoryChoice::Auto)
            .unwrap();
        assert_eq!(framed.category, cropped.category);
        assert_eq!(framed.landmarks.len(), cropped.landmarks.len());
        for (f, c) in framed.landmarks.iter().zip(&cropped.landmarks) {
            assert_eq!(f.name, c.name);
            let (dx, dy) = (
                f.x - c.x - f64::from(margin[0]),
                f.y - c.y - f64::from(margin[1]),
            );
            assert!(
                dx.abs() < 1e-9 && dy.abs() < 1e-9,
                "{}: off by ({dx}, {dy})",
                f.name
            );
        }
    }
}

#[test]
fn a_table_in_a_room_is_found_and_its_garment_recognised_with_no_region_given() {
    let recognizer = Recognizer::new(Model::default()).unwrap();
    for (k, template) in garments().into_iter().enumerate() {
        let category = template.category;
        let drawn = scene(template, 0.3 + 0.5 * k as f64, 60 + k as u64).render();
        let margin = [120 + 16 * k as u32, 90 + 12 * k as u32];
        let room = in_a_room(&drawn.image, margin);
        let framed = recognizer
            .recognize(&room, CategoryChoice::Auto)
            .unwrap_or_else(|e| panic!("{category}: {e}"));
        assert_eq!(framed.category, category, "scores {:?}", framed.scores);
        let truth: Vec<[f64; 2]> = drawn
            .landmarks_px
            .iter()
            .map(|p| [p[0] + f64::from(margin[0]), p[1] + f64::from(margin[1])])
            .collect();
        let worst = worst_error_px(category, &framed.landmarks, &truth);
        assert!(worst <= 3.0, "{category}: a landmark is {worst:.2} px off");
    }
}
