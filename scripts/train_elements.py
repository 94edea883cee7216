#!/usr/bin/env python3
"""Fits the element scorer's forests (crates/facade-split/src/elements/forest.rs).

For every photo of DATASET_DIR whose name is in the training range, runs
`facade build PHOTO --dump-candidates FILE` to dump each candidate box with its features, labels
each candidate with its overlap (IoU) with the nearest ground-truth window, fits a
gradient-boosted regression forest to that overlap (scikit-learn), checks that the exported
tables give scikit-learn's own predictions, and writes them as a Rust file.

Usage: train_elements.py FACADE_BINARY DATASET_DIR [PHOTOS [STAGE]] [--network A-B=FILE,...]
(PHOTOS: ranges of photo numbers, "A-B[/STEP],...", default "1-60"; stage 1: the appearance
forest, written to crates/facade-split/src/elements/forest_appearance.rs; stage 2: the
repetition forest over the appearance and repetition features, which the binary computes with
its current appearance forest, written to forest_repetition.rs: rebuild the binary between the
stages; needs rebuild again after stage 2). --network gives the window network that scores
the photos of each range (`facade build --network FILE`), so a training photo is scored by a
network fitted without it, as an unseen photo is: with the README's folds,
"1-30=w_31-60.bin,31-60=w_1-30.bin", the exports of `scripts/train_cnn.py DATASET 31-60 4000
w_31-60.bin` and of 1-30.)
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


# The training photos: the first half of cmp-dev; the second half is held out (the README
# reports both).
TRAINING = "1-60"


def parse_photos(spec):
    """Photo numbers from "A-B[/STEP],..." (a single number is a range of one)."""
    out = []
    for part in spec.split(","):
        span, _, step = part.partition("/")
        a, _, b = span.partition("-")
        out += range(int(a), int(b or a) + 1, int(step or 1))
    return out


def main():
    argv = sys.argv[1:]
    networks = {}
    if "--network" in argv:
        i = argv.index("--network")
        for part in argv[i + 1].split(","):
            span, _, path = part.partition("=")
            for n in parse_photos(span):
                networks[n] = path
        del argv[i : i + 2]
    if len(argv) < 2:
        sys.exit(__doc__)
    binary, dataset = argv[0], Path(argv[1])
    photos = parse_photos(argv[2] if len(argv) > 2 else TRAINING)
    stage = argv[3] if len(argv) > 3 else "1"
    if stage not in ("1", "2"):
        sys.exit(f"unknown stage {stage!r}: 1 or 2")
    X, y = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for n in photos:
            photo = dataset / f"cmp_b{n:04d}.jpg"
            xml = photo.with_suffix(".xml")
            if not photo.exists() or not xml.exists():
                continue
            dump = Path(tmp) / f"{n}.jsonl"
            out = Path(tmp) / f"{n}.facade"
            subprocess.run([binary, "build", str(photo), "--out", str(out), "--force",
                            "--dump-candidates", str(dump)]
                           + (["--network", networks[n]] if n in networks else []),
                           check=True, capture_output=True)
            line = subprocess.run([binary, "check", str(out)], capture_output=True, text=True).stdout
            info = json.loads(line)
            truth = windows(xml, info["width_px"], info["height_px"])
            for l in dump.read_text().splitlines():
                c = json.loads(l)
                X.append(c["f"] + c["f2"] if stage == "2" else c["f"])
                # How well the box fits: its overlap with the nearest true window.
                y.append(max((iou(c["box"], t) for t in truth), default=0.0))
    X, y = np.array(X), np.array(y)
    write_forest(X, y, stage)


# The forest's size: small trees, few of them, leaves of many candidates, so it does not learn
# the training photos by heart. Two-fold cross-validation inside cmp_b0001-0060 (photos 1-30
# against 31-60, both stages refitted per fold, window F1 at min_score 0.35) cannot separate the
# sizes tried: depth 2 x 100 trees 0.642, 2 x 200 0.641, 2 x 300 0.634, 3 x 100 0.631,
# 3 x 200 (rate 0.05) 0.634, 3 x 300 0.629, 4 x 100 0.623, 5 x 100 0.621, with its two folds
# 0.01-0.04 apart. Depth 3 x 100, the size first tried, is kept.
FOREST = dict(max_depth=3, n_estimators=100, learning_rate=0.1, subsample=0.8,
              min_samples_leaf=50, random_state=0)
ELEMENTS = Path(__file__).resolve().parent.parent / "crates/facade-split/src/elements"


def write_forest(X, y, stage):
    out = ELEMENTS / ("forest_appearance.rs" if stage == "1" else "forest_repetition.rs")
    from sklearn.ensemble import GradientBoostingRegressor

    m = GradientBoostingRegressor(**FOREST).fit(X, y)
    base = float(m._raw_predict_init(X[:1])[0, 0])
    # Complete trees of depth D in heap order (node i's children are 2i+1 and 2i+2): a leaf
    # above the last level is copied into both subtrees under a split that always goes left,
    # so evaluation is D steps without branches on the tree's shape.
    depth = FOREST["max_depth"]
    internal, leaves = 2 ** depth - 1, 2 ** depth
    feature, threshold, leaf = [], [], []
    always_left = 1.7976931348623157e308

    for est in m.estimators_[:, 0]:
        t = est.tree_
        f, th, lv = [0] * internal, [always_left] * internal, [0.0] * leaves

        def fill(i, slot, d):
            if d == depth:
                assert t.children_left[i] == -1, "a tree deeper than max_depth"
                lv[slot - internal] = float(t.value[i, 0, 0])
            elif t.children_left[i] == -1:
                fill(i, 2 * slot + 1, d + 1)
                fill(i, 2 * slot + 2, d + 1)
            else:
                f[slot], th[slot] = int(t.feature[i]), float(t.threshold[i])
                fill(t.children_left[i], 2 * slot + 1, d + 1)
                fill(t.children_right[i], 2 * slot + 2, d + 1)

        fill(0, 0, 0)
        feature += f
        threshold += th
        leaf += lv

    # The tables must give sklearn's own predictions.
    def raw(x):
        s = 0.0
        for k in range(len(leaf) // leaves):
            i = 0
            for _ in range(depth):
                go_right = not (float(np.float32(x[feature[k * internal + i]])) <= threshold[k * internal + i])
                i = 2 * i + 1 + int(go_right)
            s += leaf[k * leaves + i - internal]
        return base + m.learning_rate * s

    check = X[:: max(1, len(X) // 500)]
    ours = np.array([raw(x) for x in check])
    assert np.allclose(ours, m.predict(check), atol=1e-9), "export differs"
    loss = float(np.sqrt(np.mean((np.clip(m.predict(X), 0, 1) - y) ** 2)))
    rows = lambda v, fmt: "\n".join("        " + ", ".join(fmt(a) for a in v[i:i + 8]) + ","
                                    for i in range(0, len(v), 8))
    out.write_text(
        f"//! Written by scripts/train_elements.py (stage {stage}): do not edit.\n"
        f"//! {len(y)} candidates of the training photos, {int((y >= 0.5).sum())} on a window "
        f"(IoU >= 0.5); training RMS error of the IoU {loss:.4f};\n//! {FOREST}.\n\n"
        "use super::forest::Forest;\n\n"
        "pub(super) const FOREST: Forest = Forest {\n"
        f"    base: {base!r},\n"
        f"    shrink: {m.learning_rate!r},\n"
        f"    n_features: {X.shape[1]},\n"
        f"    depth: {depth},\n"
        f"    feature: &[\n{rows(feature, str)}\n    ],\n"
        f"    threshold: &[\n{rows(threshold, repr)}\n    ],\n"
        f"    leaf: &[\n{rows(leaf, repr)}\n    ],\n"
        "};\n"
    )
    print(f"# {len(y)} candidates, {int((y >= 0.5).sum())} on a window; training RMS IoU error {loss:.4f}; "
          f"{len(leaf) // leaves} trees of depth {depth} -> {out}")


if __name__ == "__main__":
    main()
