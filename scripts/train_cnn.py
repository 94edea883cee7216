#!/usr/bin/env python3
"""Fits the window-probability network of crates/facade-split/src/elements/cnn.rs.

The network sees a photo as facade-split's working image does (integer-factor block means of
the photo at a longer side of about 384 px: luma by Rec. 709, blue minus red, saturation as
max minus min channel), at half that size, each channel less its mean, over the luma's
standard deviation (at least 0.05); it predicts, at a quarter of the working size, whether a pixel lies in an
annotated window. Training: random 96 px crops of the training photos, scaled by 0.75-1.33,
mirrored, with their luma's gain, offset and gamma varied, chroma scaled by 0.6-1.4 or (one
crop in five) removed; eight crops a step, Adam with a one-cycle rate of at most 3e-3; loss
binary cross-entropy plus soft Dice. One crop in ten is a generated plain wall (a level, a
lighting gradient, noise, sometimes a faint pattern) with no window: without them the first
export mapped a plain wall to a probability of one half. Deterministic for a given seed on a given PyTorch.

Usage: train_cnn.py DATASET_DIR [PHOTOS [STEPS [OUT]]]
PHOTOS: "A-B[/STEP],..." as train_elements.py takes them (default 1-60, the tuned half), STEPS
default 4000, OUT default crates/facade-split/src/elements/cnn_weights.bin. Prints the pixel IoU of the thresholded map
against the annotated windows on the training photos and on the rest of DATASET_DIR.
Needs torch, numpy and Pillow (pip install torch numpy pillow).
"""
import math
import struct
import sys
import time
from pathlib import Path

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F
from PIL import Image

sys.path.insert(0, str(Path(__file__).resolve().parent))
from train_elements import parse_photos, windows  # noqa: E402  (the same photos and annotations)

CHANNELS = (8, 16, 24, 32)
CROP = 96
BATCH = 8
# The share of training crops that are a plain wall (see `plain`).
PLAIN_SHARE = 0.1


def work_input(rgb):
    """The network's input before normalisation, and its pixel size in photo pixels."""
    H, W, _ = rgb.shape
    long, short = max(W, H), max(1, min(W, H))
    base = round(384 * min(4, max(1, (long / short) / 2)))
    k = max(1, math.ceil(long / base))
    w, h = W // k, H // k
    a = rgb[: h * k, : w * k].astype(np.float32) / 255
    luma = a @ np.array([0.2126, 0.7152, 0.0722], np.float32)
    x = np.stack([luma, a[..., 2] - a[..., 0], a.max(2) - a.min(2)], 0)
    x = x.reshape(3, h, k, w, k).mean((2, 4))
    h2, w2 = h // 2, w // 2
    return x[:, : h2 * 2, : w2 * 2].reshape(3, h2, 2, w2, 2).mean((2, 4)), 2 * k


def norm(x):
    mu = x.reshape(3, -1).mean(1)[:, None, None]
    # cnn.rs's MIN_LUMA_SD: a plain wall's noise is not stretched into texture (no cmp-dev
    # photo has a deviation under 0.11).
    return ((x - mu) / max(float(x[0].std()) + 1e-3, 0.05)).astype(np.float32)


def load(dataset, numbers):
    out = []
    for n in numbers:
        p = dataset / f"cmp_b{n:04d}"
        if not p.with_suffix(".jpg").exists():
            continue
        rgb = np.asarray(Image.open(p.with_suffix(".jpg")).convert("RGB"))
        H, W, _ = rgb.shape
        x, s = work_input(rgb)
        m = np.zeros(x.shape[1:], np.float32)
        for l, t, r, b in windows(p.with_suffix(".xml"), W, H):
            m[round(t / s) : round(b / s), round(l / s) : round(r / s)] = 1
        out.append((x, m))
    return out


def block(i, o):
    return nn.Sequential(nn.Conv2d(i, o, 3, padding=1), nn.ReLU(), nn.Conv2d(o, o, 3, padding=1), nn.ReLU())


class Net(nn.Module):
    def __init__(s, c):
        super().__init__()
        s.e0, s.e1, s.e2, s.e3 = block(3, c[0]), block(c[0], c[1]), block(c[1], c[2]), block(c[2], c[3])
        s.d2 = nn.Sequential(nn.Conv2d(c[3] + c[2], c[2], 3, padding=1), nn.ReLU())
        s.d1 = nn.Sequential(nn.Conv2d(c[2] + c[1], c[1], 3, padding=1), nn.ReLU())
        s.out = nn.Conv2d(c[1], 1, 1)

    def half(s, x):
        """Logits at half the input's size (what cnn.rs computes)."""
        a = s.e0(x)
        b = s.e1(F.max_pool2d(a, 2))
        c = s.e2(F.max_pool2d(b, 2))
        d = s.e3(F.max_pool2d(c, 2))
        up = lambda t, r: F.interpolate(t, size=r.shape[-2:], mode="nearest")
        c = s.d2(torch.cat([up(d, c), c], 1))
        b = s.d1(torch.cat([up(c, b), b], 1))
        return s.out(b)

    def forward(s, x):
        return F.interpolate(s.half(x), size=x.shape[-2:], mode="bilinear", align_corners=False)

    def layers(s):
        return [s.e0[0], s.e0[2], s.e1[0], s.e1[2], s.e2[0], s.e2[2], s.e3[0], s.e3[2], s.d2[0], s.d1[0], s.out]


def export(net, path):
    out = bytearray(b"FCN1") + struct.pack("<I", 11)
    for conv in net.layers():
        w = conv.weight.detach().numpy()  # [oc][ic][ky][kx]
        oc, ic, k, _ = w.shape
        out += struct.pack("<III", k, ic, oc)
        out += np.ascontiguousarray(w.transpose(2, 3, 1, 0)).astype("<f4").tobytes()
        out += conv.bias.detach().numpy().astype("<f4").tobytes()
    Path(path).write_bytes(bytes(out))


def main():
    args = sys.argv[1:]
    if not args:
        sys.exit(__doc__)
    dataset = Path(args[0])
    photos = parse_photos(args[1] if len(args) > 1 else "1-60")
    steps = int(args[2]) if len(args) > 2 else 4000
    out = args[3] if len(args) > 3 else "crates/facade-split/src/elements/cnn_weights.bin"
    torch.set_num_threads(2)
    torch.manual_seed(0)
    rng = np.random.default_rng(0)
    train = load(dataset, photos)
    numbers = sorted(int(p.stem[len("cmp_b") :]) for p in dataset.glob("cmp_b*.jpg"))
    rest = load(dataset, [n for n in numbers if n not in set(photos)])
    net = Net(CHANNELS)
    opt = torch.optim.Adam(net.parameters(), 3e-3)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, 3e-3, total_steps=steps)

    def plain():
        # A wall with no window: a level, a lighting gradient, noise and sometimes a faint
        # regular pattern, grey or lightly tinted; a photo of one must map to no window.
        yy, xx = np.mgrid[0:CROP, 0:CROP].astype(np.float32) / CROP
        luma = rng.uniform(0.1, 0.9) + rng.uniform(-0.15, 0.15) * xx + rng.uniform(-0.15, 0.15) * yy
        luma = luma + rng.normal(0, rng.uniform(0.001, 0.03), (CROP, CROP))
        if rng.random() < 0.5:
            luma = luma + rng.uniform(0.005, 0.03) * ((xx * CROP * 7 + yy * CROP * 13) % 5) / 4
        x = np.zeros((3, CROP, CROP), np.float32)
        x[0] = np.clip(luma, 0, 1)
        if rng.random() < 0.5:
            x[1] = rng.uniform(-0.1, 0.1)
            x[2] = rng.uniform(0, 0.15)
        return torch.from_numpy(norm(x)), torch.zeros(1, CROP, CROP)

    def sample():
        if rng.random() < PLAIN_SHARE:
            return plain()
        x, m = train[rng.integers(len(train))]
        x = x.copy()
        x[0] = np.clip(x[0] * rng.uniform(0.7, 1.3) + rng.uniform(-0.1, 0.1), 0, 1) ** rng.uniform(0.7, 1.4)
        if rng.random() < 0.2:
            x[1:] = 0
        else:
            x[1:] *= rng.uniform(0.6, 1.4)
        s = rng.uniform(0.75, 1.33)
        h, w = m.shape
        H, W = max(CROP, int(h * s)), max(CROP, int(w * s))
        xt = F.interpolate(torch.from_numpy(norm(x))[None], size=(H, W), mode="bilinear", align_corners=False)[0]
        yt = F.interpolate(torch.from_numpy(m)[None, None], size=(H, W), mode="nearest")[0]
        i, j = rng.integers(H - CROP + 1), rng.integers(W - CROP + 1)
        xt, yt = xt[:, i : i + CROP, j : j + CROP], yt[:, i : i + CROP, j : j + CROP]
        if rng.random() < 0.5:
            xt, yt = xt.flip(-1), yt.flip(-1)
        return xt, yt

    t0 = time.time()
    for step in range(steps):
        xs, ys = zip(*[sample() for _ in range(BATCH)])
        x, y = torch.stack(xs), torch.stack(ys)
        z = net(x)
        p = torch.sigmoid(z)
        loss = F.binary_cross_entropy_with_logits(z, y) + 1 - (2 * (p * y).sum() + 1) / (p.sum() + y.sum() + 1)
        opt.zero_grad()
        loss.backward()
        opt.step()
        sched.step()
        if step % 500 == 0:
            print(f"step {step}: loss {loss.item():.3f}, {time.time() - t0:.0f} s", flush=True)
    net.eval()
    export(net, out)

    def iou(data):
        r = []
        with torch.no_grad():
            for x, m in data:
                p = torch.sigmoid(net(torch.from_numpy(norm(x))[None]))[0, 0].numpy() > 0.5
                u = (p | (m > 0)).sum()
                r.append((p & (m > 0)).sum() / u if u else 1.0)
        return float(np.mean(r)) if r else float("nan")

    print(f"pixel IoU of the map at 0.5: training photos {iou(train):.3f}, the rest {iou(rest):.3f}")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
