//! Filling polygons into a mask: a pixel is inside when its centre is, by the even-odd rule
//! over all the polygons (so a polygon inside another cuts a hole, as COCO's polygon lists
//! allow). Scanline filling: per row the crossings of the edges with the row's centre line,
//! sorted, filled pairwise. Also the dilation that grows a mask by a square of pixels.
//!
//! Cost: O(height × edges + filled pixels) to fill; O(width × height) to dilate (running
//! counts per row, then per column).

use recognizer::polygon_approximation::Point;

/// The row-major mask of the pixels of a `width` × `height` image whose centres lie inside the
/// polygons (vertices in pixels, each polygon closed implicitly).
pub fn fill(polygons: &[Vec<Point>], width: usize, height: usize) -> Vec<bool> {
    let mut mask = vec![false; width * height];
    let mut crossings = Vec::new();
    for y in 0..height {
        let yc = y as f64 + 0.5;
        crossings.clear();
        for polygon in polygons {
            let n = polygon.len();
            for i in 0..n {
                let (a, b) = (polygon[i], polygon[(i + 1) % n]);
                if (a[1] > yc) != (b[1] > yc) {
                    crossings.push(a[0] + (yc - a[1]) * (b[0] - a[0]) / (b[1] - a[1]));
                }
            }
        }
        crossings.sort_by(f64::total_cmp);
        for pair in crossings.chunks_exact(2) {
            // Pixel x is inside when its centre x + 0.5 lies in [pair[0], pair[1]).
            let first = (pair[0] - 0.5).ceil().max(0.0) as usize;
            let end = ((pair[1] - 0.5).ceil().max(0.0) as usize).min(width);
            for x in first..end {
                mask[y * width + x] = true;
            }
        }
    }
    mask
}

/// `mask` grown by `radius` pixels: a pixel is set when any pixel of the (2·radius + 1)² square
/// around it is.
pub fn dilate(mask: &[bool], width: usize, height: usize, radius: usize) -> Vec<bool> {
    let pass = |src: &[bool], len: usize, lines: usize, at: &dyn Fn(usize, usize) -> usize| {
        let mut out = vec![false; src.len()];
        for line in 0..lines {
            // Set pixels in the window [i − radius, i + radius] of the line.
            let mut count = 0usize;
            for i in 0..len.min(radius) {
                count += usize::from(src[at(line, i)]);
            }
            for i in 0..len {
                if i + radius < len {
                    count += usize::from(src[at(line, i + radius)]);
                }
                if i > radius {
                    count -= usize::from(src[at(line, i - radius - 1)]);
                }
                out[at(line, i)] = count > 0;
            }
        }
        out
    };
    let rows = pass(mask, width, height, &|y, x| y * width + x);
    pass(&rows, height, width, &|x, y| y * width + x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whether a point lies inside a polygon by the crossing number, pixel by pixel: the
    /// brute-force truth for the scanline fill.
    fn inside(polygon: &[Point], p: Point) -> bool {
        let mut inside = false;
        let mut j = polygon.len() - 1;
        for i in 0..polygon.len() {
            let (a, b) = (polygon[i], polygon[j]);
            if (a[1] > p[1]) != (b[1] > p[1])
                && p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0]
            {
                inside = !inside;
            }
            j = i;
        }
        inside
    }

    #[test]
    fn a_rectangle_fills_the_pixels_whose_centres_it_holds() {
        let square = vec![[1.0, 1.0], [4.0, 1.0], [4.0, 3.0], [1.0, 3.0]];
        let mask = fill(&[square], 6, 4);
        let rows: Vec<String> = mask
            .chunks(6)
            .map(|r| r.iter().map(|&b| if b { '#' } else { '.' }).collect())
            .collect();
        assert_eq!(rows, ["......", ".###..", ".###..", "......"]);
    }

    #[test]
    fn a_concave_polygon_with_a_hole_fills_as_the_crossing_number_says() {
        let outer = vec![
            [2.3, 1.7],
            [30.2, 3.1],
            [18.0, 14.5],
            [29.0, 27.9],
            [1.1, 25.0],
            [9.4, 13.0],
        ];
        let hole = vec![[5.0, 20.0], [12.0, 20.0], [12.0, 24.0], [5.0, 24.0]];
        let (w, h) = (32, 30);
        let mask = fill(&[outer.clone(), hole.clone()], w, h);
        for y in 0..h {
            for x in 0..w {
                let c = [x as f64 + 0.5, y as f64 + 0.5];
                let truth = inside(&outer, c) != inside(&hole, c);
                assert_eq!(mask[y * w + x], truth, "pixel {x}, {y}");
            }
        }
    }

    #[test]
    fn dilation_sets_the_square_around_each_pixel() {
        let (w, h) = (7, 5);
        let mut mask = vec![false; w * h];
        mask[2 * w + 1] = true;
        let grown = dilate(&mask, w, h, 1);
        for y in 0..h {
            for x in 0..w {
                let truth = x <= 2 && (1..=3).contains(&y);
                assert_eq!(grown[y * w + x], truth, "pixel {x}, {y}");
            }
        }
        assert_eq!(dilate(&mask, w, h, 0), mask);
    }
}
