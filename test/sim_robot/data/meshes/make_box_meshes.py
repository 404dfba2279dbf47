#!/usr/bin/env python3
"""Writes the crate meshes of the simulator tests: the box [0, 0.25] x [-0.25, 0.25] x [0, 0.125] m
(edges exact in binary, so that float meshes hold them exactly) as an ASCII STL in millimetres, an
OBJ in metres and a COLLADA file in millimetres (<unit meter="0.001">, Z up)."""

import os

HERE = os.path.dirname(os.path.abspath(__file__))
LO, HI = (0.0, -0.25, 0.0), (0.25, 0.25, 0.125)
# Quads of corner indices (index = 4 ix + 2 iy + iz), wound outwards, with their normals.
QUADS = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
NORMALS = [(-1, 0, 0), (1, 0, 0), (0, -1, 0), (0, 1, 0), (0, 0, -1), (0, 0, 1)]


def corners(scale):
    return [(x * scale, y * scale, z * scale) for x in (LO[0], HI[0]) for y in (LO[1], HI[1])
            for z in (LO[2], HI[2])]


def triangles(quad):
    return [(quad[0], quad[1], quad[2]), (quad[0], quad[2], quad[3])]


def write_stl(path):
    c = corners(1000.0)
    with open(path, 'w') as f:
        f.write('solid box_mm\n')
        for quad, normal in zip(QUADS, NORMALS):
            for tri in triangles(quad):
                f.write(' facet normal %g %g %g\n  outer loop\n' % normal)
                for i in tri:
                    f.write('   vertex %g %g %g\n' % c[i])
                f.write('  endloop\n endfacet\n')
        f.write('endsolid box_mm\n')


def write_obj(path):
    with open(path, 'w') as f:
        f.write('# box [0, 0.25] x [-0.25, 0.25] x [0, 0.125] m\n')
        for v in corners(1.0):
            f.write('v %g %g %g\n' % v)
        for quad in QUADS:
            for tri in triangles(quad):
                f.write('f %d %d %d\n' % tuple(i + 1 for i in tri))


def write_dae(path):
    pos = ' '.join('%g %g %g' % v for v in corners(1000.0))
    idx = ' '.join('%d' % i for q in QUADS for t in triangles(q) for i in t)
    with open(path, 'w') as f:
        f.write(f'''<?xml version="1.0" encoding="utf-8"?>
<!-- The crate of box_mm.stl in millimetres (unit 0.001 m), Z up. -->
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="millimeter" meter="0.001"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="box" name="box">
      <mesh>
        <source id="box-positions">
          <float_array id="box-positions-array" count="24">{pos}</float_array>
          <technique_common>
            <accessor source="#box-positions-array" count="8" stride="3">
              <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
            </accessor>
          </technique_common>
        </source>
        <vertices id="box-vertices"><input semantic="POSITION" source="#box-positions"/></vertices>
        <triangles count="12"><input semantic="VERTEX" source="#box-vertices" offset="0"/><p>{idx}</p></triangles>
      </mesh>
    </geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="scene" name="scene">
      <node id="box-node" name="box"><instance_geometry url="#box"/></node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
''')


if __name__ == '__main__':
    write_stl(os.path.join(HERE, 'box_mm.stl'))
    write_obj(os.path.join(HERE, 'box.obj'))
    write_dae(os.path.join(HERE, 'box_mm.dae'))
