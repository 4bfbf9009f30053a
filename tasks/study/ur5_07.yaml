description: 'Study task ur5_07 (seed 1) on models/ur5_track.urdf.xacro: Cartesian ends, 3 joints planned, track 0.71 m in T = 1.0 s (bare-robot track bound 0.68 s); dynamics-limited: the ILP at selection carries 18.628 kg of the 21.117 kg static capacity.'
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
time: 1.0
joints:
  planned:
  - track
  - shoulder_pan_joint
  - shoulder_lift_joint
  prescribed:
    elbow_joint:
      start: -1.3422
      goal: -1.8653
      profile: quintic
    wrist_1_joint:
      start: -0.2037
      goal: 0.057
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
  - 2.6835
  - -0.4228
  - 0.7012
  guess:
    track: 2.5184
    shoulder_pan_joint: 2.1859
    shoulder_lift_joint: -1.8253
goal:
  position:
  - 1.3092
  - 0.2101
  - 0.1785
  guess:
    track: 1.8062
    shoulder_pan_joint: -0.1963
    shoulder_lift_joint: -2.5171
