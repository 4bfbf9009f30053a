description: 'Study task puma_12 (seed 1) on models/puma_track.urdf.xacro (shoulder_height 0): Cartesian ends, 3 joints planned, track 0.85 m in T = 2.178 s (bare-robot track bound 2.06 s); dynamics-limited: the ILP at selection carries 8.600 kg of the 19.668 kg static capacity.'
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
time: 2.178
joints:
  planned:
  - track
  - waist
  - shoulder
  prescribed:
    elbow:
      start: -2.4623
      goal: -1.9619
      profile: quintic
start:
  position:
  - 1.4771
  - -0.1845
  - 0.2499
  guess:
    track: 1.5976
    waist: 0.9921
    shoulder: 0.5085
goal:
  position:
  - 0.8399
  - 0.0335
  - 0.5467
  guess:
    track: 0.7429
    waist: -2.8089
    shoulder: 0.7953
