description: 'Study task ur5_02 (seed 1) on models/ur5_track.urdf.xacro: Cartesian ends, 3 joints planned, track 1.11 m in T = 1.035 s (bare-robot track bound 0.77 s); dynamics-limited: the ILP at selection carries 11.749 kg of the 18.018 kg static capacity.'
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
time: 1.035
joints:
  planned:
  - track
  - shoulder_pan_joint
  - shoulder_lift_joint
  prescribed:
    elbow_joint:
      start: 1.318
      goal: 0.7802
      profile: quintic
    wrist_1_joint:
      start: -0.9269
      goal: -1.1238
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
  - 1.1872
  - -0.0213
  - 0.1766
  guess:
    track: 1.7956
    shoulder_pan_joint: 2.9964
    shoulder_lift_joint: -0.7939
goal:
  position:
  - 0.8945
  - 0.4439
  - 0.7864
  guess:
    track: 0.6806
    shoulder_pan_joint: 0.8984
    shoulder_lift_joint: -1.4313
