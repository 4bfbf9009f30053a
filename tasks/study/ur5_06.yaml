description: 'Study task ur5_06 (seed 1) on models/ur5_track.urdf.xacro: Cartesian ends, 3 joints planned, track 0.96 m in T = 0.91 s (bare-robot track bound 0.76 s); dynamics-limited: the ILP at selection carries 7.611 kg of the 15.954 kg static capacity.'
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
time: 0.91
joints:
  planned:
  - track
  - shoulder_pan_joint
  - shoulder_lift_joint
  prescribed:
    elbow_joint:
      start: 1.1299
      goal: 1.1055
      profile: quintic
    wrist_1_joint:
      start: -1.1729
      goal: -1.4368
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
  - 0.8216
  - -0.6477
  - 0.3607
  guess:
    track: 0.6413
    shoulder_pan_joint: -1.4623
    shoulder_lift_joint: -0.975
goal:
  position:
  - 2.0379
  - 0.5589
  - 0.3775
  guess:
    track: 1.6033
    shoulder_pan_joint: 0.755
    shoulder_lift_joint: -0.9632
