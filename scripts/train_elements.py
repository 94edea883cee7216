#!/usr/bin/env python3
"""Fits the element scorer's logistic weights (crates/facade-split/src/elements/score.rs).

For every photo of DATASET_DIR whose name is in the training range, runs
`facade build PHOTO --dump-candidates FILE` to dump each candidate box with its features, labels a candidate 1 when it matches a ground-truth window at IoU >= 0.5 (the
window_eval.py rule), and fits an L2-regularised logistic regression by Newton's method
(numpy only). Prints the weights as a Rust array, ready to paste.

Usage: train_elements.py FACADE_BINARY DATASET_DIR [FIRST LAST [STAGE]]
(default photos 1..60, stage 1: the appearance weights `WEIGHTS`, printed; stage `forest`:
the second-stage forest over the appearance and repetition features the binary computes with
its current `WEIGHTS`, written to crates/facade-split/src/elements/forest_trees.rs; needs
scikit-learn)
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
    stage = sys.argv[5] if len(sys.argv) > 5 else "1"
    if stage not in ("1", "forest"):
        sys.exit(f"unknown stage {stage!r}: 1 or forest")
    key, name = "f", "WEIGHTS: [f64; N_FEATURES + 1]"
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
                X.append(c["f"] + c["f2"] if stage == "forest" else c[key])
                y.append(1.0 if any(iou(c["box"], t) >= 0.5 for t in truth) else 0.0)
    X, y = np.array(X), np.array(y)
    if stage == "forest":
        write_forest(X, y)
        return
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


# The forest's size: small trees, few of them, leaves of many candidates, so it does not learn
# the training photos by heart (chosen on cmp_b0001-0060 by its own held-out photos).
FOREST = dict(max_depth=3, n_estimators=100, learning_rate=0.1, subsample=0.8,
              min_samples_leaf=50, random_state=0)
FOREST_RS = Path(__file__).resolve().parent.parent / "crates/facade-split/src/elements/forest_trees.rs"


def write_forest(X, y):
    from sklearn.ensemble import GradientBoostingClassifier

    m = GradientBoostingClassifier(**FOREST).fit(X, y)
    base = float(m._raw_predict_init(X[:1])[0, 0])
    feature, threshold, right, leaf, roots = [], [], [], [], []

    def emit(t, i):
        me = len(feature)
        if t.children_left[i] == -1:
            feature.append(255)
            threshold.append(0.0)
            right.append(0)
            leaf.append(float(t.value[i, 0, 0]))
            return
        feature.append(int(t.feature[i]))
        threshold.append(float(t.threshold[i]))
        right.append(0)
        leaf.append(0.0)
        emit(t, t.children_left[i])
        right[me] = len(feature)
        emit(t, t.children_right[i])

    for est in m.estimators_[:, 0]:
        roots.append(len(feature))
        emit(est.tree_, 0)
    assert len(feature) < 65536

    # The table must give sklearn's own scores.
    def raw(x):
        s = 0.0
        for r in roots:
            n = r
            while feature[n] != 255:
                n = n + 1 if np.float32(x[feature[n]]) <= threshold[n] else right[n]
            s += leaf[n]
        return base + m.learning_rate * s

    check = X[:: max(1, len(X) // 500)]
    ours = np.array([raw(x) for x in check])
    assert np.allclose(ours, m.decision_function(check), atol=1e-9), "export differs"
    p = m.predict_proba(X)[:, 1]
    loss = -np.mean(y * np.log(p + 1e-12) + (1 - y) * np.log(1 - p + 1e-12))
    rows = lambda v, fmt: "\n".join("    " + ", ".join(fmt(a) for a in v[i:i + 8]) + ","
                                    for i in range(0, len(v), 8))
    FOREST_RS.write_text(
        "//! Written by scripts/train_elements.py (stage `forest`): do not edit.\n"
        f"//! {len(y)} candidates of the training photos, {int(y.sum())} windows; "
        f"training log-loss {loss:.4f}; {FOREST}.\n"
        "//! Nodes in pre-order: a split's left child follows it, `RIGHT` names its right child;\n"
        "//! a leaf has `FEATURE` 255 and its value in `LEAF`.\n\n"
        f"pub(super) const BASE: f64 = {base!r};\n"
        f"pub(super) const SHRINK: f64 = {m.learning_rate!r};\n"
        f"pub(super) const ROOTS: [u16; {len(roots)}] = [\n{rows(roots, str)}\n];\n"
        f"pub(super) const FEATURE: [u8; {len(feature)}] = [\n{rows(feature, str)}\n];\n"
        f"pub(super) const THRESHOLD: [f64; {len(feature)}] = [\n{rows(threshold, repr)}\n];\n"
        f"pub(super) const RIGHT: [u16; {len(feature)}] = [\n{rows(right, str)}\n];\n"
        f"pub(super) const LEAF: [f64; {len(feature)}] = [\n{rows(leaf, repr)}\n];\n"
    )
    print(f"# {len(y)} candidates, {int(y.sum())} positive; training log-loss {loss:.4f}; "
          f"{len(roots)} trees, {len(feature)} nodes -> {FOREST_RS}")


if __name__ == "__main__":
    main()
