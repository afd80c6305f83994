#!/usr/bin/env python3
"""Writes the shipped rig files kid.json and cat.json (format: docs/rig-format.md).

The .json files are the rigs; this script is how their outlines were drawn
(sampled curves are easier to tune as formulas than as point lists).
Run: python3 models/rigs/author_rigs.py   (rewrites both files next to it)
"""
import json
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
STROKE = 0.024


def r4(v):
    return round(v, 4)


def pts(seq):
    return [[r4(x), r4(y)] for x, y in seq]


def band(upper, lower):
    return {"band": {"upper": pts(upper), "lower": pts(lower)}}


def rect(x0, y0, x1, y1):
    return {"polygon": pts([(x0, y0), (x1, y0), (x1, y1), (x0, y1)])}


def ellipse(cx, cy, rx, ry, samples=None):
    e = {"centre": [cx, cy], "radii": [rx, ry]}
    if samples:
        e["samples"] = samples
    return {"ellipse": e}


def blink(param, squash, lid=False):
    """Eye parts squash toward the anchor as the eye closes; a lid also closes."""
    keys = []
    for at in (0.0, 0.5):
        k = {"at": at, "scale": [1, r4(1 - squash * (1 - at))]}
        if lid:
            k["shape"] = {"open": at}
        keys.append(k)
    return {"param": param, "keys": keys}


def gaze(dx, dy_up, dy_down):
    return [
        {"param": "gaze_x", "keys": [{"at": -1, "translate": [-dx, 0]}, {"at": 1, "translate": [dx, 0]}]},
        {"param": "gaze_y", "keys": [{"at": -1, "translate": [0, -dy_down]}, {"at": 1, "translate": [0, dy_up]}]},
    ]


def mirror(parts, suffix_from="_left", suffix_to="_right"):
    out = []
    for p in parts:
        out.append({"name": p["name"].replace(suffix_from, suffix_to), "mirror_of": p["name"]})
    return out


def mouth_blendshapes():
    return [
        {"param": "mouth_open", "keys": [{"at": 0.5, "shape": {"open": 0.5}}, {"at": 1, "shape": {"open": 1}}]},
        {"param": "smile", "keys": [{"at": 1, "shape": {"smile": 1}}]},
        {"param": "mouth_wide", "keys": [{"at": -1, "shape": {"wide": -1}}, {"at": 1, "shape": {"wide": 1}}]},
    ]


def write(name, rig):
    path = os.path.join(HERE, name + ".json")
    with open(path, "w") as f:
        json.dump(rig, f, indent=1, separators=(",", ": "))
        f.write("\n")
    print("wrote", path)


# ---------------------------------------------------------------- kid
def kid():
    skin, skin_shade, ink = "#ffddbd", "#f0c0a0", "#4a2e28"
    hair, hair_ink, brow = "#683e28", "#3a2118", "#583422"
    white, iris, pupil = "#ffffff", "#4a84c4", "#1c1c28"
    mouth, blush, shirt = "#a02c3c", "#ff808c", "#fab03c"

    face = []
    for i in range(64):
        t = 2 * math.pi * i / 64
        s, c = math.sin(t), math.cos(t)
        face.append((c, 1.05 * s) if s >= 0 else (c * (1.0 - 0.16 * s * s), s))

    a0 = -38.0 * math.pi / 180
    a1 = math.pi - a0
    hair_back = [(1.14 * math.cos(a0 + (a1 - a0) * i / 44), 0.06 + 1.2 * math.sin(a0 + (a1 - a0) * i / 44))
                 for i in range(45)]

    fr_up, fr_low = [], []
    for i in range(61):
        x = -1.06 + 2.12 * i / 60
        ux = x / 1.06
        top = 0.07 + 1.15 * math.sqrt(max(0.0, 1 - ux * ux))
        lock = abs(math.sin(2.5 * math.pi * (ux + 1)))
        bottom = 0.64 - 0.6 * abs(ux) ** 2.6 - 0.13 * lock
        fr_up.append((x, top))
        fr_low.append((x, min(top, bottom)))

    br_up, br_low = [], []
    for i in range(16):
        u = -1 + 2.0 * i / 15
        mid = 0.045 * (1 - u * u) + 0.012 * u
        half = 0.012 + 0.018 * (0.5 + 0.5 * u) * math.sqrt(1 - 0.9 * u * u)
        br_up.append((0.16 * u, mid + half))
        br_low.append((0.16 * u, mid - half))

    sh_up, sh_low = [], []
    for i in range(25):
        x = -1.9 + 3.8 * i / 24
        ux = x / 1.9
        sh_up.append((x, -1.22 - 0.55 * abs(ux) ** 2.2 - 0.16 * math.exp(-x * x / 0.07)))
        sh_low.append((x, -4.0))

    breathe = lambda dy: [{"param": "breath", "keys": [{"at": 1, "translate": [0, dy]}]}]
    eye_anchor = [-0.37, -0.02, 0.72]
    eye_r = [0.14, 0.175]
    left_eye = [
        {"name": "eye_white_left", "shape": ellipse(0, 0, *eye_r), "anchor": eye_anchor, "decal": True,
         "fill": white, "stroke": {"colour": ink, "width": STROKE}, "blendshapes": [blink("eye_open_l", 0.6)]},
        {"name": "iris_left", "shape": ellipse(0.01, -0.025, 0.1, 0.115), "anchor_of": "eye_white_left",
         "decal": True, "clip": "eye_white_left",
         "fill": {"linear": {"from": [0, 0.09], "to": [0, -0.14], "colours": ["#2f5f9c", "#7fb4e6"]}},
         "blendshapes": [blink("eye_open_l", 0.6)] + gaze(0.06, 0.04, 0.05)},
        {"name": "pupil_left", "shape": ellipse(0.01, -0.025, 0.055, 0.065), "anchor_of": "eye_white_left",
         "decal": True, "clip": "eye_white_left", "fill": pupil,
         "blendshapes": [blink("eye_open_l", 0.6)] + gaze(0.065, 0.045, 0.055)},
        {"name": "highlight_left", "shape": ellipse(0.045, 0.03, 0.032, 0.032), "anchor_of": "eye_white_left",
         "decal": True, "clip": "eye_white_left", "fill": white,
         "blendshapes": [blink("eye_open_l", 0.6)] + gaze(0.05, 0.035, 0.045)},
        {"name": "lid_left", "shape": {"eyelid": {"eye_radii": eye_r}}, "anchor_of": "eye_white_left",
         "decal": True, "fill": skin, "stroke": {"colour": ink, "width": r4(1.6 * STROKE)},
         "blendshapes": [blink("eye_open_l", 0.6, lid=True)]},
    ]
    ear_left = [
        {"name": "ear_left", "shape": ellipse(0, 0, 0.15, 0.2), "anchor": [-0.96, -0.08, -0.3], "fill": skin,
         "stroke": {"colour": ink, "width": STROKE},
         "views": [{"yaw": 40, "scale": [0.75, 1], "offset": [0.05, 0], "depth": -0.3}]},
        {"name": "inner_ear_left", "shape": ellipse(0.02, 0, 0.07, 0.11), "anchor_of": "ear_left",
         "fill": skin_shade, "views": [{"yaw": 40, "scale": [0.75, 1], "offset": [0.05, 0], "depth": -0.3}]},
    ]
    parts = [
        {"name": "neck", "layer": "body", "shape": rect(-0.27, -1.6, 0.27, -0.5), "anchor": [0, 0, -3.0],
         "attach": "body", "fill": skin_shade, "stroke": {"colour": ink, "width": STROKE},
         "blendshapes": breathe(0.015)},
        {"name": "shoulders", "layer": "body", "shape": band(sh_up, sh_low), "anchor": [0, 0, -2.9],
         "attach": "body", "fill": {"linear": {"from": [0, -1.2], "to": [0, -1.9], "colours": [shirt, "#e8902c"]}},
         "stroke": {"colour": ink, "width": STROKE}, "blendshapes": breathe(0.04)},
        # On the face's surface: rigid and anchored behind the head, it swung
        # the other way when the head pitched (a second outline above the
        # fringe at yaw 30 with pitch).
        {"name": "hair_back", "layer": "hair back", "shape": {"polygon": pts(hair_back)}, "anchor": [0, 0, -0.8],
         "attach": "surface", "fill": hair, "stroke": {"colour": hair_ink, "width": STROKE},
         "views": [{"yaw": 30, "offset": [0.12, 0], "scale": [0.96, 1]},
                   {"yaw": -30, "offset": [-0.12, 0], "scale": [0.96, 1]}]},
    ] + ear_left + mirror(ear_left) + [
        {"name": "face", "layer": "face", "shape": {"polygon": pts(face)}, "anchor": [0, 0, 0], "attach": "surface",
         "fill": skin, "stroke": {"colour": ink, "width": STROKE}},
        {"name": "blush_left", "layer": "cheeks", "shape": ellipse(0, 0, 0.14, 0.075), "anchor": [-0.58, -0.3, 0.55],
         "decal": True, "fill": blush, "opacity": {"param": "blush", "keys": [[0, 0.45], [1, 0.9]]},
         "blendshapes": [{"param": "smile", "keys": [{"at": 1, "translate": [0, 0.03], "scale": [1.1, 1.1]}]}]},
        {"name": "blush_right", "mirror_of": "blush_left"},
        {"name": "nose", "layer": "nose", "shape": ellipse(0, 0, 0.06, 0.042), "anchor": [0, -0.24, 1.0],
         "decal": True, "fill": skin_shade,
         "views": [{"yaw": 40, "scale": [1.2, 1], "offset": [-0.03, 0]}, {"yaw": -40, "scale": [1.2, 1], "offset": [0.03, 0]}]},
        {"name": "mouth", "layer": "mouth", "shape": {"mouth": {}}, "anchor": [0, -0.52, 0.78], "decal": True,
         "fill": mouth, "stroke": {"colour": ink, "width": STROKE}, "blendshapes": mouth_blendshapes()},
        {"name": "teeth", "layer": "mouth", "shape": rect(-0.2, -0.055, 0.2, 0.09), "anchor_of": "mouth",
         "decal": True, "clip": "mouth", "fill": white,
         "blendshapes": [{"param": "smile", "keys": [{"at": 1, "translate": [0, 0.03]}]}]},
        {"name": "tongue", "layer": "mouth", "shape": ellipse(0, -0.1, 0.12, 0.08), "anchor_of": "mouth",
         "decal": True, "clip": "mouth", "fill": "#e06878",
         "blendshapes": [{"param": "mouth_open", "keys": [{"at": 1, "translate": [0, -0.15]}]}]},
    ] + left_eye + mirror(left_eye) + [
        {"name": "fringe", "layer": "hair front", "shape": band(fr_up, fr_low), "anchor": [0, 0, 0.9],
         "attach": "surface", "fill": {"linear": {"from": [0, 1.2], "to": [0, 0.4], "colours": ["#7a4a30", hair]}},
         "stroke": {"colour": hair_ink, "width": STROKE}},
        {"name": "brow_left", "layer": "brows", "shape": band(br_up, br_low), "anchor": [-0.37, 0.3, 0.95],
         "decal": True, "fill": brow,
         "blendshapes": [{"param": "brow_l", "keys": [{"at": 1, "translate": [0, 0.09], "rotate_deg": 6}]}]},
        {"name": "brow_right", "mirror_of": "brow_left"},
    ]
    return {
        "format": "toonface-rig", "version": 1, "name": "kid",
        "comment": "A round-faced kid with a brown bob; symmetric about x = 0. Made by author_rigs.py.",
        "head": {"radii": [1.0, 1.05], "surface_depth": 0.8, "neck_pivot": [0, -0.85]},
        "parameters": {"blush": {"min": 0, "max": 1, "rest": 0}},
        "parts": parts,
    }


# ---------------------------------------------------------------- cat
def cat():
    fur, fur_light, fur_dark, ink = "#f29a44", "#f8b866", "#c8682a", "#4a2a18"
    cream, pink, eye_green, pupil = "#fff4e2", "#f28a9a", "#8fd04a", "#1a1a12"

    head = []
    n = 84
    for i in range(n):
        t = 2 * math.pi * i / n
        c, s = math.cos(t), math.sin(t)
        rx, ry = 1.12, 0.94
        x, y = rx * c, ry * s
        if s < 0.15:
            # Cheek fluff: three tufts on each lower side.
            side = abs(c)
            tuft = max(0.0, side - 0.45) * 0.16 * abs(math.sin(7 * t))
            x += math.copysign(tuft, c)
            y -= tuft * 0.4
        head.append((x, y))

    def ear(outer_x):
        # Left ear (image left): tip up and out.
        return {"polygon": pts([(0.26, -0.18), (0.05, 0.22), (-0.07, 0.42), (-0.16, 0.25), (-0.28, -0.16)])}

    ear_left = [
        {"name": "ear_left", "shape": ear(-1), "anchor": [-0.62, 0.78, -0.2], "fill": fur,
         "stroke": {"colour": ink, "width": STROKE},
         "blendshapes": [{"param": "ear_twitch", "keys": [{"at": 1, "rotate_deg": 14, "origin": [0, -0.15]}]}],
         "views": [{"yaw": 35, "scale": [0.7, 0.95], "offset": [0.06, 0], "depth": -1.0}]},
        {"name": "inner_ear_left", "shape": {"polygon": pts([(0.14, -0.12), (-0.05, 0.3), (-0.17, -0.1)])},
         "anchor_of": "ear_left", "fill": pink,
         "blendshapes": [{"param": "ear_twitch", "keys": [{"at": 1, "rotate_deg": 14, "origin": [0, -0.15]}]}],
         "views": [{"yaw": 35, "scale": [0.7, 0.95], "offset": [0.06, 0], "depth": -1.0}]},
    ]
    eye_anchor = [-0.4, 0.06, 0.74]
    eye_r = [0.17, 0.2]
    left_eye = [
        {"name": "eye_white_left", "shape": ellipse(0, 0, *eye_r), "anchor": eye_anchor, "decal": True,
         "fill": {"linear": {"from": [0, 0.2], "to": [0, -0.2], "colours": ["#b8e878", eye_green]}},
         "stroke": {"colour": ink, "width": r4(1.2 * STROKE)}, "blendshapes": [blink("eye_open_l", 0.7)]},
        {"name": "pupil_left", "shape": ellipse(0, 0, 0.04, 0.15), "anchor_of": "eye_white_left", "decal": True,
         "clip": "eye_white_left", "fill": pupil,
         "blendshapes": [blink("eye_open_l", 0.7)] + gaze(0.09, 0.05, 0.05) +
                        [{"param": "pupil", "keys": [{"at": 1, "scale": [3.2, 1.0]}]}]},
        {"name": "highlight_left", "shape": ellipse(0.06, 0.07, 0.035, 0.04), "anchor_of": "eye_white_left",
         "decal": True, "clip": "eye_white_left", "fill": "#ffffff",
         "blendshapes": [blink("eye_open_l", 0.7)] + gaze(0.05, 0.03, 0.03)},
        {"name": "lid_left", "shape": {"eyelid": {"eye_radii": eye_r, "margin": 0.05}}, "anchor_of": "eye_white_left",
         "decal": True, "fill": fur, "stroke": {"colour": ink, "width": r4(1.7 * STROKE)},
         "blendshapes": [blink("eye_open_l", 0.7, lid=True)]},
    ]
    stripes = []
    for k, (x, h) in enumerate([(-0.16, 0.24), (0.0, 0.3), (0.16, 0.24)]):
        stripes.append({"name": "stripe_%d" % k, "shape": {"polygon": pts(
            [(x - 0.05, 0.9), (x + 0.05, 0.9), (x + 0.012, 0.9 - h), (x - 0.012, 0.9 - h)])},
            "anchor": [0, 0, 0.4], "attach": "surface", "fill": fur_dark})
    whiskers_left = []
    for k, (y, tilt) in enumerate([(0.03, 0.05), (-0.04, -0.02), (-0.11, -0.09)]):
        whiskers_left.append({"name": "whisker_%d_left" % k, "shape": {"polygon": pts(
            [(0, 0), (-0.3, y * 0.3 + tilt * 0.5 + 0.012), (-0.62, y + tilt)])},
            "anchor": [-0.34, -0.36, 0.82], "fill": "none", "stroke": {"colour": ink, "width": 0.014, "closed": False},
            "blendshapes": [{"param": "smile", "keys": [{"at": 1, "rotate_deg": -5}]}],
            # The far side's whiskers foreshortened: drawn full length they
            # crossed the cheek's outline at yaw 30.
            "views": [{"yaw": 30, "scale": [0.55, 1]}]})
    brow_left = {"name": "brow_left", "shape": {"path": {"start": [-0.12, 0.0], "curves": [
        [-0.06, 0.1, 0.06, 0.1, 0.13, 0.01], [0.06, 0.035, -0.06, 0.035, -0.12, 0.0]]}},
        "anchor": [-0.4, 0.34, 0.8], "decal": True, "fill": fur_dark,
        "blendshapes": [{"param": "brow_l", "keys": [{"at": 1, "translate": [0, 0.08], "rotate_deg": 8}]}]}
    parts = [
        {"name": "body", "layer": "body", "shape": {"path": {"start": [-1.5, -4.0], "curves": [
            [-1.5, -2.0, -0.6, -1.0, -0.3, -0.6], [-0.1, -0.5, 0.1, -0.5, 0.3, -0.6], [0.6, -1.0, 1.5, -2.0, 1.5, -4.0], [0.5, -4.0, -0.5, -4.0, -1.5, -4.0]]}},
         "anchor": [0, 0, -2.9], "attach": "body", "fill": fur, "stroke": {"colour": ink, "width": STROKE},
         "blendshapes": [{"param": "breath", "keys": [{"at": 1, "scale": [1.02, 1.0], "translate": [0, 0.04]}]}]},
        {"name": "chest", "layer": "body", "shape": ellipse(0, -1.9, 0.55, 0.7), "anchor": [0, 0, -2.8],
         "attach": "body", "fill": cream,
         "blendshapes": [{"param": "breath", "keys": [{"at": 1, "translate": [0, 0.04]}]}]},
        {"name": "collar", "layer": "accessories", "shape": band([(-0.42, -1.02), (-0.2, -1.1), (0, -1.12), (0.2, -1.1), (0.42, -1.02)],
                                                                [(-0.42, -1.14), (-0.2, -1.22), (0, -1.24), (0.2, -1.22), (0.42, -1.14)]),
         "anchor": [0, 0, -2.7], "attach": "body", "fill": "#d02a3a", "stroke": {"colour": ink, "width": STROKE},
         "blendshapes": [{"param": "breath", "keys": [{"at": 1, "translate": [0, 0.04]}]}]},
        {"name": "bell", "layer": "accessories", "shape": ellipse(0, -1.3, 0.09, 0.09), "anchor": [0, 0, -2.6],
         "attach": "body", "fill": {"linear": {"from": [0, -1.22], "to": [0, -1.38], "colours": ["#ffe680", "#d8a020"]}},
         "stroke": {"colour": ink, "width": STROKE},
         "blendshapes": [{"param": "breath", "keys": [{"at": 1, "translate": [0, 0.04]}]}]},
    ] + ear_left + mirror(ear_left) + [
        {"name": "face", "layer": "face", "shape": {"polygon": pts(head)}, "anchor": [0, 0, 0], "attach": "surface",
         "fill": {"linear": {"from": [0, 0.9], "to": [0, -0.9], "colours": [fur_light, fur]}},
         "stroke": {"colour": ink, "width": STROKE}},
    ] + stripes + [
        {"name": "muzzle", "layer": "face", "shape": {"path": {"start": [0, -0.12], "curves": [
            [0.2, -0.1, 0.44, -0.16, 0.44, -0.36], [0.44, -0.58, 0.16, -0.64, 0, -0.6],
            [-0.16, -0.64, -0.44, -0.58, -0.44, -0.36], [-0.44, -0.16, -0.2, -0.1, 0, -0.12]]}},
         "anchor": [0, 0, 0.82], "decal": True, "fill": cream},
        {"name": "mouth", "layer": "mouth", "shape": {"mouth": {"half_width": 0.13, "max_open": 0.26,
                                                                 "corner_lift": 0.025, "smile_lift": 0.09}},
         "anchor": [0, -0.44, 0.85], "decal": True, "fill": "#7a1e2e", "stroke": {"colour": ink, "width": STROKE},
         "blendshapes": mouth_blendshapes()},
        {"name": "fangs", "layer": "mouth", "shape": {"polygon": pts([(-0.1, 0.06), (-0.06, 0.06), (-0.08, -0.045),
                                                                      (0.08, -0.045), (0.06, 0.06), (0.1, 0.06), (0.1, 0.1), (-0.1, 0.1)])},
         "anchor_of": "mouth", "decal": True, "clip": "mouth", "fill": "#ffffff"},
        {"name": "tongue", "layer": "mouth", "shape": ellipse(0, -0.09, 0.09, 0.07), "anchor_of": "mouth",
         "decal": True, "clip": "mouth", "fill": pink,
         "blendshapes": [{"param": "mouth_open", "keys": [{"at": 1, "translate": [0, -0.14]}]}]},
        {"name": "nose", "layer": "nose", "shape": {"path": {"start": [0, -0.07], "curves": [
            [0.04, -0.04, 0.1, 0.0, 0.09, 0.03], [0.08, 0.06, -0.08, 0.06, -0.09, 0.03],
            [-0.1, 0.0, -0.04, -0.04, 0, -0.07]]}},
         "anchor": [0, -0.22, 1.0], "decal": True, "fill": pink, "stroke": {"colour": ink, "width": r4(0.8 * STROKE)},
         "views": [{"yaw": 40, "offset": [-0.03, 0]}, {"yaw": -40, "offset": [0.03, 0]}]},
    ] + whiskers_left + mirror(whiskers_left) + left_eye + mirror(left_eye) + [brow_left, {"name": "brow_right", "mirror_of": "brow_left"}]
    return {
        "format": "toonface-rig", "version": 1, "name": "cat",
        "comment": "An orange tabby cat with pointed ears, slit pupils and whiskers. Made by author_rigs.py.",
        "head": {"radii": [1.12, 0.94], "surface_depth": 0.75, "neck_pivot": [0, -0.8]},
        "parameters": {"ear_twitch": {"min": 0, "max": 1, "rest": 0}, "pupil": {"min": 0, "max": 1, "rest": 0}},
        "parts": parts,
    }


if __name__ == "__main__":
    write("kid", kid())
    write("cat", cat())
