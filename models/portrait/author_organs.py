#!/usr/bin/env python3
"""Writes organs.json, the portrait's cartoon organ library (docs/portrait.md).

Every variant is a set of rig parts (docs/rig-format.md) drawn in the kid's
style and frame (models/rigs/author_rigs.py): the same anchors, blendshapes
and 2.5D views, so a composed portrait blinks, smiles, talks and turns as the
kid does. A variant of a landmark class (face, eyes, brows, nose, mouth) also
lists the iBUG landmark points its drawing depicts, sampled from the very
curves it draws; toonface measures its descriptor from them on load.
Colours are palette keys ("$skin"), filled in when a portrait is composed.

Run: python3 models/portrait/author_organs.py   (rewrites organs.json next to it)
"""
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "rigs"))
from author_rigs import STROKE, band, blink, ellipse, gaze, mirror, mouth_blendshapes, pts, r4, rect  # noqa: E402

EYE_Y = -0.02  # the eye centres' height, as the kid's
LAYERS = ["body", "hair back", "ears", "face", "beard", "cheeks", "nose", "mouth", "eyes", "hair front",
          "brows", "glasses"]
PALETTE = {
    "skin": "#ffddbd", "skin_shade": "#f0c0a0", "ink": "#4a2e28", "hair": "#683e28", "hair_light": "#7a4a30",
    "hair_ink": "#3a2118", "brows": "#583422", "mouth": "#a02c3c", "lips": "#8a3440", "iris": "#4a84c4",
    "iris_dark": "#2f5f9c", "iris_light": "#7fb4e6", "pupil": "#1c1c28", "white": "#ffffff",
    "blush": "#ff808c", "shirt": "#fab03c", "shirt_shade": "#e8902c", "tongue": "#e06878",
    "frames": "#2c2c34",
}


def p3(index, x, y):
    return [index, r4(x), r4(y)]


def mirror_x(points):
    """Left-organ landmark points -> the right organ's (iBUG relabelling)."""
    flip = {17: 26, 18: 25, 19: 24, 20: 23, 21: 22, 36: 45, 37: 44, 38: 43, 39: 42, 40: 47, 41: 46}
    return [p3(flip[i], -x, y) for i, x, y in points]


# ---------------------------------------------------------------- face
def face_outline(w, d, p, k, n=64):
    """Upper half an ellipse (w x 1.05); lower half a superellipse of
    exponent p (2 round, > 2 square, < 2 pointed) whose sides narrow by k
    toward the chin (heart)."""
    out = []
    for i in range(n):
        t = 2 * math.pi * i / n
        c, s = math.cos(t), math.sin(t)
        if s >= 0:
            out.append((w * c, 1.05 * s))
        else:
            out.append(lower_point(w, d, p, k, t))
    return out


def lower_point(w, d, p, k, t):
    c, s = math.cos(t), math.sin(t)
    e = 2.0 / p
    x = w * math.copysign(abs(c) ** e, c) * (1 - k * s * s)
    y = -d * abs(s) ** e
    return (x, y)


def face_variant(name, label, w, d, p, k):
    outline = face_outline(w, d, p, k)
    points = [p3(i, *lower_point(w, d, p, k, math.pi + math.pi * i / 16)) for i in range(17)]
    ear = [
        {"name": "ear_left", "layer": "ears", "shape": ellipse(0, 0, 0.15, 0.2), "anchor": [r4(-w + 0.04), -0.08, -0.3],
         "fill": "$skin", "stroke": {"colour": "$ink", "width": STROKE},
         "views": [{"yaw": 40, "scale": [0.75, 1], "offset": [0.05, 0], "depth": -0.3}]},
        {"name": "inner_ear_left", "layer": "ears", "shape": ellipse(0.02, 0, 0.07, 0.11), "anchor_of": "ear_left",
         "fill": "$skin_shade", "views": [{"yaw": 40, "scale": [0.75, 1], "offset": [0.05, 0], "depth": -0.3}]},
    ]
    parts = ear + mirror(ear) + [
        {"name": "face", "layer": "face", "shape": {"polygon": pts(outline)}, "anchor": [0, 0, 0], "attach": "surface",
         "fill": "$skin", "stroke": {"colour": "$ink", "width": STROKE}},
    ]
    return {"name": name, "label": label, "points": points, "parts": parts}


def faces():
    return [
        face_variant("oval", "Oval", 0.96, 1.16, 2.0, 0.16),
        face_variant("round", "Round", 1.04, 0.9, 2.15, 0.06),
        face_variant("square", "Square", 1.0, 0.98, 3.4, 0.02),
        face_variant("long", "Long", 0.9, 1.2, 2.2, 0.1),
        face_variant("heart", "Heart", 1.04, 1.04, 1.75, 0.34),
        face_variant("pointed", "Pointed chin", 0.95, 1.12, 1.45, 0.18),
    ]


# ---------------------------------------------------------------- eyes
def eye_variant(name, label, rx, ry, tilt_deg, spacing):
    """The kid's eye at radii (rx, ry), its outer corner raised by tilt_deg,
    its centre spacing from the middle."""
    # The left eye's outer corner is at -x: raising it turns it clockwise.
    tilt = -tilt_deg
    s = min(rx / 0.14, ry / 0.175)
    anchor = [r4(-spacing), EYE_Y, 0.72]
    iris = ellipse(r4(0.01 * s), r4(-0.025 * s), r4(0.1 * s), r4(0.115 * s))
    pupil = ellipse(r4(0.01 * s), r4(-0.025 * s), r4(0.055 * s), r4(0.065 * s))
    highlight = ellipse(r4(0.045 * s), r4(0.03 * s), r4(0.032 * s), r4(0.032 * s))
    white = ellipse(0, 0, rx, ry)
    for shape in (white, iris, pupil, highlight):
        shape["ellipse"]["tilt_deg"] = tilt
    left = [
        {"name": "eye_white_left", "layer": "eyes", "shape": white, "anchor": anchor, "decal": True,
         "fill": "$white", "stroke": {"colour": "$ink", "width": STROKE}, "blendshapes": [blink("eye_open_l", 0.6)]},
        {"name": "iris_left", "layer": "eyes", "shape": iris, "anchor_of": "eye_white_left", "decal": True,
         "clip": "eye_white_left",
         "fill": {"linear": {"from": [0, r4(0.09 * s)], "to": [0, r4(-0.14 * s)], "colours": ["$iris_dark", "$iris_light"]}},
         "blendshapes": [blink("eye_open_l", 0.6)] + gaze(0.06, 0.04, 0.05)},
        {"name": "pupil_left", "layer": "eyes", "shape": pupil, "anchor_of": "eye_white_left", "decal": True,
         "clip": "eye_white_left", "fill": "$pupil",
         "blendshapes": [blink("eye_open_l", 0.6)] + gaze(0.065, 0.045, 0.055)},
        {"name": "highlight_left", "layer": "eyes", "shape": highlight, "anchor_of": "eye_white_left", "decal": True,
         "clip": "eye_white_left", "fill": "$white",
         "blendshapes": [blink("eye_open_l", 0.6)] + gaze(0.05, 0.035, 0.045)},
        {"name": "lid_left", "layer": "eyes", "shape": {"eyelid": {"eye_radii": [rx, ry], "tilt_deg": tilt}},
         "anchor_of": "eye_white_left", "decal": True, "fill": "$skin",
         "stroke": {"colour": "$ink", "width": r4(1.6 * STROKE)}, "blendshapes": [blink("eye_open_l", 0.6, lid=True)]},
    ]
    # Landmarks on the drawn outline: corners, and the lids a third of the
    # width in from each corner, turned with the eye.
    a = math.radians(tilt)
    on = [(-rx, 0), (-rx / 3, ry * math.sqrt(8) / 3), (rx / 3, ry * math.sqrt(8) / 3), (rx, 0),
          (rx / 3, -ry * math.sqrt(8) / 3), (-rx / 3, -ry * math.sqrt(8) / 3)]
    points = []
    for i, (x, y) in enumerate(on):
        xr, yr = x * math.cos(a) - y * math.sin(a), x * math.sin(a) + y * math.cos(a)
        points.append(p3(36 + i, anchor[0] + xr, anchor[1] + yr))
    return {"name": name, "label": label, "points": points + mirror_x(points), "parts": left + mirror(left)}


def eyes():
    return [
        eye_variant("round", "Round", 0.14, 0.175, 0, 0.37),
        eye_variant("big", "Big", 0.165, 0.2, 0, 0.38),
        eye_variant("small", "Small", 0.11, 0.135, 0, 0.36),
        eye_variant("almond", "Almond", 0.165, 0.115, 0, 0.37),
        eye_variant("upturned", "Upturned", 0.15, 0.15, 10, 0.37),
        eye_variant("downturned", "Downturned", 0.15, 0.15, -9, 0.37),
        eye_variant("wide_set", "Wide-set", 0.13, 0.16, 0, 0.44),
        eye_variant("close_set", "Close-set", 0.13, 0.16, 0, 0.3),
    ]


# ---------------------------------------------------------------- brows
def brow_variant(name, label, arch, slope, half_thickness, lift=0.0, peak=0.0, half_length=0.16):
    """A brow along mid(u) = arch * bump(u) + slope * u for u in -1 (outer
    end) .. 1 (inner end), `peak` moving the bump's top toward the outer end
    (an angled brow), thickest in its inner half."""
    def mid(u):
        v = (u - peak) / (1 - peak * math.copysign(1, u - peak)) if peak else u
        bump = 1 - abs(v) ** (1.2 if peak else 2)
        return 0.3 + lift + arch * bump - slope * u

    up, low = [], []
    for i in range(16):
        u = -1 + 2.0 * i / 15
        half = half_thickness * (0.55 + 0.45 * (0.5 + 0.5 * u)) * math.sqrt(1 - 0.9 * u * u) + 0.004
        up.append((half_length * u, mid(u) - 0.3 + half))
        low.append((half_length * u, mid(u) - 0.3 - half))
    part = {"name": "brow_left", "layer": "brows", "shape": band(up, low), "anchor": [-0.37, 0.3, 0.95],
            "decal": True, "fill": "$brows",
            "blendshapes": [{"param": "brow_l", "keys": [{"at": 1, "translate": [0, 0.09], "rotate_deg": 6}]}]}
    points = [p3(17 + i, -0.37 + half_length * u, mid(u)) for i, u in enumerate((-1, -0.5, 0, 0.5, 1))]
    return {"name": name, "label": label, "points": points + mirror_x(points),
            "parts": [part, {"name": "brow_right", "mirror_of": "brow_left"}]}


def brows():
    return [
        brow_variant("soft_arch", "Soft arch", 0.045, -0.012, 0.018),
        brow_variant("straight", "Straight", 0.008, 0.0, 0.02, lift=-0.01),
        brow_variant("high_arch", "High arch", 0.085, 0.005, 0.017, lift=0.03),
        brow_variant("angled", "Angled", 0.07, -0.01, 0.019, peak=-0.35),
        brow_variant("rising", "Rising", 0.03, 0.045, 0.018),
        brow_variant("falling", "Falling", 0.03, -0.05, 0.018, lift=-0.01),
        brow_variant("thick", "Thick", 0.04, 0.02, 0.034, lift=-0.015),
        brow_variant("thin", "Thin", 0.05, 0.0, 0.008, lift=0.02),
    ]


# ---------------------------------------------------------------- nose
def nose_variant(name, label, half_width, bottom_y, bridge=False):
    tip_y = bottom_y + 0.03
    ry = 0.042 * (0.8 + 0.2 * half_width / 0.06)
    parts = [{"name": "nose", "layer": "nose", "shape": ellipse(0, 0, half_width, r4(ry)), "anchor": [0, r4(tip_y), 1.0],
              "decal": True, "fill": "$skin_shade",
              "views": [{"yaw": 40, "scale": [1.2, 1], "offset": [-0.03, 0]},
                        {"yaw": -40, "scale": [1.2, 1], "offset": [0.03, 0]}]}]
    if bridge:
        # The ridge's shadow down to the tip, on one side (lit from the left).
        length = -0.1 - tip_y
        up = [(0.012 + 0.004 * i / 6, length * (1 - i / 6)) for i in range(7)]
        low = [(0.03 + 0.01 * i / 6, length * (1 - i / 6)) for i in range(7)]
        up, low = [(x, y) for x, y in up], [(x, y) for x, y in low]
        parts.append({"name": "nose_ridge", "layer": "nose",
                      "shape": {"band": {"upper": pts(sorted(up)), "lower": pts(sorted(low))}},
                      "anchor": [0, r4(tip_y), 1.0], "decal": True, "fill": "$skin_shade", "opacity": 0.7})
    points = [p3(27, 0, EYE_Y), p3(28, 0, EYE_Y + (tip_y - EYE_Y) / 3), p3(29, 0, EYE_Y + 2 * (tip_y - EYE_Y) / 3),
              p3(30, 0, tip_y), p3(31, -half_width * 1.15, bottom_y + 0.012), p3(32, -half_width * 0.55, bottom_y + 0.003),
              p3(33, 0, bottom_y), p3(34, half_width * 0.55, bottom_y + 0.003), p3(35, half_width * 1.15, bottom_y + 0.012)]
    return {"name": name, "label": label, "points": points, "parts": parts}


def noses():
    return [
        nose_variant("button", "Button", 0.06, -0.27),
        nose_variant("small", "Small", 0.045, -0.235),
        nose_variant("wide", "Wide", 0.095, -0.28),
        nose_variant("long", "Long", 0.06, -0.35, bridge=True),
        nose_variant("long_narrow", "Long and narrow", 0.044, -0.33, bridge=True),
        nose_variant("broad_long", "Broad and long", 0.09, -0.34, bridge=True),
    ]


# ---------------------------------------------------------------- mouth
def mouth_variant(name, label, half_width, lip, corner_lift=0.02):
    parts = [
        {"name": "mouth", "layer": "mouth", "shape": {"mouth": {"half_width": half_width, "corner_lift": corner_lift}},
         "anchor": [0, -0.52, 0.78], "decal": True, "fill": "$mouth", "stroke": {"colour": "$lips", "width": lip},
         "blendshapes": mouth_blendshapes()},
        {"name": "teeth", "layer": "mouth", "shape": rect(r4(-0.95 * half_width), -0.055, r4(0.95 * half_width), 0.09),
         "anchor_of": "mouth", "decal": True, "clip": "mouth", "fill": "$white",
         "blendshapes": [{"param": "smile", "keys": [{"at": 1, "translate": [0, 0.03]}]}]},
        {"name": "tongue", "layer": "mouth", "shape": ellipse(0, -0.1, r4(0.57 * half_width), 0.08), "anchor_of": "mouth",
         "decal": True, "clip": "mouth", "fill": "$tongue",
         "blendshapes": [{"param": "mouth_open", "keys": [{"at": 1, "translate": [0, -0.15]}]}]},
    ]
    # The closed mouth's line: y = lift * u^2 (the generator's rest upper
    # lip); its stroke is the lips, half of it above the line, half below.
    y0 = -0.52

    def line(x):
        return y0 + corner_lift * (x / half_width) ** 2

    h = lip / 2
    outer_up = [(-half_width, line(-half_width))] + [(x, line(x) + h) for x in
                                                      (-2 * half_width / 3, -half_width / 3, 0, half_width / 3, 2 * half_width / 3)]
    outer_up.append((half_width, line(half_width)))
    outer_low = [(x, line(x) - h) for x in (2 * half_width / 3, half_width / 3, 0, -half_width / 3, -2 * half_width / 3)]
    inner = [(-0.9 * half_width, line(-0.9 * half_width))] + [(x, line(x)) for x in (-half_width / 3, 0, half_width / 3)]
    inner += [(0.9 * half_width, line(0.9 * half_width))] + [(x, line(x)) for x in (half_width / 3, 0, -half_width / 3)]
    points = [p3(48 + i, x, y) for i, (x, y) in enumerate(outer_up + outer_low + inner)]
    return {"name": name, "label": label, "points": points, "parts": parts}


def mouths():
    return [
        mouth_variant("medium", "Medium", 0.21, 0.026),
        mouth_variant("small", "Small", 0.15, 0.024),
        mouth_variant("wide", "Wide", 0.29, 0.026),
        mouth_variant("full_lips", "Full lips", 0.21, 0.06),
        mouth_variant("wide_full", "Wide, full lips", 0.29, 0.058),
        mouth_variant("thin", "Thin lips", 0.21, 0.014),
    ]


# ---------------------------------------------------------------- hair
def arc(rx, ry, cy, a0_deg, a1_deg, n=45, wave=0.0, waves=0, bumps=0, bump=0.0):
    out = []
    a0, a1 = math.radians(a0_deg), math.radians(a1_deg)
    for i in range(n):
        a = a0 + (a1 - a0) * i / (n - 1)
        r = 1 + bump * abs(math.sin(bumps * a)) if bumps else 1
        x, y = rx * r * math.cos(a), cy + ry * r * math.sin(a)
        if waves:
            x += wave * math.sin(waves * (y - cy)) * math.copysign(1, math.cos(a))
        out.append((x, y))
    return out


def back(outline):
    # On the face's surface, not rigid: a rigid part anchored behind the head
    # swings the other way when it pitches and showed as a second outline
    # above the fringe at yaw 30 with pitch. Turned, it shows a little more
    # on the back of the head's side.
    return {"name": "hair_back", "layer": "hair back", "shape": {"polygon": pts(outline)}, "anchor": [0, 0, -0.8],
            "attach": "surface", "fill": "$hair", "stroke": {"colour": "$hair_ink", "width": STROKE},
            "views": [{"yaw": 30, "offset": [0.12, 0], "scale": [0.96, 1]},
                      {"yaw": -30, "offset": [-0.12, 0], "scale": [0.96, 1]}]}


def front(upper, lower):
    return {"name": "fringe", "layer": "hair front", "shape": band(upper, lower), "anchor": [0, 0, 0.9],
            "attach": "surface", "fill": {"linear": {"from": [0, 1.2], "to": [0, 0.4], "colours": ["$hair_light", "$hair"]}},
            "stroke": {"colour": "$hair_ink", "width": STROKE}}


def cap(bottom, width=1.06, locks=0.0, lock_count=2.5, part_at=None, n=61, top_r=1.15):
    """The hair over the forehead: from the skull's top down to bottom(ux)."""
    up, low = [], []
    for i in range(n):
        x = -width + 2 * width * i / (n - 1)
        ux = x / width
        top = 0.07 + top_r * math.sqrt(max(0.0, 1 - ux * ux))
        b = bottom(ux)
        if locks:
            b -= locks * abs(math.sin(lock_count * math.pi * (ux + 1)))
        if part_at is not None:
            b += 0.12 * math.exp(-((ux - part_at) ** 2) / 0.004)
        up.append((x, top))
        low.append((x, min(top, b)))
    return up, low


def hair_variant(name, label, parts):
    return {"name": name, "label": label, "parts": parts}


def hairs():
    bob_back = arc(1.14, 1.2, 0.06, -38, 218)
    fringe = cap(lambda ux: 0.64 - 0.6 * abs(ux) ** 2.6, locks=0.13)
    no_fringe = cap(lambda ux: 0.86 - 0.75 * abs(ux) ** 2.2, part_at=-0.35)
    short_back = arc(1.09, 1.14, 0.04, 5, 175)
    crew_back = arc(1.05, 1.1, 0.02, 20, 160)
    long_back = [(1.16, -1.75)] + arc(1.16, 1.24, 0.06, -20, 200) + [(-1.16, -1.75)]
    wavy_back = [(1.2, -1.7)] + arc(1.18, 1.26, 0.06, -20, 200, wave=0.05, waves=9) + [(-1.2, -1.7)]
    curly_back = arc(1.26, 1.3, 0.1, -30, 210, n=120, bumps=9, bump=0.06)
    side_low = lambda ux: 0.8 - 0.5 * abs(ux) ** 2 - 0.28 * max(0.0, ux + 0.2) * (1 - ux) / 1.2
    return [
        hair_variant("bob_fringe", "Bob with a fringe", [back(bob_back), front(*fringe)]),
        hair_variant("bob", "Bob, side part", [back(bob_back), front(*no_fringe)]),
        hair_variant("short", "Short", [back(short_back),
                                        front(*cap(lambda ux: 0.8 - 0.55 * abs(ux) ** 2.4, locks=0.05, lock_count=4))]),
        hair_variant("crew", "Crew cut", [back(crew_back),
                                          front(*cap(lambda ux: 0.9 - 0.5 * abs(ux) ** 2, width=1.03, top_r=1.1))]),
        hair_variant("long_straight", "Long, straight", [back(long_back), front(*no_fringe)]),
        hair_variant("long_fringe", "Long with a fringe", [back(long_back), front(*fringe)]),
        hair_variant("long_wavy", "Long, wavy", [back(wavy_back),
                                                 front(*cap(lambda ux: 0.8 - 0.7 * abs(ux) ** 2, locks=0.08, lock_count=3))]),
        hair_variant("curly", "Curly", [back(curly_back),
                                        front(*cap(lambda ux: 0.72 - 0.5 * abs(ux) ** 2, width=1.1, locks=0.09, lock_count=6,
                                                   top_r=1.2))]),
        hair_variant("side_swept", "Side-swept fringe", [back(short_back), front(*cap(side_low, locks=0.04, lock_count=3))]),
        hair_variant("receding", "Receding", [back(arc(1.07, 1.1, 0.02, -5, 185)),
                                              front(*cap(lambda ux: 1.0 - 0.5 * abs(ux) ** 1.6 + 0.12 * math.exp(-ux * ux / 0.08),
                                                         width=1.03, top_r=1.1))]),
        hair_variant("bald", "Bald", [back([(x, y) for x, y in arc(1.04, 0.62, -0.06, -10, 190, n=41)]),
                                      {"name": "scalp_shine", "layer": "hair front", "shape": ellipse(0.3, 0.82, 0.16, 0.07),
                                       "anchor": [0, 0, 0.9], "attach": "surface", "fill": "$white", "opacity": 0.35}]),
    ]


# ---------------------------------------------------------------- beard, glasses
def beards():
    jaw = face_outline(1.0, 1.0, 2.0, 0.16, n=64)
    lower = [(x, y) for x, y in jaw if y < -0.2]
    lower.sort(key=lambda p: p[0])
    full_up = [(x, -0.2 - 0.25 * (1 - (x / 1.0) ** 2) * 0.5) for x, _ in lower]
    moustache_up = [(0.2 * u, -0.38 + 0.015 * (1 - u * u)) for u in [i / 8 - 1 for i in range(17)]]
    moustache_low = [(0.2 * u, -0.45 + 0.05 * u * u) for u in [i / 8 - 1 for i in range(17)]]
    # Every face variant's jaw is inside this outline pushed out: the beards
    # are cut to the face's own outline ("clip"), so they end at its jaw.
    beyond = [(1.15 * x, -0.2 + 1.35 * (y + 0.2)) for x, y in lower]
    # Stubble is translucent, so it is drawn as bands (ladders of quads the
    # surface warp bends locally): an ear-clipped polygon's long slivers
    # overlap under the warp and show as darker seams at yaw 30. It keeps to
    # the jaw and the upper lip, off the cheeks and the mouth.
    jaw_low = [(x, y) for x, y in lower if y < -0.3]
    jaw_up = [(x, min(y + 0.2 + 0.12 * x * x, -0.3)) for x, y in jaw_low]
    jaw_low = [(1.15 * x, -0.2 + 1.35 * (y + 0.2)) for x, y in jaw_low]
    lip_up = [(0.24 * u, -0.37 + 0.015 * (1 - u * u)) for u in [i / 8 - 1 for i in range(17)]]
    lip_low = [(0.24 * u, -0.46 + 0.05 * u * u) for u in [i / 8 - 1 for i in range(17)]]

    # The draw order is the anchor's depth after the head's rotation, so a
    # part hangs from its own height: the full beard at the mouth's (always
    # behind the mouth, z 0.7 keeps it in front of the blush at pitch +-20),
    # the lip parts just above it (behind the mouth, the moustache in front).
    def hung(points, y0):
        return [(x, y - y0) for x, y in points]

    lip_y = -0.42
    smile = [{"param": "smile", "keys": [{"at": 1, "translate": [0, 0.02], "scale": [1.08, 1]}]}]
    stubble = {"name": "stubble", "layer": "beard", "shape": band(jaw_up, jaw_low),
               "anchor": [0, 0, 0.3], "attach": "surface", "clip": "face", "fill": "$hair", "opacity": 0.28}
    stubble_lip = {"name": "stubble_lip", "layer": "beard", "shape": band(hung(lip_up, lip_y), hung(lip_low, lip_y)),
                   "anchor": [0, lip_y, 0.7], "attach": "surface", "fill": "$hair", "opacity": 0.28,
                   "blendshapes": smile}
    full = {"name": "beard", "layer": "beard", "shape": {"polygon": pts(hung(full_up[::-1] + beyond, -0.52))},
            "anchor": [0, -0.52, 0.7], "attach": "surface", "clip": "face", "fill": "$hair",
            "stroke": {"colour": "$hair_ink", "width": STROKE}}
    moustache = {"name": "moustache", "layer": "beard",
                 "shape": band(hung(moustache_up, lip_y), hung(moustache_low, lip_y)),
                 "anchor": [0, lip_y, 0.85], "attach": "surface", "fill": "$hair", "blendshapes": smile}
    goatee = {"name": "goatee", "layer": "beard", "shape": ellipse(0, -0.78, 0.16, 0.13), "anchor": [0, 0, 0.3],
              "attach": "surface", "fill": "$hair", "stroke": {"colour": "$hair_ink", "width": STROKE},
              "blendshapes": [{"param": "mouth_open", "keys": [{"at": 1, "translate": [0, -0.1]}]}]}
    return [
        {"name": "none", "label": "None", "parts": []},
        {"name": "stubble", "label": "Stubble", "parts": [stubble, stubble_lip]},
        {"name": "moustache", "label": "Moustache", "parts": [moustache]},
        {"name": "goatee", "label": "Goatee and moustache", "parts": [goatee, moustache]},
        {"name": "full", "label": "Full beard", "parts": [full, moustache]},
    ]


def glasses():
    def frames(name, shape_left, width):
        left = {"name": "glasses_left", "layer": "glasses", "shape": shape_left, "anchor": [-0.37, -0.02, 0.86],
                "decal": True, "fill": "none", "stroke": {"colour": "$frames", "width": width, "closed": True}}
        bridge = {"name": "glasses_bridge", "layer": "glasses",
                  "shape": band([(-0.13, 0.03), (0, 0.05), (0.13, 0.03)], [(-0.13, 0.0), (0, 0.02), (0.13, 0.0)]),
                  "anchor": [0, 0.02, 0.95], "decal": True, "fill": "$frames"}
        return {"name": name, "label": name.replace("_", " ").capitalize(),
                "parts": [left, {"name": "glasses_right", "mirror_of": "glasses_left"}, bridge]}

    def rounded_rect(hw, hh, r, n=6):
        out = []
        for cx, cy, a0 in ((hw - r, hh - r, 0), (-hw + r, hh - r, 90), (-hw + r, -hh + r, 180), (hw - r, -hh + r, 270)):
            for i in range(n + 1):
                a = math.radians(a0 + 90 * i / n)
                out.append((cx + r * math.cos(a), cy + r * math.sin(a)))
        return {"polygon": pts(out)}

    return [
        {"name": "none", "label": "None", "parts": []},
        frames("round", ellipse(0, 0, 0.23, 0.23), 0.028),
        frames("rectangular", rounded_rect(0.25, 0.18, 0.06), 0.034),
    ]


# ---------------------------------------------------------------- the library
def canonical_points():
    """The kid's face as 68 landmarks: where a variant's own points go."""
    face = face_variant("kid", "", 1.0, 1.0, 2.0, 0.16)["points"]
    brow = brow_variant("kid", "", 0.045, 0.012, 0.018)["points"]
    nose = nose_variant("kid", "", 0.06, -0.27)["points"]
    eye = eye_variant("kid", "", 0.14, 0.175, 0, 0.37)["points"]
    mouth = mouth_variant("kid", "", 0.21, 0.024)["points"]
    by_index = {i: (x, y) for i, x, y in face + brow + nose + eye + mouth}
    return [[by_index[i][0], by_index[i][1]] for i in range(68)]


def library():
    sh_up, sh_low = [], []
    for i in range(25):
        x = -1.9 + 3.8 * i / 24
        ux = x / 1.9
        sh_up.append((x, -1.22 - 0.55 * abs(ux) ** 2.2 - 0.16 * math.exp(-x * x / 0.07)))
        sh_low.append((x, -4.0))
    breathe = lambda dy: [{"param": "breath", "keys": [{"at": 1, "translate": [0, dy]}]}]
    base = [
        {"name": "neck", "layer": "body", "shape": rect(-0.27, -1.6, 0.27, -0.5), "anchor": [0, 0, -3.0],
         "attach": "body", "fill": "$skin_shade", "stroke": {"colour": "$ink", "width": STROKE}, "blendshapes": breathe(0.015)},
        {"name": "shoulders", "layer": "body", "shape": band(sh_up, sh_low), "anchor": [0, 0, -2.9], "attach": "body",
         "fill": {"linear": {"from": [0, -1.2], "to": [0, -1.9], "colours": ["$shirt", "$shirt_shade"]}},
         "stroke": {"colour": "$ink", "width": STROKE}, "blendshapes": breathe(0.04)},
        {"name": "blush_left", "layer": "cheeks", "shape": ellipse(0, 0, 0.14, 0.075), "anchor": [-0.58, -0.3, 0.55],
         "decal": True, "fill": "$blush", "opacity": {"param": "blush", "keys": [[0, 0.45], [1, 0.9]]},
         "blendshapes": [{"param": "smile", "keys": [{"at": 1, "translate": [0, 0.03], "scale": [1.1, 1.1]}]}]},
        {"name": "blush_right", "mirror_of": "blush_left"},
    ]
    return {
        "format": "toonface-organs", "version": 1,
        "comment": "The portrait's cartoon organ library, in the kid's style and frame. Made by author_organs.py.",
        "head": {"radii": [1.0, 1.05], "surface_depth": 0.8, "neck_pivot": [0, -0.85]},
        "parameters": {"blush": {"min": 0, "max": 1, "rest": 0}},
        "layers": LAYERS,
        "palette": PALETTE,
        "canonical_points": [[r4(x), r4(y)] for x, y in canonical_points()],
        "parts": base,
        "classes": {"face": faces(), "eyes": eyes(), "brows": brows(), "nose": noses(), "mouth": mouths(),
                    "hair": hairs(), "beard": beards(), "glasses": glasses()},
    }


def main():
    path = os.path.join(HERE, "organs.json")
    with open(path, "w") as f:
        json.dump(library(), f, indent=1, separators=(",", ": "))
        f.write("\n")
    print("wrote", path)


if __name__ == "__main__":
    main()
