description: 'Study task ur5_10 (seed 1) on models/ur5_track.urdf.xacro: Cartesian ends, 3 joints planned, track 1.37 m in T = 1.309 s (bare-robot track bound 0.99 s); dynamics-limited: the ILP at selection carries 35.797 kg of the 45.996 kg static capacity.'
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
time: 1.309
joints:
  planned:
  - track
  - shoulder_pan_joint
  - shoulder_lift_joint
  prescribed:
    elbow_joint:
      start: 2.2093
      goal: 1.8934
      profile: quintic
    wrist_1_joint:
      start: -1.4486
      goal: -0.7139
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
  - 2.8048
  - -0.0099
  - 0.2993
  guess:
    track: 2.4718
    shoulder_pan_joint: -0.3634
    shoulder_lift_joint: -1.7072
goal:
  position:
  - 0.8114
  - 0.0389
  - 0.4526
  guess:
    track: 1.1017
    shoulder_pan_joint: 2.6265
    shoulder_lift_joint: -1.8398
