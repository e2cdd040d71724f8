# coassembly task file: the HRC model set console (Zeylikman et al., IROS 2018).
# Format: docs/task-format.md. Units: metres, degrees, seconds.
# This file gives rules, a bill of materials and a layout, not joints: the design
# (which bracket joins which attach points) is derived by `coassembly recipes`.
task: console
description: two 4-column towers joined by a 16 in span, three levels; 4 T, 8 F, 12 S90, 4 S180, 4 T180 (hrc_model_set.md §2.2)
# Attach points within this distance of each other in the layout share a bracket
# (they never coincide: about 8 mm apart on a T, 10 mm on an S90).
tolerance: 0.015

components:
  dowel_6in:
    shape: dowel
    length: 0.1524
    diameter: 0.0127
    description: '6 in birch dowel, 1/2 in diameter'
  panel_6x8:
    shape: panel
    size: [0.2032, 0.1524, 0.003175]
    description: '6 x 8 in plywood, 1/8 in'
  panel_6x16:
    shape: panel
    size: [0.4064, 0.1524, 0.003175]
    description: '6 x 16 in plywood, 1/8 in'

brackets:
  T:
    description: 'Top 90: one socket pointing down, a 90-degree plywood corner slot'
    size: [0.041169, 0.041169, 0.035052]   # bounding box, hrc_model_set.md §1.3
    slots:
      socket: {takes: dowel, count: 1}
      corner: {takes: panel, count: 1}
  T180:
    description: 'Top 180: one socket down, a straight plywood edge slot that takes two panel corners'
    size: [0.05716, 0.0381, 0.034925]   # bounding box, hrc_model_set.md §1.3
    slots:
      socket: {takes: dowel, count: 1}
      edge: {takes: panel, count: 2}
  F:
    description: 'Foot: one socket, mouth up, the plate on the floor'
    size: [0.042924, 0.042903, 0.028575]   # bounding box, hrc_model_set.md §1.3
    slots:
      socket: {takes: dowel, count: 1}
  S90:
    description: 'Shelf 90: coaxial sockets down and up, a 90-degree corner slot'
    size: [0.041152, 0.041152, 0.060477]   # bounding box, hrc_model_set.md §1.3
    slots:
      socket down: {takes: dowel, count: 1}
      socket up: {takes: dowel, count: 1}
      corner: {takes: panel, count: 1}
  S180:
    description: 'Shelf 180: coaxial sockets down and up, a straight edge slot for two panel corners'
    size: [0.057196, 0.038057, 0.060325]   # bounding box, hrc_model_set.md §1.3
    slots:
      socket down: {takes: dowel, count: 1}
      socket up: {takes: dowel, count: 1}
      edge: {takes: panel, count: 2}

screws:
  screw_1_4: {length: 0.00635, description: '#4 x 1/4 in, Phillips'}
  screw_1_2: {length: 0.0127, description: '#4 x 1/2 in, Phillips'}

# Screws per connection, after hrc_model_set.md §2.1 (the site's bill of materials,
# checked against the STL screw holes of §1.3): one 1/2" screw per dowel socket,
# two 1/4" screws per corner plate, one 1/4" per panel on the 180-degree edge slots.
# Inferred choices, recorded in docs/task-format.md: the 180-degree brackets' edge
# slot takes two panel corners (the abutting 6x8 and 6x16), one screw each; T180 has
# no dowel screw (its STL bore has no hole), so the console's 48 1/2" screws leave 4
# spare; the chair's CL/CR upper socket is the 15-degree tilted one (measured ~15,
# not the site's 95-degree wording) and its screw counts like any socket.
screw_rules:
  - {bracket: T, slot: socket, screw: screw_1_2, count: 1}
  - {bracket: T, slot: corner, screw: screw_1_4, count: 2}
  - {bracket: T180, slot: edge, screw: screw_1_4, count: 1}
  - {bracket: F, slot: socket, screw: screw_1_2, count: 1}
  - {bracket: S90, slot: socket down, screw: screw_1_2, count: 1}
  - {bracket: S90, slot: socket up, screw: screw_1_2, count: 1}
  - {bracket: S90, slot: corner, screw: screw_1_4, count: 2}
  - {bracket: S180, slot: socket down, screw: screw_1_2, count: 1}
  - {bracket: S180, slot: socket up, screw: screw_1_2, count: 1}
  - {bracket: S180, slot: edge, screw: screw_1_4, count: 1}
  # T180 socket: no screw (see above)

bill_of_materials:   # the site's counts (hrc_model_set.md §2.1)
  dowel_6in: 24
  panel_6x8: 6
  panel_6x16: 2
  T: 4
  F: 8
  S90: 12
  S180: 4
  T180: 4
  screw_1_4: 48
  screw_1_2: 48

# Component configurations (thesis Fig. 6.1/6.2): how each structural kind connects,
# and how many of the object's components take that configuration.
configurations:
  - name: tower_bottom
    component: panel_6x8
    recurrence: 2
    attach:
      corner_nw: {bracket: S90, slot: corner}
      corner_sw: {bracket: S90, slot: corner}
      corner_ne: {bracket: S180, slot: edge, insertion: [[0, 1, 0], [1, 0, 0]]}
      corner_se: {bracket: S180, slot: edge, insertion: [[0, -1, 0], [1, 0, 0]]}
  - name: tower_middle
    component: panel_6x8
    recurrence: 2
    attach:
      corner_ne: {bracket: S90, slot: corner}
      corner_nw: {bracket: S90, slot: corner}
      corner_sw: {bracket: S90, slot: corner}
      corner_se: {bracket: S90, slot: corner}
  - name: tower_top
    component: panel_6x8
    recurrence: 2
    attach:
      corner_nw: {bracket: T, slot: corner}
      corner_sw: {bracket: T, slot: corner}
      corner_ne: {bracket: T180, slot: edge, insertion: [[0, 1, 0], [1, 0, 0]]}
      corner_se: {bracket: T180, slot: edge, insertion: [[0, -1, 0], [1, 0, 0]]}
  - name: span_bottom
    component: panel_6x16
    recurrence: 1
    attach:
      corner_ne: {bracket: S180, slot: edge, insertion: [[0, 1, 0], [1, 0, 0]]}
      corner_nw: {bracket: S180, slot: edge, insertion: [[0, 1, 0], [-1, 0, 0]]}
      corner_sw: {bracket: S180, slot: edge, insertion: [[0, -1, 0], [-1, 0, 0]]}
      corner_se: {bracket: S180, slot: edge, insertion: [[0, -1, 0], [1, 0, 0]]}
  - name: span_top
    component: panel_6x16
    recurrence: 1
    attach:
      corner_ne: {bracket: T180, slot: edge, insertion: [[0, 1, 0], [1, 0, 0]]}
      corner_nw: {bracket: T180, slot: edge, insertion: [[0, 1, 0], [-1, 0, 0]]}
      corner_sw: {bracket: T180, slot: edge, insertion: [[0, -1, 0], [-1, 0, 0]]}
      corner_se: {bracket: T180, slot: edge, insertion: [[0, -1, 0], [1, 0, 0]]}
  - name: outer_1
    component: dowel_6in
    recurrence: 4
    attach:
      bottom: {bracket: F, slot: socket}
      top: {bracket: S90, slot: socket down}
  - name: outer_2
    component: dowel_6in
    recurrence: 4
    attach:
      bottom: {bracket: S90, slot: socket up}
      top: {bracket: S90, slot: socket down}
  - name: outer_3
    component: dowel_6in
    recurrence: 4
    attach:
      bottom: {bracket: S90, slot: socket up}
      top: {bracket: T, slot: socket}
  - name: inner_1
    component: dowel_6in
    recurrence: 4
    attach:
      bottom: {bracket: F, slot: socket}
      top: {bracket: S180, slot: socket down}
  - name: inner_2
    component: dowel_6in
    recurrence: 4
    attach:
      bottom: {bracket: S180, slot: socket up}
      top: {bracket: S90, slot: socket down}
  - name: inner_3
    component: dowel_6in
    recurrence: 4
    attach:
      bottom: {bracket: S90, slot: socket up}
      top: {bracket: T180, slot: socket}

# Pose of each structural component in the assembled object: z up, the floor at
# z = 0; rpy in degrees (fixed axes x, y, z).
layout:
  P_bottom_left: {component: panel_6x8, xyz: [-0.3048, 0, 0.160337]}
  P_bottom_mid: {component: panel_6x16, xyz: [0, 0, 0.160337]}
  P_bottom_right: {component: panel_6x8, xyz: [0.3048, 0, 0.160337], rpy: [0, 0, 180]}
  P_top_left: {component: panel_6x8, xyz: [-0.3048, 0, 0.484491]}
  P_top_mid: {component: panel_6x16, xyz: [0, 0, 0.484491]}
  P_top_right: {component: panel_6x8, xyz: [0.3048, 0, 0.484491], rpy: [0, 0, 180]}
  P_middle_left: {component: panel_6x8, xyz: [-0.30262, 0, 0.322414]}
  P_middle_right: {component: panel_6x8, xyz: [0.30262, 0, 0.322414], rpy: [0, 0, 180]}
  D_left_outer_n_1: {component: dowel_6in, xyz: [-0.40204, 0.07211, 0.079375]}
  D_left_outer_n_2: {component: dowel_6in, xyz: [-0.40204, 0.07211, 0.241452]}
  D_left_outer_n_3: {component: dowel_6in, xyz: [-0.40204, 0.07211, 0.403529]}
  D_left_inner_n_1: {component: dowel_6in, xyz: [-0.2032, 0.07355, 0.079375]}
  D_left_inner_n_2: {component: dowel_6in, xyz: [-0.2032, 0.07355, 0.241452]}
  D_left_inner_n_3: {component: dowel_6in, xyz: [-0.2032, 0.07355, 0.403529]}
  D_left_outer_s_1: {component: dowel_6in, xyz: [-0.40204, -0.07211, 0.079375]}
  D_left_outer_s_2: {component: dowel_6in, xyz: [-0.40204, -0.07211, 0.241452]}
  D_left_outer_s_3: {component: dowel_6in, xyz: [-0.40204, -0.07211, 0.403529]}
  D_left_inner_s_1: {component: dowel_6in, xyz: [-0.2032, -0.07355, 0.079375]}
  D_left_inner_s_2: {component: dowel_6in, xyz: [-0.2032, -0.07355, 0.241452]}
  D_left_inner_s_3: {component: dowel_6in, xyz: [-0.2032, -0.07355, 0.403529]}
  D_right_outer_n_1: {component: dowel_6in, xyz: [0.40204, 0.07211, 0.079375]}
  D_right_outer_n_2: {component: dowel_6in, xyz: [0.40204, 0.07211, 0.241452]}
  D_right_outer_n_3: {component: dowel_6in, xyz: [0.40204, 0.07211, 0.403529]}
  D_right_inner_n_1: {component: dowel_6in, xyz: [0.2032, 0.07355, 0.079375]}
  D_right_inner_n_2: {component: dowel_6in, xyz: [0.2032, 0.07355, 0.241452]}
  D_right_inner_n_3: {component: dowel_6in, xyz: [0.2032, 0.07355, 0.403529]}
  D_right_outer_s_1: {component: dowel_6in, xyz: [0.40204, -0.07211, 0.079375]}
  D_right_outer_s_2: {component: dowel_6in, xyz: [0.40204, -0.07211, 0.241452]}
  D_right_outer_s_3: {component: dowel_6in, xyz: [0.40204, -0.07211, 0.403529]}
  D_right_inner_s_1: {component: dowel_6in, xyz: [0.2032, -0.07355, 0.079375]}
  D_right_inner_s_2: {component: dowel_6in, xyz: [0.2032, -0.07355, 0.241452]}
  D_right_inner_s_3: {component: dowel_6in, xyz: [0.2032, -0.07355, 0.403529]}
