# The smallest task: one dowel with a foot. One design, one recipe, no assembly.
task: pair
components:
  rod: {shape: dowel, length: 0.1, diameter: 0.0127}
brackets:
  F:
    slots: {socket: {takes: dowel}}
bill_of_materials: {rod: 1, F: 1}
configurations:
  - {name: leg, component: rod, attach: {bottom: {bracket: F, slot: socket}}}
