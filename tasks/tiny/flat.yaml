# Two panels edge to edge on six posts: the smallest flat (docs/operations.md, Flats).
# The straight brackets E take the abutting corners of both panels, so the panels are
# joined at a build spot and placed as one; brute-force tests check the orders.
task: flat
tolerance: 0.015
components:
  post: {shape: dowel, length: 0.1524, diameter: 0.0127}
  panel: {shape: panel, size: [0.2032, 0.1524, 0.003175]}
brackets:
  C:
    slots: {socket: {takes: dowel}, corner: {takes: panel}}
  E:
    slots: {socket: {takes: dowel}, edge: {takes: panel, count: 2}}
bill_of_materials: {post: 6, panel: 2, C: 4, E: 2}
configurations:
  - name: half
    component: panel
    recurrence: 2
    attach:
      corner_nw: {bracket: C, slot: corner}
      corner_sw: {bracket: C, slot: corner}
      corner_ne: {bracket: E, slot: edge, insertion: [[0, 1, 0], [1, 0, 0]]}
      corner_se: {bracket: E, slot: edge, insertion: [[0, -1, 0], [1, 0, 0]]}
  - {name: outer, component: post, recurrence: 4, attach: {top: {bracket: C, slot: socket}}}
  - {name: inner, component: post, recurrence: 2, attach: {top: {bracket: E, slot: socket}}}
layout:
  A: {component: panel, xyz: [-0.1016, 0, 0.160337]}
  B: {component: panel, xyz: [0.1016, 0, 0.160337], rpy: [0, 0, 180]}
  D_an: {component: post, xyz: [-0.19884, 0.07211, 0.079375]}
  D_as: {component: post, xyz: [-0.19884, -0.07211, 0.079375]}
  D_bn: {component: post, xyz: [0.19884, 0.07211, 0.079375]}
  D_bs: {component: post, xyz: [0.19884, -0.07211, 0.079375]}
  D_n: {component: post, xyz: [0, 0.07355, 0.079375]}
  D_s: {component: post, xyz: [0, -0.07355, 0.079375]}
