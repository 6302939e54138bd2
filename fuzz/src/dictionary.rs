//! Dictionaries: the keys of each input format's schema (from the seed files and the types
//! that read them) and the syntax of JSON, TOML and YAML, which the mutator inserts whole so that a
//! mutation of text input lands on a known key or token more often than bytes alone would.
//!
//! Cost: none; constant data.

/// JSON syntax and values.
const JSON_SYNTAX: [&str; 14] = [
    "{", "}", "[", "]", ",", ":", "\"", "null", "true", "false", "{}", "[]", "\"\"", "\\u0000",
];

/// The keys of a model file and its values' names.
pub const MODEL: &[&str] = &concat_tokens::<{ JSON_SYNTAX.len() + 43 }>(&[
    &JSON_SYNTAX,
    &[
        "\"version\"",
        "\"background\"",
        "\"segmentation\"",
        "\"min_polygon_edge_px\"",
        "\"auto_min_angle_std_deg\"",
        "\"auto_checks_proportions\"",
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
        "\"relearn_table_under_other_light\"",
        "\"trim_border_without_garment\"",
        "\"join_split_garment\"",
        "\"find_table_region\"",
        "\"recut_under_uneven_light\"",
        "\"min_garment_fraction\"",
        "\"second_garment_fraction\"",
        "64",
        "2048",
        "16",
        "1e-300",
    ],
]);

/// The keys of a COCO keypoints file.
pub const COCO: &[&str] = &concat_tokens::<{ JSON_SYNTAX.len() + 26 }>(&[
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
]);

/// The keys of a sample annotation.
pub const ANNOTATION: &[&str] = &concat_tokens::<{ JSON_SYNTAX.len() + 28 }>(&[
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
]);

/// The keys of a `regress` baseline and of the report fields it reads.
pub const REGRESS: &[&str] = &concat_tokens::<{ JSON_SYNTAX.len() + 22 }>(&[
    &JSON_SYNTAX,
    &[
        "\"schema\"",
        "\"foldbench.baseline/2\"",
        "\"foldbench.report/2\"",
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
]);

/// TOML syntax and values.
const TOML_SYNTAX: [&str; 19] = [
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
];

/// The keys and syntax of a scenario file.
pub const SCENARIO: &[&str] = &concat_tokens::<{ TOML_SYNTAX.len() + 105 }>(&[
    &TOML_SYNTAX,
    &[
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
        "closed_loop",
        "retries",
        "open_loop_beside",
        "[photo]",
        "bright_spot_gain",
        "bright_spot_radius_fraction",
        "shadow_strength",
        "shadow_blur_px",
        "sheen",
        "texture_contrast",
        "melange",
        "stitching_probability",
        "stitch_inset_cm",
        "pocket_probability",
        "label_probability",
        "buttons_probability",
        "defocus_sigma_px",
        "exposure_stops",
        "white_balance_gain",
        "chroma_noise_sigma",
        "chroma_noise_scale_px",
        "jpeg_quality",
        "gripper",
        "\"two_finger\"",
        "\"ideal\"",
        "finger_opening_cm",
        "pinch_depth_cm",
        "ridge_height_cm",
        "grip_force_n",
        "pad_friction",
        "positioning_sigma_cm",
        "shorts_weight",
        "shorts_rise_cm",
        "shorts_inseam_cm",
        "shorts_hem_fraction",
        "square_towel_weight",
        "square_towel_aspect",
        "short_sleeve_poses",
        "long_sleeve_poses",
        "leg_poses",
        "spread",
        "down",
        "bent",
        "apart",
        "together",
        "sleeve_down_gap_cm",
        "elbow_position_fraction",
        "elbow_bend_deg",
        "legs_together_gap_cm",
        "towel_corner_radius_cm",
        "hem_corner_radius_cm",
        "split",
        "\"train\"",
    ],
]);

/// YAML syntax and values: block and flow collections, quoting, anchors and aliases, tags, the
/// special floats.
const YAML_SYNTAX: [&str; 28] = [
    ": ", "- ", "\n", "\n  ", "\n- ", "[", "]", "{", "}", ", ", "'", "\"", "#", "---\n", "...\n",
    "&a ", "*a", "!!str ", "!!float ", "<<: ", "? ", "|\n", ">\n", "~", "null", ".nan", ".inf",
    "-.inf",
];

/// foldbench's landmark names (`garment`), quoted: the keypoints of its own COCO files and the
/// targets of a mapping.
const LANDMARK_NAMES: [&str; 21] = [
    "\"top_left\"",
    "\"top_right\"",
    "\"bottom_right\"",
    "\"bottom_left\"",
    "\"left_waist\"",
    "\"right_waist\"",
    "\"right_hem_outer\"",
    "\"right_hem_inner\"",
    "\"crotch\"",
    "\"left_hem_inner\"",
    "\"left_hem_outer\"",
    "\"left_shoulder\"",
    "\"right_shoulder\"",
    "\"right_sleeve_outer\"",
    "\"right_sleeve_inner\"",
    "\"right_armpit\"",
    "\"right_bottom\"",
    "\"left_bottom\"",
    "\"left_armpit\"",
    "\"left_sleeve_inner\"",
    "\"left_sleeve_outer\"",
];

/// The category names of foldbench and of the CTU data set, and the shapes a garment lies in.
const CATEGORY_NAMES: [&str; 11] = [
    "\"towel\"",
    "\"pants\"",
    "\"short_sleeved\"",
    "\"long_sleeved\"",
    "\"tshirt\"",
    "\"polo\"",
    "\"shirt\"",
    "\"sweater\"",
    "\"flat\"",
    "\"wrinkled\"",
    "\"folded\"",
];

/// The CTU data set's node names (`harness/mappings/ctu.toml`, its misspellings included, and
/// the points it ignores), quoted.
const CTU_NODE_NAMES: [&str; 30] = [
    "\"top-left\"",
    "\"top-right\"",
    "\"top-rigth\"",
    "\"bottom-left\"",
    "\"bottom-right\"",
    "\"bottom-rigth\"",
    "\"left-leg-outer\"",
    "\"left-leg-inner\"",
    "\"crotch\"",
    "\"right-leg-inner\"",
    "\"rigth-leg-inner\"",
    "\"right-leg-outer\"",
    "\"rigth-leg-outer\"",
    "\"right-shoulder\"",
    "\"rigth-shoulder\"",
    "\"left-shoulder\"",
    "\"left-sleave-outer\"",
    "\"left-sleeve-outer\"",
    "\"left-sleave-inner\"",
    "\"left-sleeve-inner\"",
    "\"left-armpit\"",
    "\"right-armpit\"",
    "\"rigth-armpit\"",
    "\"right-sleave-inner\"",
    "\"right-sleeve-inner\"",
    "\"right-sleave-outer\"",
    "\"right-sleeve-outer\"",
    "\"neckline-left\"",
    "\"collar-rigth\"",
    "\"fold_1\"",
];

/// The keys of a COCO keypoints file as external data sets write it, and the images the seeds'
/// folder holds.
pub const COCO_KEYPOINTS: &[&str] =
    &concat_tokens::<{ JSON_SYNTAX.len() + LANDMARK_NAMES.len() + CATEGORY_NAMES.len() + 27 }>(&[
        &JSON_SYNTAX,
        &LANDMARK_NAMES,
        &CATEGORY_NAMES,
        &[
            "\"images\"",
            "\"annotations\"",
            "\"categories\"",
            "\"id\"",
            "\"file_name\"",
            "\"width\"",
            "\"height\"",
            "\"image_id\"",
            "\"category_id\"",
            "\"keypoints\"",
            "\"num_keypoints\"",
            "\"segmentation\"",
            "\"counts\"",
            "\"size\"",
            "\"iscrowd\"",
            "\"bbox\"",
            "\"area\"",
            "\"attributes\"",
            "\"shape\"",
            "\"name\"",
            "\"supercategory\"",
            "\"skeleton\"",
            "\"a.png\"",
            "\"b.png\"",
            "\"PXn0\"",
            "4294967295",
            "65535",
        ],
    ]);

/// The keys of a CTU annotation, its type and shape names and node names.
pub const CTU: &[&str] =
    &concat_tokens::<{ YAML_SYNTAX.len() + CATEGORY_NAMES.len() + CTU_NODE_NAMES.len() + 9 }>(&[
        &YAML_SYNTAX,
        &CATEGORY_NAMES,
        &CTU_NODE_NAMES,
        &[
            "\"path_c\"",
            "\"path_d\"",
            "\"type\"",
            "\"shape\"",
            "\"facing\"",
            "\"node_names\"",
            "\"poly_c\"",
            "\"moves\"",
            "\"a.png\"",
        ],
    ]);

/// The keys of a keypoint mapping, the names it maps from and to.
pub const KEYPOINT_MAP: &[&str] = &concat_tokens::<
    { TOML_SYNTAX.len() + LANDMARK_NAMES.len() + CATEGORY_NAMES.len() + CTU_NODE_NAMES.len() + 8 },
>(&[
    &TOML_SYNTAX,
    &LANDMARK_NAMES,
    &CATEGORY_NAMES,
    &CTU_NODE_NAMES,
    &[
        "name",
        "mirror_counterclockwise",
        "skip",
        "[[category]]",
        "from",
        "to",
        "[category.keypoints]",
        "keypoints",
    ],
]);

/// The parts, one after the other, as one array (a dictionary is its format's syntax plus its
/// keys).
const fn concat_tokens<const N: usize>(parts: &[&[&'static str]]) -> [&'static str; N] {
    let mut out = [""; N];
    let (mut i, mut part) = (0, 0);
    while part < parts.len() {
        let mut j = 0;
        while j < parts[part].len() {
            assert!(i < N, "the token counts add up");
            out[i] = parts[part][j];
            i += 1;
            j += 1;
        }
        part += 1;
    }
    assert!(i == N, "the token counts add up");
    out
}
