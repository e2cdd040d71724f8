# coassembly scene: the seed's workcell (Costa 2022, §5.1), one human and one robot.
# Units: metres, seconds. Documented in docs/scene-format.md.
scene: default
agents:
  - {name: human, kind: human}
  - {name: robot, kind: robot}
# Fixtures at the human's workstation where elements are built. Each is a zone.
build_spots:
  - {name: spot_1}
  - {name: spot_2}
  - {name: spot_3}
# When false, the robot holds a moved element until its first connection is snapped
# (a joint robot+human operation); when true, fixtures hold placed elements.
fixtures_hold: false
# Collaborative speed cap of the tool centre point inside the workstation, m/s
# (250 mm/s is the customary reduced speed for collaborative operation).
collaborative_tcp_speed: 0.25
