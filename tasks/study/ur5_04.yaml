description: 'Study task ur5_04 (seed 1) on models/ur5_track.urdf.xacro: Cartesian ends, 3 joints planned, track 1.24 m in T = 0.943 s (bare-robot track bound 0.88 s); dynamics-limited: the ILP at selection carries 22.094 kg of the 67.171 kg static capacity.'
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
time: 0.943
joints:
  planned:
  - track
  - shoulder_pan_joint
  - shoulder_lift_joint
  prescribed:
    elbow_joint:
      start: -0.8979
      goal: -0.0636
      profile: quintic
    wrist_1_joint:
      start: -1.4733
      goal: -0.7501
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
  - 1.5136
  - 0.1585
  - 1.0162
  guess:
    track: 1.3276
    shoulder_pan_joint: -1.9727
    shoulder_lift_joint: -1.4492
goal:
  position:
  - 2.526
  - -0.1121
  - 1.0224
  guess:
    track: 2.5695
    shoulder_pan_joint: -3.945
    shoulder_lift_joint: -1.7513
