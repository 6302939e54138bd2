//! libFuzzer target `coco-keypoints`: the `foldbench-fuzz` target of that name, on libFuzzer's inputs.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    foldbench_fuzz::targets::find("coco-keypoints")
        .expect("a listed target")
        .run(data);
});
