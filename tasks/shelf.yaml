# coassembly task file: the HRC model set shelf (Zeylikman et al., IROS 2018).
# Format: docs/task-format.md. Units: metres, degrees, seconds.
# This file gives rules, a bill of materials and a layout, not joints: the design
# (which bracket joins which attach points) is derived by `coassembly recipes`.
task: shelf
description: two 6 x 8 in shelves on four two-dowel columns; 4 T, 4 S90, 4 F (hrc_model_set.md §2.2)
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

brackets:
  T:
    description: 'Top 90: one socket pointing down, a 90-degree plywood corner slot'
    size: [0.041169, 0.041169, 0.035052]   # bounding box, hrc_model_set.md §1.3
    slots:
      socket: {takes: dowel, count: 1}
      corner: {takes: panel, count: 1}
  S90:
    description: 'Shelf 90: coaxial sockets down and up, a 90-degree corner slot'
    size: [0.041152, 0.041152, 0.060477]   # bounding box, hrc_model_set.md §1.3
    slots:
      socket down: {takes: dowel, count: 1}
      socket up: {takes: dowel, count: 1}
      corner: {takes: panel, count: 1}
  F:
    description: 'Foot: one socket, mouth up, the plate on the floor'
    size: [0.042924, 0.042903, 0.028575]   # bounding box, hrc_model_set.md §1.3
    slots:
      socket: {takes: dowel, count: 1}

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
  - {bracket: F, slot: socket, screw: screw_1_2, count: 1}
  - {bracket: S90, slot: socket down, screw: screw_1_2, count: 1}
  - {bracket: S90, slot: socket up, screw: screw_1_2, count: 1}
  - {bracket: S90, slot: corner, screw: screw_1_4, count: 2}

bill_of_materials:   # the site's counts (hrc_model_set.md §2.1)
  dowel_6in: 8
  panel_6x8: 2
  T: 4
  S90: 4
  F: 4
  screw_1_4: 16
  screw_1_2: 16

# Component configurations (thesis Fig. 6.1/6.2): how each structural kind connects,
# and how many of the object's components take that configuration.
configurations:
  - name: top
    component: panel_6x8
    recurrence: 1
    attach:
      corner_ne: {bracket: T, slot: corner}
      corner_nw: {bracket: T, slot: corner}
      corner_sw: {bracket: T, slot: corner}
      corner_se: {bracket: T, slot: corner}
  - name: lower
    component: panel_6x8
    recurrence: 1
    attach:
      corner_ne: {bracket: S90, slot: corner}
      corner_nw: {bracket: S90, slot: corner}
      corner_sw: {bracket: S90, slot: corner}
      corner_se: {bracket: S90, slot: corner}
  - name: upper_column
    component: dowel_6in
    recurrence: 4
    attach:
      bottom: {bracket: S90, slot: socket up}
      top: {bracket: T, slot: socket}
  - name: lower_column
    component: dowel_6in
    recurrence: 4
    attach:
      bottom: {bracket: F, slot: socket}
      top: {bracket: S90, slot: socket down}

# Pose of each structural component in the assembled object: z up, the floor at
# z = 0; rpy in degrees (fixed axes x, y, z).
layout:
  P_low: {component: panel_6x8, xyz: [0, 0, 0.160337]}
  P_top: {component: panel_6x8, xyz: [0, 0, 0.322414]}
  D_low_1: {component: dowel_6in, xyz: [0.09724, 0.07211, 0.079375]}
  D_up_1: {component: dowel_6in, xyz: [0.09724, 0.07211, 0.241452]}
  D_low_2: {component: dowel_6in, xyz: [-0.09724, 0.07211, 0.079375]}
  D_up_2: {component: dowel_6in, xyz: [-0.09724, 0.07211, 0.241452]}
  D_low_3: {component: dowel_6in, xyz: [-0.09724, -0.07211, 0.079375]}
  D_up_3: {component: dowel_6in, xyz: [-0.09724, -0.07211, 0.241452]}
  D_low_4: {component: dowel_6in, xyz: [0.09724, -0.07211, 0.079375]}
  D_up_4: {component: dowel_6in, xyz: [0.09724, -0.07211, 0.241452]}
