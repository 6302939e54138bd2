//! Dictionaries: the keys of each input format's schema (from the seed files and the types
//! that read them) and the syntax of JSON and TOML, which the mutator inserts whole so that a
//! mutation of text input lands on a known key or token more often than bytes alone would.
//!
//! Cost: none; constant data.

/// JSON syntax and values.
const JSON_SYNTAX: [&str; 14] = [
    "{", "}", "[", "]", ",", ":", "\"", "null", "true", "false", "{}", "[]", "\"\"", "\\u0000",
];

/// The keys of a model file and its values' names.
pub const MODEL: &[&str] = &concat_tokens::<{ JSON_SYNTAX.len() + 36 }>(
    &JSON_SYNTAX,
    &[
        "\"version\"",
        "\"background\"",
        "\"segmentation\"",
        "\"min_polygon_edge_px\"",
        "\"garments\"",
        "\"towel\"",
        "\"pants\"",
        "\"short_sleeved\"",
        "\"long_sleeved\"",
        "\"polygon_vertices\"",
        "\"angles\"",
        "\"mean_rad\"",
        "\"variance_rad2\"",
        "\"weight\"",
        "\"mean\"",
        "\"covariance\"",
        "\"gmm\"",
        "\"log_p_b\"",
        "\"log_p_f\"",
        "\"width_px\"",
        "\"height_px\"",
        "\"trimap_erosion_px\"",
        "\"refinement_band_cells\"",
        "\"refine_full_resolution\"",
        "\"grabcut\"",
        "\"components\"",
        "\"iterations\"",
        "\"gamma\"",
        "\"background_components\"",
        "\"border_strip_fraction\"",
        "\"min_garment_fraction\"",
        "\"second_garment_fraction\"",
        "64",
        "2048",
        "16",
        "1e-300",
    ],
);

/// The keys of a COCO keypoints file.
pub const COCO: &[&str] = &concat_tokens::<{ JSON_SYNTAX.len() + 26 }>(
    &JSON_SYNTAX,
    &[
        "\"info\"",
        "\"images\"",
        "\"annotations\"",
        "\"categories\"",
        "\"description\"",
        "\"version\"",
        "\"scenario\"",
        "\"seed\"",
        "\"split\"",
        "\"id\"",
        "\"file_name\"",
        "\"width\"",
        "\"height\"",
        "\"image_id\"",
        "\"category_id\"",
        "\"keypoints\"",
        "\"num_keypoints\"",
        "\"bbox\"",
        "\"area\"",
        "\"segmentation\"",
        "\"counts\"",
        "\"size\"",
        "\"iscrowd\"",
        "\"name\"",
        "\"supercategory\"",
        "\"skeleton\"",
    ],
);

/// The keys of a sample annotation.
pub const ANNOTATION: &[&str] = &concat_tokens::<{ JSON_SYNTAX.len() + 28 }>(
    &JSON_SYNTAX,
    &[
        "\"category\"",
        "\"seed\"",
        "\"attempt\"",
        "\"rejected\"",
        "\"landmarks\"",
        "\"template\"",
        "\"placement\"",
        "\"fabric\"",
        "\"pattern\"",
        "\"surface\"",
        "\"camera\"",
        "\"sim\"",
        "\"area_px\"",
        "\"bbox_px\"",
        "\"mask_rle\"",
        "\"name\"",
        "\"x\"",
        "\"y\"",
        "\"x_cm\"",
        "\"y_cm\"",
        "\"position_cm\"",
        "\"particle\"",
        "\"visible\"",
        "\"width_px\"",
        "\"height_px\"",
        "\"outline_cm\"",
        "\"landmark_vertices\"",
        "\"camera_to_world\"",
    ],
);

/// The keys of a `regress` baseline and of the report fields it reads.
pub const REGRESS: &[&str] = &concat_tokens::<{ JSON_SYNTAX.len() + 22 }>(
    &JSON_SYNTAX,
    &[
        "\"schema\"",
        "\"foldbench.baseline/2\"",
        "\"foldbench.report/1\"",
        "\"scenario\"",
        "\"metrics\"",
        "\"name\"",
        "\"value\"",
        "\"better\"",
        "\"higher\"",
        "\"lower\"",
        "\"tolerance\"",
        "\"relative\"",
        "\"absolute\"",
        "\"timing_total_ms\"",
        "\"timing_ms\"",
        "\"total\"",
        "\"landmarks\"",
        "\"median_cm\"",
        "\"mean_cm\"",
        "\"segmentation\"",
        "\"success_rate\"",
        "\"landmarks.towel.median_cm\"",
    ],
);

/// The keys and syntax of a scenario file.
pub const SCENARIO: &[&str] = &[
    "[",
    "]",
    "[[",
    "]]",
    "=",
    "\"",
    "'",
    "\n",
    "{",
    "}",
    ",",
    ".",
    "true",
    "false",
    "nan",
    "inf",
    "-inf",
    "1979-05-27T07:32:00Z",
    "0x7fffffffffffffff",
    "name",
    "seed",
    "[counts.train]",
    "[counts.test]",
    "towel",
    "pants",
    "short_sleeved",
    "long_sleeved",
    "[folding]",
    "count",
    "reference",
    "[folding.robot]",
    "[shapes]",
    "[spread]",
    "[physics]",
    "[camera]",
    "[appearance]",
    "[sensor]",
    "towel_short_side_cm",
    "towel_aspect",
    "pants_waist_cm",
    "pants_length_cm",
    "shirt_body_width_cm",
    "drop_height_cm",
    "wrinkle_amplitude_cm",
    "compression",
    "settle_speed_cm_per_s",
    "min_settle_secs",
    "max_settle_secs",
    "max_strain",
    "step_rate_hz",
    "solver_iterations",
    "particle_spacing_cm",
    "self_contacts",
    "width_px",
    "height_px",
    "cm_per_px",
    "tilt_deg",
    "offset_cm",
    "palette",
    "fabrics",
    "surfaces",
    "noise_sigma",
    "blur_px",
    "vignetting",
    "light_gradient",
    "max_attempts",
    "reach_cm",
    "arm_bases_cm",
    "grasp_radius_cm",
    "gripper_speed_cm_per_s",
    "record_rate_hz",
];

/// `a` then `b`, as one array (a dictionary is its format's syntax plus its keys).
const fn concat_tokens<const N: usize>(
    a: &[&'static str],
    b: &[&'static str],
) -> [&'static str; N] {
    assert!(a.len() + b.len() == N, "the token counts add up");
    let mut out = [""; N];
    let mut i = 0;
    while i < a.len() {
        out[i] = a[i];
        i += 1;
    }
    while i < N {
        out[i] = b[i - a.len()];
        i += 1;
    }
    out
}
