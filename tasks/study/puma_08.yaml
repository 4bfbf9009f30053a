description: 'Study task puma_08 (seed 1) on models/puma_track.urdf.xacro (shoulder_height 0): Cartesian ends, 3 joints planned, track 0.83 m in T = 2.115 s (bare-robot track bound 1.99 s); dynamics-limited: the ILP at selection carries 5.836 kg of the 13.575 kg static capacity.'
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
time: 2.115
joints:
  planned:
  - track
  - waist
  - shoulder
  prescribed:
    elbow:
      start: -2.2223
      goal: -1.9692
      profile: quintic
start:
  position:
  - 1.334
  - -0.1424
  - 0.3405
  guess:
    track: 1.0878
    waist: 2.6171
    shoulder: 0.4152
goal:
  position:
  - 0.3447
  - 0.0616
  - 0.5429
  guess:
    track: 0.258
    waist: -2.5235
    shoulder: 0.7911
