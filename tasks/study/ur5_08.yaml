description: 'Study task ur5_08 (seed 1) on models/ur5_track.urdf.xacro: Cartesian ends, 3 joints planned, track 1.19 m in T = 1.03 s (bare-robot track bound 0.83 s); dynamics-limited: the ILP at selection carries 21.383 kg of the 25.038 kg static capacity.'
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
time: 1.03
joints:
  planned:
  - track
  - shoulder_pan_joint
  - shoulder_lift_joint
  prescribed:
    elbow_joint:
      start: 0.8355
      goal: 1.2284
      profile: quintic
    wrist_1_joint:
      start: -1.4946
      goal: -2.0244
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
  - 0.9582
  - 0.0428
  - 0.9686
  guess:
    track: 0.7596
    shoulder_pan_joint: -2.3622
    shoulder_lift_joint: -2.3357
goal:
  position:
  - 1.931
  - -0.445
  - 0.8049
  guess:
    track: 1.9533
    shoulder_pan_joint: -4.5149
    shoulder_lift_joint: -2.9
