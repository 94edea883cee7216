//! `facade rectify`: a photo taken from the street becomes a fronto-parallel view of the facade,
//! automatically from its lines or from four corners.
//!
//! `--json` prints one line: `{"image", "width", "height", "out_width", "out_height",
//! "homography": [9 numbers, row-major, input pixels -> output pixels, pixel centres at +0.5],
//! "ms", "unchanged", "method", "focal_px", "focal_source", "segments", "vertical_lines",
//! "horizontal_lines", "notes", "out"}`. `ms` is deciding the map plus resampling, decoding and
//! encoding excluded.

use std::path::PathBuf;

use anyhow::Context as _;

use facade_split::rectify::{FocalSource, Method};

use crate::cli::BadInput;
use crate::service::{self, RectifyRequest};

/// Arguments of `facade rectify`.
#[derive(clap::Args, Debug, Clone)]
pub struct RectifyArgs {
    /// The photo (PNG or JPEG).
    pub photo: PathBuf,
    /// The rectified photo to write (PNG) [default: beside the photo, STEM.rectified.png].
    #[arg(long, short, value_name = "RECT.png")]
    pub out: Option<PathBuf>,
    /// Print the result as one JSON line on stdout.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub how: RectifyHow,
    /// Replace an existing output.
    #[arg(long)]
    pub force: bool,
}

/// How to rectify: the flags shared by `rectify`, `new` and `build`.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct RectifyHow {
    /// The facade's corners in the photo, in pixels, any order: x1,y1,x2,y2,x3,y3,x4,y4
    /// (overrides the automatic rectification).
    #[arg(long, value_name = "X1,Y1,...,X4,Y4", value_parser = parse_corners, allow_hyphen_values = true)]
    pub corners: Option<Corners>,
    /// The camera's focal length in pixels, when known (otherwise from the photo's EXIF
    /// 35 mm equivalent, else estimated from its lines, else assumed to be its longer side).
    #[arg(long, value_name = "PX", conflicts_with = "corners")]
    pub focal_px: Option<f64>,
    /// What to keep: `facade`, the whole extent of the facade's lines (corners the photo does
    /// not cover repeat its edge; the default), or `inscribed`, the largest rectangle the
    /// photo covers.
    #[arg(long, value_enum, conflicts_with = "corners")]
    pub crop: Option<CropArg>,
}

/// `--crop`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CropArg {
    #[default]
    Facade,
    Inscribed,
}

/// Four corners.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Corners(pub [(f64, f64); 4]);

/// Parses eight comma-separated finite numbers.
pub fn parse_corners(s: &str) -> Result<Corners, String> {
    let values: Vec<f64> = s
        .split(',')
        .map(|v| {
            v.trim()
                .parse::<f64>()
                .map_err(|_| format!("{:?} is not a number", v.trim()))
        })
        .collect::<Result<_, _>>()?;
    if values.len() != 8 {
        return Err(format!(
            "expected 8 numbers x1,y1,x2,y2,x3,y3,x4,y4, got {}",
            values.len()
        ));
    }
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        return Err(format!(
            "corner coordinates must be finite, got {}",
            facade_core::Num(*v)
        ));
    }
    Ok(Corners([
        (values[0], values[1]),
        (values[2], values[3]),
        (values[4], values[5]),
        (values[6], values[7]),
    ]))
}

impl RectifyHow {
    /// The request these flags make.
    pub fn request(&self) -> Result<RectifyRequest, BadInput> {
        if let Some(f) = self.focal_px
            && !(f.is_finite() && (1.0..=1e6).contains(&f))
        {
            return Err(BadInput(format!(
                "--focal-px must be between 1 and 1000000 pixels, got {}",
                facade_core::Num(f)
            )));
        }
        Ok(match self.corners {
            Some(Corners(c)) => RectifyRequest::Corners(c),
            None => RectifyRequest::Automatic {
                focal_px: self.focal_px,
                crop: match self.crop.unwrap_or_default() {
                    CropArg::Facade => facade_split::rectify::Crop::Facade,
                    CropArg::Inscribed => facade_split::rectify::Crop::Inscribed,
                },
            },
        })
    }
}

/// The rectification `new` and `build` do: none, unless `--rectify` or `--corners`.
pub fn rectify_plan(rectify: bool, how: &RectifyHow) -> Result<Option<RectifyRequest>, BadInput> {
    if !rectify && how.corners.is_none() {
        if how.focal_px.is_some() {
            return Err(BadInput("--focal-px needs --rectify".into()));
        }
        if how.crop.is_some() {
            return Err(BadInput("--crop needs --rectify".into()));
        }
        return Ok(None);
    }
    how.request().map(Some)
}

/// Runs `facade rectify`.
pub fn run(args: &RectifyArgs) -> anyhow::Result<()> {
    let request = args.how.request()?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| service::rectified_png_beside(&args.photo));
    service::check_outputs_with_extensions(
        &[(Some(out.as_path()), "png")],
        &[args.photo.as_path()],
        args.force,
    )?;
    let r = service::rectify_file(&args.photo, &request)?;
    facade_core::write_atomic(&out, &r.png)
        .with_context(|| format!("cannot write {}", out.display()))?;
    let rect = &r.rect;
    for note in &rect.notes {
        tracing::info!("{}: {note}", args.photo.display());
    }
    eprintln!(
        "wrote {} ({} x {} px{})",
        out.display(),
        rect.out_width_px,
        rect.out_height_px,
        if rect.unchanged {
            ", the photo unchanged: it is already rectified"
        } else {
            ""
        }
    );
    if args.json {
        let line = serde_json::json!({
            "image": crate::cmd_split::file_name(&args.photo),
            "width": rect.width_px,
            "height": rect.height_px,
            "out_width": rect.out_width_px,
            "out_height": rect.out_height_px,
            "homography": rect.homography.0,
            "ms": ((rect.ms + r.warp_ms) * 1000.0).round() / 1000.0,
            "unchanged": rect.unchanged,
            "method": match rect.method {
                Method::Automatic => "automatic",
                Method::Corners => "corners",
            },
            "focal_px": (rect.focal_px * 100.0).round() / 100.0,
            "focal_source": match rect.focal_source {
                FocalSource::Estimated => "estimated",
                FocalSource::Assumed => "assumed",
                FocalSource::Given if r.focal_from_exif => "exif",
                FocalSource::Given => "given",
            },
            "segments": rect.segments,
            "vertical_lines": rect.vertical_lines,
            "horizontal_lines": rect.horizontal_lines,
            "notes": rect.notes,
            "out": out.display().to_string(),
        });
        crate::cmd_doc::write_stdout_line(&line.to_string())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corners_parse_and_bad_ones_are_refused() {
        let c = parse_corners("1,2, 3,4,5,6,7,-8").unwrap();
        assert_eq!(c.0[3], (7.0, -8.0));
        assert!(parse_corners("1,2,3").unwrap_err().contains("8 numbers"));
        assert!(
            parse_corners("1,2,3,4,5,6,7,x")
                .unwrap_err()
                .contains("not a number")
        );
        assert!(
            parse_corners("1,2,3,4,5,6,7,inf")
                .unwrap_err()
                .contains("finite")
        );
        assert!(parse_corners("1,2,3,4,5,6,7,NaN").is_err());
    }
}
