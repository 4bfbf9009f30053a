description: 'Study task puma_09 (seed 1) on models/puma_track.urdf.xacro (shoulder_height 0): Cartesian ends, 3 joints planned, track 1.10 m in T = 2.503 s (bare-robot track bound 2.23 s); dynamics-limited: the ILP at selection carries 10.840 kg of the 15.031 kg static capacity.'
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
time: 2.503
joints:
  planned:
  - track
  - waist
  - shoulder
  prescribed:
    elbow:
      start: -2.101
      goal: -2.1171
      profile: quintic
start:
  position:
  - 0.59
  - -0.2446
  - 0.4163
  guess:
    track: 0.7083
    waist: 1.1204
    shoulder: 0.4722
goal:
  position:
  - 1.883
  - -0.0337
  - 0.4826
  guess:
    track: 1.8045
    waist: 2.7359
    shoulder: 0.8833
