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

/// Reads an image file as 8-bit RGB, with the file named in any error.
pub fn read_rgb(path: &Path) -> Result<RgbImage> {
    let bytes = read_bytes(path)?;
    decode_rgb(&bytes).map_err(|source| Error::Image {
        path: path.to_path_buf(),
        what: "image",
        source,
    })
}

/// The most a decoder may allocate for one image, bytes: a 50 Mpx image of the widest pixel
/// type (RGBA, 16 bits per channel), so a header that claims more is an error before any pixel
/// buffer exists.
pub const MAX_DECODE_ALLOC_BYTES: u64 = 50_000_000 * 8;

/// Decodes PNG or JPEG bytes (the format guessed from the content) as 8-bit RGB, with the
/// decoder's allocations bounded by [`MAX_DECODE_ALLOC_BYTES`].
pub fn decode_rgb(bytes: &[u8]) -> std::result::Result<RgbImage, image::ImageError> {
    let mut limits = image::Limits::default();
    limits.max_alloc = Some(MAX_DECODE_ALLOC_BYTES);
    let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes)).with_guessed_format()?;
    reader.limits(limits);
    Ok(reader.decode()?.to_rgb8())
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
    fn a_header_claiming_more_pixels_than_the_limit_is_an_error_before_decoding() {
        // A valid 1×1 grey PNG whose IHDR (CRC fixed) claims 100000×100000: 10¹⁰ bytes.
        let mut png = png_bytes(&image::DynamicImage::ImageLuma8(image::GrayImage::new(
            1, 1,
        )))
        .unwrap();
        png[16..20].copy_from_slice(&100_000u32.to_be_bytes());
        png[20..24].copy_from_slice(&100_000u32.to_be_bytes());
        let crc = crc32fast::hash(&png[12..29]);
        png[29..33].copy_from_slice(&crc.to_be_bytes());
        let e = decode_rgb(&png).unwrap_err();
        assert!(matches!(e, image::ImageError::Limits(_)), "{e}");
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
