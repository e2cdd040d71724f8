# coassembly task file: the HRC model set chair (Zeylikman et al., IROS 2018).
# Format: docs/task-format.md. Units: metres, degrees, seconds.
# This file gives rules, a bill of materials and a layout, not joints: the design
# (which bracket joins which attach points) is derived by `coassembly recipes`.
task: chair
description: four legs, a 6 x 8 in seat, two uprights leaning 15 degrees back, a 6.75 in rail and a 6.75 x 2.5 in back; 2 T, 4 F, CL, CR, 2 CB (hrc_model_set.md §2.2)
# Attach points within this distance of each other in the layout share a bracket
# (they never coincide: about 8 mm apart on a T, 10 mm on an S90).
tolerance: 0.02

components:
  dowel_6in:
    shape: dowel
    length: 0.1524
    diameter: 0.0127
    description: '6 in birch dowel, 1/2 in diameter'
  dowel_6_75in:
    shape: dowel
    length: 0.17145
    diameter: 0.0127
    description: '6.75 in dowel: the top rail of the back'
  panel_6x8:
    shape: panel
    size: [0.2032, 0.1524, 0.003175]
    description: '6 x 8 in plywood, 1/8 in'
  panel_6_75x2_5:
    shape: panel
    size: [0.17145, 0.0635, 0.003175]
    description: '6.75 x 2.5 in plywood: the back'

brackets:
  T:
    description: 'Top 90: one socket pointing down, a 90-degree plywood corner slot'
    size: [0.041169, 0.041169, 0.035052]   # bounding box, hrc_model_set.md §1.3
    slots:
      socket: {takes: dowel, count: 1}
      corner: {takes: panel, count: 1}
  F:
    description: 'Foot: one socket, mouth up, the plate on the floor'
    size: [0.042924, 0.042903, 0.028575]   # bounding box, hrc_model_set.md §1.3
    slots:
      socket: {takes: dowel, count: 1}
  CL:
    description: 'Chair left: a socket down (back leg), a socket up tilted 15 degrees back (upright), a corner slot'
    size: [0.04782, 0.041168, 0.066501]   # bounding box, hrc_model_set.md §1.3
    slots:
      socket down: {takes: dowel, count: 1}
      socket up: {takes: dowel, count: 1}
      corner: {takes: panel, count: 1}
  CR:
    description: 'Chair right: the mirror image of CL'
    size: [0.041168, 0.046445, 0.066226]   # bounding box, hrc_model_set.md §1.3
    slots:
      socket down: {takes: dowel, count: 1}
      socket up: {takes: dowel, count: 1}
      corner: {takes: panel, count: 1}
  CB:
    description: 'Chair back: an elbow of two perpendicular sockets (upright from below, rail from the side) and a corner slot in their plane'
    size: [0.01905, 0.048783, 0.048783]   # bounding box, hrc_model_set.md §1.3
    slots:
      socket down: {takes: dowel, count: 1}
      socket side: {takes: dowel, count: 1}
      corner: {takes: panel, count: 1}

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
  - {bracket: CL, slot: socket down, screw: screw_1_2, count: 1}
  - {bracket: CL, slot: socket up, screw: screw_1_2, count: 1}
  - {bracket: CL, slot: corner, screw: screw_1_4, count: 2}
  - {bracket: CR, slot: socket down, screw: screw_1_2, count: 1}
  - {bracket: CR, slot: socket up, screw: screw_1_2, count: 1}
  - {bracket: CR, slot: corner, screw: screw_1_4, count: 2}
  - {bracket: CB, slot: socket down, screw: screw_1_2, count: 1}
  - {bracket: CB, slot: socket side, screw: screw_1_2, count: 1}
  - {bracket: CB, slot: corner, screw: screw_1_4, count: 2}

bill_of_materials:   # the site's counts (hrc_model_set.md §2.1)
  dowel_6in: 6
  dowel_6_75in: 1
  panel_6x8: 1
  panel_6_75x2_5: 1
  T: 2
  F: 4
  CL: 1
  CR: 1
  CB: 2
  screw_1_4: 12
  screw_1_2: 14

# Component configurations (thesis Fig. 6.1/6.2): how each structural kind connects,
# and how many of the object's components take that configuration.
configurations:
  - name: seat
    component: panel_6x8
    recurrence: 1
    attach:
      corner_ne: {bracket: T, slot: corner}
      corner_nw: {bracket: T, slot: corner}
      corner_sw: {bracket: CL, slot: corner}
      corner_se: {bracket: CR, slot: corner}
  # The back slides up into the CB corner slots along one wall of each L (its local +y
  # runs up the uprights), not along the diagonal: two corners on one rail can only be
  # entered together that way.
  - name: back
    component: panel_6_75x2_5
    recurrence: 1
    attach:
      corner_nw: {bracket: CB, slot: corner, insertion: [0, 1, 0]}
      corner_ne: {bracket: CB, slot: corner, insertion: [0, 1, 0]}
  - name: front_leg
    component: dowel_6in
    recurrence: 2
    attach:
      bottom: {bracket: F, slot: socket}
      top: {bracket: T, slot: socket}
  - name: back_leg_left
    component: dowel_6in
    recurrence: 1
    attach:
      bottom: {bracket: F, slot: socket}
      top: {bracket: CL, slot: socket down}
  - name: back_leg_right
    component: dowel_6in
    recurrence: 1
    attach:
      bottom: {bracket: F, slot: socket}
      top: {bracket: CR, slot: socket down}
  - name: upright_left
    component: dowel_6in
    recurrence: 1
    attach:
      bottom: {bracket: CL, slot: socket up}
      top: {bracket: CB, slot: socket down}
  - name: upright_right
    component: dowel_6in
    recurrence: 1
    attach:
      bottom: {bracket: CR, slot: socket up}
      top: {bracket: CB, slot: socket down}
  - name: rail
    component: dowel_6_75in
    recurrence: 1
    attach:
      bottom: {bracket: CB, slot: socket side}
      top: {bracket: CB, slot: socket side}

# Pose of each structural component in the assembled object: z up, the floor at
# z = 0; rpy in degrees (fixed axes x, y, z).
layout:
  S: {component: panel_6x8, xyz: [0, 0, 0.160337]}
  L_FL: {component: dowel_6in, xyz: [-0.09725, 0.072, 0.079375]}
  L_FR: {component: dowel_6in, xyz: [0.09725, 0.072, 0.079375]}
  L_BL: {component: dowel_6in, xyz: [-0.09725, -0.072, 0.079375]}
  L_BR: {component: dowel_6in, xyz: [0.09725, -0.072, 0.079375]}
  U_L: {component: dowel_6in, xyz: [-0.09725, -0.091722, 0.238856], rpy: [15, 0, 0]}
  U_R: {component: dowel_6in, xyz: [0.09725, -0.091722, 0.238856], rpy: [15, 0, 0]}
  R: {component: dowel_6_75in, xyz: [0, -0.115223, 0.326562], rpy: [0, 90, 0]}
  B: {component: panel_6_75x2_5, xyz: [0, -0.103905, 0.284322], rpy: [105, 0, 0]}
