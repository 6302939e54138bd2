//! The segmentation's fallbacks and `auto`'s proportions check on real photographs of
//! `../shared/real-photos/` that need them (development images: each was made while looking at
//! them), against the categories in that folder's `labels.json`: with the departure off each
//! photo fails as the paper's path does, with it on `auto` names the labelled category.

use recognizer::segmentation::GarmentMaskError;
use recognizer::{Category, CategoryChoice, Model, RecognizeError, Recognizer};

fn photo(prefix: &str) -> image::RgbImage {
    let folder = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/real-photos");
    let path = std::fs::read_dir(&folder)
        .unwrap_or_else(|e| panic!("{}: {e}", folder.display()))
        .flatten()
        .map(|e| e.path())
        .find(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with(prefix))
        })
        .unwrap_or_else(|| panic!("{prefix}* is absent from {}", folder.display()));
    image::open(&path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8()
}

fn recognise(
    image: &image::RgbImage,
    edit: impl FnOnce(&mut Model),
) -> Result<Category, RecognizeError> {
    let mut model = Model::default();
    edit(&mut model);
    let recognizer = Recognizer::new(model).expect("a valid model");
    recognizer
        .recognize(image, CategoryChoice::Auto)
        .map(|r| r.category)
}

/// Without the fallback (`disable`) the photo fails as `paper_error` says; with it `auto` names
/// `category`.
fn fails_without_and_is_named_with_the_fallback(
    prefix: &str,
    disable: impl FnOnce(&mut Model),
    paper_error: impl FnOnce(&GarmentMaskError) -> bool,
    category: Category,
) {
    let image = photo(prefix);
    match recognise(&image, disable) {
        Err(RecognizeError::Segmentation(e)) if paper_error(&e) => {}
        other => panic!("{prefix} without the fallback: {other:?}"),
    }
    assert_eq!(recognise(&image, |_| {}), Ok(category));
}

#[test]
fn a_black_shirt_whose_cuffs_reach_the_borders_is_found_by_the_trimmed_strip() {
    // labels.json: "black long-sleeve on white sheet, cuffs near borders".
    fails_without_and_is_named_with_the_fallback(
        "576ea34f",
        |m| m.segmentation.trim_border_without_garment = false,
        |e| matches!(e, GarmentMaskError::NoGarment { .. }),
        Category::LongSleeved,
    );
}

#[test]
fn a_white_tee_whose_surely_garment_regions_split_is_one_garment() {
    // labels.json: "white tee on beige cloth (low contrast)".
    fails_without_and_is_named_with_the_fallback(
        "3b258cc6",
        |m| m.segmentation.join_split_garment = false,
        |e| matches!(e, GarmentMaskError::MultipleGarments { .. }),
        Category::ShortSleeved,
    );
}

/// Without `auto`'s proportions check the photo is named `unchecked`; with it, `category`.
fn named_right_only_with_the_proportions_check(
    prefix: &str,
    unchecked: Category,
    category: Category,
) {
    let image = photo(prefix);
    let without = recognise(&image, |m| m.auto_checks_proportions = false);
    assert_eq!(without, Ok(unchecked), "{prefix} without the check");
    assert_eq!(recognise(&image, |_| {}), Ok(category), "{prefix}");
}

#[test]
fn a_sweater_matched_by_pants_ten_waists_long_is_long_sleeved_once_proportions_are_checked() {
    // labels.json: "cream cable sweater on red, cuffs near borders". The pants model matches at
    // the lowest energy, with a waist a tenth of the pants' length.
    named_right_only_with_the_proportions_check("e6abee3d", Category::Pants, Category::LongSleeved);
}
