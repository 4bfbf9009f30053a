description: 'Study task ur5_05 (seed 1) on models/ur5_track.urdf.xacro: Cartesian ends, 3 joints planned, track 1.21 m in T = 0.956 s (bare-robot track bound 0.88 s); dynamics-limited: the ILP at selection carries 9.689 kg of the 17.053 kg static capacity.'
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
time: 0.956
joints:
  planned:
  - track
  - shoulder_pan_joint
  - shoulder_lift_joint
  prescribed:
    elbow_joint:
      start: -1.1446
      goal: -1.8371
      profile: quintic
    wrist_1_joint:
      start: -0.4028
      goal: 0.0928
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
  - 1.0458
  - -0.6405
  - 0.5436
  guess:
    track: 1.158
    shoulder_pan_joint: 1.566
    shoulder_lift_joint: -2.2551
goal:
  position:
  - 2.0747
  - 0.436
  - 0.3194
  guess:
    track: 2.3705
    shoulder_pan_joint: -0.7659
    shoulder_lift_joint: -2.2629
