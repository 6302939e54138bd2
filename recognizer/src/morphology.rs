//! Binary morphology on masks: erosion by a square, used to keep only confident trimap labels
//! and to find the boundary band of a low-resolution mask.
//!
//! Cost: O(W·H) whatever the radius (separable passes with distances to the nearest unset
//! pixel).

/// Binary erosion by a (2r+1)² square; pixels outside the image count as set.
pub fn erode_square(mask: &[bool], w: usize, h: usize, r: usize) -> Vec<bool> {
    if r == 0 {
        return mask.to_vec();
    }
    let mut horizontal = vec![false; mask.len()];
    let mut gap = vec![0usize; w.max(h)];
    for y in 0..h {
        erode_line(&mask[y * w..(y + 1) * w], r, &mut gap[..w], |x, v| {
            horizontal[y * w + x] = v
        });
    }
    let mut out = vec![false; mask.len()];
    let mut column = vec![false; h];
    for x in 0..w {
        for (y, c) in column.iter_mut().enumerate() {
            *c = horizontal[y * w + x];
        }
        erode_line(&column, r, &mut gap[..h], |y, v| out[y * w + x] = v);
    }
    out
}

/// One line of the separable erosion: `set(k, v)` receives whether no unset pixel lies within
/// `r` of pixel `k`. `ahead` is scratch space of the line's length.
fn erode_line(line: &[bool], r: usize, ahead: &mut [usize], mut set: impl FnMut(usize, bool)) {
    let len = line.len();
    // Every unset pixel of the line lies within len − 1 of every pixel, so a larger radius acts
    // as len; the clamp keeps the sums below from overflowing.
    let r = r.min(len);
    // ahead[k]: distance to the next unset pixel at or after k (more than r when none).
    let mut next = usize::MAX;
    for k in (0..len).rev() {
        if !line[k] {
            next = k;
        }
        ahead[k] = if next == usize::MAX { r + 1 } else { next - k };
    }
    let mut behind = r + 1;
    for k in 0..len {
        behind = if line[k] { behind + 1 } else { 0 };
        set(k, behind > r && ahead[k] > r);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn a_radius_beyond_the_image_keeps_only_a_full_mask() {
        // Pixels outside count as set, so a full mask survives any radius; one unset pixel
        // within reach of every pixel clears them all. usize::MAX would wrap `len + r`.
        for r in [20, usize::MAX] {
            assert!(erode_square(&[true; 12], 4, 3, r).iter().all(|&v| v));
            let mut mask = [true; 12];
            mask[5] = false;
            assert!(erode_square(&mask, 4, 3, r).iter().all(|&v| !v));
        }
    }

    #[test]
    fn equals_brute_force_square_erosion() {
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        for _ in 0..100 {
            let (w, h) = (rng.random_range(1..15), rng.random_range(1..15));
            let r = rng.random_range(0..4);
            let mask: Vec<bool> = (0..w * h).map(|_| rng.random_bool(0.8)).collect();
            let eroded = erode_square(&mask, w, h, r);
            for y in 0..h as i64 {
                for x in 0..w as i64 {
                    let r = r as i64;
                    let expected = (-r..=r).all(|dy| {
                        (-r..=r).all(|dx| {
                            let (nx, ny) = (x + dx, y + dy);
                            nx < 0
                                || ny < 0
                                || nx >= w as i64
                                || ny >= h as i64
                                || mask[(ny * w as i64 + nx) as usize]
                        })
                    });
                    assert_eq!(eroded[(y * w as i64 + x) as usize], expected);
                }
            }
        }
    }
}
