//! A small convolutional network's window probability for every working pixel.
//!
//! The network (a four-level U-Net: two 3x3 convolutions a level in the encoder with 2x2
//! max-pooling between, one 3x3 convolution a level in the decoder on the nearest-upsampled
//! coarser level joined with the encoder's, 8, 16, 24 and 32 channels, 47 089 weights) sees the
//! working image at half its size as luma, blue minus red and saturation, each less its mean
//! over the photo and over the photo's luma deviation, and predicts at a quarter of the working
//! size whether a pixel lies in a window. It was fitted by `scripts/train_cnn.py` on
//! cmp_b0001-0060 only. Its map is not a detector on its own: its regions over one half join
//! the candidates, the scorer reads it as two more features of every candidate box (its mean
//! inside the box, and in the ring of wall around), and the forests decide.

use super::work::WorkImage;
use crate::simd::{Kernel, wide};

/// The fitted weights: `scripts/train_cnn.py`'s export (see [`Net::parse`] for the layout).
const WEIGHTS: &[u8] = include_bytes!("cnn_weights.bin");

/// The largest export [`Net::load`] reads (the embedded one is 184 KiB; 64 layers of the widest
/// 3x3 convolution take about 36 MiB).
const MAX_EXPORT_BYTES: u64 = 64 << 20;

/// The widest layer (output channels) the forward pass is written for.
const MAX_CHANNELS: usize = 64;

/// One convolution: `k` x `k` kernel, `ic` inputs, `oc` outputs; weights stored
/// `[ky][kx][ic][oc]`, so an output pixel's channels are one run of multiply-adds.
struct Conv {
    k: usize,
    ic: usize,
    oc: usize,
    w: Vec<f32>,
    b: Vec<f32>,
}

/// The network's layers in order: encoder levels 0-3 (two each), decoder levels 2 and 1, output.
pub(crate) struct Net {
    layers: Vec<Conv>,
}

/// A cursor over an export's bytes.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let s = self
            .bytes
            .get(self.at..self.at.saturating_add(n))
            .ok_or("the export ends early")?;
        self.at += n;
        Ok(s)
    }

    fn u32(&mut self) -> Result<usize, String> {
        self.take(4)
            .map(|s| u32::from_le_bytes([s[0], s[1], s[2], s[3]]) as usize)
    }

    fn floats(&mut self, n: usize) -> Result<Vec<f32>, String> {
        let s = self.take(n.saturating_mul(4))?;
        Ok(s.chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect())
    }
}

/// A row-major, channel-last feature map.
struct Map {
    w: usize,
    h: usize,
    c: usize,
    v: Vec<f32>,
}

/// The window probability on a grid a quarter of the working image's size.
pub(crate) struct WindowMap {
    pub w: usize,
    pub h: usize,
    /// Probabilities 0..=1, row-major.
    pub p: Vec<f32>,
}

impl WindowMap {
    /// The map on a `w` x `h` working grid (four working pixels a map pixel), interpolated
    /// linearly between map pixel centres (clamped at the borders).
    pub(crate) fn upsampled(&self, w: usize, h: usize) -> Vec<f32> {
        // Working pixel centre `x + 0.5` lies at map coordinate `(x + 0.5) / 4 - 0.5`.
        let axis = |n_out: usize, n_map: usize| -> Vec<(usize, usize, f32)> {
            (0..n_out)
                .map(|x| {
                    let m = ((x as f32 + 0.5) / 4.0 - 0.5).clamp(0.0, (n_map - 1) as f32);
                    let i = (m.floor() as usize).min(n_map - 1);
                    (i, (i + 1).min(n_map - 1), m - i as f32)
                })
                .collect()
        };
        let (xs, ys) = (axis(w, self.w), axis(h, self.h));
        let mut out = Vec::with_capacity(w * h);
        for &(y0, y1, fy) in &ys {
            let (r0, r1) = (
                &self.p[y0 * self.w..][..self.w],
                &self.p[y1 * self.w..][..self.w],
            );
            for &(x0, x1, fx) in &xs {
                let top = r0[x0] + (r0[x1] - r0[x0]) * fx;
                let bottom = r1[x0] + (r1[x1] - r1[x0]) * fx;
                out.push(top + (bottom - top) * fy);
            }
        }
        out
    }
}

impl Net {
    /// The embedded network.
    pub(crate) fn embedded() -> &'static Net {
        static NET: std::sync::OnceLock<Net> = std::sync::OnceLock::new();
        NET.get_or_init(|| {
            Net::parse(WEIGHTS).unwrap_or_else(|e| panic!("the embedded network: {e}"))
        })
    }

    /// A network from an export file (see [`Net::parse`]), read only as a regular file of at
    /// most [`MAX_EXPORT_BYTES`] (`facade_core::read_input`: a FIFO never blocks the build).
    pub(crate) fn load(path: &std::path::Path) -> Result<Net, crate::SplitError> {
        use facade_core::InputError;
        let network = |message: String| crate::SplitError::Network {
            path: path.to_path_buf(),
            message,
        };
        let bytes = facade_core::read_input(path, MAX_EXPORT_BYTES).map_err(|e| match e {
            InputError::Open { path, source } => crate::SplitError::Io { path, source },
            InputError::NotRegular { kind, .. } => {
                network(format!("it is {kind}, not a regular file"))
            }
            InputError::TooLarge { size, max, .. } => network(format!(
                "it is {size} bytes, over the {max} an export may have"
            )),
        })?;
        Net::parse(&bytes).map_err(network)
    }

    /// Reads the export: the bytes `FCN1`, the layer count (u32), then per layer its kernel
    /// size, inputs and outputs (u32 each), its weights `[ky][kx][ic][oc]` and its biases, all
    /// little-endian f32.
    fn parse(bytes: &[u8]) -> Result<Net, String> {
        let mut r = Reader { bytes, at: 0 };
        if r.take(4)? != b"FCN1" {
            return Err("not an FCN1 export".into());
        }
        let n = r.u32()?;
        if n > 64 {
            return Err(format!("{n} layers"));
        }
        let mut layers = Vec::with_capacity(n);
        for _ in 0..n {
            let (k, ic, oc) = (r.u32()?, r.u32()?, r.u32()?);
            if !matches!(k, 1 | 3)
                || ic == 0
                || oc == 0
                || oc > MAX_CHANNELS
                || ic > 4 * MAX_CHANNELS
            {
                return Err(format!("a layer of kernel {k}, {ic} -> {oc} channels"));
            }
            let w = r.floats(k * k * ic * oc)?;
            let b = r.floats(oc)?;
            if w.iter().chain(&b).any(|v| !v.is_finite()) {
                return Err("a weight is not finite".into());
            }
            layers.push(Conv { k, ic, oc, w, b });
        }
        let at = r.at;
        if at != bytes.len() {
            return Err("bytes after the last layer".into());
        }
        let chain = [(1, 0), (2, 1), (3, 2), (4, 3), (5, 4), (6, 5), (7, 6)];
        if layers.len() != 11
            || chain
                .iter()
                .any(|&(l, from)| layers[l].ic != layers[from].oc)
            || layers[0].ic != 3
            || layers[8].ic != layers[7].oc + layers[5].oc
            || layers[9].ic != layers[8].oc + layers[3].oc
            || layers[10].ic != layers[9].oc
            || layers[10].oc != 1
            || layers[10].k != 1
        {
            return Err("the layers do not chain as a four-level U-Net".into());
        }
        Ok(Net { layers })
    }

    /// The window map of a working image.
    pub(crate) fn window_map(&self, work: &WorkImage) -> WindowMap {
        let input = input(work);
        let l = &self.layers;
        let a = conv(&conv(&input, &l[0]), &l[1]);
        let b = conv(&conv(&pool(&a), &l[2]), &l[3]);
        let c = conv(&conv(&pool(&b), &l[4]), &l[5]);
        let d = conv(&conv(&pool(&c), &l[6]), &l[7]);
        let c = conv(&join(&d, &c), &l[8]);
        let b = conv(&join(&c, &b), &l[9]);
        let z = conv(&b, &l[10]);
        WindowMap {
            w: z.w,
            h: z.h,
            p: z.v.iter().map(|&v| 1.0 / (1.0 + (-v).exp())).collect(),
        }
    }
}

/// The least luma deviation the input is divided by: a photo of less contrast (a plain wall; the
/// flattest cmp-dev photo has 0.114) is not stretched to a photo's usual contrast, so its noise
/// is not read as texture.
const MIN_LUMA_SD: f64 = 0.05;

/// The network's input: the working image's 2x2 means of luma, blue minus red and saturation,
/// less each one's mean, over the luma's standard deviation plus 1e-3 (at least [`MIN_LUMA_SD`]).
fn input(work: &WorkImage) -> Map {
    let (w, h) = ((work.width / 2).max(1), (work.height / 2).max(1));
    let mut v = vec![0.0f32; w * h * 3];
    let chans = [&work.luma, &work.blue_red, &work.saturation];
    for y in 0..h {
        for x in 0..w {
            for (k, ch) in chans.iter().enumerate() {
                let at = |xx: usize, yy: usize| {
                    ch[yy.min(work.height - 1) * work.width + xx.min(work.width - 1)]
                };
                let (x2, y2) = (2 * x, 2 * y);
                v[(y * w + x) * 3 + k] =
                    (at(x2, y2) + at(x2 + 1, y2) + at(x2, y2 + 1) + at(x2 + 1, y2 + 1)) / 4.0;
            }
        }
    }
    let n = (w * h) as f64;
    let mut mean = [0.0f64; 3];
    for p in v.chunks_exact(3) {
        for k in 0..3 {
            mean[k] += f64::from(p[k]);
        }
    }
    mean.iter_mut().for_each(|m| *m /= n);
    let var = v
        .chunks_exact(3)
        .map(|p| (f64::from(p[0]) - mean[0]).powi(2))
        .sum::<f64>()
        / n;
    let sd = (var.sqrt() + 1e-3).max(MIN_LUMA_SD);
    for p in v.chunks_exact_mut(3) {
        for k in 0..3 {
            p[k] = ((f64::from(p[k]) - mean[k]) / sd) as f32;
        }
    }
    Map { w, h, c: 3, v }
}

/// 2x2 max-pooling (a last odd row or column is dropped, as PyTorch's `max_pool2d` does).
fn pool(m: &Map) -> Map {
    let (w, h) = ((m.w / 2).max(1), (m.h / 2).max(1));
    let mut v = vec![f32::NEG_INFINITY; w * h * m.c];
    for y in 0..h {
        for x in 0..w {
            let o = &mut v[(y * w + x) * m.c..][..m.c];
            for (dy, dx) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                let (sx, sy) = ((2 * x + dx).min(m.w - 1), (2 * y + dy).min(m.h - 1));
                for (a, &b) in o.iter_mut().zip(&m.v[(sy * m.w + sx) * m.c..][..m.c]) {
                    *a = a.max(b);
                }
            }
        }
    }
    Map { w, h, c: m.c, v }
}

/// `coarse` upsampled to `fine`'s size by nearest neighbour (PyTorch's `nearest`: source
/// index `floor(i * in / out)`), its channels first, then `fine`'s.
fn join(coarse: &Map, fine: &Map) -> Map {
    let c = coarse.c + fine.c;
    let mut v = Vec::with_capacity(fine.w * fine.h * c);
    let src = |i: usize, n_in: usize, n_out: usize| {
        (((i as f64) * (n_in as f64 / n_out as f64)).floor() as usize).min(n_in - 1)
    };
    for y in 0..fine.h {
        let sy = src(y, coarse.h, fine.h);
        for x in 0..fine.w {
            let sx = src(x, coarse.w, fine.w);
            v.extend_from_slice(&coarse.v[(sy * coarse.w + sx) * coarse.c..][..coarse.c]);
            v.extend_from_slice(&fine.v[(y * fine.w + x) * fine.c..][..fine.c]);
        }
    }
    Map {
        w: fine.w,
        h: fine.h,
        c,
        v,
    }
}

/// The offsets `0..k` of a `k`-wide kernel centred on position `p` of an axis of `n` that lie
/// on the axis (zero padding: the others add nothing); the tap at offset `o` reads position
/// `p + o - k / 2`.
#[inline(always)]
fn taps(p: usize, k: usize, n: usize) -> std::ops::Range<usize> {
    let r = k / 2;
    r.saturating_sub(p)..k.min(n + r - p)
}

/// One convolution with zero padding, followed by a ReLU unless it is the 1x1 output layer.
fn conv(m: &Map, l: &Conv) -> Map {
    let v = match l.oc {
        1 => wide(ConvKernel::<1> { m, l }),
        8 => wide(ConvKernel::<8> { m, l }),
        16 => wide(ConvKernel::<16> { m, l }),
        24 => wide(ConvKernel::<24> { m, l }),
        32 => wide(ConvKernel::<32> { m, l }),
        _ => conv_any(m, l),
    };
    Map {
        w: m.w,
        h: m.h,
        c: l.oc,
        v,
    }
}

/// [`conv`] for `OC` output channels known when compiling, so a pixel's sums stay in
/// registers: the same additions in the same order as [`conv_any`].
struct ConvKernel<'a, const OC: usize> {
    m: &'a Map,
    l: &'a Conv,
}

impl<const OC: usize> Kernel for ConvKernel<'_, OC> {
    type Output = Vec<f32>;

    #[inline(always)]
    fn run(self) -> Vec<f32> {
        let (m, l) = (self.m, self.l);
        let (ic, k) = (l.ic, l.k);
        let r = k / 2;
        let relu = k == 3;
        let bias: [f32; OC] = std::array::from_fn(|o| l.b[o]);
        let rows: Vec<&[f32; OC]> =
            l.w.chunks_exact(OC)
                .map(|c| <&[f32; OC]>::try_from(c).unwrap_or(&[0.0; OC]))
                .collect();
        let mut v = vec![0.0f32; m.w * m.h * OC];
        for y in 0..m.h {
            for x in 0..m.w {
                let mut acc = bias;
                for ky in taps(y, k, m.h) {
                    let iy = y + ky - r;
                    for kx in taps(x, k, m.w) {
                        let ix = x + kx - r;
                        let px = &m.v[(iy * m.w + ix) * ic..][..ic];
                        let wt = &rows[(ky * k + kx) * ic..][..ic];
                        for (&p, row) in px.iter().zip(wt) {
                            for o in 0..OC {
                                acc[o] += p * row[o];
                            }
                        }
                    }
                }
                let out = &mut v[(y * m.w + x) * OC..][..OC];
                for (o, a) in out.iter_mut().zip(acc) {
                    *o = if relu { a.max(0.0) } else { a };
                }
            }
        }
        v
    }
}

/// [`conv`] for any number of output channels (at most [`MAX_CHANNELS`]).
fn conv_any(m: &Map, l: &Conv) -> Vec<f32> {
    let (ic, oc, k) = (l.ic, l.oc, l.k);
    let r = k / 2;
    let relu = k == 3;
    let mut v = vec![0.0f32; m.w * m.h * oc];
    for y in 0..m.h {
        for x in 0..m.w {
            let mut acc = [0.0f32; MAX_CHANNELS];
            let acc = &mut acc[..oc];
            acc.copy_from_slice(&l.b);
            for ky in taps(y, k, m.h) {
                let iy = y + ky - r;
                for kx in taps(x, k, m.w) {
                    let ix = x + kx - r;
                    let px = &m.v[(iy * m.w + ix) * ic..][..ic];
                    let wt = &l.w[(ky * k + kx) * ic * oc..][..ic * oc];
                    for (&p, row) in px.iter().zip(wt.chunks_exact(oc)) {
                        for (a, &w) in acc.iter_mut().zip(row) {
                            *a += p * w;
                        }
                    }
                }
            }
            let out = &mut v[(y * m.w + x) * oc..][..oc];
            for (o, &a) in out.iter_mut().zip(acc.iter()) {
                *o = if relu { a.max(0.0) } else { a };
            }
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_network_parses_and_chains() {
        let net = Net::embedded();
        assert_eq!(net.layers.len(), 11);
        assert_eq!(net.layers[0].ic, 3);
        assert_eq!(net.layers[10].oc, 1);
    }

    /// The working image of a generated facade, in colour, with its true windows in working
    /// pixels.
    fn generated(seed: u64) -> (WorkImage, Vec<[f64; 4]>) {
        let f = crate::synth::generate(&crate::synth::SynthSpec {
            width_px: 768,
            height_px: 576,
            seed,
            ..Default::default()
        });
        let luma = f.luma();
        let work = WorkImage::new(luma.view(), Some(f.rgb.as_raw()), 384);
        let k = work.factor;
        let boxes = f.windows_px.iter().map(|b| b.map(|v| v / k)).collect();
        (work, boxes)
    }

    #[test]
    fn windows_of_a_generated_facade_are_likelier_than_its_wall() {
        for seed in [1, 2, 3] {
            let (work, boxes) = generated(seed);
            let map = Net::embedded().window_map(&work);
            assert_eq!((map.w, map.h), (work.width / 4, work.height / 4));
            let inside = |x: usize, y: usize| {
                let (cx, cy) = (4.0 * x as f64 + 2.0, 4.0 * y as f64 + 2.0);
                boxes
                    .iter()
                    .any(|b| cx >= b[0] && cx < b[2] && cy >= b[1] && cy < b[3])
            };
            let (mut win, mut wall) = (Vec::new(), Vec::new());
            for y in 0..map.h {
                for x in 0..map.w {
                    let p = f64::from(map.p[y * map.w + x]);
                    if inside(x, y) { &mut win } else { &mut wall }.push(p);
                }
            }
            let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
            let (pw, pn) = (mean(&win), mean(&wall));
            assert!(
                pw > 0.5 && pn < 0.25,
                "seed {seed}: windows {pw:.3}, wall {pn:.3}"
            );
        }
    }

    #[test]
    fn a_plain_wall_maps_to_no_window() {
        // Noise of 4 levels on a light wall, and a near-constant wall with a faint pattern
        // (the first export mapped both to about one half).
        let mut rng = crate::synth::Rng::new(9);
        let noisy: Vec<u8> = (0..320 * 240)
            .map(|_| (180.0 + 4.0 * rng.normal()).clamp(0.0, 255.0) as u8)
            .collect();
        let faint: Vec<u8> = (0..120 * 160)
            .map(|i| 120 + ((i % 120 * 7 + i / 120 * 13) % 5) as u8)
            .collect();
        for (w, h, px) in [(320, 240, &noisy), (120, 160, &faint)] {
            let image = crate::LumaRef::from_u8(w, h, px).unwrap();
            let work = WorkImage::new(image, None, 384);
            let map = Net::embedded().window_map(&work);
            let high = map.p.iter().copied().fold(0.0f32, f32::max);
            assert!(high < 0.5, "{w} x {h}: up to {high}");
        }
    }

    #[test]
    fn degenerate_images_give_finite_probabilities() {
        let flat = vec![128u8; 64 * 48];
        let dark = vec![0u8; 3 * 3];
        let mut checker = vec![0u8; 40 * 40];
        for (i, v) in checker.iter_mut().enumerate() {
            *v = if (i % 40 + i / 40) % 2 == 0 { 255 } else { 0 };
        }
        for (w, h, px) in [(64, 48, &flat), (3, 3, &dark), (40, 40, &checker)] {
            let image = crate::LumaRef::from_u8(w, h, px).unwrap();
            let work = WorkImage::new(image, None, 384);
            let map = Net::embedded().window_map(&work);
            assert!(map.w >= 1 && map.h >= 1 && map.p.len() == map.w * map.h);
            assert!(
                map.p
                    .iter()
                    .all(|p| p.is_finite() && (0.0..=1.0).contains(p)),
                "{w} x {h}"
            );
        }
    }

    #[test]
    fn every_layer_s_fixed_width_kernel_is_the_general_one() {
        let mut s = 7u64;
        let mut rand = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
        };
        for l in &Net::embedded().layers {
            for (w, h) in [(1, 1), (2, 3), (9, 7)] {
                let m = Map {
                    w,
                    h,
                    c: l.ic,
                    v: (0..w * h * l.ic).map(|_| rand()).collect(),
                };
                let got = conv(&m, l).v;
                let want = conv_any(&m, l);
                assert_eq!(got, want, "{} -> {} channels, {w} x {h}", l.ic, l.oc);
            }
        }
    }

    #[test]
    fn the_upsampled_map_interpolates_between_pixel_centres() {
        // A ramp p = x / 8 along x, constant along y: on the working grid the value at pixel
        // x is the map coordinate of its centre, (x + 0.5) / 4 - 0.5, clamped to the map.
        let (w, h) = (5, 2);
        let map = WindowMap {
            w,
            h,
            p: (0..w * h).map(|i| (i % w) as f32 / 8.0).collect(),
        };
        let up = map.upsampled(4 * w, 4 * h);
        assert_eq!(up.len(), 16 * w * h);
        for y in 0..4 * h {
            for x in 0..4 * w {
                let m = ((x as f32 + 0.5) / 4.0 - 0.5).clamp(0.0, (w - 1) as f32);
                let got = up[y * 4 * w + x];
                assert!((got - m / 8.0).abs() < 1e-6, "x {x}, y {y}: {got}");
            }
        }
    }

    #[test]
    fn an_export_file_is_read_only_as_a_regular_file() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("net.bin");
        std::fs::write(&file, WEIGHTS).unwrap();
        assert_eq!(Net::load(&file).unwrap().layers.len(), 11);
        let refused = |path: &std::path::Path| Net::load(path).err().map(|e| e.to_string());
        let folder = refused(dir.path()).unwrap();
        assert!(
            folder.contains("it is a folder, not a regular file"),
            "{folder}"
        );
        let missing = refused(&dir.path().join("none.bin")).unwrap();
        assert!(missing.starts_with("cannot read"), "{missing}");
        std::fs::write(&file, &WEIGHTS[..100]).unwrap();
        let short = refused(&file).unwrap();
        assert!(short.contains("the export ends early"), "{short}");
    }

    #[test]
    fn a_damaged_export_is_refused() {
        assert!(Net::parse(&WEIGHTS[..WEIGHTS.len() - 1]).is_err());
        assert!(Net::parse(b"XXXX").is_err());
        let mut extra = WEIGHTS.to_vec();
        extra.push(0);
        assert!(Net::parse(&extra).is_err());
    }
}
