//! A region of interest: the part of a photo that shows the table (beyond the pipeline's
//! input, whose view the table fills; Stria et al. 2014 crop their photos to the table). A
//! rectangle or a simple polygon in the image's continuous pixel coordinates (pixel (i, j)
//! covers [i, i + 1) × [j, j + 1)); a pixel is inside when its centre is (crossing number).
//!
//! Segmentation runs on the region's bounding box: pixels outside the polygon are not garment,
//! take no part in the colour models, and the `auto` background learns from the strip just
//! inside the region's edges ([`crate::segmentation::segment_garment_in`]).
//!
//! Text form (the CLI's `--roi`): a rectangle `x0,y0,x1,y1` or a polygon `x,y;x,y;...`.
//!
//! Cost: validation O(V²) (the edge-crossing test); the inside mask O(V·H_box + W_box·H_box)
//! (one scan line per row of the bounding box).

use crate::boundary_refinement::PixelBox;

/// The smallest region: its bounding box at least this many pixels each way.
pub const MIN_ROI_SIDE_PX: f64 = 32.0;

/// Why a region of interest is not valid for an image.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RoiError {
    #[error("{text:?} is neither a rectangle x0,y0,x1,y1 nor a polygon x,y;x,y;...: {reason}")]
    Syntax { text: String, reason: String },
    #[error("a polygon needs at least 3 vertices, got {0}")]
    TooFewVertices(usize),
    #[error("a rectangle needs x0 < x1 and y0 < y1, got {x0},{y0},{x1},{y1}")]
    EmptyRectangle { x0: f64, y0: f64, x1: f64, y1: f64 },
    #[error("vertex {index} ({x}, {y}) lies outside the {width}×{height} px image")]
    OutsideImage {
        index: usize,
        x: f64,
        y: f64,
        width: usize,
        height: usize,
    },
    #[error("edges {first} and {second} cross or touch: the polygon is not simple")]
    NotSimple { first: usize, second: usize },
    #[error(
        "the region's bounding box is {width:.1}×{height:.1} px; at least {MIN_ROI_SIDE_PX}×{MIN_ROI_SIDE_PX} is needed"
    )]
    TooSmall { width: f64, height: f64 },
}

/// A validated region of interest of an image of a given size.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionOfInterest {
    vertices: Vec<[f64; 2]>,
    bounds: PixelBox,
}

impl RegionOfInterest {
    /// The rectangle [x0, x1) × [y0, y1) in pixels.
    pub fn rectangle(
        x0: f64,
        y0: f64,
        x1: f64,
        y1: f64,
        width: usize,
        height: usize,
    ) -> Result<Self, RoiError> {
        if !(x0 < x1 && y0 < y1) {
            return Err(RoiError::EmptyRectangle { x0, y0, x1, y1 });
        }
        Self::polygon(vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]], width, height)
    }

    /// A simple polygon (either orientation) with every vertex inside the image.
    pub fn polygon(vertices: Vec<[f64; 2]>, width: usize, height: usize) -> Result<Self, RoiError> {
        if vertices.len() < 3 {
            return Err(RoiError::TooFewVertices(vertices.len()));
        }
        let (w, h) = (width as f64, height as f64);
        for (index, &[x, y]) in vertices.iter().enumerate() {
            if !((0.0..=w).contains(&x) && (0.0..=h).contains(&y)) {
                return Err(RoiError::OutsideImage {
                    index,
                    x,
                    y,
                    width,
                    height,
                });
            }
        }
        let n = vertices.len();
        let edge = |i: usize| (vertices[i], vertices[(i + 1) % n]);
        for first in 0..n {
            for second in first + 1..n {
                let adjacent = second == first + 1 || (first == 0 && second == n - 1);
                let (a, b) = edge(first);
                let (c, d) = edge(second);
                if segments_meet(a, b, c, d, adjacent) {
                    return Err(RoiError::NotSimple { first, second });
                }
            }
        }
        let min = |k: usize| vertices.iter().map(|v| v[k]).fold(f64::INFINITY, f64::min);
        let max = |k: usize| vertices.iter().map(|v| v[k]).fold(0.0, f64::max);
        let (box_w, box_h) = (max(0) - min(0), max(1) - min(1));
        if box_w < MIN_ROI_SIDE_PX || box_h < MIN_ROI_SIDE_PX {
            return Err(RoiError::TooSmall {
                width: box_w,
                height: box_h,
            });
        }
        // The pixels whose centres c can lie inside, min ≤ c < max (the crossing-number test's
        // ties): [ceil(min − ½), ceil(max − ½)).
        let first_px = |v: f64, limit: usize| ((v - 0.5).ceil().max(0.0) as usize).min(limit);
        let bounds = PixelBox {
            x0: first_px(min(0), width),
            y0: first_px(min(1), height),
            x1: first_px(max(0), width),
            y1: first_px(max(1), height),
        };
        Ok(Self { vertices, bounds })
    }

    /// Parses the text form (see the module doc) for an image of `width`×`height` px.
    pub fn parse(text: &str, width: usize, height: usize) -> Result<Self, RoiError> {
        let syntax = |reason: String| RoiError::Syntax {
            text: text.to_string(),
            reason,
        };
        let numbers = |part: &str| -> Result<Vec<f64>, RoiError> {
            part.split(',')
                .map(|v| {
                    let v = v.trim();
                    v.parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| syntax(format!("{v:?} is not a number")))
                })
                .collect()
        };
        if text.contains(';') {
            let vertices = text
                .split(';')
                .filter(|p| !p.trim().is_empty())
                .map(|p| match numbers(p)?.as_slice() {
                    &[x, y] => Ok([x, y]),
                    other => Err(syntax(format!(
                        "vertex {:?} has {} coordinates, not 2",
                        p.trim(),
                        other.len()
                    ))),
                })
                .collect::<Result<Vec<_>, _>>()?;
            Self::polygon(vertices, width, height)
        } else {
            match numbers(text)?.as_slice() {
                &[x0, y0, x1, y1] => Self::rectangle(x0, y0, x1, y1, width, height),
                other => Err(syntax(format!("{} numbers, not 4", other.len()))),
            }
        }
    }

    pub fn vertices(&self) -> &[[f64; 2]] {
        &self.vertices
    }

    /// The pixels whose centres may lie inside: the box segmentation runs on.
    pub fn bounding_box(&self) -> PixelBox {
        self.bounds
    }

    /// Whether the centre of every pixel of the bounding box is inside (an axis-aligned
    /// rectangle on whole pixels).
    pub fn fills_its_box(&self) -> bool {
        self.inside_mask().iter().all(|&m| m)
    }

    /// Over the bounding box, row-major: whether each pixel's centre is inside.
    pub fn inside_mask(&self) -> Vec<bool> {
        let b = self.bounds;
        let (w, n) = (b.width(), self.vertices.len());
        let mut mask = vec![false; w * b.height()];
        let mut crossings = Vec::with_capacity(n);
        for (row, y) in (b.y0..b.y1).enumerate() {
            let yc = y as f64 + 0.5;
            crossings.clear();
            for i in 0..n {
                let (p, q) = (self.vertices[i], self.vertices[(i + 1) % n]);
                if (p[1] > yc) != (q[1] > yc) {
                    crossings.push(p[0] + (yc - p[1]) * (q[0] - p[0]) / (q[1] - p[1]));
                }
            }
            crossings.sort_by(f64::total_cmp);
            for pair in crossings.chunks_exact(2) {
                // Pixel centres x + ½ in [pair[0], pair[1]), as the crossing-number test.
                let first = |c: f64| ((c - 0.5).ceil().max(b.x0 as f64) as usize).min(b.x1);
                let (from, to) = (first(pair[0]), first(pair[1]));
                for x in from..to {
                    mask[row * w + x - b.x0] = true;
                }
            }
        }
        mask
    }
}

/// Whether edges ab and cd of a polygon meet where they should not: anywhere for edges that
/// share no vertex; for `adjacent` edges (b = c, or a = d for the last and the first), where
/// either has no length or they fold back onto each other.
fn segments_meet(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2], adjacent: bool) -> bool {
    let cross = |o: [f64; 2], p: [f64; 2], q: [f64; 2]| {
        (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])
    };
    if adjacent {
        let (shared, p, q) = if b == c { (b, a, d) } else { (a, b, c) };
        let dot = (p[0] - shared[0]) * (q[0] - shared[0]) + (p[1] - shared[1]) * (q[1] - shared[1]);
        return p == shared || q == shared || (cross(shared, p, q) == 0.0 && dot > 0.0);
    }
    let within = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        r[0] >= p[0].min(q[0])
            && r[0] <= p[0].max(q[0])
            && r[1] >= p[1].min(q[1])
            && r[1] <= p[1].max(q[1])
    };
    let (d1, d2) = (cross(c, d, a), cross(c, d, b));
    let (d3, d4) = (cross(a, b, c), cross(a, b, d));
    (d1 * d2 < 0.0 && d3 * d4 < 0.0)
        || (d1 == 0.0 && within(c, d, a))
        || (d2 == 0.0 && within(c, d, b))
        || (d3 == 0.0 && within(a, b, c))
        || (d4 == 0.0 && within(a, b, d))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_scene::inside;

    #[test]
    fn parses_rectangles_and_polygons_and_names_what_is_wrong() {
        let rect = RegionOfInterest::parse("10, 20,110,90", 200, 100).unwrap();
        assert_eq!(
            rect.bounding_box(),
            PixelBox {
                x0: 10,
                y0: 20,
                x1: 110,
                y1: 90
            }
        );
        assert!(rect.fills_its_box());
        let poly = RegionOfInterest::parse("0,0;200,0;100,100", 200, 100).unwrap();
        assert_eq!(poly.vertices(), &[[0.0, 0.0], [200.0, 0.0], [100.0, 100.0]]);
        assert!(!poly.fills_its_box());
        let err = |text| RegionOfInterest::parse(text, 200, 100).unwrap_err();
        assert!(matches!(err("10,20,110"), RoiError::Syntax { .. }));
        assert!(matches!(err("10,x,110,90"), RoiError::Syntax { .. }));
        assert!(matches!(err("0,0;10;5,5"), RoiError::Syntax { .. }));
        assert_eq!(err("0,0;100,0"), RoiError::TooFewVertices(2));
        assert!(matches!(
            err("110,20,10,90"),
            RoiError::EmptyRectangle { .. }
        ));
        assert!(matches!(
            err("10,20,210,90"),
            RoiError::OutsideImage { index: 1, .. }
        ));
        assert!(matches!(err("10,20,30,90"), RoiError::TooSmall { .. }));
        // A bow tie: edges 0 and 2 cross.
        assert_eq!(
            err("0,0;100,100;100,0;0,100"),
            RoiError::NotSimple {
                first: 0,
                second: 2
            }
        );
        // A spike folding back onto its edge.
        assert!(matches!(
            err("0,0;100,0;50,0;50,80"),
            RoiError::NotSimple { .. }
        ));
        assert!(err("1e999,0,50,50").to_string().contains("not a number"));
    }

    #[test]
    fn the_inside_mask_is_the_crossing_number_test_of_each_pixel_centre() {
        let polygons = [
            vec![
                [3.2, 4.7],
                [90.5, 10.0],
                [60.0, 70.3],
                [80.0, 95.5],
                [10.0, 80.0],
            ],
            vec![
                [0.0, 0.0],
                [100.0, 0.0],
                [100.0, 100.0],
                [50.0, 40.0],
                [0.0, 100.0],
            ],
            vec![[20.0, 10.0], [60.0, 10.0], [60.0, 50.0], [20.0, 50.0]],
            // Edges through pixel centres.
            vec![
                [20.5, 10.5],
                [60.5, 10.5],
                [60.5, 50.5],
                [40.5, 70.5],
                [20.5, 50.5],
            ],
        ];
        for vertices in polygons {
            let roi = RegionOfInterest::polygon(vertices.clone(), 100, 100).unwrap();
            let b = roi.bounding_box();
            let mask = roi.inside_mask();
            for y in 0..100 {
                for x in 0..100 {
                    let truth = inside(&vertices, [x as f64 + 0.5, y as f64 + 0.5]);
                    let in_box = (b.x0..b.x1).contains(&x) && (b.y0..b.y1).contains(&y);
                    let found = in_box && mask[(y - b.y0) * b.width() + x - b.x0];
                    assert_eq!(found, truth, "{vertices:?} at ({x}, {y})");
                }
            }
        }
    }
}
