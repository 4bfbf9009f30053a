description: 'Study task ur5_01 (seed 1) on models/ur5_track.urdf.xacro: Cartesian ends, 3 joints planned, track 1.23 m in T = 0.977 s (bare-robot track bound 0.90 s); dynamics-limited: the ILP at selection carries 24.383 kg of the 39.363 kg static capacity.'
payload_frame: ee_link
knots: 50
actuators:
  track:
    K1: 400.0
    K2: 200.0
  shoulder_pan_joint:
    K1: 150.0
    K2: 47.62
  shoulder_lift_joint:
    K1: 150.0
    K2: 47.62
  elbow_joint:
    K1: 150.0
    K2: 47.62
  wrist_1_joint:
    K1: 28.0
    K2: 8.75
  wrist_2_joint:
    K1: 28.0
    K2: 8.75
  wrist_3_joint:
    K1: 28.0
    K2: 8.75
limits:
  track:
  - 0.0
  - 3.0
  shoulder_lift_joint:
  - -pi
  - '0'
tolerances:
  eps1: 0.0001
  eps2: 0.001
  eps3: 0.001
weights:
  W: 1.0e4
max_iterations: 300
time: 0.977
joints:
  planned:
  - track
  - shoulder_pan_joint
  - shoulder_lift_joint
  prescribed:
    elbow_joint:
      start: 2.5712
      goal: 1.6495
      profile: quintic
    wrist_1_joint:
      start: -0.5517
      goal: -1.0244
      profile: quintic
    wrist_2_joint:
      start: -1.5708
      goal: -1.5708
      profile: quintic
    wrist_3_joint:
      start: 0.0
      goal: 0.0
      profile: quintic
start:
  position:
  - 2.2001
  - -0.1265
  - 0.2492
  guess:
    track: 2.2608
    shoulder_pan_joint: -2.9101
    shoulder_lift_joint: -1.7309
goal:
  position:
  - 1.0955
  - 0.3771
  - 0.529
  guess:
    track: 1.0297
    shoulder_pan_joint: -5.1743
    shoulder_lift_joint: -1.7427
