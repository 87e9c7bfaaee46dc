//! An 8-bit RGB image and its PNG encoding.

use std::path::Path;

use crate::error::SimError;

/// An 8-bit sRGB image, rows top to bottom, pixels left to right, three bytes per pixel.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RgbImage {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// `width * height * 3` bytes.
    pub pixels: Vec<u8>,
}

impl RgbImage {
    /// An image filled with one colour.
    pub fn filled(width: u32, height: u32, color: [u8; 3]) -> Self {
        let pixels = color.repeat(width as usize * height as usize);
        RgbImage {
            width,
            height,
            pixels,
        }
    }

    /// The colour at column `x`, row `y` (row 0 at the top), or `None` outside the image.
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 3]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = 3 * (y as usize * self.width as usize + x as usize);
        Some([self.pixels[i], self.pixels[i + 1], self.pixels[i + 2]])
    }

    /// The image encoded as PNG (8-bit RGB, no interlacing, fixed compression settings, so the
    /// same pixels always give the same bytes).
    pub fn to_png(&self) -> Result<Vec<u8>, SimError> {
        let err = |source| SimError::Png {
            width: self.width,
            height: self.height,
            source,
        };
        let expected = 3 * self.width as usize * self.height as usize;
        if self.pixels.len() != expected {
            return Err(SimError::PixelBuffer {
                width: self.width,
                height: self.height,
                len: self.pixels.len(),
                expected,
            });
        }
        let mut out = Vec::new();
        {
            let mut encoder = png::Encoder::new(&mut out, self.width, self.height);
            encoder.set_color(png::ColorType::Rgb);
            encoder.set_depth(png::BitDepth::Eight);
            encoder.set_compression(png::Compression::Balanced);
            encoder.set_filter(png::Filter::Adaptive);
            let mut writer = encoder.write_header().map_err(err)?;
            writer.write_image_data(&self.pixels).map_err(err)?;
            writer.finish().map_err(err)?;
        }
        Ok(out)
    }

    /// Writes the image as a PNG file: to a temporary name in the same folder first, renamed
    /// when complete, so that a reader never sees half a file.
    pub fn write_png(&self, path: &Path) -> Result<(), SimError> {
        let bytes = self.to_png()?;
        Ok(atomicio::write(path, &bytes)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_round_trip_through_the_decoder() {
        let mut img = RgbImage::filled(5, 3, [10, 20, 30]);
        img.pixels[3 * 7] = 200;
        let bytes = img.to_png().unwrap();
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (5, 3));
        assert_eq!(&buf[..info.buffer_size()], &img.pixels[..]);
    }

    #[test]
    fn a_short_pixel_buffer_is_an_error() {
        let img = RgbImage {
            width: 4,
            height: 4,
            pixels: vec![0; 5],
        };
        assert!(
            img.to_png()
                .unwrap_err()
                .to_string()
                .contains("expected 48")
        );
    }

    #[test]
    fn writing_is_atomic_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.png");
        RgbImage::filled(2, 2, [1, 2, 3]).write_png(&path).unwrap();
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("a.png")]);
    }
}
