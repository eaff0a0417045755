#!/usr/bin/env python3
"""Writes the scale family of scenes (issue 15): a floor of rooms joined by doorways, each lit
by a ceiling panel and furnished, seeded, with boxes (tables, shelves, beds), spheres, tori and
chairs from an OBJ (chair.obj, written here too). The sizes are fixed at what a user would
choose for rooms in metres: patches 0.4 m, elements 0.05 m; only the number of rooms grows, so
the triangle count does (about 1.0e5 per room).

    scenes/scale/generate.py            # rewrites scale_100k.json, scale_300k.json, scale_1m.json, chair.obj

Standard library only; the same seed gives the same files byte for byte."""
import json
import os
import random
import sys

W, D, H = 4.0, 5.0, 2.8     # room size (x, z, y), metres
GAP = 0.1                   # wall thickness between rooms
DOOR_W, DOOR_H = 0.9, 2.1   # doorway
PATCH, ELEMENT = 0.4, 0.05

# name: (rooms along x, rooms along z, seed)
SCENES = {"scale_100k": (1, 1, 1), "scale_300k": (3, 1, 2), "scale_1m": (3, 3, 3)}


def quad(a, b, c, d):
    return [list(map(lambda v: round(v, 6), p)) for p in (a, b, c, d)]


def facing(normal, a, b, c, d):
    """The quad (a, b, c, d), reversed where its front (cross(b - a, d - a)) is not along `normal`."""
    e1 = [b[k] - a[k] for k in range(3)]
    e2 = [d[k] - a[k] for k in range(3)]
    n = (e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0])
    return quad(a, b, c, d) if sum(n[k] * normal[k] for k in range(3)) > 0 else quad(d, c, b, a)


def surface(name, material, **shape):
    s = {"name": name, "material": material}
    s.update(shape)
    return s


def wall(name, x0, x1, z0, z1, inward, door):
    """A vertical wall from (x0, z0) to (x1, z1), facing `inward` (a unit (x, z) normal), cut
    around a centred doorway when `door`."""
    ux, uz = x1 - x0, z1 - z0
    length = abs(ux) + abs(uz)
    ux, uz = ux / length, uz / length

    def pt(t, y):
        return (x0 + ux * t, y, z0 + uz * t)

    def piece(t0, t1, y0, y1):
        return facing((inward[0], 0, inward[1]), pt(t0, y0), pt(t1, y0), pt(t1, y1), pt(t0, y1))
    if not door:
        return [surface(name, "white", polygon=piece(0, length, 0, H))]
    t0, t1 = (length - DOOR_W) / 2, (length + DOOR_W) / 2
    return [surface(name, "white", polygon=piece(0, t0, 0, H)),
            surface(name, "white", polygon=piece(t1, length, 0, H)),
            surface(name, "white", polygon=piece(t0, t1, DOOR_H, H))]


def box(name, material, size, at, yaw=0.0):
    t = {"translate": [round(v, 4) for v in at]}
    if yaw:
        t = {"rotate": {"axis": [0, 1, 0], "deg": round(yaw, 2)}, "translate": t["translate"]}
    return surface(name, material, box={"size": [round(v, 4) for v in size]}, transform=t)


def furnish(rng, prefix, ox, oz):
    """Furniture of one room whose corner is (ox, 0, oz): a table with a torus and a sphere on
    it, two chairs, a shelf and a bed against the walls, a ball on the floor; placed apart
    from each other and from the centred doorways, so no two faces overlap."""
    out = []
    tx, tz = ox + rng.uniform(1.2, 1.4), oz + rng.uniform(1.2, 2.0)
    yaw = rng.choice([0, 90]) + rng.uniform(-10, 10)
    out.append(box(prefix + "table", "wood", [1.2, 0.05, 0.8], [tx, 0.725, tz], yaw))
    for i, (dx, dz) in enumerate([(-0.55, -0.35), (0.55, -0.35), (-0.55, 0.35), (0.55, 0.35)]):
        out.append(box(prefix + "table", "wood", [0.05, 0.7, 0.05], [tx + dx, 0.35, tz + dz]))
    out.append(surface(prefix + "torus", "brass",
                       torus={"major_radius": 0.12, "minor_radius": 0.035},
                       transform={"translate": [round(tx + rng.uniform(-0.3, 0.3), 4), 0.785,
                                                round(tz + rng.uniform(-0.2, 0.2), 4)]}))
    out.append(surface(prefix + "vase", "blue", sphere={"radius": 0.1},
                       transform={"translate": [round(tx + rng.uniform(-0.4, 0.4), 4), 0.85,
                                                round(tz + rng.uniform(-0.25, 0.25), 4)]}))
    for side in (-1, 1):
        out.append(surface(prefix + "chair", "wood", mesh={"file": "chair.obj"},
                           transform={"rotate": {"axis": [0, 1, 0], "deg": round(90 - 90 * side + rng.uniform(-15, 15), 2)},
                                      "translate": [round(tx + side * 0.9, 4), 0, round(tz + rng.uniform(-0.2, 0.2), 4)]}))
    out.append(box(prefix + "shelf", "white", [1.0, 1.8, 0.35], [ox + rng.uniform(0.55, 1.0), 0.9, oz + 0.2]))
    out.append(box(prefix + "bed", "red", [1.4, 0.45, 1.9], [ox + W - 0.75, 0.225, oz + D - 1.05]))
    out.append(surface(prefix + "ball", "green", sphere={"radius": rng.uniform(0.15, 0.25)},
                       transform={"translate": [round(ox + rng.uniform(0.5, 1.2), 4), 0.25,
                                                round(oz + rng.uniform(3.5, 4.5), 4)]}))
    return out


def room(rng, i, j, nx, nz):
    ox, oz = i * (W + GAP), j * (D + GAP)
    p = "room%d_%d/" % (i, j)
    out = [surface(p + "floor", "floor", polygon=quad((ox, 0, oz), (ox, 0, oz + D), (ox + W, 0, oz + D), (ox + W, 0, oz))),
           surface(p + "ceiling", "white", polygon=quad((ox, H, oz), (ox + W, H, oz), (ox + W, H, oz + D), (ox, H, oz + D)))]
    # Walls: z = oz (front), z = oz + D (back), x = ox (left), x = ox + W (right); doorways to neighbours.
    out += wall(p + "wall", ox, ox + W, oz, oz, (0, 1), j > 0)
    out += wall(p + "wall", ox, ox + W, oz + D, oz + D, (0, -1), j < nz - 1)
    out += wall(p + "wall", ox, ox, oz, oz + D, (1, 0), i > 0)
    out += wall(p + "wall", ox + W, ox + W, oz, oz + D, (-1, 0), i < nx - 1)
    # Door reveals across the gap to the next room (+x and +z), facing into the opening.
    if i < nx - 1:
        x0, x1, zc = ox + W, ox + W + GAP, oz + D / 2
        za, zb = zc - DOOR_W / 2, zc + DOOR_W / 2
        out.append(surface(p + "reveal", "white", polygon=facing((0, 0, 1), (x0, 0, za), (x0, DOOR_H, za), (x1, DOOR_H, za), (x1, 0, za))))
        out.append(surface(p + "reveal", "white", polygon=facing((0, 0, -1), (x1, 0, zb), (x1, DOOR_H, zb), (x0, DOOR_H, zb), (x0, 0, zb))))
        out.append(surface(p + "reveal", "white", polygon=facing((0, -1, 0), (x0, DOOR_H, za), (x0, DOOR_H, zb), (x1, DOOR_H, zb), (x1, DOOR_H, za))))
        out.append(surface(p + "reveal", "floor", polygon=facing((0, 1, 0), (x0, 0, za), (x1, 0, za), (x1, 0, zb), (x0, 0, zb))))
    if j < nz - 1:
        z0, z1, xc = oz + D, oz + D + GAP, ox + W / 2
        xa, xb = xc - DOOR_W / 2, xc + DOOR_W / 2
        out.append(surface(p + "reveal", "white", polygon=facing((1, 0, 0), (xa, 0, z1), (xa, DOOR_H, z1), (xa, DOOR_H, z0), (xa, 0, z0))))
        out.append(surface(p + "reveal", "white", polygon=facing((-1, 0, 0), (xb, 0, z0), (xb, DOOR_H, z0), (xb, DOOR_H, z1), (xb, 0, z1))))
        out.append(surface(p + "reveal", "white", polygon=facing((0, -1, 0), (xa, DOOR_H, z0), (xa, DOOR_H, z1), (xb, DOOR_H, z1), (xb, DOOR_H, z0))))
        out.append(surface(p + "reveal", "floor", polygon=facing((0, 1, 0), (xa, 0, z0), (xa, 0, z1), (xb, 0, z1), (xb, 0, z0))))
    lx, lz = ox + W / 2, oz + D / 2
    out.append(surface(p + "light", "light", polygon=quad((lx - 0.3, H - 0.01, lz - 0.3), (lx + 0.3, H - 0.01, lz - 0.3),
                                                          (lx + 0.3, H - 0.01, lz + 0.3), (lx - 0.3, H - 0.01, lz + 0.3))))
    return out + furnish(rng, p, ox, oz)


def chair_obj():
    """A chair of six boxes (seat, four legs, back), 0.45 m seat height, facing +x; parts of
    similar size so one element grid suits all."""
    parts = [((-0.22, 0.42, -0.22), (0.22, 0.47, 0.22)),
             ((-0.22, 0.0, -0.22), (-0.18, 0.42, -0.18)), ((0.18, 0.0, -0.22), (0.22, 0.42, -0.18)),
             ((-0.22, 0.0, 0.18), (-0.18, 0.42, 0.22)), ((0.18, 0.0, 0.18), (0.22, 0.42, 0.22)),
             ((-0.21, 0.47, -0.21), (-0.17, 0.95, 0.21))]  # inset: no edge shared with the seat
    v, f = [], []
    for (x0, y0, z0), (x1, y1, z1) in parts:
        b = len(v)
        v += [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0), (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
        for q in ((0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (3, 7, 6, 2), (0, 4, 7, 3), (1, 2, 6, 5)):
            f.append([b + k + 1 for k in q])
    lines = ["# A chair of six boxes, written by scenes/scale/generate.py"]
    lines += ["v %.3f %.3f %.3f" % p for p in v]
    lines += ["f " + " ".join(map(str, q)) for q in f]
    return "\n".join(lines) + "\n"


def scene(nx, nz, seed):
    rng = random.Random(seed)
    surfaces = []
    for j in range(nz):
        for i in range(nx):
            surfaces += room(rng, i, j, nx, nz)
    return {
        "version": 1,
        "materials": {
            "white": {"reflectance": [0.75, 0.74, 0.72]},
            "floor": {"reflectance": [0.45, 0.35, 0.25]},
            "wood": {"reflectance": [0.55, 0.4, 0.25]},
            "brass": {"reflectance": [0.7, 0.55, 0.3]},
            "blue": {"reflectance": [0.2, 0.3, 0.6]},
            "red": {"reflectance": [0.6, 0.12, 0.1]},
            "green": {"reflectance": [0.15, 0.45, 0.12]},
            "light": {"reflectance": [0.78, 0.78, 0.78], "emission": [60.0, 57.0, 50.0]},
        },
        "surfaces": surfaces,
        "camera": {"position": [0.4, 1.6, 0.4], "look_at": [2.5, 1.0, 3.5], "up": [0, 1, 0],
                   "fov_y_deg": 70, "width": 512, "height": 512},
        "solver": {"patch_size": PATCH, "element_size": ELEMENT, "tolerance": 0.001, "matrix_budget_mb": 4096},
    }


def dump(doc):
    """JSON with one material and one surface per line."""
    one = lambda v: json.dumps(v, separators=(", ", ": "))
    lines = ["{", '  "version": 1,', '  "materials": {']
    mats = list(doc["materials"].items())
    lines += ["    %s: %s%s" % (json.dumps(k), one(v), "," if i + 1 < len(mats) else "") for i, (k, v) in enumerate(mats)]
    lines += ["  },", '  "surfaces": [']
    surf = doc["surfaces"]
    lines += ["    %s%s" % (one(v), "," if i + 1 < len(surf) else "") for i, v in enumerate(surf)]
    lines += ["  ],", '  "camera": ' + one(doc["camera"]) + ",", '  "solver": ' + one(doc["solver"]), "}"]
    return "\n".join(lines) + "\n"


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "chair.obj"), "w") as f:
        f.write(chair_obj())
    for name, (nx, nz, seed) in SCENES.items():
        with open(os.path.join(here, name + ".json"), "w") as f:
            f.write(dump(scene(nx, nz, seed)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
