#!/usr/bin/env python3
"""Writes the zoo's meshes (run from anywhere: `python3 assets/hands/zoo/meshes/generate.py`).

Small, closed, counter-clockwise (outward-wound) meshes in the formats vendors ship:
STL (binary) and OBJ in metres, COLLADA in millimetres with a node transform, as
SolidWorks/Blender exports are. Output is deterministic.
"""
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def box(cx, cy, cz, sx, sy, sz):
    hx, hy, hz = sx / 2, sy / 2, sz / 2
    v = [(cx + x * hx, cy + y * hy, cz + z * hz) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
    # index = 4*(x>0) + 2*(y>0) + (z>0)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    f = []
    for a, b, c, d in quads:
        f += [(a, b, c), (a, c, d)]
    return v, f


def merge(*parts):
    v, f = [], []
    for pv, pf in parts:
        o = len(v)
        v += pv
        f += [(a + o, b + o, c + o) for a, b, c in pf]
    return v, f


def cylinder_x(cy, cz, r, length, n=24, phi0=0.0, phi1=2 * math.pi):
    """Closed cylinder (or a closed sector prism when phi1 - phi0 < 2 pi) with its axis along x."""
    full = abs(phi1 - phi0 - 2 * math.pi) < 1e-12
    m = n if full else n + 1
    ring = []
    for k in range(m):
        phi = phi0 + (phi1 - phi0) * k / n
        ring.append((cy + r * math.cos(phi), cz + r * math.sin(phi)))
    if not full:
        ring.append((cy, cz))
    k = len(ring)
    v = [(-length / 2, y, z) for y, z in ring] + [(length / 2, y, z) for y, z in ring]
    f = []
    for i in range(k):
        j = (i + 1) % k
        f += [(i, j, k + j), (i, k + j, k + i)]
    # caps (fan from centre vertex)
    c0, c1 = len(v), len(v) + 1
    v += [(-length / 2, cy, cz), (length / 2, cy, cz)]
    for i in range(k):
        j = (i + 1) % k
        f += [(c0, j, i), (c1, k + i, k + j)]
    return v, f


def write_stl(name, mesh):
    v, f = mesh
    with open(os.path.join(HERE, name), "wb") as out:
        out.write(b"dexplan zoo".ljust(80, b" "))
        out.write(struct.pack("<I", len(f)))
        for a, b, c in f:
            pa, pb, pc = v[a], v[b], v[c]
            u = [pb[i] - pa[i] for i in range(3)]
            w = [pc[i] - pa[i] for i in range(3)]
            n = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]]
            ln = math.sqrt(sum(x * x for x in n)) or 1.0
            out.write(struct.pack("<3f", *[x / ln for x in n]))
            for p in (pa, pb, pc):
                out.write(struct.pack("<3f", *p))
            out.write(b"\0\0")


def write_obj(name, mesh):
    v, f = mesh
    with open(os.path.join(HERE, name), "w") as out:
        out.write("# dexplan zoo mesh (metres)\n")
        for p in v:
            out.write("v %.6f %.6f %.6f\n" % p)
        for a, b, c in f:
            out.write("f %d %d %d\n" % (a + 1, b + 1, c + 1))


def write_dae(name, mesh, shift_mm):
    """COLLADA in millimetres (<unit meter="0.001">); the node translates by shift_mm."""
    v, f = mesh
    sx, sy, sz = shift_mm
    pos = " ".join("%.4f %.4f %.4f" % ((x * 1000 - sx), (y * 1000 - sy), (z * 1000 - sz)) for x, y, z in v)
    idx = " ".join("%d %d %d" % t for t in f)
    doc = f"""<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><contributor><authoring_tool>dexplan zoo generate.py</authoring_tool></contributor>
    <unit name="millimeter" meter="0.001"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="body-mesh" name="body">
      <mesh>
        <source id="body-positions">
          <float_array id="body-positions-array" count="{3 * len(v)}">{pos}</float_array>
          <technique_common>
            <accessor source="#body-positions-array" count="{len(v)}" stride="3">
              <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
            </accessor>
          </technique_common>
        </source>
        <vertices id="body-vertices"><input semantic="POSITION" source="#body-positions"/></vertices>
        <triangles count="{len(f)}"><input semantic="VERTEX" source="#body-vertices" offset="0"/><p>{idx}</p></triangles>
      </mesh>
    </geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="Scene" name="Scene">
      <node id="body" name="body" type="NODE">
        <matrix sid="transform">1 0 0 {sx} 0 1 0 {sy} 0 0 1 {sz} 0 0 0 1</matrix>
        <instance_geometry url="#body-mesh"/>
      </node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#Scene"/></scene>
</COLLADA>
"""
    with open(os.path.join(HERE, name), "w") as out:
        out.write(doc)


# --- flat-2f85: base housing (visual, COLLADA + the same mesh as STL for the loader test) ---
base = merge(box(0, 0, 0.030, 0.036, 0.060, 0.060), cylinder_x(0, 0.0, 0.0375, 0.036, n=32))
# the coupling disc is along x here; rotate it to z: swap x and z of the second part
disc_v, disc_f = cylinder_x(0, 0, 0.0375, 0.008, n=32)
disc_v = [(z, y, x + 0.004) for x, y, z in disc_v]
disc_f = [(a, c, b) for a, b, c in disc_f]  # the swap mirrors: keep the winding outward
base = merge(box(0, 0, 0.034, 0.036, 0.060, 0.052), (disc_v, disc_f))
write_dae("flat-2f85-base.dae", base, (0.0, 0.0, 30.0))
write_stl("flat-2f85-base.stl", base)
# inner finger with its pad (visual STL, link frame at the coupler pivot)
write_stl("flat-2f85-inner-finger.stl", merge(box(0, -0.0110, 0.0185, 0.022, 0.024, 0.037)))
# --- thesis-curved: curved fingertip (collision OBJ): the inner half-cylinder, radius 6 mm ---
write_obj("thesis-curved-fingertip.obj", cylinder_x(0, 0, 0.006, 0.012, n=16, phi0=math.pi / 2, phi1=3 * math.pi / 2))
