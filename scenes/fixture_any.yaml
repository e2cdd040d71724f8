# coassembly scene: the default cell with a fixture that holds any element as the anchor,
# for studies and tests of tasks that no fixture of the default cell holds (docs/scene-format.md).
# Units: metres, seconds. Documented in docs/scene-format.md.
scene: fixture_any
agents:
  - {name: operator, kind: human}
  - {name: ur5e, kind: robot}
# Fixtures at the human's workstation where elements are built. Each is a zone.
# pose: world_from_spot, on the workstation's top at the spot's centre (see workcell).
build_spots:
  - {name: spot_1, pose: {xyz: [0.45, 0.32, 0.75], rpy: [0, 0, 0]}}
  - {name: spot_2, pose: {xyz: [0.45, -0.32, 0.75], rpy: [0, 0, 0]}}
  - {name: spot_3, pose: {xyz: [0.73, 0.32, 0.75], rpy: [0, 0, 0]}}
# When false, the robot holds a moved element until its first connection is snapped
# (a joint robot+human operation); when true, fixtures hold placed elements.
fixtures_hold: false
# Collaborative speed cap of the tool centre point inside the workstation, m/s
# (250 mm/s is the customary reduced speed for collaborative operation).
collaborative_tcp_speed: 0.25
# The workcell: robot, tables, storage, build-spot fixtures, object area, zones
# (docs/scene-format.md). World frame: z up, origin on the floor under the robot's base,
# x from the robot towards the human's workstation. A pose is {xyz: [m], rpy: [deg]}
# (fixed-axis roll, pitch, yaw, as in URDF).
workcell:
  units: {length: m, angle: deg}
  robot:
    model: ur5e
    urdf: scenes/ur5e/ur5e_gripper.urdf   # generated: python -m tmp.motion.urdf
    base: {xyz: [0.0, 0.0, 0.75], rpy: [0, 0, 180]} # world_from_base; base = UR DH base frame (q = 0 reaches along +x)
    neutral: [-95, -120, 120, -90, -90, 0]          # deg; transfers start and end here (tool down, outside every zone)
    limits:                                         # UR5e User Manual, per joint
      position: 360                                 # +-deg
      velocity: 180                                 # deg/s
      acceleration: 180                             # deg/s^2: our assumption, UR publishes none
  tables:                                           # boxes standing on the floor
    - {name: robot_table, center: [0.0, 0.0], size: [0.50, 0.50], height: 0.75}
    - {name: storage_table, center: [-0.07, -0.565], size: [0.66, 0.57], height: 0.75}
    - {name: workstation, center: [0.625, 0.0], size: [0.65, 1.10], height: 0.75}
  storage:                                          # reached by the robot only
    table: storage_table
    area: {pose: {xyz: [-0.07, -0.56, 0.75], rpy: [0, 0, 0]}, size: [0.62, 0.46]}
    order: [bracket, dowel, panel]                  # sections from the area's +y edge
    gap: 0.02                                       # between sections
    dowel_rack: {pitch: 0.05, rib_height: 0.03, rib_width: 0.015, rib_spacing: 0.09}
    panel_rack: {pitch: 0.045, column_gap: 0.03, base_height: 0.02, slot_depth: 0.008}
    bracket_tray: {pitch: 0.075, height: 0.01}
  build_spot:                                       # the fixture of every build spot
    cradle: [0.09, 0.006, 0.06]                      # rib the dowel or panel rests on (thin: closed fingers pass beside it)
    zone: [0.26, 0.32, 0.45]                        # zone box on the spot, z from the table
    bracket_bay: {offset: [0.0, -0.145], pitch: 0.065, count: 4}  # where brackets are put down (the gripper clear of an 8 in panel on the cradle)
  object_area:
    pose: {xyz: [0.62, 0.0, 0.75], rpy: [0, 0, 0]}
    upside_down: true                               # the table is built on its top
    pedestal: [0.09, 0.06, 0.08]                    # holds the anchor; smaller than a 6x8 panel
    fixture: any                                    # any element may be the anchor (a study cell: nothing holds it yet)
    zone: [0.36, 0.32, 0.55]
    bracket_bay: {offset: [0.0, -0.13], pitch: 0.065, count: 4}
  collaborative_region: {table: workstation, height: 1.0}   # collaborative_tcp_speed applies inside
  motion:                                           # how robot operations are planned (docs/motion.md)
    approach: 0.05                                  # m: pre-grasp and pre-place, back along the tool axis
    lift: 0.05                                      # m: a part raised straight off its support
    insertion: 0.05                                 # m: pre-insertion, back along the mating direction (beyond every engagement)
    insertion_speed: 0.02                           # m/s: the tool on the final approach of an insertion
    min_clearance: 0.002                            # m: closer than this counts as a collision
    support_margin: 0.02                            # m: a part may touch its support this close to rest
    zone_margin: 0.02                               # m: the swept volume inflated when tested against zones
    gripper_speed: 0.038                            # m/s: the RG2's slowest closing speed (data sheet 38-127 mm/s)
