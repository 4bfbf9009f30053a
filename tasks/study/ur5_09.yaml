description: 'Study task ur5_09 (seed 1) on models/ur5_track.urdf.xacro: joint-space ends, 7 joints planned, track 0.99 m in T = 0.894 s (bare-robot track bound 0.77 s); dynamics-limited: the ILP at selection carries 14.516 kg of the 29.576 kg static capacity.'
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
time: 0.894
joints:
  planned:
  - track
  - shoulder_pan_joint
  - shoulder_lift_joint
  - elbow_joint
  - wrist_1_joint
  - wrist_2_joint
  - wrist_3_joint
start:
  joints:
    track: 1.8543
    shoulder_pan_joint: -2.8119
    shoulder_lift_joint: -1.1101
    elbow_joint: -0.648
    wrist_1_joint: -1.8082
    wrist_2_joint: 2.6373
    wrist_3_joint: -2.4697
goal:
  joints:
    track: 0.8623
    shoulder_pan_joint: -0.7602
    shoulder_lift_joint: -1.8774
    elbow_joint: -0.3001
    wrist_1_joint: -1.2384
    wrist_2_joint: 2.2177
    wrist_3_joint: -2.4071
