//! CLIP image preprocessing: resize the shortest side, centre crop, scale to [0, 1], normalise
//! with the manifest's mean and standard deviation, lay out as CHW.
//!
//! Resizing is PIL's separable convolution resampling (the one CLIP's torchvision transform
//! calls): for each output pixel a filter, widened by the scale when shrinking so that it
//! antialiases, is centred on the pixel's centre in input coordinates. It runs in floating point,
//! so results agree with PIL's 8-bit fixed-point version to within rounding.

use super::manifest::{ImageSpec, Resample};
use super::{RgbImage, ScorerError};

fn bilinear(x: f64) -> f64 {
    let x = x.abs();
    if x < 1.0 { 1.0 - x } else { 0.0 }
}

fn bicubic(x: f64) -> f64 {
    const A: f64 = -0.5;
    let x = x.abs();
    if x < 1.0 {
        ((A + 2.0) * x - (A + 3.0)) * x * x + 1.0
    } else if x < 2.0 {
        (((x - 5.0) * x + 8.0) * x - 4.0) * A
    } else {
        0.0
    }
}

/// For each output index, the first input index and the normalised weights.
fn coefficients(in_size: usize, out_size: usize, resample: Resample) -> Vec<(usize, Vec<f32>)> {
    let (filter, support): (fn(f64) -> f64, f64) = match resample {
        Resample::Bilinear => (bilinear, 1.0),
        Resample::Bicubic => (bicubic, 2.0),
    };
    let scale = in_size as f64 / out_size as f64;
    let filter_scale = scale.max(1.0);
    let support = support * filter_scale;
    (0..out_size)
        .map(|i| {
            let center = (i as f64 + 0.5) * scale;
            let lo = ((center - support + 0.5).floor().max(0.0)) as usize;
            let hi = ((center + support + 0.5).floor() as usize).min(in_size);
            let mut w: Vec<f64> = (lo..hi)
                .map(|x| filter((x as f64 - center + 0.5) / filter_scale))
                .collect();
            let sum: f64 = w.iter().sum();
            if sum != 0.0 {
                for v in &mut w {
                    *v /= sum;
                }
            }
            (lo, w.into_iter().map(|v| v as f32).collect())
        })
        .collect()
}

/// Resizes an interleaved RGB float image (values in 0..=255).
fn resize(src: &[f32], w: usize, h: usize, out_w: usize, out_h: usize, r: Resample) -> Vec<f32> {
    let horizontal = if out_w == w {
        src.to_vec()
    } else {
        let cx = coefficients(w, out_w, r);
        let mut tmp = vec![0f32; out_w * h * 3];
        for y in 0..h {
            for (ox, (lo, ws)) in cx.iter().enumerate() {
                let mut acc = [0f32; 3];
                for (k, &wt) in ws.iter().enumerate() {
                    let p = (y * w + lo + k) * 3;
                    for c in 0..3 {
                        acc[c] += wt * src[p + c];
                    }
                }
                let q = (y * out_w + ox) * 3;
                tmp[q..q + 3].copy_from_slice(&acc);
            }
        }
        tmp
    };
    if out_h == h {
        return horizontal;
    }
    let cy = coefficients(h, out_h, r);
    let mut out = vec![0f32; out_w * out_h * 3];
    for (oy, (lo, ws)) in cy.iter().enumerate() {
        for x in 0..out_w {
            let mut acc = [0f32; 3];
            for (k, &wt) in ws.iter().enumerate() {
                let p = ((lo + k) * out_w + x) * 3;
                for c in 0..3 {
                    acc[c] += wt * horizontal[p + c];
                }
            }
            let q = (oy * out_w + x) * 3;
            out[q..q + 3].copy_from_slice(&acc);
        }
    }
    out
}

/// Preprocesses one image into `size * size * 3` CHW floats, appended to `out`.
pub fn preprocess_into(
    image: &RgbImage,
    spec: &ImageSpec,
    resize_px: u32,
    out: &mut Vec<f32>,
) -> Result<(), ScorerError> {
    let (w, h) = (image.width as usize, image.height as usize);
    if w == 0 || h == 0 || image.pixels.len() != w * h * 3 {
        return Err(ScorerError::BadImage {
            message: format!(
                "{}x{} image with {} bytes (expected {} RGB bytes)",
                w,
                h,
                image.pixels.len(),
                w * h * 3
            ),
        });
    }
    // The shortest side becomes `resize_px`, keeping the aspect ratio (torchvision's Resize).
    let short = w.min(h) as f64;
    let s = resize_px as f64 / short;
    let (rw, rh) = if w <= h {
        (
            resize_px as usize,
            ((h as f64 * s).round() as usize).max(resize_px as usize),
        )
    } else {
        (
            ((w as f64 * s).round() as usize).max(resize_px as usize),
            resize_px as usize,
        )
    };
    let src: Vec<f32> = image.pixels.iter().map(|&b| b as f32).collect();
    let resized = resize(&src, w, h, rw, rh, spec.resample);
    let size = spec.size as usize;
    // torchvision's CenterCrop rounds the offset to the nearest pixel.
    let top = ((rh as f64 - size as f64) / 2.0).round() as usize;
    let left = ((rw as f64 - size as f64) / 2.0).round() as usize;
    let start = out.len();
    out.resize(start + 3 * size * size, 0.0);
    let dst = &mut out[start..];
    for c in 0..3 {
        let (m, sd) = (spec.mean[c], spec.std[c]);
        for y in 0..size {
            for x in 0..size {
                let v = resized[((top + y) * rw + left + x) * 3 + c];
                // PIL rounds and clips to 8 bits after resampling; do the same so that an
                // overshooting bicubic kernel gives the values a PIL-based pipeline gives.
                let v = v.round().clamp(0.0, 255.0) / 255.0;
                dst[c * size * size + y * size + x] = (v - m) / sd;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn spec(size: u32, r: Resample) -> ImageSpec {
        ImageSpec {
            onnx: PathBuf::new(),
            input: String::new(),
            output: String::new(),
            size,
            resize: None,
            resample: r,
            mean: [0.0; 3],
            std: [1.0; 3],
        }
    }

    #[test]
    fn identity_when_sizes_match() {
        let img = RgbImage {
            width: 4,
            height: 4,
            pixels: (0..48).map(|i| (i * 5) as u8).collect(),
        };
        let mut out = Vec::new();
        preprocess_into(&img, &spec(4, Resample::Bicubic), 4, &mut out).expect("ok");
        // CHW: red channel first.
        assert!((out[0] - 0.0).abs() < 1e-6);
        assert!((out[1] - 15.0 / 255.0).abs() < 1e-6);
        assert!((out[16] - 5.0 / 255.0).abs() < 1e-6);
    }

    #[test]
    fn constant_image_stays_constant_and_crop_is_centred() {
        let img = RgbImage {
            width: 300,
            height: 200,
            pixels: [10u8, 200, 90].repeat(300 * 200),
        };
        for r in [Resample::Bilinear, Resample::Bicubic] {
            let mut out = Vec::new();
            preprocess_into(&img, &spec(64, r), 80, &mut out).expect("ok");
            assert_eq!(out.len(), 3 * 64 * 64);
            assert!(out[..4096].iter().all(|v| (v - 10.0 / 255.0).abs() < 1e-5));
            assert!(
                out[4096..8192]
                    .iter()
                    .all(|v| (v - 200.0 / 255.0).abs() < 1e-5)
            );
        }
        let bad = RgbImage {
            width: 3,
            height: 3,
            pixels: vec![0; 5],
        };
        assert!(preprocess_into(&bad, &spec(4, Resample::Bilinear), 4, &mut Vec::new()).is_err());
    }

    #[test]
    fn halving_with_bilinear_averages_neighbours() {
        // A 2x downscale with PIL's bilinear filter weights the 4 nearest input columns
        // 1/8, 3/8, 3/8, 1/8.
        let row: Vec<f32> = [0.0, 0.0, 80.0, 80.0, 0.0, 0.0, 80.0, 80.0]
            .iter()
            .flat_map(|&v| [v, v, v])
            .collect();
        let out = resize(&row, 8, 1, 4, 1, Resample::Bilinear);
        assert!(
            (out[3] - (0.0 / 8.0 + 80.0 * 3.0 / 8.0 + 80.0 * 3.0 / 8.0 + 0.0)).abs() < 1e-4,
            "{out:?}"
        );
    }
}
