description: 'Study task puma_10 (seed 1) on models/puma_track.urdf.xacro (shoulder_height 0): Cartesian ends, 3 joints planned, track 0.98 m in T = 2.317 s (bare-robot track bound 2.13 s); dynamics-limited: the ILP at selection carries 9.297 kg of the 24.577 kg static capacity.'
xacro_args:
  shoulder_height: 0.0
payload_frame: tool
knots: 50
actuators:
  track:
    K1: 40.62
    K2: 6.15
  waist:
    K1: 10.02
    K2: 1.75
  shoulder:
    K1: 30.0
    K2: 4.68
  elbow:
    K1: 6.67
    K2: 1.45
    bounded: false  # as in tasks/puma_dynamics.yaml: the elbow cannot hold the arm
limits:
  track:
  - 0.0
  - 2.0
  shoulder:
  - -2*pi/3
  - 2*pi/3
tolerances:
  eps1: 0.0001
  eps2: 0.001
  eps3: 0.001
weights:
  W: 1.0e4
max_iterations: 300
time: 2.317
joints:
  planned:
  - track
  - waist
  - shoulder
  prescribed:
    elbow:
      start: -1.8922
      goal: -2.353
      profile: quintic
start:
  position:
  - 0.9053
  - 0.0518
  - 0.5823
  guess:
    track: 0.8891
    waist: -1.8732
    shoulder: 0.8531
goal:
  position:
  - 1.8525
  - -0.1953
  - 0.3305
  guess:
    track: 1.8669
    waist: 1.4972
    shoulder: 0.6415
