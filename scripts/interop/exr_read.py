#!/usr/bin/env python3
"""Reads an EXR with the official OpenEXR Python bindings (PyPI `openexr`, installed by
scripts/setup) and prints one JSON line: every part's name and channels (name, pixel type),
and for the depth and normal channels, looked up by name: the background depth values, the
foreground depth range, the largest deviation of a drawn normal from unit length, and the
range of the AO channel.

Usage: exr_read.py FILE.exr
"""
import json
import sys

import numpy as np
import OpenEXR


def main():
    path = sys.argv[1]
    out = {"parts": []}
    channels = {}
    with OpenEXR.File(path, separate_channels=True) as f:
        for part in f.parts:
            names = sorted(part.channels.keys())
            out["parts"].append({
                "name": part.name(),
                "channels": [[n, str(part.channels[n].pixels.dtype)] for n in names],
            })
            for n in names:
                channels[n] = part.channels[n].pixels
    depth = channels.get("depth.Z")
    if depth is not None:
        background = depth >= 1e9
        out["background_depth"] = sorted({float(v) for v in depth[background]})[:3]
        fg = depth[~background]
        out["foreground_depth"] = [float(fg.min()), float(fg.max())] if fg.size else []
        out["foreground_pixels"] = int(fg.size)
        if all(k in channels for k in ("normal.X", "normal.Y", "normal.Z")):
            n = np.stack([channels["normal.X"], channels["normal.Y"], channels["normal.Z"]], -1)
            length = np.linalg.norm(n[~background], axis=-1)
            out["normal_length_error"] = float(np.abs(length - 1).max()) if length.size else None
        alpha = channels.get("A")
        if alpha is not None:
            # The sky matte: 1 where geometry was drawn, 0 where the depth is the background.
            out["alpha_on_background"] = sorted({float(v) for v in alpha[background]})[:3]
            out["alpha_on_foreground_min"] = float(alpha[~background].min()) if fg.size else None
        sky = channels.get("sky.B")
        if sky is not None and "B" in channels:
            # Colour and sky add up to the frame: each is zero where the other is not.
            out["sky_on_foreground_max"] = float(sky[~background].max()) if fg.size else None
            out["color_on_background_max"] = float(channels["B"][background].max())
            out["sky_on_background_min"] = float(sky[background].min())
        ids = channels.get("shape.id")
        if ids is not None:
            out["shape_ids"] = sorted({int(v) for v in ids[~background]})
            out["shape_ids_on_background"] = sorted({float(v) for v in ids[background]})
    ao = channels.get("ao.Y")
    if ao is not None:
        out["ao_range"] = [float(ao.min()), float(ao.max())]
    print(json.dumps(out))


if __name__ == "__main__":
    main()
