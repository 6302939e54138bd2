//! File input and output: images in, atomic writes out.
//!
//! Every output is written to a temporary file in its destination folder and renamed over the
//! destination, so a reader never sees half a file and an interrupted run leaves the old one.

use std::io::Write;
use std::path::Path;

use image::{ImageEncoder, RgbImage};

use crate::error::{Error, Result};

/// The folder holding `path` (`.` for a bare file name).
pub fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// Creates `dir` and its parents.
pub fn create_folder(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(Error::io("creating folder", dir))
}

/// Removes the file at `path`; nothing to do when there is none.
pub fn remove_if_exists(path: &Path) -> Result<()> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(Error::io("removing", path)(e)),
        _ => Ok(()),
    }
}

/// Writes `bytes` to `path` atomically, creating the parent folder.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = folder_of(path);
    create_folder(dir)?;
    let mut file = tempfile::NamedTempFile::new_in(dir)
        .map_err(Error::io("creating a temporary file in", dir))?;
    file.write_all(bytes).map_err(Error::io("writing", path))?;
    // A temporary file is created private (0600); an output is an ordinary file (0644).
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        file.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))
            .map_err(Error::io("setting the permissions of", path))?;
    }
    file.as_file()
        .sync_all()
        .map_err(Error::io("flushing", path))?;
    file.persist(path)
        .map_err(|e| e.error)
        .map_err(Error::io("renaming the temporary file to", path))?;
    Ok(())
}

/// PNG bytes of an 8-bit image.
pub fn png_bytes(image: &image::DynamicImage) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(
            image.as_bytes(),
            image.width(),
            image.height(),
            image.color().into(),
        )
        .map_err(|source| Error::Encode {
            what: "PNG",
            source,
        })?;
    Ok(out)
}

/// PNG bytes of an RGB image.
pub fn rgb_png_bytes(image: &RgbImage) -> Result<Vec<u8>> {
    png_bytes(&image::DynamicImage::ImageRgb8(image.clone()))
}

/// PNG bytes of a grey image.
pub fn gray_png_bytes(image: &image::GrayImage) -> Result<Vec<u8>> {
    png_bytes(&image::DynamicImage::ImageLuma8(image.clone()))
}

/// JPEG bytes of an RGB image at `quality` (1–100).
pub fn jpeg_bytes(image: &RgbImage, quality: u8) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut bytes, quality)
        .encode_image(image)
        .map_err(|source| Error::Encode {
            what: "JPEG",
            source,
        })?;
    Ok(bytes)
}

/// Writes an RGB image as PNG, atomically.
pub fn write_png(path: &Path, image: &RgbImage) -> Result<()> {
    write_atomic(path, &rgb_png_bytes(image)?)
}

/// Reads a file's bytes.
pub fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(Error::io("reading", path))
}

/// Reads a text file.
pub fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(Error::io("reading", path))
}

/// How large an image file may be. Checked on the file's header before anything is decoded, so
/// a file claiming a huge size allocates nothing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ImageLimits {
    pub max_pixels: u64,
}

impl ImageLimits {
    /// 50 Mpx, e.g. 8660×5773: about twice a modern phone's photo. The README's "Limits" says
    /// what the recognizer needs at this size.
    pub const DEFAULT_MAX_PIXELS: u64 = 50_000_000;
}

impl Default for ImageLimits {
    fn default() -> Self {
        Self {
            max_pixels: Self::DEFAULT_MAX_PIXELS,
        }
    }
}

/// Decodes an image file's bytes (PNG or JPEG) within `limits`; `path` and `what` name it in
/// any error.
pub fn decode_image(
    bytes: &[u8],
    path: &Path,
    what: &'static str,
    limits: ImageLimits,
) -> Result<image::DynamicImage> {
    let image_error = |source| Error::Image {
        path: path.to_path_buf(),
        what,
        source,
    };
    let reader = || {
        image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| image_error(image::ImageError::IoError(e)))
    };
    let (width, height) = reader()?.into_dimensions().map_err(image_error)?;
    if u64::from(width) * u64::from(height) > limits.max_pixels {
        return Err(Error::ImageTooLarge {
            path: path.to_path_buf(),
            what,
            width,
            height,
            max_pixels: limits.max_pixels,
        });
    }
    let mut decoder_limits = image::Limits::default();
    decoder_limits.max_image_width = Some(width);
    decoder_limits.max_image_height = Some(height);
    // The decoded buffer (at most 16-bit RGBA) and the decoder's own working memory.
    decoder_limits.max_alloc = Some(limits.max_pixels.saturating_mul(16));
    let mut reader = reader()?;
    reader.limits(decoder_limits);
    reader.decode().map_err(image_error)
}

/// Reads an image file as 8-bit RGB within the default [`ImageLimits`], with the file named in
/// any error.
pub fn read_rgb(path: &Path) -> Result<RgbImage> {
    read_rgb_within(path, ImageLimits::default())
}

/// Reads an image file as 8-bit RGB within `limits`.
pub fn read_rgb_within(path: &Path, limits: ImageLimits) -> Result<RgbImage> {
    Ok(decode_image(&read_bytes(path)?, path, "image", limits)?.to_rgb8())
}

/// Reads a JSON file as `T`; `what` names `T` in the error ("a sample annotation").
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path, what: &'static str) -> Result<T> {
    parse_json(&read_text(path)?, path, what)
}

/// Parses the JSON text of the file `path` as `T`; `what` names `T` in the error.
pub fn parse_json<T: serde::de::DeserializeOwned>(
    text: &str,
    path: &Path,
    what: &'static str,
) -> Result<T> {
    serde_json::from_str(text).map_err(|source| Error::Json {
        path: path.to_path_buf(),
        what,
        source,
    })
}

/// A value as pretty JSON with a final newline.
pub fn json_bytes(value: &impl serde::Serialize) -> Result<Vec<u8>> {
    let mut text = serde_json::to_string_pretty(value).map_err(|source| Error::Serialize {
        what: "JSON",
        source,
    })?;
    text.push('\n');
    Ok(text.into_bytes())
}

/// Writes a value as pretty JSON, atomically.
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<()> {
    write_atomic(path, &json_bytes(value)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_atomic_write_replaces_the_file_whole_and_leaves_it_readable_by_all() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub/out.json");
        write_atomic(&path, b"first").unwrap();
        write_atomic(&path, b"second").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        // Only the file itself is left: no temporary beside it.
        assert_eq!(
            std::fs::read_dir(path.parent().unwrap()).unwrap().count(),
            1
        );
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(&path).unwrap().permissions().mode();
            assert_eq!(mode & 0o777, 0o644);
        }
    }

    #[test]
    fn an_image_over_the_pixel_limit_is_refused_from_its_header() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("wide.png");
        write_png(&path, &RgbImage::new(40, 25)).unwrap();
        let at_limit = ImageLimits { max_pixels: 1000 };
        assert_eq!(
            read_rgb_within(&path, at_limit).unwrap().dimensions(),
            (40, 25)
        );
        let e = read_rgb_within(&path, ImageLimits { max_pixels: 999 }).unwrap_err();
        let text = e.to_string();
        assert!(
            text.contains("wide.png") && text.contains("40×25"),
            "{text}"
        );
        assert!(
            text.contains("1000 pixels") && text.contains("999"),
            "{text}"
        );
        // A PNG header claiming 100 000 × 100 000 pixels over a few bytes of data: refused
        // before any allocation of its size.
        let mut header = png_bytes(&image::DynamicImage::ImageRgb8(RgbImage::new(1, 1))).unwrap();
        header[16..20].copy_from_slice(&100_000u32.to_be_bytes());
        header[20..24].copy_from_slice(&100_000u32.to_be_bytes());
        let crc = crc32fast::hash(&header[12..29]);
        header[29..33].copy_from_slice(&crc.to_be_bytes());
        let e = decode_image(&header, &path, "image", ImageLimits::default()).unwrap_err();
        assert!(
            matches!(e, Error::ImageTooLarge { width: 100_000, .. }),
            "{e}"
        );
    }

    #[test]
    fn a_file_that_is_not_an_image_is_an_error_naming_it() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.png");
        std::fs::write(&path, b"not a png").unwrap();
        let e = read_rgb(&path).unwrap_err();
        assert!(
            e.to_string().contains("bad.png is not a readable image"),
            "{e}"
        );
    }
}
