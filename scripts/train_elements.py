#!/usr/bin/env python3
"""Fits the element scorer's logistic weights (crates/facade-split/src/elements/score.rs).

For every photo of DATASET_DIR whose name is in the training range, runs
`facade build PHOTO --dump-candidates FILE` to dump each candidate box with its features, labels a candidate 1 when it matches a ground-truth window at IoU >= 0.5 (the
window_eval.py rule), and fits an L2-regularised logistic regression by Newton's method
(numpy only). Prints the weights as a Rust array, ready to paste.

Usage: train_elements.py FACADE_BINARY DATASET_DIR [FIRST LAST [STAGE]]
(default photos 1..60, stage 1: the appearance weights `WEIGHTS`; stage 2: the repetition
weights `WEIGHTS2`, fitted on the features the binary computes with its current `WEIGHTS`)
"""
import json
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np


def windows(xml, w, h):
    root = ET.fromstring("<root>" + xml.read_text() + "</root>")
    out = []
    for o in root.iter("object"):
        if o.findtext("labelname", "").strip() != "window":
            continue
        xs = [float(v.text) for v in o.find("points").findall("x")]
        ys = [float(v.text) for v in o.find("points").findall("y")]
        t, b = sorted(v * h for v in xs)
        l, r = sorted(v * w for v in ys)
        out.append((l, t, r, b))
    return out


def iou(a, b):
    ix = max(0.0, min(a[2], b[2]) - max(a[0], b[0]))
    iy = max(0.0, min(a[3], b[3]) - max(a[1], b[1]))
    inter = ix * iy
    u = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
    return inter / u if u > 0 else 0.0


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    binary, dataset = sys.argv[1], Path(sys.argv[2])
    first, last = (int(sys.argv[3]), int(sys.argv[4])) if len(sys.argv) > 4 else (1, 60)
    stage = int(sys.argv[5]) if len(sys.argv) > 5 else 1
    key, name = ("f", "WEIGHTS: [f64; N_FEATURES + 1]") if stage == 1 else ("f2", "WEIGHTS2: [f64; N_FEATURES2 + 1]")
    X, y = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for n in range(first, last + 1):
            photo = dataset / f"cmp_b{n:04d}.jpg"
            xml = photo.with_suffix(".xml")
            if not photo.exists() or not xml.exists():
                continue
            dump = Path(tmp) / f"{n}.jsonl"
            out = Path(tmp) / f"{n}.facade"
            subprocess.run([binary, "build", str(photo), "--out", str(out), "--force",
                            "--dump-candidates", str(dump)], check=True, capture_output=True)
            line = subprocess.run([binary, "check", str(out)], capture_output=True, text=True).stdout
            info = json.loads(line)
            truth = windows(xml, info["width_px"], info["height_px"])
            for l in dump.read_text().splitlines():
                c = json.loads(l)
                X.append(c[key])
                y.append(1.0 if any(iou(c["box"], t) >= 0.5 for t in truth) else 0.0)
    X, y = np.array(X), np.array(y)
    Xb = np.hstack([X, np.ones((len(X), 1))])
    w = np.zeros(Xb.shape[1])
    lam = 1e-3
    for _ in range(50):
        p = 1 / (1 + np.exp(-Xb @ w))
        g = Xb.T @ (p - y) / len(y) + lam * np.r_[w[:-1], 0]
        H = (Xb * (p * (1 - p))[:, None]).T @ Xb / len(y) + lam * np.eye(len(w))
        w -= np.linalg.solve(H, g)
    p = 1 / (1 + np.exp(-Xb @ w))
    print(f"# {len(y)} candidates, {int(y.sum())} positive; training log-loss "
          f"{-np.mean(y * np.log(p + 1e-12) + (1 - y) * np.log(1 - p + 1e-12)):.4f}")
    print(f"const {name} = [")
    print("    " + ", ".join(f"{v:.4}" for v in w) + ",")
    print("];")


if __name__ == "__main__":
    main()
