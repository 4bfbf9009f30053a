description: 'Study task ur5_03 (seed 1) on models/ur5_track.urdf.xacro: Cartesian ends, 3 joints planned, track 0.93 m in T = 0.847 s (bare-robot track bound 0.72 s); dynamics-limited: the ILP at selection carries 33.291 kg of the 1659.014 kg static capacity.'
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
time: 0.847
joints:
  planned:
  - track
  - shoulder_pan_joint
  - shoulder_lift_joint
  prescribed:
    elbow_joint:
      start: -2.3677
      goal: -2.8421
      profile: quintic
    wrist_1_joint:
      start: 0.0132
      goal: 0.6635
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
  - 0.8009
  - 0.0205
  - 0.5797
  guess:
    track: 0.6935
    shoulder_pan_joint: -1.3285
    shoulder_lift_joint: -0.7468
goal:
  position:
  - 1.5879
  - 0.1025
  - 0.3917
  guess:
    track: 1.6256
    shoulder_pan_joint: 0.341
    shoulder_lift_joint: -1.048
