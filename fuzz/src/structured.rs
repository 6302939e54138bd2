//! Structure-aware cases, built with `arbitrary` from random bytes (the approach of
//! `cargo fuzz`'s structured fuzzing, Rust Fuzz Book ch. 2.3): small images drawn and encoded
//! as PNG or JPEG, image headers that claim sizes near and past the decoder's limit, and
//! JSON/TOML/YAML documents whose tree is edited (a node replaced by a random value, a key dropped,
//! an element repeated) so the result still parses and reaches the reader's validation.
//!
//! Cost: an image case draws and encodes at most 64×64 px; a header case encodes 1×1 px; a
//! tree case parses and prints its entry once, O(L).

use arbitrary::{Arbitrary, Unstructured};
use image::{DynamicImage, RgbImage};
use serde_json::Value;

use crate::targets::Format;

/// A structure-aware case for a target of `format` from `entry` (a corpus entry), or `None`
/// when the bytes run out or the entry does not parse (the caller then mutates bytes).
pub fn case(
    u: &mut Unstructured,
    format: Format,
    entry: &[u8],
    dictionary: &[&str],
) -> Option<Vec<u8>> {
    match format {
        Format::Image => match u.int_in_range(0..=49u8).ok()? {
            0 => huge_header(u).ok(),
            _ => small_image(u).ok(),
        },
        Format::Json => {
            let mut value: Value = serde_json::from_slice(entry).ok()?;
            edit_tree(u, &mut value, dictionary).ok()?;
            match bool::arbitrary(u).ok()? {
                true => serde_json::to_vec_pretty(&value).ok(),
                false => serde_json::to_vec(&value).ok(),
            }
        }
        Format::Yaml => {
            let mut value: Value = serde_yaml_ng::from_slice(entry).ok()?;
            edit_tree(u, &mut value, dictionary).ok()?;
            match bool::arbitrary(u).ok()? {
                true => serde_yaml_ng::to_string(&value)
                    .ok()
                    .map(String::into_bytes),
                // JSON is YAML's flow style.
                false => serde_json::to_vec(&value).ok(),
            }
        }
        Format::Toml => {
            let mut value: Value = toml::from_str(std::str::from_utf8(entry).ok()?).ok()?;
            edit_tree(u, &mut value, dictionary).ok()?;
            toml::to_string(&value).ok().map(String::into_bytes)
        }
    }
}

/// How an image's pixels are stored in its file.
#[derive(Debug, Clone, Copy, Arbitrary)]
enum PixelType {
    Rgb8,
    Rgba8,
    Luma8,
    LumaA8,
    Rgb16,
    Luma16,
}

#[derive(Debug, Clone, Copy, Arbitrary)]
enum Encoding {
    Png,
    Jpeg { quality: u8 },
}

/// A small image: a background, maybe a filled polygon on it, noise.
#[derive(Debug, Arbitrary)]
struct SmallImage {
    width: u8,
    height: u8,
    background: [u8; 3],
    garment: Option<Polygon>,
    noise: u8,
    pixel: PixelType,
    encoding: Encoding,
}

/// A polygon in coordinates scaled to the image (0–255 across each side).
#[derive(Debug, Arbitrary)]
struct Polygon {
    colour: [u8; 3],
    corners: [(u8, u8); 6],
}

impl Polygon {
    /// Whether the pixel centre (x, y) of a `width`×`height` image is inside (even-odd rule).
    fn contains(&self, x: u32, y: u32, width: u32, height: u32) -> bool {
        let px = (f64::from(x) + 0.5) / f64::from(width) * 255.0;
        let py = (f64::from(y) + 0.5) / f64::from(height) * 255.0;
        let n = self.corners.len();
        (0..n)
            .filter(|&i| {
                let (ax, ay) = self.corners[i];
                let (bx, by) = self.corners[(i + 1) % n];
                let (ax, ay, bx, by) = (f64::from(ax), f64::from(ay), f64::from(bx), f64::from(by));
                (ay > py) != (by > py) && px < ax + (py - ay) / (by - ay) * (bx - ax)
            })
            .count()
            % 2
            == 1
    }
}

/// A drawn image of 1–64 px a side, encoded.
fn small_image(u: &mut Unstructured) -> arbitrary::Result<Vec<u8>> {
    let spec = SmallImage::arbitrary(u)?;
    let (width, height) = (
        u32::from(spec.width % 64) + 1,
        u32::from(spec.height % 64) + 1,
    );
    let mut noise = u
        .bytes(usize::from(spec.noise))
        .unwrap_or_default()
        .iter()
        .cycle();
    let rgb = RgbImage::from_fn(width, height, |x, y| {
        let base = match &spec.garment {
            Some(p) if p.contains(x, y, width, height) => p.colour,
            _ => spec.background,
        };
        let n = noise.next().copied().unwrap_or(0) / 8;
        image::Rgb(base.map(|c| c.wrapping_add(n)))
    });
    encode(&DynamicImage::ImageRgb8(rgb), spec.pixel, spec.encoding)
}

fn encode(
    image: &DynamicImage,
    pixel: PixelType,
    encoding: Encoding,
) -> arbitrary::Result<Vec<u8>> {
    let bytes = match encoding {
        Encoding::Jpeg { quality } => {
            harness::files::jpeg_bytes(&image.to_rgb8(), quality.clamp(1, 100))
        }
        Encoding::Png => harness::files::png_bytes(&match pixel {
            PixelType::Rgb8 => image.clone(),
            PixelType::Rgba8 => DynamicImage::ImageRgba8(image.to_rgba8()),
            PixelType::Luma8 => DynamicImage::ImageLuma8(image.to_luma8()),
            PixelType::LumaA8 => DynamicImage::ImageLumaA8(image.to_luma_alpha8()),
            PixelType::Rgb16 => DynamicImage::ImageRgb16(image.to_rgb16()),
            PixelType::Luma16 => DynamicImage::ImageLuma16(image.to_luma16()),
        }),
    };
    bytes.map_err(|_| arbitrary::Error::IncorrectFormat)
}

/// Sizes around the decoder's allocation limit (50 Mpx of the widest pixel) and past every
/// bound: the largest JPEG side, 10¹⁰ px, 2³² − 1 on one side.
const HEADER_SIZES: [(u32, u32); 8] = [
    (7072, 7072),
    (8000, 6400),
    (10_000, 5_000),
    (20_000, 20_000),
    (65_535, 65_535),
    (100_000, 100_000),
    (u32::MAX, 1),
    (1, u32::MAX),
];

/// A 1×1 image whose header claims a size from [`HEADER_SIZES`] (JPEG sides capped at 65 535).
fn huge_header(u: &mut Unstructured) -> arbitrary::Result<Vec<u8>> {
    let (width, height) = *u.choose(&HEADER_SIZES)?;
    header_claiming(
        width,
        height,
        PixelType::arbitrary(u)?,
        Encoding::arbitrary(u)?,
    )
}

/// A 1×1 image of `pixel` and `encoding` whose header claims `width`×`height`.
fn header_claiming(
    width: u32,
    height: u32,
    pixel: PixelType,
    encoding: Encoding,
) -> arbitrary::Result<Vec<u8>> {
    let one = DynamicImage::ImageRgb8(RgbImage::new(1, 1));
    let mut bytes = encode(&one, pixel, encoding)?;
    match encoding {
        Encoding::Png => {
            bytes[16..20].copy_from_slice(&width.to_be_bytes());
            bytes[20..24].copy_from_slice(&height.to_be_bytes());
            crate::mutation::fix_png_crcs(&mut bytes);
        }
        Encoding::Jpeg { .. } => {
            // The baseline frame header: FF C0, length (2), precision (1), height, width.
            let sof = bytes
                .windows(2)
                .position(|w| w == [0xFF, 0xC0])
                .ok_or(arbitrary::Error::IncorrectFormat)?;
            let side = |v: u32| u16::try_from(v).unwrap_or(u16::MAX).to_be_bytes();
            bytes[sof + 5..sof + 7].copy_from_slice(&side(height));
            bytes[sof + 7..sof + 9].copy_from_slice(&side(width));
        }
    }
    Ok(bytes)
}

/// The number of nodes of a tree (itself included).
fn node_count(value: &Value) -> usize {
    1 + match value {
        Value::Array(items) => items.iter().map(node_count).sum(),
        Value::Object(map) => map.values().map(node_count).sum(),
        _ => 0,
    }
}

/// The `index`-th node in pre-order.
fn node_mut(value: &mut Value, index: usize) -> Option<&mut Value> {
    if index == 0 {
        return Some(value);
    }
    let mut index = index - 1;
    let children: Box<dyn Iterator<Item = &mut Value>> = match value {
        Value::Array(items) => Box::new(items.iter_mut()),
        Value::Object(map) => Box::new(map.values_mut()),
        _ => return None,
    };
    for child in children {
        let n = node_count(child);
        if index < n {
            return node_mut(child, index);
        }
        index -= n;
    }
    None
}

/// One edit of a random node: replaced by a random value, a key of its removed, its first
/// element repeated, or a number nudged to the edge of its type.
fn edit_tree(
    u: &mut Unstructured,
    value: &mut Value,
    dictionary: &[&str],
) -> arbitrary::Result<()> {
    let index = u.choose_index(node_count(value))?;
    let node = node_mut(value, index).ok_or(arbitrary::Error::IncorrectFormat)?;
    match (u.int_in_range(0..=3u8)?, &mut *node) {
        (1, Value::Object(map)) if !map.is_empty() => {
            let key = map.keys().nth(u.choose_index(map.len())?).cloned();
            key.map(|k| map.remove(&k));
        }
        (2, Value::Array(items)) if !items.is_empty() => {
            let copies = u.int_in_range(1..=64)?;
            let first = items[0].clone();
            items.extend(std::iter::repeat_n(first, copies));
        }
        (3, Value::Number(_)) => *node = random_number(u)?,
        _ => *node = random_value(u, dictionary, 3)?,
    }
    Ok(())
}

/// Numbers at the edges: zero, signs, the integer widths' ends, the float range's ends.
fn random_number(u: &mut Unstructured) -> arbitrary::Result<Value> {
    let edges = [
        Value::from(0),
        Value::from(-1),
        Value::from(u64::MAX),
        Value::from(i64::MIN),
        Value::from(u64::from(u32::MAX) + 1),
        Value::from(f64::MAX),
        Value::from(f64::MIN_POSITIVE),
        Value::from(5e-324),
        Value::from(-0.0),
        Value::from(0.5),
    ];
    Ok(match u.int_in_range(0..=2u8)? {
        0 => u.choose(&edges)?.clone(),
        1 => Value::from(i64::arbitrary(u)?),
        _ => serde_json::Number::from_f64(f64::arbitrary(u)?).map_or(Value::Null, Value::Number),
    })
}

/// A random JSON value at most `depth` levels deep, its keys and strings often dictionary tokens.
fn random_value(u: &mut Unstructured, dictionary: &[&str], depth: u8) -> arbitrary::Result<Value> {
    let word = |u: &mut Unstructured| -> arbitrary::Result<String> {
        let keys: Vec<&str> = dictionary
            .iter()
            .filter_map(|t| t.strip_prefix('"').and_then(|t| t.strip_suffix('"')))
            .collect();
        match bool::arbitrary(u)? && !keys.is_empty() {
            true => Ok(u.choose(&keys)?.to_string()),
            false => String::arbitrary(u),
        }
    };
    let kinds = if depth == 0 { 4 } else { 6 };
    Ok(match u.choose_index(kinds)? {
        0 => Value::Null,
        1 => Value::Bool(bool::arbitrary(u)?),
        2 => random_number(u)?,
        3 => Value::String(word(u)?),
        4 => Value::Array(
            (0..u.int_in_range(0..=4)?)
                .map(|_| random_value(u, dictionary, depth - 1))
                .collect::<arbitrary::Result<_>>()?,
        ),
        _ => Value::Object(
            (0..u.int_in_range(0..=4)?)
                .map(|_| Ok((word(u)?, random_value(u, dictionary, depth - 1)?)))
                .collect::<arbitrary::Result<_>>()?,
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_polygon_contains_the_centre_of_a_square_and_not_its_outside() {
        let square = Polygon {
            colour: [0; 3],
            corners: [
                (64, 64),
                (192, 64),
                (192, 192),
                (64, 192),
                (64, 192),
                (64, 192),
            ],
        };
        assert!(square.contains(5, 5, 10, 10));
        assert!(!square.contains(0, 0, 10, 10));
        assert!(!square.contains(9, 5, 10, 10));
    }

    #[test]
    fn node_mut_visits_every_node_of_a_tree_in_pre_order() {
        let mut v = serde_json::json!({"a": [1, {"b": 2}], "c": 3});
        let n = node_count(&v);
        assert_eq!(n, 6);
        let leaves: Vec<Value> = (0..n)
            .filter_map(|i| node_mut(&mut v, i).filter(|x| x.is_number()).cloned())
            .collect();
        assert_eq!(leaves, [1, 2, 3].map(Value::from));
        assert!(node_mut(&mut v, n).is_none());
    }

    #[test]
    fn an_edited_yaml_tree_is_yaml_again_in_block_or_flow_style() {
        let original: Value = serde_yaml_ng::from_slice(crate::seeds::CTU[0]).unwrap();
        let (mut edited, mut changed) = (0, 0);
        for seed in 0..200u8 {
            let bytes: Vec<u8> = (0..512u32)
                .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8 ^ seed.wrapping_mul(31))
                .collect();
            let mut u = Unstructured::new(&bytes);
            let entry = crate::seeds::CTU[0];
            let Some(case) = case(&mut u, Format::Yaml, entry, crate::dictionary::CTU) else {
                continue;
            };
            edited += 1;
            let value: Value = serde_yaml_ng::from_slice(&case).unwrap();
            changed += usize::from(value != original);
        }
        assert!(edited > 100, "{edited} of 200 edited");
        assert!(changed > edited / 2, "{changed} of {edited} changed");
    }

    #[test]
    fn a_header_claims_its_size_and_the_decoder_refuses_one_past_the_limit() {
        for (width, height) in HEADER_SIZES {
            for encoding in [Encoding::Png, Encoding::Jpeg { quality: 90 }] {
                let bytes = header_claiming(width, height, PixelType::Rgb8, encoding).unwrap();
                let reader = image::ImageReader::new(std::io::Cursor::new(&bytes))
                    .with_guessed_format()
                    .unwrap();
                let claimed = match encoding {
                    Encoding::Png => (width, height),
                    Encoding::Jpeg { .. } => (width.min(65_535), height.min(65_535)),
                };
                let pixels = u64::from(claimed.0) * u64::from(claimed.1);
                let too_large = pixels > harness::files::ImageLimits::DEFAULT_MAX_PIXELS;
                match reader.into_dimensions() {
                    Ok(size) => assert_eq!(size, claimed),
                    // The PNG decoder may refuse the header itself.
                    Err(e) => assert!(too_large && matches!(e, image::ImageError::Limits(_))),
                }
                if too_large {
                    let e = crate::targets::decode_rgb(&bytes).unwrap_err();
                    assert!(
                        matches!(
                            e,
                            harness::error::Error::ImageTooLarge { .. }
                                | harness::error::Error::Image { .. }
                        ),
                        "{claimed:?}: {e}"
                    );
                }
            }
        }
    }
}
