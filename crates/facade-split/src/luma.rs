//! Luminance images (8 or 16 bits per sample, row-major, no padding) and pixel regions.

use crate::SplitError;

/// The samples of a luminance image.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Samples {
    U8(Vec<u8>),
    U16(Vec<u16>),
}

/// An owned luminance image. 8-bit samples count as `v * 257` on the 16-bit scale, so an 8-bit
/// image and its exact 16-bit widening give identical results.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Luma {
    width_px: u32,
    height_px: u32,
    samples: Samples,
}

/// A borrowed luminance image: what the detector reads.
#[derive(Clone, Copy, Debug)]
pub struct LumaRef<'a> {
    pub(crate) width_px: u32,
    pub(crate) height_px: u32,
    pub(crate) samples: SamplesRef<'a>,
}

/// Borrowed samples.
#[derive(Clone, Copy, Debug)]
pub enum SamplesRef<'a> {
    U8(&'a [u8]),
    U16(&'a [u16]),
}

impl SamplesRef<'_> {
    /// Units of the 16-bit scale per sample unit: 257 for 8-bit samples, 1 for 16-bit.
    pub(crate) fn unit(&self) -> u16 {
        match self {
            SamplesRef::U8(_) => 257,
            SamplesRef::U16(_) => 1,
        }
    }
}

/// Test samples of a `w` x `h` image, 8-bit and 16-bit: a fixed pseudo-random pattern with
/// every level and strong steps between neighbours.
#[cfg(test)]
pub(crate) fn test_samples(w: u32, h: u32) -> (Vec<u8>, Vec<u16>) {
    (
        (0..w * h).map(|i| (i * 7919 % 251) as u8).collect(),
        (0..w * h).map(|i| (i * 104_729 % 65_521) as u16).collect(),
    )
}

fn check_len(width_px: u32, height_px: u32, found: usize) -> Result<(), SplitError> {
    let expected = width_px as usize * height_px as usize;
    if expected != found || expected == 0 {
        return Err(SplitError::BufferSize {
            width_px,
            height_px,
            expected,
            found,
        });
    }
    Ok(())
}

impl Luma {
    /// An 8-bit image; `samples.len()` must be `width_px * height_px` > 0.
    pub fn from_u8(width_px: u32, height_px: u32, samples: Vec<u8>) -> Result<Self, SplitError> {
        check_len(width_px, height_px, samples.len())?;
        Ok(Self {
            width_px,
            height_px,
            samples: Samples::U8(samples),
        })
    }

    /// A 16-bit image; `samples.len()` must be `width_px * height_px` > 0.
    pub fn from_u16(width_px: u32, height_px: u32, samples: Vec<u16>) -> Result<Self, SplitError> {
        check_len(width_px, height_px, samples.len())?;
        Ok(Self {
            width_px,
            height_px,
            samples: Samples::U16(samples),
        })
    }

    pub fn width_px(&self) -> u32 {
        self.width_px
    }

    pub fn height_px(&self) -> u32 {
        self.height_px
    }

    pub fn samples(&self) -> &Samples {
        &self.samples
    }

    /// The whole image as a region.
    pub fn full_region(&self) -> Region {
        Region::new(0, 0, self.width_px, self.height_px)
    }

    pub fn view(&self) -> LumaRef<'_> {
        let samples = match &self.samples {
            Samples::U8(v) => SamplesRef::U8(v),
            Samples::U16(v) => SamplesRef::U16(v),
        };
        LumaRef {
            width_px: self.width_px,
            height_px: self.height_px,
            samples,
        }
    }

    /// The image with rows and columns swapped (x becomes y).
    pub fn transposed(&self) -> Self {
        fn t<T: Copy>(v: &[T], w: usize, h: usize) -> Vec<T> {
            (0..w)
                .flat_map(|x| (0..h).map(move |y| v[y * w + x]))
                .collect()
        }
        let (w, h) = (self.width_px as usize, self.height_px as usize);
        let samples = match &self.samples {
            Samples::U8(v) => Samples::U8(t(v, w, h)),
            Samples::U16(v) => Samples::U16(t(v, w, h)),
        };
        Self {
            width_px: self.height_px,
            height_px: self.width_px,
            samples,
        }
    }
}

impl<'a> LumaRef<'a> {
    /// A view of borrowed 8-bit samples (a raw luminance buffer).
    pub fn from_u8(width_px: u32, height_px: u32, samples: &'a [u8]) -> Result<Self, SplitError> {
        check_len(width_px, height_px, samples.len())?;
        Ok(Self {
            width_px,
            height_px,
            samples: SamplesRef::U8(samples),
        })
    }

    /// A view of borrowed 16-bit samples.
    pub fn from_u16(width_px: u32, height_px: u32, samples: &'a [u16]) -> Result<Self, SplitError> {
        check_len(width_px, height_px, samples.len())?;
        Ok(Self {
            width_px,
            height_px,
            samples: SamplesRef::U16(samples),
        })
    }

    pub fn width_px(&self) -> u32 {
        self.width_px
    }

    pub fn height_px(&self) -> u32 {
        self.height_px
    }

    /// Writes row `y`, columns `x0..x0 + out.len()`, on the 16-bit scale into `out`.
    pub(crate) fn row_u16(&self, y: u32, x0: u32, out: &mut [u16]) {
        let start = y as usize * self.width_px as usize + x0 as usize;
        let end = start + out.len();
        match self.samples {
            SamplesRef::U8(v) => {
                for (o, &s) in out.iter_mut().zip(&v[start..end]) {
                    *o = u16::from(s) * 257;
                }
            }
            SamplesRef::U16(v) => out.copy_from_slice(&v[start..end]),
        }
    }
}

/// A rectangle of pixels `[x0, x1) x [y0, y1)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Region {
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
}

impl Region {
    pub fn new(x0: u32, y0: u32, x1: u32, y1: u32) -> Self {
        Self { x0, y0, x1, y1 }
    }

    pub fn width_px(&self) -> u32 {
        self.x1.saturating_sub(self.x0)
    }

    pub fn height_px(&self) -> u32 {
        self.y1.saturating_sub(self.y0)
    }

    /// The region from a facade-core rectangle, rounded to whole pixels and clamped to the image.
    pub fn from_rect(rect: facade_core::Rect, width_px: u32, height_px: u32) -> Self {
        let c = |v: f64, max: u32| v.round().clamp(0.0, f64::from(max)) as u32;
        Self::new(
            c(rect.x0, width_px),
            c(rect.y0, height_px),
            c(rect.x1, width_px),
            c(rect.y1, height_px),
        )
    }

    /// Checks that the region is non-empty and inside a `width_px` x `height_px` image.
    pub fn check(&self, width_px: u32, height_px: u32) -> Result<(), SplitError> {
        if self.x0 < self.x1 && self.y0 < self.y1 && self.x1 <= width_px && self.y1 <= height_px {
            return Ok(());
        }
        let Self { x0, y0, x1, y1 } = *self;
        Err(SplitError::BadRegion {
            x0,
            y0,
            x1,
            y1,
            width_px,
            height_px,
        })
    }

    /// The same region in an image with x and y swapped.
    pub fn transposed(&self) -> Self {
        Self::new(self.y0, self.x0, self.y1, self.x1)
    }
}
