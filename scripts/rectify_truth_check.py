#!/usr/bin/env python3
"""Are the dataset's photos themselves exactly rectified? An independent check of the
rectification benchmark's ground truth, from the window annotations.

For every photo of DATASET_DIR (CMP-style .jpg + .xml) with at least six windows, runs
`FACADE rectify PHOTO --json` on the photo as it is (unwarped) and takes its homography H. The
photo's "movement" is how far H moves the image corners after the best similarity, in % of the
diagonal (the error `rectify_bench --angle-scale 0` reports). The annotations were drawn by
hand on the photo, so they show what the photo shows: the slope of the window edges of each
column (left edges, x against y) and each row (top edges, y against x) of three or more
windows, before and after mapping them through H. If the photos were exactly rectified, H
would be the identity up to noise, and mapping through it would make the edges straighter
about as often as not. Prints, for the photos H moves by over 1 % and for the rest: the median
over photos of their mean edge slope before and after, how many of the photos H changes come
out straighter, and how many it leaves unchanged (the identity); photos rectify refuses are
listed.

Usage: rectify_truth_check.py FACADE_BINARY DATASET_DIR
"""
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image

sys.path.insert(0, str(Path(__file__).resolve().parent))
from train_elements import windows  # noqa: E402


def apply(h, pts):
    v = np.c_[pts, np.ones(len(pts))] @ h.T
    return v[:, :2] / v[:, 2:3]


def movement(h, w, hgt):
    """Largest corner distance after the best similarity, in % of the diagonal."""
    src = np.array([[0, 0], [w, 0], [w, hgt], [0, hgt]], float)
    dst = apply(h, src)
    sc, dc = src - src.mean(0), dst - dst.mean(0)
    # Least squares similarity dst ~ s R src (complex form: z' = a z).
    zs, zd = sc[:, 0] + 1j * sc[:, 1], dc[:, 0] + 1j * dc[:, 1]
    a = (np.conj(zs) @ zd) / (np.conj(zs) @ zs)
    r = np.abs(a * zs - zd) / abs(a)
    return 100 * r.max() / np.hypot(w, hgt)


def edge_groups(pts, axis, tol):
    """Indices of the groups of >= 3 points sharing coordinate `axis` (within `tol`, chained)
    that span at least a fifth of the other coordinate's range."""
    a, b = pts[:, axis], pts[:, 1 - axis]
    order = np.argsort(a)
    groups, cur = [], [order[0]]
    for i in order[1:]:
        if a[i] - a[cur[-1]] <= tol:
            cur.append(i)
        else:
            groups.append(cur)
            cur = [i]
    groups.append(cur)
    return [g for g in groups if len(g) >= 3 and np.ptp(b[g]) >= 0.2 * np.ptp(b)]


def mean_slope(cols, rows, col_groups, row_groups):
    """Mean |slope| of the lines fitted through each group: x against y for the columns' left
    edges, y against x for the rows' top edges."""
    v = [abs(np.polyfit(cols[g, 1], cols[g, 0], 1)[0]) for g in col_groups]
    v += [abs(np.polyfit(rows[g, 0], rows[g, 1], 1)[0]) for g in row_groups]
    return float(np.mean(v)) if v else None


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    binary, dataset = sys.argv[1], Path(sys.argv[2])
    groups = {"moved over 1 %": [], "moved at most 1 %": []}
    failed = []
    with tempfile.TemporaryDirectory() as tmp:
        for photo in sorted(dataset.glob("*.jpg")):
            xml = photo.with_suffix(".xml")
            if not xml.exists():
                continue
            w, hgt = Image.open(photo).size
            truth = windows(xml, w, hgt)
            if len(truth) < 6:
                continue
            run = subprocess.run([binary, "rectify", str(photo), "--out", f"{tmp}/r.png", "--json",
                                  "--force"], capture_output=True, text=True)
            if run.returncode != 0:
                failed.append(photo.stem)
                continue
            h = np.array(json.loads(run.stdout.strip().splitlines()[-1])["homography"]).reshape(3, 3)
            cols = np.array([(t[0], (t[1] + t[3]) / 2) for t in truth])
            rows = np.array([((t[0] + t[2]) / 2, t[1]) for t in truth])
            # The same windows before and after: grouped once, in the photo as given.
            cg, rg = edge_groups(cols, 0, 0.015 * w), edge_groups(rows, 1, 0.015 * hgt)
            before = mean_slope(cols, rows, cg, rg)
            after = mean_slope(apply(h, cols), apply(h, rows), cg, rg)
            if before is None:
                continue
            key = "moved over 1 %" if movement(h, w, hgt) > 1.0 else "moved at most 1 %"
            groups[key].append((photo.stem, before, after))
    print("| photos | count | median over photos of the mean slope of the annotated window edges, "
          "as given | after our rectification | straighter after | unchanged |")
    print("|---|---|---|---|---|---|")
    for key, v in groups.items():
        if not v:
            continue
        b, a = np.array([x[1] for x in v]), np.array([x[2] for x in v])
        same = np.isclose(a, b, rtol=1e-6, atol=1e-9)
        print(f"| {key} | {len(v)} | {np.median(b):.4f} | {np.median(a):.4f} | "
              f"{(a < b)[~same].sum()} of {(~same).sum()} | {same.sum()} |")
    for name, b, a in groups["moved over 1 %"]:
        print(f"  {name}: {b:.4f} -> {a:.4f}")
    if failed:
        print(f"rectify refused {len(failed)} photos: {', '.join(failed)}")


if __name__ == "__main__":
    main()
