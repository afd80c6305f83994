#!/usr/bin/env python3
"""Writes the VDFES kid: a character drawn without an artist (docs/vdfes.md).

An analytic 3D head (an ellipsoid skull, a bowl-cut hair cap, a fringe, ears,
eyes with pupils and lids, brows, a nose, a mouth) is drawn orthographically
at every key view of the grid, hidden strokes left out, into one Inkscape
SVG per expression set (one layer per view, laid out as a model sheet), with
the template the builder reads and the 3D truth of every stroke. Some views
are styled on purpose, so view-dependence is exercised: at longitude 45 the
far eye is drawn larger and the nose sharper; at 90 the ear is turned to the
viewer.

Run: python3 models/vdfes/author_kid.py [OUT_DIR]  (default: models/vdfes/kid)
Deterministic: the same files byte for byte on every run.
"""
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))

LATITUDES = [-30, 0, 30]
LONGITUDES = [-90, -45, 0, 45, 90]
DRAWN_LONGITUDES = [0, 45, 90]  # symmetric: the builder mirrors the rest
BOX_MIN = [-1.25, -1.25, -1.15]
BOX_MAX = [1.25, 1.3, 1.15]
PX_PER_UNIT = 105.0
CELL_PX = 400.0
INK = "#3a2a24"

SKULL = ((0.0, 0.0, 0.0), (0.95, 1.05, 0.9))
HAIR = ((0.0, 0.05, -0.03), (1.03, 1.12, 1.0))
HAIR_CUT_Y = 0.42  # the bowl cut: hair above this height

COLOURS = {
    "skull": "#ffddbd", "hair": "#6a3e26", "fringe": "#6a3e26", "ear": "#f6c9a6",
    "eye": "#ffffff", "pupil": "#2a2430", "lid": "#f3c8a4", "brow": "#5a3420",
    "nose": "#f0c0a0", "mouth": "#b8485a",
}


# ---------------------------------------------------------------- geometry
def to_view(p, lat, lon):
    """The rotation of avatar/vdfes/view.hpp: yaw = longitude, pitch = -latitude."""
    yaw, pitch = math.radians(lon), math.radians(-lat)
    x1 = p[0] * math.cos(yaw) - p[2] * math.sin(yaw)
    z1 = p[0] * math.sin(yaw) + p[2] * math.cos(yaw)
    return (x1, p[1] * math.cos(pitch) + z1 * math.sin(pitch), -p[1] * math.sin(pitch) + z1 * math.cos(pitch))


def view_direction(lat, lon):
    """The world direction toward the viewer (the inverse rotation of +z)."""
    yaw, pitch = math.radians(lon), math.radians(-lat)
    # Inverse of to_view applied to (0, 0, 1).
    y = math.sin(pitch)
    z1 = math.cos(pitch)
    return (z1 * math.sin(yaw), y, z1 * math.cos(yaw))


def on_ellipsoid(ell, theta_deg, phi_deg, lift=0.0):
    """The point of the ellipsoid in the direction (azimuth theta from +z toward
    +x, elevation phi), pushed out by `lift` along the normal; and the normal."""
    (cx, cy, cz), (a, b, c) = ell
    t, f = math.radians(theta_deg), math.radians(phi_deg)
    d = (math.sin(t) * math.cos(f), math.sin(f), math.cos(t) * math.cos(f))
    s = 1.0 / math.sqrt((d[0] / a) ** 2 + (d[1] / b) ** 2 + (d[2] / c) ** 2)
    p = (d[0] * s, d[1] * s, d[2] * s)
    n = (p[0] / a ** 2, p[1] / b ** 2, p[2] / c ** 2)
    ln = math.sqrt(sum(v * v for v in n))
    n = tuple(v / ln for v in n)
    return (cx + p[0] + lift * n[0], cy + p[1] + lift * n[1], cz + p[2] + lift * n[2]), n


def ray_hits(ell, origin, direction, cut_y=None):
    """Whether the ray origin + t direction (t > 1e-6) meets the ellipsoid's
    solid (above cut_y when given)."""
    (cx, cy, cz), (a, b, c) = ell
    o = ((origin[0] - cx) / a, (origin[1] - cy) / b, (origin[2] - cz) / c)
    d = (direction[0] / a, direction[1] / b, direction[2] / c)
    qa = sum(v * v for v in d)
    qb = 2 * sum(o[i] * d[i] for i in range(3))
    qc = sum(v * v for v in o) - 1
    disc = qb * qb - 4 * qa * qc
    if disc <= 0:
        return False
    r = math.sqrt(disc)
    t0, t1 = (-qb - r) / (2 * qa), (-qb + r) / (2 * qa)
    t0 = max(t0, 1e-6)
    if cut_y is not None:  # clip [t0, t1] to y > cut_y
        dy = direction[1]
        if abs(dy) < 1e-12:
            if origin[1] <= cut_y:
                return False
        else:
            tc = (cut_y - origin[1]) / dy
            if dy > 0:
                t0 = max(t0, tc)
            else:
                t1 = min(t1, tc)
    return t1 > t0


def visible(p, normal, lat, lon, under_skull=False):
    """Whether the point faces the viewer and nothing is in front of it. A part
    drawn under the skull (an ear) is not hidden by it: its fill covers it."""
    v = view_direction(lat, lon)
    if normal is not None and sum(normal[i] * v[i] for i in range(3)) < 0.12:
        return False
    if not under_skull and ray_hits(SKULL, p, v):
        return False
    return not ray_hits(HAIR, p, v, HAIR_CUT_Y)


def hull(points):
    """Andrew's monotone chain over (x, y, payload): the convex outline, counter-clockwise."""
    pts = sorted(set(points))
    if len(pts) < 3:
        return pts

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def resample_loop(loop, n):
    """n points evenly spaced along the closed polyline."""
    seg = [math.dist(loop[i][:2], loop[(i + 1) % len(loop)][:2]) for i in range(len(loop))]
    total = sum(seg)
    out, i, acc = [], 0, 0.0
    for k in range(n):
        target = total * k / n
        while acc + seg[i] < target:
            acc += seg[i]
            i += 1
        t = (target - acc) / seg[i] if seg[i] > 0 else 0
        a, b = loop[i], loop[(i + 1) % len(loop)]
        out.append(tuple(a[j] + (b[j] - a[j]) * t for j in range(len(a))))
    return out


def silhouette(samples, lat, lon, n=64):
    """The outline of a convex solid's surface samples at the view: image points
    with the 3D points they come from."""
    projected = []
    for p in samples:
        q = to_view(p, lat, lon)
        projected.append((round(q[0], 9), round(q[1], 9), p[0], p[1], p[2]))
    outline = hull(projected)
    return resample_loop(outline, n)


def skull_samples():
    out = []
    for i in range(73):
        for j in range(144):
            out.append(on_ellipsoid(SKULL, j * 2.5, -90 + i * 2.5)[0])
    return out


def hair_samples():
    out = []
    for i in range(73):
        for j in range(144):
            p = on_ellipsoid(HAIR, j * 2.5, -90 + i * 2.5)[0]
            if p[1] >= HAIR_CUT_Y:
                out.append(p)
    # The cut's rim: the solid's flat underside.
    (cx, cy, cz), (a, b, c) = HAIR
    k = math.sqrt(max(0.0, 1 - ((HAIR_CUT_Y - cy) / b) ** 2))
    for j in range(288):
        t = 2 * math.pi * j / 288
        out.append((cx + a * k * math.sin(t), HAIR_CUT_Y, cz + c * k * math.cos(t)))
    return out


# ---------------------------------------------------------------- the face's strokes (3D loops)
def surface_loop(centre_theta, centre_phi, half_w_deg, half_h_deg, lift, n=24, shape=None, ell=SKULL):
    """A loop on the skull drawn in the (theta, phi) chart: an ellipse, or
    shape(u) -> (du, dv) in units of the half sizes for u in [0, 1)."""
    out = []
    for k in range(n):
        u = k / n
        if shape is None:
            du, dv = math.cos(2 * math.pi * u), math.sin(2 * math.pi * u)
        else:
            du, dv = shape(u)
        p, nrm = on_ellipsoid(ell, centre_theta + du * half_w_deg, centre_phi + dv * half_h_deg, lift)
        out.append((p, nrm))
    return out


def lens(u):  # a mouth: two arcs meeting at the corners
    a = 2 * math.pi * u
    return math.cos(a), math.sin(a) * (0.55 if math.sin(a) > 0 else 1.0)


def crescent(u):  # a brow: thick in the middle, pointed at the ends
    a = 2 * math.pi * u
    x = math.cos(a)
    return x, 0.35 * (1 - x * x) * (1 if math.sin(a) > 0 else -0.4) + 0.25 * (1 - x * x)


def upper_lid(open_amount):
    def shape(u):
        a = 2 * math.pi * u
        x = math.cos(a)
        top = math.sqrt(max(0.0, 1 - x * x))
        if math.sin(a) >= 0:  # the lid's top follows the eye's
            return x * 1.04, top * 1.04
        return x * 1.04, top * (2 * open_amount - 1)
    return shape


FRINGE_POINTS = 40


def fringe_shape(u):
    """The bangs: a straight top under the hair's edge, a scalloped bottom.
    Each half of the FRINGE_POINTS runs corner to corner, so the loop is as
    symmetric as the kid (both top corners and both bottom ones drawn)."""
    half = FRINGE_POINTS // 2
    k = round(u * FRINGE_POINTS)
    if k < half:  # the top, right to left
        return 1 - 2 * k / (half - 1), 1.0
    x = -1 + 2 * (k - half) / (half - 1)
    # Four scallops, as many on the left as on the right (the kid is symmetric).
    return x, -0.35 - 0.45 * abs(math.sin(4 * math.pi * (x + 1) / 2))


def ear_loop(side):
    """An ear at x = side (+1 right, -1 left): an ellipse in a plane turned 35
    deg toward the front, its inner edge inside the skull (drawn under it)."""
    out = []
    yaw = math.radians(35)
    normal = (side * math.cos(yaw), 0.0, math.sin(yaw))  # out and forward
    across = (-side * math.sin(yaw), 0.0, math.cos(yaw))  # in the ear's plane
    for k in range(20):
        a = 2 * math.pi * k / 20
        u, v = 0.1 * math.cos(a), 0.17 * math.sin(a)
        p = (side * 1.0 + u * across[0], -0.06 + v, -0.1 + u * across[2])
        out.append((p, normal))
    return out


def features(expression):
    """Every patch, extrusion and curve of the face: (component, role, closed, [(p, normal or None)])."""
    e = expression
    eye_y, eye_t = 2.0, 22.0
    f = []
    f.append(("fringe", "outline", True, surface_loop(0, 20, 34, 8, 0.015, n=FRINGE_POINTS, shape=fringe_shape, ell=HAIR)))
    for side, s in (("l", -1), ("r", 1)):
        f.append((f"ear_{side}", "outline", True, ear_loop(s)))
        lid_open = 0.0 if e == f"blink_{side}" else 0.85
        f.append((f"eye_{side}", "outline", True, surface_loop(s * eye_t, eye_y, 10, 11, 0.01)))
        f.append((f"pupil_{side}", "outline", True, surface_loop(s * (eye_t - 1.5), eye_y - 1.5, 5, 6.5, 0.02, n=16)))
        f.append((f"lid_{side}", "outline", True,
                  surface_loop(s * eye_t, eye_y, 10, 11, 0.03, n=24, shape=upper_lid(lid_open))))
        raise_deg = 5.0 if e == f"brow_raise_{side}" else 0.0
        f.append((f"brow_{side}", "outline", True,
                  surface_loop(s * (eye_t - 1), 18 + raise_deg, 11, 4, 0.02, n=24, shape=crescent)))
    # The nose: a base ring on the skull and its profile in the mid plane.
    # Its front outline spans the heights where the profile leaves the skull.
    f.append(("nose", "base", True, surface_loop(0, -10.5, 4.5, 4.5, 0.0, n=16)))
    top, _ = on_ellipsoid(SKULL, 0, -6)
    bottom, _ = on_ellipsoid(SKULL, 0, -15)
    tip = (0.0, -0.2, top[2] + 0.17)
    profile = [top, ((top[0] + tip[0]) / 2, (top[1] * 0.6 + tip[1] * 0.4), (top[2] + tip[2]) / 2 + 0.02),
               tip, (0.0, tip[1] - 0.04, tip[2] - 0.06), bottom]
    f.append(("nose", "profile", False, [(p, None) for p in profile]))
    mouth_open = 1.0 if e == "jaw_open" else 0.0
    f.append(("mouth", "outline", True,
              surface_loop(0, -31 - 3 * mouth_open, 15 - 3 * mouth_open, 3 + 7 * mouth_open, 0.01, n=28,
                           shape=lens)))
    return f


# ---------------------------------------------------------------- styling and drawing
def centroid(pts):
    return (sum(p[0] for p in pts) / len(pts), sum(p[1] for p in pts) / len(pts))


def styled(component, role, pts, lat, lon):
    """The artist's view-specific liberties (in head units of the image plane)."""
    if lon == 45 and component in ("eye_l", "pupil_l", "lid_l"):
        # The far eye drawn larger than its foreshortening, about the eye's centre.
        return [(c[0] + (p[0] - c[0]) * 1.25, c[1] + (p[1] - c[1]) * 1.12) for p in pts
                for c in [STYLE_CENTRE.get((lat, "eye_l"), centroid(pts))]]
    if lon == 45 and component == "nose" and role == "base":
        c = centroid(pts)  # sharper: the lowest point pulled down and out
        low = min(range(len(pts)), key=lambda i: pts[i][1])
        return [(p[0] + (0.03 if i == low else 0), p[1] - (0.05 if i == low else 0)) for i, p in enumerate(pts)]
    if lon == 90 and component == "ear_r":
        c = centroid(pts)  # turned to the viewer: as wide as it is drawn from the side
        return [(c[0] + (p[0] - c[0]) * 1.45, c[1] + (p[1] - c[1]) * 1.05) for p in pts]
    return pts


STYLE_CENTRE = {}


def path_data(pts, closed, to_px):
    """A smooth path through the points: Catmull-Rom as cubic Beziers."""
    q = [to_px(p) for p in pts]
    n = len(q)
    fmt = lambda v: ("%.2f" % v).rstrip("0").rstrip(".")  # noqa: E731
    d = ["M %s %s" % (fmt(q[0][0]), fmt(q[0][1]))]
    count = n if closed else n - 1
    for i in range(count):
        p0 = q[(i - 1) % n] if (closed or i > 0) else q[0]
        p1, p2 = q[i], q[(i + 1) % n]
        p3 = q[(i + 2) % n] if (closed or i + 2 < n) else q[-1]
        c1 = (p1[0] + (p2[0] - p0[0]) / 6, p1[1] + (p2[1] - p0[1]) / 6)
        c2 = (p2[0] - (p3[0] - p1[0]) / 6, p2[1] - (p3[1] - p1[1]) / 6)
        d.append("C %s %s %s %s %s %s" % tuple(fmt(v) for v in (c1[0], c1[1], c2[0], c2[1], p2[0], p2[1])))
    if closed:
        d.append("Z")
    return " ".join(d)


def projected_box(lat, lon):
    xs, ys = [], []
    for k in range(8):
        p = (BOX_MAX[0] if k & 1 else BOX_MIN[0], BOX_MAX[1] if k & 2 else BOX_MIN[1],
             BOX_MAX[2] if k & 4 else BOX_MIN[2])
        q = to_view(p, lat, lon)
        xs.append(q[0])
        ys.append(q[1])
    return min(xs), min(ys), max(xs), max(ys)


def component_of_colour(component):
    for key in ("skull", "hair", "fringe", "ear", "eye", "pupil", "lid", "brow", "nose", "mouth"):
        if component.startswith(key):
            return COLOURS[key]
    raise KeyError(component)


SKULL_SAMPLES = skull_samples()
HAIR_SAMPLES = hair_samples()
DRAW_ORDER = ["ear", "skull", "hair", "eye", "pupil", "lid", "brow", "nose", "mouth", "fringe"]


def draw_view(expression, lat, lon, keep=None):
    """The strokes of one view: [(component, role, closed, [image points])] and
    their truth; only the components in `keep` when given (an action set)."""
    strokes, truth = [], []
    component_order = {}
    for name, samples in (("skull", SKULL_SAMPLES), ("hair", HAIR_SAMPLES)):
        if keep is not None and name not in keep:
            continue
        outline = silhouette(samples, lat, lon)
        strokes.append((name, "silhouette", True, [(p[0], p[1]) for p in outline]))
        truth.append({"stroke": name + ".silhouette", "points": [[round(v, 5) for v in p[2:]] for p in outline]})
    for component, role, closed, loop in features(expression):
        if keep is not None and component not in keep:
            continue
        if role == "profile" and abs(lon) != 90:
            continue  # a profile is drawn where it is the outline: from the side
        if not all(visible(p, n, lat, lon, component.startswith("ear")) for p, n in loop):
            continue  # hidden, or partly: left out (it follows its parent)
        if component.startswith("ear"):
            # Over the skull where the ear faces the viewer; under it (its
            # root hidden) where it is seen from the front, edge on.
            v = view_direction(lat, lon)
            if sum(loop[0][1][i] * v[i] for i in range(3)) > 0.5:
                component_order[component] = "over"
        image = [to_view(p, lat, lon)[:2] for p, _ in loop]
        if component == "eye_l":
            STYLE_CENTRE[(lat, "eye_l")] = centroid(image)
        strokes.append((component, role, closed, styled(component, role, image, lat, lon)))
        truth.append({"stroke": component + "." + role, "points": [[round(v, 5) for v in p] for p, _ in loop]})
    return strokes, truth, component_order


def svg_for(expression, views, keep=None):
    cols = {lon: i for i, lon in enumerate(DRAWN_LONGITUDES)}
    rows = {lat: i for i, lat in enumerate(sorted({v[0] for v in views}, reverse=True))}
    width = CELL_PX * len(cols)
    height = CELL_PX * len(rows)
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           '<!-- Written by models/vdfes/author_kid.py: edit the script, not this file. -->',
           '<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape"'
           ' width="%d" height="%d" viewBox="0 0 %d %d">' % (width, height, width, height),
           '  <g inkscape:groupmode="layer" inkscape:label="#paper" id="paper">'
           '<rect x="0" y="0" width="%d" height="%d" fill="#fbf8f2"/></g>' % (width, height)]
    truth = {}
    for lat, lon in views:
        strokes, t, over = draw_view(expression, lat, lon, keep)
        truth["lat=%g lon=%g" % (lat, lon)] = t
        x0, y0, x1, y1 = projected_box(lat, lon)
        ox = CELL_PX * cols[lon] + CELL_PX / 2
        oy = CELL_PX * rows[lat] + CELL_PX / 2 + 6

        def to_px(p, x0=x0, y0=y0, x1=x1, y1=y1):
            return ((p[0] - (x0 + x1) / 2) * PX_PER_UNIT, -(p[1] - (y0 + y1) / 2) * PX_PER_UNIT)

        out.append('  <g inkscape:groupmode="layer" inkscape:label="lat=%g lon=%g" id="view_%d_%d"'
                   ' transform="translate(%g %g)">' % (lat, lon, lat + 90, lon + 90, ox, oy))
        bw, bh = (x1 - x0) * PX_PER_UNIT, (y1 - y0) * PX_PER_UNIT
        out.append('    <rect inkscape:label="box" x="%g" y="%g" width="%g" height="%g" fill="none"'
                   ' stroke="#b8b0a8" stroke-width="1" stroke-dasharray="4 3"/>'
                   % (round(-bw / 2, 3), round(-bh / 2, 3), round(bw, 3), round(bh, 3)))
        out.append('    <text x="%g" y="%g" font-family="sans-serif" font-size="13" fill="#8a8078">'
                   'latitude %g, longitude %g</text>' % (round(-bw / 2 + 4, 3), round(bh / 2 - 6, 3), lat, lon))

        def order(s):
            # Seen from below, the hair cap is behind the face.
            if s[0] == "hair" and lat < 0:
                return -1
            if over.get(s[0]) == "over":
                return DRAW_ORDER.index("skull") + 0.5
            return next(i for i, k in enumerate(DRAW_ORDER) if s[0].startswith(k))

        for component, role, closed, pts in sorted(strokes, key=order):
            fill = component_of_colour(component) if closed else "none"
            width_px = 2.2 if role == "silhouette" else 1.6
            out.append('    <path inkscape:label="%s.%s" d="%s" fill="%s" stroke="%s" stroke-width="%g"'
                       ' stroke-linejoin="round" stroke-linecap="round"/>'
                       % (component, role, path_data(pts, closed, to_px), fill, INK, width_px))
        out.append('  </g>')
    out.append('</svg>')
    return "\n".join(out) + "\n", truth


def template():
    def comp(name, typ, parent, strokes, depth, anchors, mirror=None, colour=None):
        c = {"name": name, "type": typ, "strokes": strokes, "depth": depth, "anchors": anchors,
             "colour": colour or component_of_colour(name)}
        if parent:
            c["parent"] = parent
        if mirror:
            c["mirror"] = mirror
        return c

    comps = [
        comp("skull", "closed", None, ["silhouette"], "inflate", "extremes"),
        comp("hair", "closed", "skull", ["silhouette"], "inflate", "extremes"),
        comp("fringe", "patch", "hair", ["outline"], "surface", "extremes"),
    ]
    for side, other in (("l", "r"), ("r", "l")):
        depth = "mirror" if side == "l" else "profile"
        comps.append(comp("ear_" + side, "patch", "skull", ["outline"], depth, "extremes", "ear_" + other))
    for side, other in (("l", "r"), ("r", "l")):
        comps.append(comp("eye_" + side, "patch", "skull", ["outline"], "surface", "extremes", "eye_" + other))
        comps.append(comp("pupil_" + side, "patch", "eye_" + side, ["outline"], "surface", "extremes",
                          "pupil_" + other))
        comps[-1]["gaze"] = True  # the pupil looks where the person looks
        comps.append(comp("lid_" + side, "patch", "eye_" + side, ["outline"], "surface", "extremes",
                          "lid_" + other))
        comps.append(comp("brow_" + side, "patch", "skull", ["outline"], "surface", "extremes", "brow_" + other))
    comps.append(comp("nose", "extrude", "skull", ["base", "profile"], "profile", "ends"))
    comps.append(comp("mouth", "patch", "skull", ["outline"], "surface", "extremes"))
    comps[0]["solver"] = {"laplacian_weight": 1, "constraint_weight": 4, "iterations": 8}
    return {
        "format": "toonface-vdfes-template", "version": 1, "character": "kid",
        "bounding_box": {"min": BOX_MIN, "max": BOX_MAX},
        "symmetric": True,
        "grid": {"latitudes_deg": LATITUDES, "longitudes_deg": LONGITUDES},
        "sets": [
            {"name": "neutral", "svg": "neutral.svg", "views": "grid"},
            {"name": "blink_r", "svg": "blink_r.svg", "views": "front_side", "changes": ["lid_r"]},
            {"name": "brow_raise_r", "svg": "brow_raise_r.svg", "views": "front_side", "changes": ["brow_r"]},
            {"name": "jaw_open", "svg": "jaw_open.svg", "views": "front_side", "changes": ["mouth"]},
        ],
        "components": comps,
    }


def main():
    out_dir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "kid")
    os.makedirs(out_dir, exist_ok=True)
    t = template()
    with open(os.path.join(out_dir, "template.json"), "w") as f:
        json.dump(t, f, indent=1)
        f.write("\n")
    truth = {}
    for s in t["sets"]:
        if s["views"] == "grid":
            views = [(lat, lon) for lat in LATITUDES for lon in DRAWN_LONGITUDES]
        else:
            views = [(0, 0), (0, 90)]
        # An action set draws only what it changes.
        text, tr = svg_for(s["name"], views, set(s["changes"]) if "changes" in s else None)
        with open(os.path.join(out_dir, s["svg"]), "w") as f:
            f.write(text)
        truth[s["name"]] = tr
    with open(os.path.join(out_dir, "truth.json"), "w") as f:
        json.dump({"format": "toonface-vdfes-truth", "version": 1,
                   "note": "3D head-unit points of every drawn stroke, before the view's styling",
                   "sets": truth}, f, indent=None, separators=(",", ":"))
        f.write("\n")
    print("author_kid.py: wrote %s (template, %d sets, truth)" % (out_dir, len(t["sets"])))


if __name__ == "__main__":
    main()
