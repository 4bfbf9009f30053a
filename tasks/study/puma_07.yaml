description: 'Study task puma_07 (seed 1) on models/puma_track.urdf.xacro (shoulder_height 0): Cartesian ends, 3 joints planned, track 0.89 m in T = 2.231 s (bare-robot track bound 2.04 s); dynamics-limited: the ILP at selection carries 7.399 kg of the 8.680 kg static capacity.'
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
time: 2.231
joints:
  planned:
  - track
  - waist
  - shoulder
  prescribed:
    elbow:
      start: -2.4735
      goal: -2.4887
      profile: quintic
start:
  position:
  - 1.1025
  - 0.2727
  - 0.1318
  guess:
    track: 0.977
    waist: -2.0022
    shoulder: 0.0798
goal:
  position:
  - -0.0989
  - 0.0893
  - 0.2477
  guess:
    track: 0.0841
    waist: -0.454
    shoulder: 0.5564
