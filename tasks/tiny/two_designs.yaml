# A tiny task whose rules admit exactly two non-isomorphic designs without its layout:
# the rod with a foot can stand under either corner of the plate. The layout picks one.
task: two_designs
tolerance: 0.015
components:
  rod: {shape: dowel, length: 0.1, diameter: 0.0127}
  plate: {shape: panel, size: [0.1, 0.08, 0.003175]}
brackets:
  T:
    slots: {socket: {takes: dowel}, corner: {takes: panel}}
  F:
    slots: {socket: {takes: dowel}}
screws:
  screw_1_2: {length: 0.0127}
screw_rules:
  - {bracket: T, slot: socket, screw: screw_1_2, count: 1}
  - {bracket: F, slot: socket, screw: screw_1_2, count: 1}
bill_of_materials: {rod: 2, plate: 1, T: 2, F: 1, screw_1_2: 3}
configurations:
  - name: plate
    component: plate
    attach:
      corner_ne: {bracket: T, slot: corner}
      corner_nw: {bracket: T, slot: corner}
  - name: footed
    component: rod
    attach:
      top: {bracket: T, slot: socket}
      bottom: {bracket: F, slot: socket}
  - name: plain
    component: rod
    attach:
      top: {bracket: T, slot: socket}
layout:
  plate: {component: plate, xyz: [0, 0, 0.11]}
  rod_a: {component: rod, xyz: [0.045, 0.035, 0.055], configuration: footed}
  rod_b: {component: rod, xyz: [-0.045, 0.035, 0.055]}
