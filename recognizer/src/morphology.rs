//! Binary morphology on masks: erosion by a square, used to keep only confident trimap labels
//! and to find the boundary band of a low-resolution mask.
//!
//! Cost: O(W·H) whatever the radius (separable passes with distances to the nearest unset
//! pixel).

/// Binary erosion by a (2r+1)² square; pixels outside the image count as set.
pub fn erode_square(mask: &[bool], w: usize, h: usize, r: usize) -> Vec<bool> {
    // Along one axis: a pixel survives if no unset pixel lies within r of it.
    let pass = |src: &[bool], len: usize, lines: usize, at: &dyn Fn(usize, usize) -> usize| {
        let mut out = vec![false; src.len()];
        for line in 0..lines {
            let mut last_unset: Option<usize> = None;
            let mut next_unset = vec![usize::MAX; len];
            let mut next = usize::MAX;
            for k in (0..len).rev() {
                if !src[at(line, k)] {
                    next = k;
                }
                next_unset[k] = next;
            }
            for k in 0..len {
                if !src[at(line, k)] {
                    last_unset = Some(k);
                }
                let behind = last_unset.is_some_and(|u| k - u <= r);
                let ahead = next_unset[k] != usize::MAX && next_unset[k] - k <= r;
                out[at(line, k)] = !behind && !ahead;
            }
        }
        out
    };
    let horizontal = pass(mask, w, h, &|y, x| y * w + x);
    pass(&horizontal, h, w, &|x, y| y * w + x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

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
